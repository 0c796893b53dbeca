"""pymdptoolbox's forest-management MDP (``mdptoolbox.example.forest``, Cordwell et al.).

Each year the forest is in age class 0..S-1. ``wait`` (0) lets it grow one class, except that a
fire (probability p) burns it back to class 0; ``cut`` (1) sells the wood and restarts at 0.
Rewards: waiting in the oldest class pays r1, cutting pays 1 in classes 1..S-2 and r2 in the
oldest, nothing in class 0 — exactly as pymdptoolbox defines them.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from ..models import CSR, FiniteMDP, NumberedNames, estimate_bytes
from ..spec import Discount, FiniteProblem, Real
from . import ProblemKind, ensure_fits


class ForestProblem(FiniteProblem):
    """pymdptoolbox's forest-management example (``mdptoolbox.example.forest``)."""

    kind: Literal["forest"]
    states: Annotated[int, Field(ge=2)] = 3
    r1: Real = Field(4.0, description="Reward for waiting in the oldest state.")
    r2: Real = Field(2.0, description="Reward for cutting in the oldest state.")
    p: Annotated[Real, Field(ge=0.0, le=1.0)] = Field(0.1, description="Probability of a fire.")
    discount: Discount = 0.96



def build(spec: ForestProblem, seed: int = 0) -> FiniteMDP:
    S, p = spec.states, spec.p
    ensure_fits(estimate_bytes(S, 2, 2), f"a forest MDP with {S} states")
    x = np.arange(S)
    grow = np.minimum(x + 1, S - 1)
    rows = np.concatenate([x, x, S + x])
    cols = np.concatenate([np.zeros(S, int), grow, np.zeros(S, int)])
    vals = np.concatenate([np.full(S, p), np.full(S, 1 - p), np.ones(S)])
    R = np.zeros((2, S))
    R[0, S - 1] = spec.r1
    R[1, 1:] = 1.0
    R[1, S - 1] = spec.r2
    initial = np.zeros(S)
    initial[0] = 1.0  # every forest starts in age class 0
    return FiniteMDP(
        states=NumberedNames(S),
        actions=("wait", "cut"),
        P=CSR.from_coo(rows, cols, vals, (2 * S, S)),
        R=R,
        available=np.ones((2, S), bool),
        terminal=np.zeros(S, bool),
        initial=initial,
        terminal_reward=np.zeros(S),
        discount=spec.discount,
        horizon=None if spec.horizon == "infinite" else spec.horizon,
        kind="forest",
    )


KIND = ProblemKind("forest", ForestProblem, build, "finite", "pymdptoolbox's forest management")
