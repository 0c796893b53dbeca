"""Watkins's Q(λ) — Q-learning with eligibility traces (Watkins 1989; Sutton & Barto 2018
§12.10; 1st ed. §7.6).

The TD error is Q-learning's, δ = r + γ max_w Q(x', w) − Q(x, u); every pair with a trace moves,
Q ← Q + α δ e, and traces decay, e ← γλe, as long as the learner keeps acting greedily. After
an exploratory input (u' not among the maximizers of Q(x', ·)) the greedy policy being learned
would not have taken that path, so all traces are cut to 0.
"""

from __future__ import annotations

from typing import Literal

from .driver import Rule, learner
from .settings import TraceConfig


class Config(TraceConfig):
    """Watkins's Q(λ) with accumulating or replacing traces."""

    algorithm: Literal["q_lambda"]


ENTRY = learner(
    "q_lambda",
    Config,
    Rule("td", "q_learning"),
    "Watkins's Q(λ): Q-learning with traces, cut after exploratory inputs",
)
