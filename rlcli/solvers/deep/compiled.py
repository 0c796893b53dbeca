"""Pieces every compiled training loop uses: networks initialized in numpy and moved into JAX,
the optimizer, the Polyak step, step-size schedules, the curve a loop logs, and running a loop
— compiled once, run in chunks so that a stop (Ctrl-C, ``--time-limit``) is seen between them —
with its compile and run timed."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np

from ...networks import Layers, init_mlp
from .environment import Transition


def network(rng: np.random.Generator, jnp: Any, sizes: Sequence[int],
            output_gain: float) -> Layers:
    """An MLP's weights (orthogonal init, in numpy from ``rng``) as float32 JAX arrays."""
    return [(jnp.asarray(w, jnp.float32), jnp.asarray(b, jnp.float32))
            for w, b in init_mlp(rng, sizes, output_gain)]


def to_numpy(layers: Layers) -> Layers:
    """Trained weights back as float64 numpy arrays (what a result stores)."""
    return [(np.asarray(w, float), np.asarray(b, float)) for w, b in layers]


def optimizer(optax: Any, learning_rate: Any, max_grad_norm: float | None,
              eps: float = 1e-8) -> Any:
    """Adam (its ε ``eps``), after clipping the gradient's global norm where asked; the
    learning rate a number or a schedule (optax's: the step's count -> α)."""
    adam = optax.adam(learning_rate, eps=eps)
    return adam if max_grad_norm is None else optax.chain(
        optax.clip_by_global_norm(max_grad_norm), adam)


LOG_POINTS = 100  # learning-curve points a run logs (at most)


def episode_log(t: Transition) -> dict[str, Any]:
    """Sums over a span of transitions that the curve is made of: episodes finished, and their
    discounted and plain returns."""
    return {"episodes": t.done.sum(), "returns": t.episode_return.sum(),
            "undiscounted": t.episode_undiscounted.sum()}


def curve_of(log: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Mean discounted and plain returns per logging point (NaN where no episode finished)."""
    n = np.asarray(log["episodes"], float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (np.where(n > 0, np.asarray(log["returns"], float) / n, np.nan),
                np.where(n > 0, np.asarray(log["undiscounted"], float) / n, np.nan))


def _silent(fraction: float, latest: float | None) -> None:
    pass


class Runtime(NamedTuple):
    """What a training function runs with: JAX, jax.numpy, optax, the stop signal's poll
    (the reason to stop, or None), and where a loop reports its progress after each chunk:
    ``report(fraction of the loop done, mean undiscounted return of the chunk's finished
    episodes or None)``."""

    jax: Any
    jnp: Any
    optax: Any
    stop: Callable[[], str | None]
    report: Callable[[float, float | None], None] = _silent


class Run(NamedTuple):
    """A finished (or stopped) loop: the final carry, the log per scanned step (those run),
    the compile and run seconds, and why it stopped early (None: it ran to the end)."""

    carry: Any
    log: Any
    compile_s: float
    train_s: float
    stopped: str | None


MAX_CHUNKS = 20  # a stop is seen within about 1/20 of the budget
MIN_CHUNKS = 10  # fewer equal ones (a prime length has one): a shorter last chunk instead


def chunk_size(length: int) -> int:
    """The steps of each chunk of a loop of ``length`` (the last may be shorter): the largest
    divisor count up to MAX_CHUNKS, as equal chunks compile once; where that is fewer than
    MIN_CHUNKS (a stop would wait for most of the run), ⌈length / MAX_CHUNKS⌉, and the last
    chunk compiles once more."""
    equal = next(d for d in range(min(length, MAX_CHUNKS), 0, -1) if length % d == 0)
    if equal >= MIN_CHUNKS or length <= MIN_CHUNKS:
        return length // equal
    return -(-length // MAX_CHUNKS)


def train_loop(rt: Runtime, body: Callable[[Any, Any], tuple[Any, Any]], carry: Any,
               xs: Any) -> Run:
    """``lax.scan(body, carry, xs)`` over the leading axis of ``xs``: one compiled function
    per chunk length (the scan over a chunk), called chunk by chunk with the carry passed on,
    polling the stop signal after each; the log of the chunks that ran, concatenated."""
    jax = rt.jax
    length = len(jax.tree_util.tree_leaves(xs)[0])
    size = chunk_size(length)
    pieces = [jax.tree_util.tree_map(lambda a, i=i: a[i:i + size], xs)
              for i in range(0, length, size)]
    scan = jax.jit(lambda c, x: jax.lax.scan(body, c, x))
    steps: dict[int, Any] = {}  # chunk length -> its compiled scan
    compile_s = 0.0

    def step_for(piece: Any) -> Any:
        nonlocal compile_s
        n = len(jax.tree_util.tree_leaves(piece)[0])
        if n not in steps:
            began = time.perf_counter()
            steps[n] = scan.lower(carry, piece).compile()
            compile_s += time.perf_counter() - began
        return steps[n]

    step_for(pieces[0])
    started, compiled_before = time.perf_counter(), compile_s
    logs, stopped = [], None
    for i, piece in enumerate(pieces, 1):
        carry, log = jax.block_until_ready(step_for(piece)(carry, piece))
        logs.append(log)
        rt.report(i / len(pieces), _chunk_return(log))
        stopped = rt.stop()
        if stopped is not None:
            break
    log = jax.tree_util.tree_map(lambda *a: np.concatenate([np.asarray(x) for x in a]), *logs)
    run_s = time.perf_counter() - started - (compile_s - compiled_before)
    return Run(carry, log, compile_s, run_s, stopped)


def _chunk_return(log: Any) -> float | None:
    """The mean undiscounted return of the episodes a chunk finished (None: none did)."""
    if not isinstance(log, dict) or "episodes" not in log:
        return None
    finished = float(np.asarray(log["episodes"]).sum())
    return float(np.asarray(log["undiscounted"]).sum()) / finished if finished else None


def polyak(jax: Any, tau: float, online: Any, target: Any) -> Any:
    """The target's step toward the online parameters, φ⁻ ← τφ + (1 − τ)φ⁻ (τ = 1: a copy)."""
    return jax.tree_util.tree_map(lambda o, t: tau * o + (1.0 - tau) * t, online, target)


def step_sizes(rate: Any, updates: int) -> np.ndarray:
    """α at each of a run's ``updates``: a schedule over them (a number is a constant)."""
    from ... import schedules

    count = max(updates, 1)
    if isinstance(rate, int | float):
        return np.full(count, float(rate), np.float32)
    return np.array([schedules.value(rate, k, updates) for k in range(count)], np.float32)
