"""The loop and the ending every iterative exact solver shares: sweeps of a certified backup
until the tolerance, the rounding floor (``FloorWatch``), ``max_iterations`` or a stop
(``certified_sweeps``), and the ``Solution`` with the words for why it stopped (``finish``,
``stopped_by``, which the learners use too; ``trace_row``). The numbers themselves — backups,
certificates, rounding — are ``rlcli.solvers.kernels``'.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import SolverError
from .base import Solution, Task
from .kernels import Bellman, Contraction, certify, greedy, rounding_floor

# A bound stuck at its rounding floor. Within FLOOR_FACTOR of the rounding allowance, the part
# of the bound that sweeps can shrink (κ·span Δ/2, or κ·‖Δ‖∞) is no larger than the rounding
# error of one backup: further sweeps only move rounding noise. A bound that is there and has
# not decreased (by more than STALL_DECREASE, relative) for STALL_WINDOW certified backups is at
# the floor, and the solver stops (``stop_reason`` "rounding_floor"). A slowly converging run
# (γ close to 1) has its bound far above the allowance and is never stopped by this.
FLOOR_FACTOR = 2.0
STALL_WINDOW = 20
STALL_DECREASE = 1e-6


class FloorWatch:
    """The best certified (estimate, bound) so far, and whether the bound is stuck at the floor."""

    def __init__(self) -> None:
        self.best: np.ndarray | None = None
        self.best_bound = np.inf
        self.floor = 0.0  # the rounding floor at the best estimate
        self.since = 0  # certified backups since the bound last decreased

    def stuck(self, estimate: np.ndarray, bound: float, BV: np.ndarray, c: Contraction) -> bool:
        """Record one certified backup; True once the bound can no longer shrink."""
        floor = rounding_floor(BV, c)
        self.since = 0 if bound < self.best_bound * (1.0 - STALL_DECREASE) else self.since + 1
        if bound < self.best_bound:
            self.best, self.best_bound, self.floor = estimate, bound, floor
        return (self.best is not None and self.since >= STALL_WINDOW
                and self.best_bound <= FLOOR_FACTOR * floor)


def certified_sweeps(
    backup: Callable[[np.ndarray], np.ndarray],
    V: np.ndarray,
    c: Contraction,
    live: np.ndarray,
    config: Any,
    task: Task,
) -> tuple[np.ndarray, float, int, list[Any], float | None]:
    """Repeat V ← backup(V) until ``certify`` bounds the error by ``config.tolerance``, the
    bound is stuck at its rounding floor (``FloorWatch``), ``config.max_iterations`` sweeps are
    done or ``task.stop`` says stop; returns (estimate, bound, sweeps, trace, floor) — the best
    estimate and bound, and the rounding floor, when it stopped at the floor; else the last,
    and floor None.

    ``backup`` is any monotone γ-contraction with backup(V + c) = backup(V) + γc — the Bellman
    operator (value iteration), its soft version, or T_π (iterative policy evaluation).
    """
    trace: list[Any] = []
    estimate, bound, k = V, np.inf, 0
    watch = FloorWatch()
    for k in range(1, config.max_iterations + 1):
        BV = backup(V)
        # rewards near 1e308 overflow V, and no sweep can recover; min and max see any inf or
        # NaN (they propagate NaN) without an n-sized temporary on this hot path
        if len(BV) and not (np.isfinite(BV.min()) and np.isfinite(BV.max())):
            raise SolverError("numerical breakdown: the values overflowed to non-finite numbers; "
                              "rescale the problem (rewards, costs, matrices, initial state)")
        estimate, bound = certify(V, BV, c, live)
        trace.append(trace_row(k, float(np.abs(BV - V).max(initial=0.0)), bound))
        if task.progress:
            task.progress(k, bound)
        V = BV
        if bound <= config.tolerance or task.stop.reason():
            break
        if watch.stuck(estimate, bound, BV, c):
            assert watch.best is not None
            return watch.best, watch.best_bound, k, trace, watch.floor
    return estimate, bound, k, trace, None


def finish(
    B: Bellman,
    V: np.ndarray,
    bound: float,
    iterations: int,
    trace: list[Any],
    config: Any,
    task: Task,
    criterion: str,
    *,
    Q: np.ndarray | None = None,
    policy: np.ndarray | None = None,
    policy_probabilities: np.ndarray | None = None,
    floor: float | None = None,
) -> Solution:
    """The ``Solution`` of an iterative exact solver that stopped with V and its bound: Q of V,
    the greedy policy (unless one is given), and ``converged`` only if the bound met the
    tolerance — otherwise the message says what stopped it: the rounding ``floor`` when the
    solver found its bound stuck there, an interrupt, the time limit, or ``max_iterations``."""
    Q = B.q(V) if Q is None else Q
    converged = bound <= config.tolerance
    if converged:
        reason, how = "tolerance", ""
    elif floor is not None:
        reason, how = "rounding_floor", floor_message(config.tolerance, floor, bound) + "; "
    else:
        # the sweeps ran out, or the stop signal cut them short (it is polled after each sweep)
        out_of_sweeps = iterations >= config.max_iterations
        reason = "max_iterations" if out_of_sweeps else task.stop.reason() or "max_iterations"
        how = stopped_by(config, task, reason) + "; "
    return Solution(
        values=V,
        q_values=Q,
        policy=greedy(Q, B.live) if policy is None else policy,
        policy_probabilities=policy_probabilities,
        converged=converged,
        iterations=iterations,
        error_bound=bound,
        trace=trace,
        message=how + criterion,
        stop_reason=reason,
    )


def floor_message(tolerance: float, floor: float, bound: float) -> str:
    """Why a solver stopped at its rounding floor, in words."""
    if tolerance < floor:
        return (
            f"stopped at the rounding floor: tolerance {tolerance:.2g} is below the rounding "
            f"floor {floor:.2g} of this problem; the best certified bound is {bound:.2g}"
        )
    return (
        f"stopped at the rounding floor: the bound stopped shrinking at {bound:.2g}, within "
        f"rounding noise of the floor {floor:.2g} of this problem, above the tolerance "
        f"{tolerance:.2g}"
    )


def stopped_by(config: Any, task: Task, why: str | None) -> str:
    """Why an anytime solver stopped before meeting its criterion (``why``: a
    ``Solution.stop_reason``), in words."""
    if why == "interrupted":
        return "interrupted"
    if why == "time_limit":
        return f"stopped at time_limit={task.stop.time_limit:g} s"
    return f"stopped at max_iterations={config.max_iterations}"


def trace_row(iteration: int, residual: float, bound: float) -> dict[str, float | None]:
    """One convergence-trace entry; a bound not yet established (∞) is ``None`` (JSON null)."""
    return {
        "iteration": iteration,
        "residual": residual,
        "error_bound": bound if np.isfinite(bound) else None,
    }
