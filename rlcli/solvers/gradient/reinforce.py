"""REINFORCE — the stochastic policy gradient (3.142) with reward-to-go (3.148) and an optional
baseline (3.153) (Williams 1992; Sutton & Barto 2018 §13.3–13.4).

Per batch D of episodes sampled from π_θ:
ĝ = (1/|D|) Σ_τ Σ_k γ^k (G_k − b(x_k)) ∇_θ ln π_θ(u_k | x_k), G_k = Σ_{j≥k} γ^{j−k} r_j, then
θ ← θ + αĝ (3.133). ``baseline``: ``none`` (b = 0), ``mean`` (the running mean of all earlier
returns G_k), or ``value`` (a learned V(x): a table on a finite MDP, xᵀPx + c on lqr, regressed
on the returns). The baseline comes from earlier batches only, so ĝ is unbiased for ∇J.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from ..base import FINITE, LQ
from .driver import Agent, Algorithm, Context, Improvement, gradient_learner
from .estimators import Baseline, baseline_values, learn_baseline, score_gradient
from .rollouts import Batch, reward_to_go
from .settings import CriticRate, GradientConfig


class Config(GradientConfig, CriticRate):
    """REINFORCE (3.148) with a baseline (3.153)."""

    algorithm: Literal["reinforce"]
    baseline: Baseline = Field(
        "value", description="none, mean (running mean of returns) or value (a learned V(x)).")


def setup(ctx: Context, agent: Agent) -> None:
    if ctx.config.baseline == "value":  # type: ignore[attr-defined]
        agent.critic = ctx.new_critic()


def improve(ctx: Context, agent: Agent, batch: Batch) -> Improvement:
    config: Config = ctx.config  # type: ignore[assignment]
    G = reward_to_go(batch, ctx.gamma)
    b = baseline_values(agent, batch, config.baseline)
    g = score_gradient(ctx, agent, batch, batch.discounts(ctx.gamma) * (G - b))
    ctx.step_actor(agent, g)
    learn_baseline(agent, batch, config.baseline, G, config.critic_rate)
    return Improvement(g)


ENTRY = gradient_learner(
    "reinforce", Config, Algorithm(Context.on_policy, improve, setup),
    "stochastic policy gradient with reward-to-go (3.148) and a baseline (3.153)",
    FINITE | LQ)
