"""The experience-replay buffer of DQN, DDPG, TD3 and SAC (Lin 1992; Mnih et al. 2015), as
arrays in the compiled loop: a ring of ``capacity`` transitions that overwrites the oldest once
full, sampled uniformly (with replacement) over the transitions it holds."""

from __future__ import annotations

from typing import Any, NamedTuple

from .environment import Transition

Array = Any


class Replay(NamedTuple):
    """obs (N, f), action (N, …), reward (N,), next_obs (N, f), terminated (N,); ``size`` the
    transitions held, ``position`` where the next one goes."""

    obs: Array
    action: Array
    reward: Array
    next_obs: Array
    terminated: Array
    size: Array
    position: Array


def empty(jnp: Any, capacity: int, features: int, action_shape: tuple[int, ...],
          action_dtype: Any) -> Replay:
    return Replay(jnp.zeros((capacity, features), jnp.float32),
                  jnp.zeros((capacity, *action_shape), action_dtype),
                  jnp.zeros(capacity, jnp.float32),
                  jnp.zeros((capacity, features), jnp.float32),
                  jnp.zeros(capacity, bool), jnp.int32(0), jnp.int32(0))


def add(jnp: Any, buffer: Replay, t: Transition) -> Replay:
    """The b transitions of one step of b environments, at the next b places of the ring."""
    capacity = buffer.reward.shape[0]
    b = t.reward.shape[0]
    where = (buffer.position + jnp.arange(b)) % capacity
    return Replay(buffer.obs.at[where].set(t.obs), buffer.action.at[where].set(t.action),
                  buffer.reward.at[where].set(t.reward),
                  buffer.next_obs.at[where].set(t.next_obs),
                  buffer.terminated.at[where].set(t.terminated),
                  jnp.minimum(buffer.size + b, capacity), (buffer.position + b) % capacity)


def sample(jax: Any, buffer: Replay, key: Array, batch: int) -> Replay:
    """``batch`` transitions drawn uniformly, with replacement, from those held (size ≥ 1)."""
    index = jax.random.randint(key, (batch,), 0, buffer.size)
    return Replay(buffer.obs[index], buffer.action[index], buffer.reward[index],
                  buffer.next_obs[index], buffer.terminated[index], buffer.size,
                  buffer.position)
