"""Modified policy iteration (Puterman & Shin 1978; Puterman 1994 §6.5).

Each iteration takes the greedy policy of V (one Bellman backup, which also certifies the
error as in value iteration), then evaluates it *partially*: at most ``evaluation_sweeps``
applications of T_μ on P^μ (a quarter of P's size for four actions), extrapolated with
MacQueen's bounds and stopped early once the evaluation is a thousand times more precise than
the current certified bound (or below the tolerance). 0 sweeps is value iteration, and
infinitely many is policy iteration.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from ..models import CSR, FiniteMDP
from .base import FINITE, INFINITE, ExactConfig, Solution, SolverEntry, Task
from .checks import initial_values
from .iterative import FloorWatch, finish, trace_row
from .kernels import Bellman, certify, contraction, evaluate_partially

# Evaluate each policy to this fraction of the current bound: finer is wasted on a policy that
# may still change, and on random MDPs coarser did not cost more improvement steps (measured).
EVALUATION_PRECISION = 1e-2


class Config(ExactConfig):
    """Modified policy iteration; the default exact solver for infinite horizons."""

    algorithm: Literal["modified_policy_iteration"]
    evaluation_sweeps: Annotated[int, Field(ge=0)] = Field(
        50, description="At most this many partial evaluation sweeps of T_μ per improvement."
    )


def solve(model: FiniteMDP, config: Config, task: Task) -> Solution:
    B = Bellman(model)
    c = contraction(model, B)
    V = initial_values(model, config.initial_values)
    trace: list[dict[str, float | None]] = []
    bound = np.inf
    mu_old: np.ndarray | None = None
    system: tuple[CSR, np.ndarray] | None = None  # (P^μ, r^μ), rebuilt when μ changes
    watch, floor = FloorWatch(), None
    for k in range(1, config.max_iterations + 1):
        BV, mu = B.values_and_actions(B.q(V))  # policy improvement: BV = T_μ V, μ greedy in V
        V_star, bound = certify(V, BV, c, B.live)
        trace.append(trace_row(k, float(np.abs(BV - V).max(initial=0.0)), bound))
        if task.progress:
            task.progress(k, bound)
        if bound <= config.tolerance or task.stop.reason():
            break
        if watch.stuck(V_star, bound, BV, c):
            assert watch.best is not None
            V_star, bound, floor = watch.best, watch.best_bound, watch.floor
            break
        stable = mu_old is not None and np.array_equal(mu, mu_old)
        if system is None or not stable:
            system = B.policy_system(mu)
        # A policy that survived an improvement is likely optimal: evaluate it to the tolerance.
        target = (
            config.tolerance / 4
            if stable
            else max(config.tolerance / 4, EVALUATION_PRECISION * bound)
        )
        V = evaluate_partially(*system, BV, c, B.live, config.evaluation_sweeps, target)
        mu_old = mu
    return finish(
        B, V_star, bound, k, trace, config, task, f"‖V−V*‖∞ ≤ {bound:.2g} after {k} improvements",
        floor=floor,
    )


ENTRY = SolverEntry(
    name="modified_policy_iteration",
    config=Config,
    solve=solve,
    families=FINITE,
    horizons=INFINITE,
    summary="greedy step + partial evaluation sweeps; certified like value iteration (default)",
)
