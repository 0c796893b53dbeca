"""SARSA — on-policy temporal-difference control, (3.114)–(3.117) (Rummery & Niranjan 1994;
Sutton & Barto 2018 §6.4).

From (x, u) the learner observes r and x', chooses u' by the exploration rule on Q, and moves
Q(x, u) ← Q(x, u) + α[r + γ Q(x', u') − Q(x, u)] before acting with u'. The target is the
value of the input actually taken next, so Q approaches the value of the exploring policy
itself: with a constant ε it learns the best ε-greedy policy (on Cliff Walking, the safe path
away from the edge), and with ε → 0 (a schedule) it approaches Q* (Singh et al. 2000).
"""

from __future__ import annotations

from typing import Literal

from .driver import Rule, learner
from .settings import ControlConfig


class Config(ControlConfig):
    """SARSA (3.116)."""

    algorithm: Literal["sarsa"]


ENTRY = learner(
    "sarsa",
    Config,
    Rule("td", "sarsa"),
    "on-policy TD control, Q += α[r + γ Q(x',u') − Q] (3.116)",
)
