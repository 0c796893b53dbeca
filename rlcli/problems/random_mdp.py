"""A random sparse MDP for scale: ``successors`` next states per (x, u), drawn uniformly.

Built straight into CSR arrays (every row has the same length, so the row pointers are a
range): 10^6 states × 4 actions × 5 successors is a few hundred MB and a second or two.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from ..errors import IssueList
from ..models import CSR, FiniteMDP, NumberedNames, estimate_bytes
from ..spec import Discount, FiniteProblem
from . import ProblemKind, ensure_fits


class RandomProblem(FiniteProblem):
    """A random sparse MDP for scale: `successors` random next states per (x, u)."""

    kind: Literal["random"]
    states: Annotated[int, Field(ge=1)]
    actions: Annotated[int, Field(ge=1)] = 4
    successors: Annotated[int, Field(ge=1)] = 5
    seed: int | None = Field(None, description="Generator seed; default: the spec's seed.")
    discount: Discount = 0.95



def build(spec: RandomProblem, seed: int = 0) -> FiniteMDP:
    n, m, k = spec.states, spec.actions, spec.successors
    if k > n:
        issues = IssueList()
        issues.add(("successors",), f"successors ({k}) cannot exceed states ({n})")
        issues.raise_if_any()
    ensure_fits(
        estimate_bytes(n, m, k), f"a random MDP with {n} states × {m} actions × {k} successors"
    )
    rng = np.random.default_rng(seed if spec.seed is None else spec.seed)
    rows = n * m
    indices = rng.integers(0, n, size=(rows, k), dtype=np.int32)
    indices.sort(axis=1)
    weights = rng.random((rows, k))
    weights /= weights.sum(axis=1, keepdims=True)
    P = CSR(
        (rows, n), np.arange(0, rows * k + 1, k, dtype=np.int64), indices.ravel(), weights.ravel()
    )
    return FiniteMDP(
        states=NumberedNames(n),
        actions=NumberedNames(m),
        P=P,
        R=rng.random((m, n)),
        available=np.ones((m, n), bool),
        terminal=np.zeros(n, bool),
        initial=np.full(n, 1.0 / n),
        terminal_reward=np.zeros(n),
        discount=spec.discount,
        horizon=None if spec.horizon == "infinite" else spec.horizon,
        kind="random",
    )


KIND = ProblemKind("random", RandomProblem, build, "finite", "a random sparse MDP for scale")
