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

from ... import envs
from ...continuous import ContinuousModel, Ops
from ...models import FiniteMDP, ensure_fits
from ...networks import Layers, NetworkPolicy, feature_count, features
from ...sampler import Sampler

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
    actions: np.ndarray | None = None  # (k, m) the inputs of a discretized box; else the model's

    @property
    def choices(self) -> np.ndarray | None:
        """The inputs the learner picks among by index, or None for the box itself."""
        return self.model.actions if self.actions is None else self.actions

    @property
    def ops(self) -> Ops:
        return Ops(self.jnp)

    @property
    def n_features(self) -> int:
        return feature_count(self.model.periodic)

    @property
    def n_actions(self) -> int:
        """Discrete actions offered (0 for an input box)."""
        return 0 if self.choices is None else len(self.choices)

    @property
    def n_inputs(self) -> int:
        return self.model.n_inputs

    def observe(self, x: Array) -> Array:
        return features(self.jnp, x, self.model.periodic)

    def draws(self, rng: np.random.Generator, steps: int, envs: int) -> Draws:
        """Exact draws of p(x0) and of the noise (none: a zero-width array), float32 as the
        loop computes; refused, before drawing, where they would not fit in memory."""
        n, count = self.model.n_states, steps * envs
        noisy = self.model.noise is not None
        ensure_fits(count * n * 12 * (1 + noisy), "the environment's draws for this budget")
        starts = self.model.reset(rng, count).astype(np.float32).reshape(steps, envs, n)
        noise = (self.model.noise.draw(rng, count, n).astype(np.float32).reshape(steps, envs, n)
                 if self.model.noise is not None else np.zeros((steps, envs, 0), np.float32))
        return Draws(starts, noise)

    def input_box(self) -> tuple[np.ndarray, np.ndarray]:
        """The inputs' bounds (low, high), (m,) each."""
        return self.model.input_low, self.model.input_high

    def policy(self, head: str, layers: Layers, activation: str) -> NetworkPolicy:
        """The trained network (numpy weights) as the system's controller."""
        m = self.model
        return NetworkPolicy(head, layers, activation, m.periodic, m.input_low, m.input_high,
                             self.choices)

    def reset(self, rng: np.random.Generator, count: int) -> np.ndarray:
        """``count`` states drawn from p(x0), (count, n)."""
        return self.model.reset(rng, count)

    def inputs(self, action: Array) -> Array:
        """The system's input u (b, m) for the learner's action: an index into the discrete
        actions, or a point clipped into the input box (Gymnasium's continuous envs clip)."""
        jnp, model = self.jnp, self.model
        if self.choices is not None:
            return jnp.asarray(self.choices, jnp.float32)[action]
        return jnp.clip(action, jnp.asarray(model.input_low, jnp.float32),
                        jnp.asarray(model.input_high, jnp.float32))

    @property
    def max_steps(self) -> int:
        return self.model.max_steps

    def step(self, noise: Array, x: Array, u: Array) -> tuple[Array, Array, Array]:
        """(x', r, terminated) of the system's own step for each (x[i], u[i]), ``noise`` the
        process noise drawn for it (``draws``)."""
        jnp, model = self.jnp, self.model
        w = None if model.noise is None else noise
        x_next, reward, terminated = model.step(self.ops, x, u, w)
        reward = jnp.asarray(reward, jnp.float32) * jnp.ones(len(x), jnp.float32)
        terminated = jnp.asarray(terminated, bool) & jnp.ones(len(x), bool)
        return x_next, reward, terminated

    def begin(self, starts: np.ndarray) -> EnvState:
        return _begin(self.jnp, starts)

    def advance(self, state: EnvState, action: Array, start: Array,
                noise: Array) -> tuple[EnvState, Transition]:
        return _advance(self, state, action, start, noise)


def _begin(jnp: Any, starts: np.ndarray) -> EnvState:
    """The parallel environments at the start of their first episodes."""
    zeros = jnp.zeros(len(starts), jnp.float32)
    return EnvState(jnp.asarray(starts, jnp.float32), jnp.zeros(len(starts), jnp.int32),
                    zeros, zeros)


def _advance(env: Any, state: EnvState, action: Array, start: Array,
             noise: Array) -> tuple[EnvState, Transition]:
    """Every environment of a model rlcli steps itself one ``step`` on: the time limit, each
    ended episode restarted from ``start``, and the bookkeeping every environment shares."""
    x_next, reward, terminated = env.step(noise, state.x, env.inputs(action))
    done = terminated | (state.t + 1 >= env.max_steps)
    return _ended(env.jnp, state, env.observe(state.x), action, reward, env.observe(x_next),
                  terminated, done, env.jnp.where(done[:, None], start, x_next),
                  env.model.discount)


