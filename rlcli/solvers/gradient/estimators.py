"""The score-function estimate every stochastic policy gradient shares (3.152):
ĝ = (1/|D|) Σ_{τ∈D} Σ_k w_k ∇_θ ln π_θ(u_k | x_k), the weights w_k being what distinguishes the
algorithms — γ^k(G_k − b(x_k)) for REINFORCE (3.148), (3.153), γ^kA_k for actor-critic (3.154),
γ^kρ_{0:k}(G̃_k − b(x_k)) off-policy (3.165) — and the baselines b of (3.153)."""

from __future__ import annotations

from typing import Literal

import numpy as np

from .driver import Agent, Context
from .rollouts import Batch

Baseline = Literal["none", "mean", "value"]


def score_gradient(ctx: Context, agent: Agent, batch: Batch, weights: np.ndarray) -> np.ndarray:
    """ĝ of (3.152) for per-step weights (T, E) over the batch's episodes."""
    k, e = batch.samples()
    return ctx.policy.score(agent.theta, batch.x[k, e], batch.u[k, e],
                            weights[k, e]) / batch.episodes


def baseline_values(agent: Agent, batch: Batch, kind: Baseline) -> np.ndarray | float:
    """b(x_k) of (3.153), from the batches before this one (so ĝ stays unbiased)."""
    if kind == "mean":
        return agent.baseline
    if kind == "value":
        assert agent.critic is not None
        return agent.critic.values(batch.x)
    return 0.0


def learn_baseline(agent: Agent, batch: Batch, kind: Baseline,
                   targets: np.ndarray, rate: float) -> None:
    """After the update: the running mean of the targets, or the critic's regression on them."""
    k, e = batch.samples()
    if kind == "mean" and len(k):
        total = agent.baseline_count + len(k)
        agent.baseline += (targets[k, e].sum() - len(k) * agent.baseline) / total
        agent.baseline_count = total
    elif kind == "value":
        assert agent.critic is not None
        agent.critic.fit(batch.x[k, e], targets[k, e], rate)
