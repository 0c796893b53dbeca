"""The spec format as pydantic v2 models: what a YAML file may say, with the names users write.

This module holds the top level of a spec (``RunSpec``), the ``policy:`` section and the types
every section shares. Each problem kind's own section is defined beside its builder
(``rlcli/problems/<kind>.py``) and each solver's beside its algorithm (``rlcli/solvers/``);
``rlcli.api`` validates the sections one by one, by kind and by algorithm.

Structure is checked here (types, ranges, unknown keys, which keys go together); meaning that
needs the whole problem (state names, probability sums) is checked where the model is built,
in ``rlcli.problems``. Both report ``Issue``s at paths into the document.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, WithJsonSchema


class Strict(BaseModel):
    """Base of every spec model: unknown keys are errors, values are immutable."""

    model_config = ConfigDict(
        extra="forbid", frozen=True, coerce_numbers_to_str=True, defer_build=True
    )


# Numbers in specs: ints and floats, never booleans (YAML reads `yes` and `on` as true).
# Finite only: `.inf` and `.nan` parse as numbers but no reward, probability or setting means them.
Real = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Count = Annotated[int, Field(ge=1, strict=True)]
Discount = Annotated[Real, Field(ge=0.0, le=1.0, description="γ ∈ [0, 1]")]
Horizon = Literal["infinite"] | Annotated[int, Field(ge=1, strict=True)]
Name = Annotated[str, Field(min_length=1)]


class FiniteProblem(Strict):
    """Keys every finite-MDP kind has besides its own."""

    horizon: Horizon = Field("infinite", description="`infinite` or the number of stages N ≥ 1.")


# A matrix as rows of numbers, or (time-varying) a list of N such matrices. Only the nesting is
# checked here: the builder (rlcli.problems.lqr) checks numbers, shapes and finiteness entry by
# entry, so that messages point at the offending entry rather than at a union of two list types.
_MATRIX_SCHEMA = {"type": "array", "items": {"type": "array", "items": {"type": "number"}}}
MatrixData = Annotated[
    list[Any],
    WithJsonSchema({"anyOf": [_MATRIX_SCHEMA, {"type": "array", "items": _MATRIX_SCHEMA}]}),
]
Matrix = Annotated[list[Any], WithJsonSchema(_MATRIX_SCHEMA)]
Vector = Annotated[list[Any], WithJsonSchema({"type": "array", "items": {"type": "number"}})]


class UniformPolicy(Strict):
    kind: Literal["uniform"]


class DeterministicPolicy(Strict):
    kind: Literal["deterministic"]
    actions: dict[Name, Name] = Field(description="μ(x): state -> action.")
    default: Literal["uniform"] | None = Field(None, description="For states not named.")


class StochasticPolicy(Strict):
    kind: Literal["stochastic"]
    probabilities: dict[Name, dict[Name, Annotated[Real, Field(ge=0.0, le=1.0)]]]
    default: Literal["uniform"] | None = None


class ResultPolicy(Strict):
    kind: Literal["result"]
    path: Name = Field(description="A result JSON written by `rlcli solve`, relative to the spec.")


class LinearPolicy(Strict):
    """u = −Kx (contract §1.5), for lqr problems."""

    kind: Literal["linear"]
    K: MatrixData = Field(description="Gain, m×n; or a list of N matrices K_k (finite horizon).")


# The policies a finite MDP takes (π(u | x) by kind); also the learners' initial and behaviour
# policies.
FinitePolicy = UniformPolicy | DeterministicPolicy | StochasticPolicy | ResultPolicy
Policy = Annotated[FinitePolicy | LinearPolicy, Field(discriminator="kind")]


class RunSpec(Strict):
    """A whole spec file (contract §1). ``problem`` and ``solver`` hold the validated models of
    their kind and algorithm; ``rlcli.api.load`` validates them section by section."""

    name: str | None = None
    description: str | None = None
    seed: Annotated[int, Field(ge=0, strict=True)] = 0
    problem: Any = Field(description="One of the problem kinds (discriminator: kind).")
    solver: Any = Field(None, description="One of the solvers (discriminator: algorithm).")
    policy: Policy | None = None


