"""Expected SARSA (van Seijen et al. 2009; Sutton & Barto 2018 §6.6, (6.9)).

Q(x, u) ← Q(x, u) + α[r + γ Σ_w π(w | x') Q(x', w) − Q(x, u)], the expectation taken under the
exploration policy π (ε-greedy, softmax, or UCB's choice). It removes the variance SARSA adds by
sampling u', so larger step sizes work (α = 1 on deterministic problems); with a greedy target
policy it would be Q-learning.
"""

from __future__ import annotations

from typing import Literal

from .driver import Rule, learner
from .settings import ControlConfig


class Config(ControlConfig):
    """Expected SARSA (Sutton & Barto 2018, (6.9))."""

    algorithm: Literal["expected_sarsa"]


ENTRY = learner(
    "expected_sarsa",
    Config,
    Rule("td", "expected_sarsa"),
    "TD control towards r + γ Σ π(w|x') Q(x',w) (S&B (6.9))",
)
