"""Every-visit Monte Carlo — control (3.111)–(3.113) and prediction (Sutton & Barto 2018
§§5.1–5.4).

Each episode is played to its end; walking it backwards, R_k = r_k + γR_{k+1} (3.111) is the
return from step k, and every visit of (x_k, u_k) moves Q(x_k, u_k) ← Q + α[R_k − Q] (3.113):
with the default α = 1/N(x, u) that is the running mean of all returns seen from the pair.
No bootstrapping — except where a time limit cuts an episode: a truncation is not a
termination, so the missing tail is the current estimate of the state it stopped in.

``monte_carlo`` is control: the inputs come from the exploration rule on Q, which improves as Q
does (generalized policy iteration, (3.105)). ``monte_carlo_prediction`` evaluates the spec's
``policy:`` instead — V^π(x) and Q^π(x, u) as averages of the returns from each visit, the
every-visit estimator of Sutton & Barto's Example 6.2 — and the result compares them with the
exact V^π of (3.65).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from ...schedules import RateSchedule, VisitsSchedule
from .driver import Rule, learner
from .settings import ControlConfig, LearnerConfig

_VISITS = VisitsSchedule.model_validate({"kind": "visits"})
_ALPHA = "Step size α ∈ (0, 1] or a schedule; default {kind: visits}, the running mean (3.113)."


class Config(ControlConfig):
    """Every-visit Monte Carlo control (3.111)–(3.113)."""

    algorithm: Literal["monte_carlo"]
    alpha: RateSchedule = Field(_VISITS, description=_ALPHA)


class PredictionConfig(LearnerConfig):
    """Every-visit Monte Carlo prediction of the spec's ``policy:``."""

    algorithm: Literal["monte_carlo_prediction"]
    alpha: RateSchedule = Field(_VISITS, description=_ALPHA)


ENTRY = learner(
    "monte_carlo",
    Config,
    Rule("mc"),
    "every-visit Monte Carlo control: Q ← mean of the returns (3.111)–(3.113)",
)
PREDICTION_ENTRY = learner(
    "monte_carlo_prediction",
    PredictionConfig,
    Rule("mc", predicts=True),
    "every-visit Monte Carlo estimate of V^π and Q^π of the spec's policy",
)
