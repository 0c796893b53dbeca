"""Double Q-learning (van Hasselt 2010; Sutton & Barto 2018 §6.7, (6.10)).

Two tables; after each step, with probability ½,
Q1(x, u) ← Q1(x, u) + α[r + γ Q2(x', argmax_w Q1(x', w)) − Q1(x, u)], else the same with Q1
and Q2 swapped. One table picks the maximizing input and the other values it, so the noise
that makes max_w Q(x', w) an overestimate in Q-learning (the maximization bias, Example 6.7)
no longer biases the target upwards. Inputs are chosen on (Q1 + Q2)/2, which is also the Q
table reported.
"""

from __future__ import annotations

from typing import Literal

from .driver import Rule, learner
from .settings import ControlConfig


class Config(ControlConfig):
    """Double Q-learning (van Hasselt 2010)."""

    algorithm: Literal["double_q_learning"]


ENTRY = learner(
    "double_q_learning",
    Config,
    Rule("td", "double_q"),
    "two Q tables, one picks argmax, the other values it: no maximization bias",
)
