"""SARSA(λ) — SARSA with eligibility traces (Sutton & Barto 2018 §12.7; 1st ed. §7.5).

Every step computes SARSA's TD error δ = r + γQ(x', u') − Q(x, u), marks the pair just taken
(accumulating: e(x, u) += 1; replacing: e(x, u) = 1), moves every pair with a trace,
Q ← Q + α δ e, and decays the traces, e ← γλe. Credit for a reward thus flows back along the
whole recent path at once: λ = 0 is one-step SARSA, λ → 1 approaches Monte Carlo.
"""

from __future__ import annotations

from typing import Literal

from .driver import Rule, learner
from .settings import TraceConfig


class Config(TraceConfig):
    """SARSA(λ) with accumulating or replacing traces."""

    algorithm: Literal["sarsa_lambda"]


ENTRY = learner(
    "sarsa_lambda",
    Config,
    Rule("td", "sarsa"),
    "SARSA with eligibility traces e ← γλe (accumulating or replacing)",
)
