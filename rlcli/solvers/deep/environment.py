"""A continuous system as the deep learners see it, inside their compiled loops: the system's
own pure step (``ContinuousModel.step``, written in ``Ops``) run under ``jax.numpy`` on a batch
of parallel environments, with Gymnasium's vector semantics — an episode that ends (terminated,
or truncated at the time limit) starts again at once from p(x0), and the transition keeps the
state it ended in, so a truncation bootstraps from V(x_T) and a termination from 0.

The randomness of the environment is drawn *outside* the compiled region, from the run's seeded
numpy Generator, as exact draws of the system's own distributions: one candidate start state
per (step, environment) — used where that environment's episode ends — and the process noise.
A compiled loop takes them as the arrays it scans over, so the same seed gives the same run,
and the start distribution is the system's, whatever its code (``ContinuousModel.initial``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from ...continuous import ContinuousModel, Ops
from ...networks import feature_count, features

Array = Any


class EnvState(NamedTuple):
    """The parallel environments between steps: states (b, n), steps into the episode (b,),
    and the episode's discounted and plain returns so far (b,)."""

    x: Array
    t: Array
    discounted: Array
    undiscounted: Array


class Transition(NamedTuple):
    """One step of every environment. ``next_obs`` is the state the step reached (before a
    reset), ``terminated`` ends the return there, ``done`` (terminated or truncated) ends the
    episode; ``episode_return`` / ``episode_undiscounted`` are the finished episode's returns
    where ``done``, 0 elsewhere."""

    obs: Array
    action: Array
    reward: Array
    next_obs: Array
    terminated: Array
    done: Array
    episode_return: Array
    episode_undiscounted: Array


class Draws(NamedTuple):
    """The environment's randomness for ``steps`` steps of ``envs`` environments: candidate
    start states (steps, envs, n) and process noise (steps, envs, n) (zeros: no noise)."""

    starts: np.ndarray
    noise: np.ndarray


@dataclass(frozen=True, eq=False)
class Environment:
    """The batched environment of ``model`` in the array library ``jnp``."""

    model: ContinuousModel
    jnp: Any

    @property
    def ops(self) -> Ops:
        return Ops(self.jnp)

    @property
    def n_features(self) -> int:
        return feature_count(self.model.periodic)

    @property
    def n_actions(self) -> int:
        """Discrete actions offered (0 for an input box)."""
        return 0 if self.model.actions is None else len(self.model.actions)

    @property
    def n_inputs(self) -> int:
        return self.model.n_inputs

    def observe(self, x: Array) -> Array:
        return features(self.jnp, x, self.model.periodic)

    def draws(self, rng: np.random.Generator, steps: int, envs: int) -> Draws:
        """Exact draws of p(x0) and of the noise, float32 as the loop computes."""
        n = self.model.n_states
        starts = self.model.reset(rng, steps * envs).reshape(steps, envs, n)
        noise = (np.zeros((steps, envs, n)) if self.model.noise is None else
                 self.model.noise.draw(rng, steps * envs, n).reshape(steps, envs, n))
        return Draws(starts.astype(np.float32), noise.astype(np.float32))

    def reset(self, starts: np.ndarray) -> EnvState:
        jnp = self.jnp
        zeros = jnp.zeros(len(starts), jnp.float32)
        return EnvState(jnp.asarray(starts, jnp.float32), jnp.zeros(len(starts), jnp.int32),
                        zeros, zeros)

    def inputs(self, action: Array) -> Array:
        """The system's input u (b, m) for the learner's action: an index into the discrete
        actions, or a point clipped into the input box (Gymnasium's continuous envs clip)."""
        jnp, model = self.jnp, self.model
        if model.actions is not None:
            return jnp.asarray(model.actions, jnp.float32)[action]
        return jnp.clip(action, jnp.asarray(model.input_low, jnp.float32),
                        jnp.asarray(model.input_high, jnp.float32))

    def step(self, state: EnvState, action: Array, start: Array,
             noise: Array) -> tuple[EnvState, Transition]:
        """Every environment one step on, each ended episode restarted from ``start``."""
        jnp, model = self.jnp, self.model
        w = None if model.noise is None else noise
        x_next, reward, terminated = model.step(self.ops, state.x, self.inputs(action), w)
        reward = jnp.asarray(reward, jnp.float32) * jnp.ones(len(state.t), jnp.float32)
        terminated = jnp.asarray(terminated, bool) & jnp.ones(len(state.t), bool)
        t = state.t + 1
        done = terminated | (t >= model.max_steps)
        discounted = state.discounted + reward * jnp.float32(model.discount) ** state.t
        undiscounted = state.undiscounted + reward
        zero = jnp.zeros_like(reward)
        transition = Transition(
            self.observe(state.x), action, reward, self.observe(x_next), terminated, done,
            jnp.where(done, discounted, zero), jnp.where(done, undiscounted, zero))
        after = EnvState(jnp.where(done[:, None], start, x_next), jnp.where(done, 0, t),
                         jnp.where(done, zero, discounted), jnp.where(done, zero, undiscounted))
        return after, transition
