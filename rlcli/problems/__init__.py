"""Problem builders: one module per ``problem.kind``, each ``build(spec) -> model``.

This is the only place that turns the names a user wrote into indices. Builders report every
semantic problem they find as ``Issue``s at paths into the spec, raised together.
"""

from __future__ import annotations

import os
from typing import Any

from ..errors import Issue, ModelError, SpecError


class IssueList(list[Issue]):
    """Collects issues under a base path; ``raise_if_any`` raises them all at once."""

    def __init__(self, base: tuple[str | int, ...] = ("problem",)):
        super().__init__()
        self.base = base

    def add(self, path: tuple[Any, ...], message: str, *, key: bool = False) -> None:
        self.append(Issue((*self.base, *path), message, key))

    def raise_if_any(self) -> None:
        if self:
            raise SpecError(list(self))


def available_memory() -> int:
    """Bytes of memory available to this process now (Linux MemAvailable, else total)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def ensure_fits(needed: int, what: str) -> None:
    """Refuse, before allocating, a model that would not fit in memory."""
    have = available_memory()
    if needed > 0.8 * have:
        raise ModelError(
            f"{what} would need about {needed / 2**30:.1f} GiB of memory and "
            f"{have / 2**30:.1f} GiB is available; make the problem smaller"
        )


BUILDERS = {
    "tabular": "tabular",
    "gridworld": "gridworld",
    "forest": "forest",
    "random": "random_mdp",
    "lqr": "lqr",
    "tictactoe": "tictactoe",
}  # kind -> module


# A finite-horizon answer holds V_k, μ_k and the state distribution d_k for every stage, and Q_k
# while that stays small (solvers/finite_horizon.py: at most 5·10^6 numbers), as arrays and again
# as the result's JSON-ready lists and text: about 100 bytes a number (measured on Frozen Lake).
STAGE_NUMBER_BYTES = 100
STORED_Q_NUMBERS = 5_000_000


def build(problem: Any, seed: int = 0) -> Any:
    """Build the model of a validated ``problem`` spec; ``seed`` feeds generated problems. A
    finite horizon must leave room for its per-stage answer (lqr checks its own)."""
    import importlib

    from ..models import FiniteMDP

    module = importlib.import_module(f"{__package__}.{BUILDERS[problem.kind]}")
    model = module.build(problem, seed)
    if isinstance(model, FiniteMDP) and model.horizon is not None:
        N, n = model.horizon, model.n_states
        q = N * n * model.n_actions
        numbers = 3 * (N + 1) * n + (q if q <= STORED_Q_NUMBERS else 0)
        ensure_fits(STAGE_NUMBER_BYTES * numbers,
                    f"a finite-horizon problem with {n} state{'s' * (n != 1)} and horizon N = {N}")
    return model
