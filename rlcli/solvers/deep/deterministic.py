"""The deterministic policy gradient with a learned critic — the kernel of TD3 and DDPG, which
configure it (``td3.py``, ``ddpg.py``) — on the shared replay loop (``offpolicy.py``).

The actor is μ_φ(x) = tanh(f_φ(x)) ∈ (−1, 1)^m (the system gets centre + half-width · μ);
its gradient is the chapter's deterministic policy gradient (3.162) (§3.4.7; Silver et al.
2014), ∇_φ J ≈ E_B[∇_φ μ_φ(x) ∇_a Q_θ1(x, a)|_{a=μ_φ(x)}], the gradient of E_B[Q_θ1(x, μ_φ(x))],
with the critic fit off-policy to a bootstrapped target from target networks:

    critics Q_θ1..Q_θc (c = ``critics``), targets θ'_i ← θ_i, φ' ← φ; n ← 0
    loop: act a = clip(μ_φ(x) + ε, −1, 1), ε ~ N(0, σ_explore²) (in half-widths)
    each update on a batch B:  n ← n + 1
        ã' = clip(μ_φ'(x') + clip(ξ, −c_ξ, c_ξ), −1, 1), ξ ~ N(0, σ_target²)   (smoothing)
        y  = r + γ (1 − terminal) min_i Q_θ'i(x', ã')                        (clipped double Q)
        critics: J(θ) = Σ_i E_B[(Q_θi(x, a) − y)²]             → Adam step on θ
        if n mod d = 0:                                                       (delayed)
            actor: J(φ) = −E_B[Q_θ1(x, μ_φ(x))]                  → Adam step on φ
            targets: θ'_i ← τθ_i + (1 − τ)θ'_i,  φ' ← τφ + (1 − τ)φ'

TD3 (Fujimoto et al. 2018): c = 2, d = 2, σ_target = 0.2, c_ξ = 0.5. DDPG (Lillicrap et al.
2016): c = 1, d = 1, no smoothing — Stable-Baselines3's DDPG is this TD3 configuration, and so
is rlcli's. Both explore with Gaussian noise (SB3's NormalActionNoise) as the Zoo's Pendulum-v1
entries do (the original DDPG used an Ornstein-Uhlenbeck process).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
from pydantic import Field

from ...networks import mlp
from ...spec import Real
from . import compiled
from .compiled import polyak
from .driver import Trained
from .environment import AnyEnvironment
from .offpolicy import OffPolicyAgent, OffPolicyConfig, critic_input, run
from .settings import Network, Positive

ACTOR_GAIN = 0.01  # the actor's output layer starts near μ = 0
Noise = Annotated[Real, Field(ge=0.0, le=10.0)]


class DeterministicConfig(OffPolicyConfig):
    """Keys TD3 and DDPG share (defaults Stable-Baselines3's TD3 and DDPG: its MLP policy's
    [400, 300] networks, Fujimoto et al.'s)."""

    network: Network = Field(Network(hidden=[400, 300], activation="relu"),
                             description="The actor's and each critic's hidden layers.")
    learning_rate: Positive = Field(1e-3, description="Adam's step size (actor and critics).")
    exploration_noise: Noise = Field(
        0.1, description="σ of the Gaussian added to the actor's action while training, in "
                         "half-widths of the input box.")


@dataclass(frozen=True)
class DeterministicVariant:
    """What makes the deterministic actor-critic kernel TD3 or DDPG."""

    critics: int
    policy_delay: int
    target_noise: float
    target_noise_clip: float


def smoothed_target(jnp: Any, reward: Any, terminated: Any, q_next: list[Any], gamma: float) -> Any:
    """y = r + γ (1 − terminal) min_i Q'_i(x', ã') from the target critics' values at ã'."""
    low = q_next[0]
    for q in q_next[1:]:
        low = jnp.minimum(low, q)
    return reward + gamma * (1.0 - terminated.astype(jnp.float32)) * low


def target_action(jnp: Any, mu_next: Any, xi: Any, variant: DeterministicVariant) -> Any:
    """ã' = clip(μ'(x') + clip(σ_target ξ, −c, c), −1, 1) for standard normal ξ."""
    noise = jnp.clip(variant.target_noise * xi, -variant.target_noise_clip,
                     variant.target_noise_clip)
    return jnp.clip(mu_next + noise, -1.0, 1.0)


def make_agent(env: AnyEnvironment, config: DeterministicConfig, rng: np.random.Generator,
               jax_modules: Any, variant: DeterministicVariant) -> OffPolicyAgent:
    jax, jnp, optax = jax_modules
    lax = jax.lax
    m, f = env.n_inputs, env.n_features
    hidden, activation = list(config.network.hidden), config.network.activation
    gamma = float(config.discount or env.model.discount)
    optimizer = compiled.optimizer(optax, config.learning_rate, config.max_grad_norm)
    actor = compiled.network(rng, jnp, [f, *hidden, m], ACTOR_GAIN)
    critics = [compiled.network(rng, jnp, [f + m, *hidden, 1], 1.0)
               for _ in range(variant.critics)]
    state = {"actor": actor, "critics": critics, "actor_target": actor,
             "critic_targets": critics, "opt_actor": optimizer.init(actor),
             "opt_critics": optimizer.init(critics), "n": jnp.int32(0)}

    def mu(layers: Any, obs: Any) -> Any:
        return jnp.tanh(mlp(jnp, layers, obs, activation))

    def q(layers: Any, obs: Any, a: Any) -> Any:
        return mlp(jnp, layers, critic_input(jnp, obs, a), activation)[:, 0]

    def act(state: Any, obs: Any, key: Any) -> Any:
        a = mu(state["actor"], obs)
        eps = config.exploration_noise * jax.random.normal(key, a.shape, jnp.float32)
        return jnp.clip(a + eps, -1.0, 1.0)

    def update(state: Any, batch: Any, key: Any) -> tuple[Any, dict[str, Any]]:
        n = state["n"] + 1
        xi = jax.random.normal(key, batch.action.shape, jnp.float32)
        a_next = target_action(jnp, mu(state["actor_target"], batch.next_obs), xi, variant)
        y = lax.stop_gradient(smoothed_target(
            jnp, batch.reward, batch.terminated,
            [q(c, batch.next_obs, a_next) for c in state["critic_targets"]], gamma))

        def critic_loss(critics: Any) -> Any:
            return sum(((q(c, batch.obs, batch.action) - y) ** 2).mean() for c in critics)

        q_loss, g = jax.value_and_grad(critic_loss)(state["critics"])
        step, opt_critics = optimizer.update(g, state["opt_critics"], state["critics"])
        critics = optax.apply_updates(state["critics"], step)

        def delayed(s: dict[str, Any]) -> tuple[dict[str, Any], Any]:
            loss, g = jax.value_and_grad(
                lambda a: -q(critics[0], batch.obs, mu(a, batch.obs)).mean())(s["actor"])
            step, opt_actor = optimizer.update(g, s["opt_actor"], s["actor"])
            actor = optax.apply_updates(s["actor"], step)
            return ({**s, "actor": actor, "opt_actor": opt_actor,
                     "actor_target": polyak(jax, config.tau, actor, s["actor_target"]),
                     "critic_targets": polyak(jax, config.tau, critics, s["critic_targets"])},
                    loss)

        s = {**state, "critics": critics, "opt_critics": opt_critics, "n": n}
        if variant.policy_delay == 1:
            s, pi_loss = delayed(s)
        else:
            s, pi_loss = lax.cond(n % variant.policy_delay == 0, delayed,
                                  lambda s: (s, jnp.float32(jnp.nan)), s)
        return s, {"q_loss": q_loss, "actor_loss": pi_loss}

    return OffPolicyAgent(state, act, update, lambda s: s["actor"], ("q_loss", "actor_loss"))


def train(env: AnyEnvironment, config: DeterministicConfig, rng: np.random.Generator,
          rt: compiled.Runtime, variant: DeterministicVariant) -> Trained:
    return run(env, config, rng, rt, make_agent(env, config, rng, rt[:3], variant))[0]