def _ended(jnp: Any, state: EnvState, obs: Array, action: Array, reward: Array,
           next_obs: Array, terminated: Array, done: Array, x_after: Array,
           discount: float) -> tuple[EnvState, Transition]:
    """The transition, with the returns of the episodes that ``done`` ends, and the state
    after the step (``x_after``: a restarted episode's first state where one ended)."""
    discounted = state.discounted + reward * jnp.float32(discount) ** state.t
    undiscounted = state.undiscounted + reward
    zero = jnp.zeros_like(reward)
    transition = Transition(obs, action, reward, next_obs, terminated, done,
                            jnp.where(done, discounted, zero), jnp.where(done, undiscounted, zero))
    after = EnvState(x_after, jnp.where(done, 0, state.t + 1),
                     jnp.where(done, zero, discounted), jnp.where(done, zero, undiscounted))
    return after, transition


@dataclass(frozen=True, eq=False)
class FiniteEnvironment:
    """A finite MDP as the deep learners' environment: the state index x (b, 1) seen as a
    one-hot vector, an action an index; the next state sampled by inverse CDF from its row of
    the ``Sampler``'s table, which every sampling learner reads (padded to the longest row:
    the first outcome whose cumulative probability exceeds a uniform draw), the expected
    reward r(x, u) (the same values V and Q as a sampled r(x, u, x'), with less variance); an
    episode ends in a terminal state or at ``max_steps``. Every input must be available in
    every live state."""

    model: FiniteMDP
    jnp: Any
    max_steps: int

    @property
    def n_features(self) -> int:
        return self.model.n_states

    @property
    def n_actions(self) -> int:
        return self.model.n_actions

    @property
    def n_inputs(self) -> int:
        return 1

    def observe(self, x: Array) -> Array:
        jnp = self.jnp
        index = x[:, 0].astype(jnp.int32)
        return (index[:, None] == jnp.arange(self.model.n_states)).astype(jnp.float32)

    def input_box(self) -> tuple[np.ndarray, np.ndarray]:
        """The action indices' range, as a one-input box."""
        return np.zeros(1), np.full(1, self.model.n_actions - 1.0)

    def policy(self, head: str, layers: Layers, activation: str) -> NetworkPolicy:
        """The trained network on one-hot states; its "inputs" are the action indices."""
        k = self.model.n_actions
        return NetworkPolicy(head, layers, activation, (), *self.input_box(),
                             np.arange(k, dtype=float)[:, None], self.model.n_states)

    def reset(self, rng: np.random.Generator, count: int) -> np.ndarray:
        """``count`` states drawn from p(x0), (count, 1)."""
        p = self.model.initial / self.model.initial.sum()
        return rng.choice(self.model.n_states, size=count, p=p).astype(float)[:, None]

    def draws(self, rng: np.random.Generator, steps: int, envs: int) -> Draws:
        ensure_fits(steps * envs * 24, "the environment's draws for this budget")
        starts = self.reset(rng, steps * envs).astype(np.float32).reshape(steps, envs, 1)
        return Draws(starts, rng.random((steps, envs, 1), dtype=np.float32))

    def inputs(self, action: Array) -> Array:
        """The input's index: the action itself."""
        return action

    def step(self, noise: Array, x: Array, u: Array) -> tuple[Array, Array, Array]:
        """(x', r, terminated) for each state index x[i] (b, 1) and input index u[i], the
        next state the first outcome of the row whose cumulative probability exceeds
        ``noise[i]`` (a uniform draw, ``draws``)."""
        jnp, model = self.jnp, self.model
        successors, cdf = (jnp.asarray(a) for a in Sampler(model).padded())
        index = x[:, 0].astype(jnp.int32)
        row = u * model.n_states + index
        k = jnp.minimum((cdf[row] <= noise[:, :1]).sum(axis=1), cdf.shape[1] - 1)
        terminal = jnp.asarray(model.terminal)
        stuck = terminal[index]  # a start in a terminal state: the episode is over at once
        x_next = jnp.where(stuck, index,
                           jnp.take_along_axis(successors[row], k[:, None], 1)[:, 0])
        reward = jnp.where(stuck, 0.0, jnp.asarray(model.R, jnp.float32)[u, index])
        return x_next.astype(jnp.float32)[:, None], reward, terminal[x_next] | stuck

    def begin(self, starts: np.ndarray) -> EnvState:
        return _begin(self.jnp, starts)

    def advance(self, state: EnvState, action: Array, start: Array,
                noise: Array) -> tuple[EnvState, Transition]:
        return _advance(self, state, action, start, noise)


