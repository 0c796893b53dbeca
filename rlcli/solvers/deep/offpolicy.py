"""The loop SAC, TD3 and DDPG share (Lin 1992's experience replay as Stable-Baselines3's
``OffPolicyAlgorithm`` runs it), compiled end to end: act in ``envs`` parallel environments,
store each transition in a replay ring, and every ``train_frequency`` steps — once more than
``learning_starts`` steps were taken — make ``gradient_steps`` updates, each on a batch drawn
uniformly from the ring. Before ``learning_starts`` the actions are uniform over the input box.

Actions live in the learner's normalized box [−1, 1]^m (the replay and the critics see them
there); the system receives centre + half-width · a, which is the ``tanh`` head of
``rlcli.networks.NetworkPolicy``: the learner's actor outputs z and a = tanh(z).

An ``OffPolicyAgent`` gives the learner's part: its initial state (numpy-initialized weights, optimizer
states, as a pytree), its exploring action, one update on a batch, and the deterministic
actor's output layers. An update's losses are NaN where not computed (TD3's delayed actor), and
each logging point reports the mean of each over the updates that computed it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
from pydantic import Field

from . import compiled, replay
from .driver import Trained
from .environment import AnyEnvironment
from .settings import MAX_DEEP_STEPS, DeepConfig, Envs, Fraction, Network, Size

Steps = Annotated[int, Field(ge=0, le=MAX_DEEP_STEPS, strict=True)]


class OffPolicyConfig(DeepConfig):
    """The keys of the replay loop (defaults Stable-Baselines3's)."""

    network: Network = Field(Network(hidden=[256, 256], activation="relu"),
                             description="The actor's and each critic's hidden layers.")
    buffer_size: Size = Field(1_000_000, description="Transitions the replay ring holds.")
    batch_size: Size = Field(256, description="Transitions per update.")
    learning_starts: Steps = Field(
        100, description="Environment steps of uniformly random actions before the first "
                         "update.")
    tau: Fraction = Field(0.005, description="Polyak step of the target networks: "
                          "θ' ← τθ + (1 − τ)θ' after each (critic) update.")
    train_frequency: Size = Field(
        1, description="Environment steps (of all envs at once) between training rounds.")
    gradient_steps: Size = Field(1, description="Updates per training round.")
    envs: Envs = Field(
        1, description="Parallel environments.")


def critic_input(jnp: Any, obs: Any, action: Any) -> Any:
    return jnp.concatenate([obs, action], axis=1)


@dataclass(frozen=True)
class OffPolicyAgent:
    """The learner inside the loop.

    ``state``: the learner's initial pytree. ``act(state, obs, key) -> a`` (b, m) in [−1, 1],
    exploring. ``update(state, batch, key) -> (state, {loss: scalar, NaN if not computed})``.
    ``actor(state) -> layers`` whose output z gives the deterministic action tanh(z)."""

    state: Any
    act: Callable[[Any, Any, Any], Any]
    update: Callable[[Any, Any, Any], tuple[Any, dict[str, Any]]]
    actor: Callable[[Any], Any]
    losses: tuple[str, ...]


def schedule(steps: int, envs: int) -> tuple[int, int]:
    """(logging points, iterations per point): about compiled.LOG_POINTS points, steps // envs
    iterations in all (rounded down to a multiple of the points)."""
    iterations = max(1, steps // envs)
    per = max(1, iterations // compiled.LOG_POINTS)
    return max(1, iterations // per), per


def run(env: AnyEnvironment, config: OffPolicyConfig, rng: np.random.Generator,
        rt: compiled.Runtime, agent: OffPolicyAgent) -> tuple[Trained, Any]:
    """One seed's training (module docstring), and the learner's final state."""
    jax, jnp = rt.jax, rt.jnp
    lax = jax.lax
    envs = config.envs
    points, per = schedule(config.steps, envs)
    iterations = points * per
    m = env.n_inputs
    first = jnp.asarray(env.reset(rng, envs), jnp.float32)
    draws = env.draws(rng, iterations, envs)
    starts = draws.starts.reshape(points, per, envs, -1)
    noise = draws.noise.reshape(points, per, envs, -1)
    key = jax.random.PRNGKey(int(rng.integers(0, 2**31 - 1)))
    capacity = min(config.buffer_size, iterations * envs)
    low, high = (jnp.asarray(bound, jnp.float32) for bound in env.input_box())
    centre, half = (high + low) / 2, (high - low) / 2
    names = agent.losses
    nan = {k: jnp.float32(jnp.nan) for k in names}

    def train_round(state: Any, buffer: replay.Replay, key: Any) -> tuple[Any, Any]:
        def one(state: Any, key: Any) -> tuple[Any, Any]:
            k_sample, k_update = jax.random.split(key)
            batch = replay.sample(jax, buffer, k_sample, config.batch_size)
            return agent.update(state, batch, k_update)

        state, losses = lax.scan(one, state, jax.random.split(key, config.gradient_steps))
        return state, _masked_mean(jnp, losses)

    def iteration(carry: Any, xs: Any) -> tuple[Any, Any]:
        state, env_state, buffer, i, key = carry
        start, w = xs
        key, k_act, k_random, k_train = jax.random.split(key, 4)
        taken = i * envs  # environment steps before this one
        explore = jax.random.uniform(k_random, (envs, m), jnp.float32, -1.0, 1.0)
        a = jnp.where(taken < config.learning_starts, explore,
                      agent.act(state, env.observe(env_state.x), k_act))
        env_state, transition = env.advance(env_state, centre + half * a, start, w)
        buffer = replay.add(jnp, buffer, transition._replace(action=a))
        train = ((i + 1) * envs > config.learning_starts) & ((i + 1) % config.train_frequency
                                                             == 0)
        state, losses = lax.cond(train, lambda s, b, k: train_round(s, b, k),
                                 lambda s, b, k: (s, nan), state, buffer, k_train)
        log = {**compiled.episode_log(transition), **losses}
        return (state, env_state, buffer, i + 1, key), log

    def point(carry: Any, xs: Any) -> tuple[Any, Any]:
        carry, logs = lax.scan(iteration, carry, xs)
        sums = {k: logs[k].sum() for k in ("episodes", "returns", "undiscounted")}
        return carry, {**sums, **_masked_mean(jnp, {k: logs[k] for k in names})}

    buffer = replay.empty(jnp, capacity, env.n_features, (m,), jnp.float32)
    done = compiled.train_loop(rt, point, (agent.state, env.begin(first), buffer, jnp.int32(0),
                                           key), (starts, noise))
    state = done.carry[0]
    log = {k: np.asarray(v) for k, v in done.log.items()}
    returns, undiscounted = compiled.curve_of(log)
    policy = env.policy("tanh", compiled.to_numpy(agent.actor(state)),
                        config.network.activation)
    steps = np.arange(1, len(returns) + 1) * per * envs
    return Trained(policy, steps, returns, undiscounted, {k: log[k] for k in names},
                   done.compile_s, done.train_s, stopped=done.stopped), state


def _masked_mean(jnp: Any, values: dict[str, Any]) -> dict[str, Any]:
    """Each loss's mean over its leading axis, ignoring NaN (NaN where all are)."""
    out = {}
    for k, v in values.items():
        known = ~jnp.isnan(v)
        n = known.sum()
        out[k] = jnp.where(n > 0, jnp.where(known, v, 0.0).sum() / jnp.maximum(n, 1), jnp.nan)
    return out
