"""Proximal policy optimization with clipping — Algorithm 5 of the reference chapter (§3.4.10;
Schulman et al. 2017), with generalized advantage estimation (Schulman et al. 2016).

Per batch D sampled from π_old = π_θ:

1. GAE(λ) advantages Â_k = Σ_j (γλ)^j δ_{k+j} (3.169)–(3.171) from the critic V_φ, and the
   λ-returns R_k(λ) = Â_k + V_φ(x_k) (3.168) as the critic's targets; Â normalized to mean 0,
   standard deviation 1 over the batch (``normalize_advantages``).
2. ``epochs`` passes over the batch in shuffled minibatches of ``minibatch`` steps, each one
   ascent step on the clipped surrogate (3.173) L = mean min(l_kÂ_k, clip(l_k, ε)Â_k), with the
   likelihood ratio l_k = π_θ(u_k | x_k)/π_old(u_k | x_k) (3.174) and clip (3.175), plus
   ``entropy_coef``·mean H(π_θ(· | x_k)). With natural steps (the default on lqr) the
   update's steps share one step of KL α along the surrogate's gradient at θ_old, F weighing
   every sample alike, as the surrogate does.
3. The critic is fit by regression on the λ-returns (Algorithm 5, line 11), moving
   ``critic_rate`` of the way to the batch's least-squares fit. The actor and the critic have
   separate parameters, so a value-loss coefficient — which weighs the two losses of a shared
   network — would only rescale the critic's gradient, and under Adam not even that (measured:
   0.5 and 5 gave identical runs); the regression of line 11 replaces it.

∇L = mean l_kÂ_k∇ ln π_θ where a sample is not clipped away, 0 where it is; at θ = θ_old every
l_k = 1 and ∇L is the plain policy gradient with advantages Â (which the trace scores against
∇J). Diagnostics per update: the approximate KL divergence E[(l − 1) − ln l] between π_old and
the final π_θ (Schulman's estimator, as in Stable-Baselines3), the fraction of samples clipped
in the last epoch, and the entropy.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, field_validator

from ...errors import Issue, SpecError
from ...schedules import ConstantSchedule, Schedule, check_range
from ...schedules import value as schedule_value
from ...spec import Real
from ..base import FINITE, LQ, Solution, Task
from ..deep import driver as deep
from ..deep.ppo import ALGORITHM as NETWORK_PPO
from ..deep.ppo import NETWORK_KEYS, NetworkKeys
from .driver import Agent, Algorithm, Context, Improvement, gradient_learner
from .rollouts import Batch, gae
from .settings import CriticRate, GradientConfig


class Config(GradientConfig, CriticRate, NetworkKeys):
    """PPO-clip (Algorithm 5) with GAE(λ): softmax or linear policies on finite MDPs and lqr,
    network policies on continuous systems (``rlcli.solvers.deep.ppo``)."""

    algorithm: Literal["ppo"]
    gae_lambda: Annotated[Real, Field(ge=0.0, le=1.0)] = Field(
        0.95, description="λ ∈ [0, 1] of GAE (3.169): 0 the TD residual, 1 the Monte Carlo "
                          "advantage.")
    clip: Schedule = Field(
        ConstantSchedule(kind="constant", value=0.2),
        description="ε > 0 of clip(l, ε) (3.175): a number, or a schedule over the budget "
                    "(which may fall to 0: ε is taken before each update, never at the end).")
    epochs: Annotated[int, Field(ge=1, le=1000, strict=True)] = Field(
        10, description="Passes over each batch.")
    minibatch: Annotated[int, Field(ge=1, strict=True)] = Field(
        2048, description="Steps per ascent step (the batch's steps if fewer). Small "
                          "minibatches cost a Python-level step each: on Frozen Lake 4×4, 64 "
                          "took 7× longer than one minibatch per epoch and learned less.")
    entropy_coef: Annotated[Real, Field(ge=0.0)] = Field(
        0.0, description="Weight of the entropy bonus H(π(· | x)).")
    normalize_advantages: bool = Field(True, description="Â to mean 0, std 1 per batch.")

    @field_validator("clip")
    @classmethod
    def _clip_range(cls, v: Any) -> Any:
        """ε > 0 where the run starts (ε = 0 allows no change of the policy); a schedule may
        fall to 0 at the end of the budget, which no update reaches."""
        first = v.value if v.kind == "constant" else v.start
        if not first > 0:
            where = "" if v.kind == "constant" else " at the start"
            raise ValueError(f"clip must be greater than 0{where}, got {first:g}")
        return check_range(v, 0.0, float("inf"), open_low=False, what="clip")


def surrogate_weights(ratio: np.ndarray, advantages: np.ndarray, clip: float) -> np.ndarray:
    """w with ∇_θ L = Σ_k w_k ∇_θ ln π_θ(u_k | x_k) for L = Σ_k min(l_kÂ_k, clip(l_k, ε)Â_k)
    (3.173): since ∇l = l∇ ln π, w_k = l_kÂ_k where the unclipped term is the minimum, and 0
    where the min takes the clipped term, which is constant in θ — l beyond 1 ± ε on the side
    that the advantage favours."""
    cut = (np.abs(ratio - 1.0) > clip) & ((advantages > 0) == (ratio > 1.0))
    return np.where(cut, 0.0, ratio * advantages)


def setup(ctx: Context, agent: Agent) -> None:
    agent.critic = ctx.new_critic()


def improve(ctx: Context, agent: Agent, batch: Batch) -> Improvement:
    config: Config = ctx.config  # type: ignore[assignment]
    critic, policy = agent.critic, ctx.policy
    assert critic is not None
    k, e = batch.samples()
    if not len(k):  # every episode started in a terminal state: nothing to learn from
        return Improvement(np.zeros_like(agent.theta),
                           {"approx_kl": 0.0, "clip_fraction": 0.0, "entropy": 0.0})
    A = gae(batch, critic.values(batch.x), critic.values(batch.x_next), ctx.gamma,
            config.gae_lambda)[k, e]
    returns = A + critic.values(batch.x)[k, e]
    if config.normalize_advantages and len(A) > 1:
        A = (A - A.mean()) / (A.std() + 1e-8)
    x, u, old = batch.x[k, e], batch.u[k, e], batch.logp[k, e]
    n = len(A)
    g0 = policy.score(agent.theta, x, u, A) / max(n, 1)  # ∇L at θ_old: every ratio is 1
    size = min(config.minibatch, n)
    done = agent.steps if ctx.by_steps else agent.episodes
    clip = schedule_value(config.clip, done, ctx.total)
    clipped = 0.0
    # natural steps (lqr): the epochs' steps share one step of KL α along g0, each less as its
    # samples are clipped away
    agent.actor.plan(g0, ctx.learning_rate(agent), config.epochs * -(-n // size))
    for _ in range(config.epochs):
        order = agent.rng.permutation(n)
        clipped = 0.0
        for start in range(0, n, size):
            mb = order[start:start + size]
            ratio = np.exp(policy.log_prob(policy.dist(agent.theta), x[mb], u[mb]) - old[mb])
            clipped += float((np.abs(ratio - 1.0) > clip).sum())
            g = policy.score(agent.theta, x[mb], u[mb],
                             surrogate_weights(ratio, A[mb], clip))
            if config.entropy_coef:
                g = g + config.entropy_coef * policy.entropy_gradient(
                    agent.theta, x[mb], np.ones(len(mb)))
            ctx.step_actor(agent, g / len(mb))
    critic.fit(x, returns, config.critic_rate)
    dist = policy.dist(agent.theta)
    log_ratio = policy.log_prob(dist, x, u) - old
    kl = float(np.mean(np.expm1(log_ratio) - log_ratio)) if n else 0.0
    entropy = float(policy.entropy(dist, x).mean()) if n else 0.0
    return Improvement(g0, {"approx_kl": kl, "clip_fraction": clipped / max(n, 1),
                            "entropy": entropy})


# Keys of the softmax and linear policies' learner that a network policy has no use for.
# Each with what stands for it there.
POLICY_GRADIENT_KEYS = {
    "actor": "a network policy is set up by `network`",
    "critic_rate": "a network policy's critic is a network, fit in the same loss",
    "batch": "a network policy has `envs` × `rollout_steps` steps a batch",
    "episodes": "the budget of a network policy is `steps`",
    "optimizer": "the network's optimizer is Adam",
    "max_steps": "the system's own time limit is problem.max_steps",
}


def uses_network(model: Any, config: Config) -> bool:
    """A network policy on a continuous system, or on a finite MDP when ``network`` is given
    (its states one-hot); else the softmax (finite) or linear-Gaussian (lqr) policy."""
    return model.family in ("continuous", "simulator") or (
        model.family == "finite" and "network" in config.model_fields_set)


def _check(model: Any, config: Config, directory: Any) -> None:
    """The keys fit the policy the model calls for, then that policy's own checks."""
    given = config.model_fields_set
    if not uses_network(model, config):
        for key in (k for k in NETWORK_KEYS if k in given):
            hint = (" (add network: to train a network on one-hot states)"
                    if model.family == "finite" else "")
            raise SpecError(Issue(("solver", key), (
                f"{key} sets up a network policy, which ppo trains on a continuous system or, "
                f"given `network`, a finite MDP; here it learns a "
                f"{'softmax' if model.family == 'finite' else 'linear-Gaussian'} policy{hint}"),
                key=True))
        _POLICY_GRADIENT.check(model, config, directory)  # type: ignore[misc]
        return
    finite = model.family == "finite"
    for key, why in POLICY_GRADIENT_KEYS.items():
        if key in given and not (finite and key == "max_steps"):
            raise SpecError(Issue(("solver", key), (
                f"{key} applies to ppo's softmax and linear policies; for a network policy "
                f"{why}"), key=True))
    deep.check_actions("ppo", NETWORK_PPO, model, config)
    if "log_std_init" in given and (model.family == "finite" or model.discrete):
        raise SpecError(Issue(("solver", "log_std_init"), (
            "log_std_init sets the Gaussian policy's σ on an input box; these inputs are "
            "discrete (a categorical policy)"), key=True))


def _solve(model: Any, config: Config, task: Task) -> Solution:
    if uses_network(model, config):
        return deep.solve("ppo", NETWORK_PPO, model, config, task)
    return _POLICY_GRADIENT.solve(model, config, task)


_POLICY_GRADIENT = gradient_learner(
    "ppo", Config, Algorithm(Context.on_policy, improve, setup, fisher_weights="uniform"),
    "PPO-clip, Algorithm 5: clipped surrogate (3.173) with GAE(λ) (3.169), minibatch epochs; "
    "softmax (finite), linear-Gaussian (lqr) or network policies (continuous systems)",
    FINITE | LQ)
ENTRY = replace(_POLICY_GRADIENT, solve=_solve, check=_check,
                families=_POLICY_GRADIENT.families | {"continuous", "simulator"})