class SimulatorEnvironment:
    """A Gymnasium environment without a model (a ``simulator``) as the deep learners'
    environment: the same algorithms, the environment run *outside* the compiled region —
    each step of the loop calls back to the host (``jax.experimental.io_callback``, ordered),
    which steps a ``SyncVectorEnv`` of the environments. Slower than a system rlcli steps
    itself, but the loop is the same compiled function.

    The environments are made with Gymnasium's ``TimeLimit`` at the problem's ``max_steps``
    and ``SAME_STEP`` autoreset, so the step that ends an episode returns the next episode's
    first observation and the ended one's last (``final_obs``, what a truncation bootstraps
    from). Their seeds are drawn from the run's generator when they start (``reset``); they
    draw their own randomness from there, so nothing is drawn beforehand."""

    def __init__(self, model: Any, jax: Any):
        self.model, self.jax, self.jnp = model, jax, jax.numpy
        self._vector: Any = None

    @property
    def n_features(self) -> int:
        return len(self.model.states)

    @property
    def n_actions(self) -> int:
        return 0 if self.model.actions is None else len(self.model.actions)

    @property
    def n_inputs(self) -> int:
        return len(self.model.inputs)

    def observe(self, x: Array) -> Array:
        return x

    def input_box(self) -> tuple[np.ndarray, np.ndarray]:
        return self.model.input_low, self.model.input_high

    def policy(self, head: str, layers: Layers, activation: str) -> NetworkPolicy:
        m = self.model
        return NetworkPolicy(head, layers, activation, (False,) * len(m.states), m.input_low,
                             m.input_high, m.actions)

    def reset(self, rng: np.random.Generator, count: int) -> np.ndarray:
        """Make and seed the ``count`` environments; their first observations."""
        self.close()
        self._vector = self.model.vector(count, max_episode_steps=self.model.max_steps,
                                         autoreset="SAME_STEP")
        observations, _ = self._vector.reset(seed=[int(s) for s in
                                                   rng.integers(0, 2**31, count)])
        return self.model.observations(observations, count).astype(np.float32)

    def draws(self, rng: np.random.Generator, steps: int, envs: int) -> Draws:
        empty = np.zeros((steps, envs, 1), np.float32)
        return Draws(empty, empty)

    def close(self) -> None:
        """Close the environments a training ran (the evaluation runs the simulator's own)."""
        if self._vector is not None:
            self._vector.close()
            self._vector = None

    def begin(self, starts: np.ndarray) -> EnvState:
        return _begin(self.jnp, starts)

    def _host_step(self, action: np.ndarray) -> tuple[np.ndarray, ...]:
        m, count = self.model, self._vector.num_envs
        u = (m.actions[np.asarray(action, np.int64)] if m.actions is not None
             else np.asarray(action, float))
        observations, rewards, terminated, truncated, info = self._vector.step(
            m.env_actions(u))
        after = m.observations(observations, count)
        final = after.copy()
        ended = np.asarray(terminated) | np.asarray(truncated)
        for i in np.flatnonzero(ended):
            final[i] = np.asarray(info["final_obs"][i], float).ravel()
        return (after.astype(np.float32), final.astype(np.float32),
                np.asarray(rewards, np.float32), np.asarray(terminated, bool), ended)

    def advance(self, state: EnvState, action: Array, start: Array,
                noise: Array) -> tuple[EnvState, Transition]:
        """Every environment one step on (Gymnasium restarts the ended ones itself)."""
        jnp, jax = self.jnp, self.jax
        b, n = state.x.shape
        shapes = (jax.ShapeDtypeStruct((b, n), jnp.float32),
                  jax.ShapeDtypeStruct((b, n), jnp.float32),
                  jax.ShapeDtypeStruct((b,), jnp.float32), jax.ShapeDtypeStruct((b,), bool),
                  jax.ShapeDtypeStruct((b,), bool))
        after, final, reward, terminated, done = jax.experimental.io_callback(
            self._host_step, shapes, action, ordered=True)
        return _ended(jnp, state, state.x, action, reward, final, terminated, done, after,
                      self.model.discount)


AnyEnvironment = Environment | FiniteEnvironment | SimulatorEnvironment
# The systems and finite MDPs rlcli steps itself implement the one environment protocol, the
# randomness of a step an array drawn beforehand. A Gymnasium simulator holds its state inside
# its environments, so it has no pure step: the loop moves it by ``advance`` only.
_IMPLEMENTS: tuple[type[envs.Environment[Array]], ...] = (Environment, FiniteEnvironment)
