"""What a solver returns: numbers only. ``rlcli.result.Result`` adds the spec's context."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True, eq=False)
class Solution:
    """A solver's answer.

    Attributes:
        values: V, shape (|X|,); for a finite horizon (N+1, |X|), stage k = 0..N.
        q_values: Q, shape (|U|, |X|) (action-major, as the kernels compute it); for a finite
            horizon (N, |U|, |X|); None where it is too large to keep.
        policy: action index per state, -1 for terminal states; (N, |X|) for a finite horizon.
            For an evaluated stochastic policy, -1 also where π randomizes (``deterministic_part``).
        policy_probabilities: π(u | x), shape (|X|, |U|), for stochastic policies.
        converged: whether ``error_bound`` met the tolerance. iterations: sweeps or steps done.
        error_bound: certified bound on ‖V − V*‖∞ (or ‖V − V^π‖∞ when evaluating).
        trace: per iteration: iteration, residual ‖BV − V‖∞, error_bound.
        message: the criterion met, in words.
        stop_reason: iterative exact solvers: "tolerance" (the bound met it), "max_iterations",
            or "rounding_floor" (the bound could no longer shrink); None for the others.
        extras: solver-specific JSON-ready fields (e.g. ``rollout``).
    """

    values: np.ndarray
    q_values: np.ndarray | None
    policy: np.ndarray
    converged: bool
    iterations: int
    error_bound: float
    message: str
    trace: list[dict[str, float]] = field(default_factory=list)
    policy_probabilities: np.ndarray | None = None
    extras: dict[str, Any] = field(default_factory=dict)
    stop_reason: str | None = None


def deterministic_part(probabilities: np.ndarray, live: np.ndarray) -> np.ndarray:
    """The action of π(· | x) where it is deterministic (one action of positive probability),
    −1 elsewhere: terminal states, and states where π randomizes — an evaluated policy's
    ``policy``, which must never be a made-up argmax of its probabilities."""
    support = probabilities > 0
    single = live & (support.sum(axis=1) == 1)
    return np.where(single, support.argmax(axis=1), -1)
