"""The spec format as pydantic v2 models: what a YAML file may say, with the names users write.

Structure is checked here (types, ranges, unknown keys, which keys go together); meaning that
needs the whole problem (state names, probability sums) is checked where the model is built,
in ``rlcli.problems``. Both report ``Issue``s at paths into the document.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    Discriminator,
    Field,
    Tag,
    WithJsonSchema,
    create_model,
    model_validator,
)

from .arrays import ArrayFile, inline_or_file
from .config import Real, Strict
from .solvers.registry import default_algorithm

Discount = Annotated[Real, Field(ge=0.0, le=1.0, description="γ ∈ [0, 1]")]
Horizon = Literal["infinite"] | Annotated[int, Field(ge=1, strict=True)]
Name = Annotated[str, Field(min_length=1)]
# Keys whose numbers may live in a file beside the spec: {file: NAME} (rlcli.arrays).
InlineMatrices = dict[Name, list[list[Real]]]
InlineRewards = dict[Name, dict[Name, Real | dict[Name, Real]]]
MatricesOrFile = Annotated[
    Annotated[InlineMatrices, Tag("<inline>")] | Annotated[ArrayFile, Tag("<file>")],
    Discriminator(inline_or_file),
]
RewardsOrFile = Annotated[
    Annotated[InlineRewards, Tag("<inline>")] | Annotated[ArrayFile, Tag("<file>")],
    Discriminator(inline_or_file),
]


class _FiniteProblem(Strict):
    horizon: Horizon = Field("infinite", description="`infinite` or the number of stages N ≥ 1.")


class Outcome(Strict):
    """One outcome of the dynamic function p(x', r | x, u), (3.12)."""

    state: Name
    action: Name
    next: Name
    probability: Annotated[Real, Field(ge=0.0, le=1.0)]
    reward: Real = 0.0


class TabularProblem(_FiniteProblem):
    """A finite MDP written out (contract §1.1)."""

    kind: Literal["tabular"]
    states: Annotated[list[Name], Field(min_length=1)] | Annotated[int, Field(ge=1)] = Field(
        description="Unique state names, or a count n (names '0'..'n-1')."
    )
    actions: Annotated[list[Name], Field(min_length=1)] | Annotated[int, Field(ge=1)] = Field(
        description="Unique action names, or a count m (names '0'..'m-1')."
    )
    discount: Discount
    transitions: dict[Name, dict[Name, dict[Name, Real]]] | None = Field(
        None, description="P(x' | x, u) as state -> action -> {next: probability}."
    )
    transition_matrices: MatricesOrFile | None = Field(
        None,
        description="One row-stochastic |X|×|X| matrix per action, in `states` order; or "
        "{file: P.npy | P.npz | P.csv} beside the spec.",
    )
    outcomes: list[Outcome] | None = Field(
        None, description="p(x', r | x, u) as a list of outcomes."
    )
    rewards: RewardsOrFile = Field(
        default_factory=dict,
        description="r(x, u) as state -> action -> value, or r(x, u, x') as ... -> {next: value}; "
        "or {file: R.npy | R.npz | R.csv} beside the spec.",
    )
    terminal_states: list[Name] = Field(default_factory=list, description="Absorbing, value 0.")
    terminal_rewards: dict[Name, Real] = Field(
        default_factory=dict, description="r_N(x) for a finite horizon."
    )
    initial: dict[Name, Real] | None = Field(None, description="p(x0); default uniform.")
    available_actions: dict[Name, list[Name]] | None = Field(
        None, description="U(x): state -> actions; default all actions everywhere."
    )

    @model_validator(mode="after")
    def _one_dynamics_form(self) -> TabularProblem:
        given = dynamics_forms(self)
        if len(given) > 1:
            raise ValueError(
                "give the dynamics in exactly one of 'transitions', 'transition_matrices' "
                f"or 'outcomes' (found {' and '.join(given)})"
            )
        return self


def dynamics_forms(problem: TabularProblem) -> list[str]:
    """Which of the three dynamics keys a tabular problem uses."""
    return [
        k
        for k in ("transitions", "transition_matrices", "outcomes")
        if getattr(problem, k) is not None
    ]


class GridRewards(Strict):
    """The reward of a move, by the tile it enters (contract §1.2)."""

    goal: Real = 1.0
    hole: Real = 0.0
    step: Real = 0.0
    cliff: Real = -100.0
    wall_bump: Real | None = Field(None, description="A blocked move; default: `step`.")


GRID_PRESETS: dict[str, dict[str, Any]] = {
    # Gymnasium FrozenLake-v1 (is_slippery=True), maps from gymnasium/envs/toy_text/frozen_lake.py.
    "frozen_lake_4x4": {
        "map": "SFFF\nFHFH\nFFFH\nHFFG",
        "success_rate": 1 / 3,
        "rewards": {"goal": 1.0, "hole": 0.0, "step": 0.0},
    },
    "frozen_lake_8x8": {
        "map": "SFFFFFFF\nFFFFFFFF\nFFFHFFFF\nFFFFFHFF\nFFFHFFFF\nFHHFFFHF\nFHFFHFHF\nFFFHFFFG",
        "success_rate": 1 / 3,
        "rewards": {"goal": 1.0, "hole": 0.0, "step": 0.0},
    },
    # Gymnasium CliffWalking-v1 / Sutton & Barto (2018) Example 6.6.
    "cliff_walking": {
        "map": "FFFFFFFFFFFF\nFFFFFFFFFFFF\nFFFFFFFFFFFF\nSCCCCCCCCCCG",
        "success_rate": 1.0,
        "rewards": {"goal": -1.0, "step": -1.0, "cliff": -100.0},
    },
}


class GridworldProblem(_FiniteProblem):
    """Frozen Lake / Cliff Walking style grid worlds (contract §1.2)."""

    kind: Literal["gridworld"]
    preset: Literal["frozen_lake_4x4", "frozen_lake_8x8", "cliff_walking"] | None = None
    map: str | list[str] | None = Field(
        None, description="Rows of S F H G W C, as one string or a list; required without a preset."
    )
    success_rate: Annotated[Real, Field(gt=0.0, le=1.0)] = Field(
        1.0, description="P(move as intended); the rest split between the perpendicular moves."
    )
    rewards: GridRewards = Field(default_factory=GridRewards)
    discount: Discount = 0.99

    @model_validator(mode="before")
    @classmethod
    def _fill_preset(cls, data: Any) -> Any:
        if isinstance(data, dict) and isinstance(data.get("preset"), str):
            preset = GRID_PRESETS.get(data["preset"])
            if preset is not None:
                merged = {**preset, **data}
                if isinstance(data.get("rewards"), dict):
                    merged["rewards"] = {**preset["rewards"], **data["rewards"]}
                return merged
        return data

    @property
    def rows(self) -> list[str]:
        if self.map is None:
            return []
        text = self.map if isinstance(self.map, str) else "\n".join(self.map)
        return [row.strip() for row in text.strip().splitlines() if row.strip()]


class ForestProblem(_FiniteProblem):
    """pymdptoolbox's forest-management example (``mdptoolbox.example.forest``)."""

    kind: Literal["forest"]
    states: Annotated[int, Field(ge=2)] = 3
    r1: Real = Field(4.0, description="Reward for waiting in the oldest state.")
    r2: Real = Field(2.0, description="Reward for cutting in the oldest state.")
    p: Annotated[Real, Field(ge=0.0, le=1.0)] = Field(0.1, description="Probability of a fire.")
    discount: Discount = 0.96


class RandomProblem(_FiniteProblem):
    """A random sparse MDP for scale: `successors` random next states per (x, u)."""

    kind: Literal["random"]
    states: Annotated[int, Field(ge=1)]
    actions: Annotated[int, Field(ge=1)] = 4
    successors: Annotated[int, Field(ge=1)] = 5
    seed: int | None = Field(None, description="Generator seed; default: the spec's seed.")
    discount: Discount = 0.95


class TictactoeRewards(Strict):
    """Rewards of a tic-tac-toe game, from the agent's side."""

    win: Real = Field(1.0, description="Earned on the move that wins.")
    loss: Real = Field(-1.0, description="Earned when the opponent's reply wins.")
    draw: Real = Field(0.0, description="Earned when the board fills without a winner.")
    move: Real = Field(0.0, description="Earned on every agent move (e.g. -0.01 to hurry).")


class TictactoeProblem(_FiniteProblem):
    """Tic-tac-toe against a fixed opponent policy, as a finite MDP (README, `tictactoe`)."""

    kind: Literal["tictactoe"]
    agent: Literal["X", "O"] = Field("X", description="The agent's mark; X moves first.")
    opponent: Literal["random", "minimax", "epsilon_minimax"] = Field(
        "minimax",
        description="Uniform random; minimax (uniform over its optimal moves); or "
        "random with probability epsilon, else minimax.",
    )
    epsilon: Annotated[Real, Field(ge=0.0, le=1.0)] = Field(
        0.1, description="For epsilon_minimax: the probability of a uniformly random move."
    )
    rewards: TictactoeRewards = Field(default_factory=TictactoeRewards)
    discount: Discount = 1.0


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


class LqrProblem(Strict):
    """A linear-quadratic problem (contract §1.4; reference (3.71)–(3.103)).

    x_{k+1} = A x_k + B u_k + w_k, cost Σ γ^k ½(xᵀQx + uᵀRu) + γ^N ½x_NᵀQ_N x_N, minimized.
    ``Phi``/``Gamma`` are the chapter's names for A/B; exactly one of each pair is required.
    """

    kind: Literal["lqr"]
    A: MatrixData | None = Field(None, description="Φ, n×n; or a list of N matrices A_k.")
    Phi: MatrixData | None = Field(None, description="Alias of A.")
    B: MatrixData | None = Field(None, description="Γ, n×m; or a list of N matrices B_k.")
    Gamma: MatrixData | None = Field(None, description="Alias of B.")
    Q: MatrixData = Field(description="State weight Q ⪰ 0, n×n; or a list of N matrices Q_k.")
    R: MatrixData = Field(description="Input weight R ≻ 0, m×m; or a list of N matrices R_k.")
    QN: Matrix | None = Field(None, description="Terminal weight Q_N ⪰ 0; default Q (Q_{N-1}).")
    W: Matrix | None = Field(None, description="Covariance of the disturbance w_k ⪰ 0; default 0.")
    x0: Vector = Field(description="Initial state of the forward pass and of the expected cost.")
    horizon: Horizon = Field("infinite", description="`infinite` or the number of stages N ≥ 1.")
    discount: Discount = 1.0


# problem.kind -> its model. The kinds are validated one at a time (``validate_section``), so
# a run builds the pydantic schema of its own kind only: a fifth of the CLI's start-up otherwise.
PROBLEMS: dict[str, type[Strict]] = {
    "tabular": TabularProblem,
    "gridworld": GridworldProblem,
    "forest": ForestProblem,
    "random": RandomProblem,
    "lqr": LqrProblem,
    "tictactoe": TictactoeProblem,
}
PROBLEM_KINDS = tuple(PROBLEMS)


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


Policy = Annotated[
    UniformPolicy | DeterministicPolicy | StochasticPolicy | ResultPolicy | LinearPolicy,
    Field(discriminator="kind"),
]


class RunSpec(Strict):
    """A whole spec file (contract §1). ``problem`` and ``solver`` hold the validated models of
    their kind and algorithm; ``rlcli.api.load`` validates them section by section."""

    name: str | None = None
    description: str | None = None
    seed: Annotated[int, Field(ge=0, strict=True)] = 0
    problem: Any = Field(description="One of the problem kinds (discriminator: kind).")
    solver: Any = Field(None, description="One of the solvers (discriminator: algorithm).")
    policy: Policy | None = None


def with_default_solver(data: dict[str, Any]) -> dict[str, Any]:
    """A missing ``solver`` or one without ``algorithm`` means the kind's default algorithm."""
    solver = data.get("solver")
    if solver is None:
        solver = {}
    if isinstance(solver, dict) and "algorithm" not in solver:
        problem = data.get("problem") if isinstance(data.get("problem"), dict) else {}
        algorithm = default_algorithm(
            problem.get("kind"), problem.get("horizon", "infinite"), problem.get("discount")
        )
        data = {**data, "solver": {"algorithm": algorithm, **solver}}
    return data


def schema_model() -> type[BaseModel]:
    """RunSpec with the full discriminated unions, for ``rlcli schema`` (imports every solver)."""
    from .solvers.registry import SOLVERS

    configs = tuple(entry.config for entry in SOLVERS.values())
    return create_model(
        "RunSpec",
        __base__=RunSpec,
        problem=(Annotated[Union[tuple(PROBLEMS.values())], Field(discriminator="kind")], ...),  # noqa: UP007
        solver=(Annotated[Union[configs], Field(discriminator="algorithm")] | None, None),  # noqa: UP007
    )
