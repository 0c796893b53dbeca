"""Pieces every compiled training loop uses: networks initialized in numpy and moved into JAX,
the optimizer, the curve a loop logs, and running a loop with its compile and run timed."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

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


def optimizer(optax: Any, learning_rate: Any, max_grad_norm: float | None) -> Any:
    """Adam, after clipping the gradient's global norm where asked."""
    adam = optax.adam(learning_rate)
    return adam if max_grad_norm is None else optax.chain(
        optax.clip_by_global_norm(max_grad_norm), adam)


def episode_log(jnp: Any, t: Transition) -> dict[str, Any]:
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


def timed(jax: Any, fn: Callable[..., Any], *args: Any) -> tuple[Any, float, float]:
    """``jax.jit(fn)(*args)`` with its compilation (or cache load) and its run timed apart."""
    started = time.perf_counter()
    compiled = jax.jit(fn).lower(*args).compile()
    compile_s = time.perf_counter() - started
    started = time.perf_counter()
    out = jax.block_until_ready(compiled(*args))
    return out, compile_s, time.perf_counter() - started
