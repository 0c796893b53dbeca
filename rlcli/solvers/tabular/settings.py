"""Settings every tabular learner shares: the budget, seeds, step size α, exploration and
eligibility traces (reference chapter §3.4.1; Sutton & Barto 2018 chs. 5–7, 12)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator

from ...defaults import EPISODES, MAX_STEPS
from ...schedules import ConstantSchedule, RateSchedule, Schedule, check_range
from ...spec import Count, Real, Strict

MAX_SEEDS = 10_000


class EpsilonGreedy(Strict):
    """ε-greedy (3.107): a uniformly random available input with probability ε, else a greedy
    one (ties broken at random)."""

    kind: Literal["epsilon_greedy"]
    epsilon: Schedule = Field(ConstantSchedule(kind="constant", value=0.1),
                              description="ε ∈ [0, 1]: a number or a schedule.")

    @field_validator("epsilon")
    @classmethod
    def _epsilon_range(cls, v: Any) -> Any:
        return check_range(v, 0.0, 1.0, open_low=False, what="epsilon")


class Softmax(Strict):
    """Softmax / Boltzmann (3.108): π(u | x) ∝ exp(Q(x, u)/temperature) over the available
    inputs."""

    kind: Literal["softmax"]
    temperature: Schedule = Field(ConstantSchedule(kind="constant", value=1.0),
                                  description="Temperature > 0: a number or a schedule.")

    @field_validator("temperature")
    @classmethod
    def _temperature_range(cls, v: Any) -> Any:
        return check_range(v, 0.0, float("inf"), open_low=True, what="temperature")


class UpperConfidenceBound(Strict):
    """UCB (3.109): argmax Q(x, u) + c·sqrt(ln t / N(x, u)), t the visits of x; untried inputs
    first."""

    kind: Literal["ucb"]
    c: Annotated[Real, Field(ge=0.0)] = Field(2.0, description="Weight of the exploration bonus.")


Exploration = Annotated[EpsilonGreedy | Softmax | UpperConfidenceBound, Field(discriminator="kind")]


class LearnerConfig(Strict):
    """Settings every model-free learner shares: the budget, seeds and the step size α."""

    episodes: Count | None = Field(
        None, description=f"Budget: episodes per seed (default {EPISODES} unless `steps`).")
    steps: Count | None = Field(
        None, description="Budget: environment steps per seed, instead of `episodes`.")
    max_steps: Count = Field(
        MAX_STEPS,
        description="Time limit of an episode: a truncation (bootstrapped), not a termination.")
    seeds: Annotated[int, Field(ge=1, le=MAX_SEEDS, strict=True)] = Field(
        1, description="Independent learners run together; the result reports their spread.")
    alpha: RateSchedule = Field(ConstantSchedule(kind="constant", value=0.1),
                                description="Step size α ∈ (0, 1]: a number, a schedule, or "
                                            "{kind: visits} for 1/N(x, u).")
    initial_q: Real = Field(0.0, description="Q at the start (above the optimum: optimistic).")
    time_limit: Annotated[Real, Field(gt=0.0)] | None = Field(
        None, description="Seconds; stop here (exit code 3) with the tables learned so far.")

    @field_validator("alpha")
    @classmethod
    def _alpha_range(cls, v: Any) -> Any:
        return check_range(v, 0.0, 1.0, open_low=True, what="alpha")

    @model_validator(mode="after")
    def _one_budget(self) -> LearnerConfig:
        if self.episodes is not None and self.steps is not None:
            raise ValueError("give the budget as 'episodes' or as 'steps', not both")
        return self

    def budget(self) -> tuple[bool, int]:
        """(whether the budget counts steps, its size)."""
        if self.steps is not None:
            return True, self.steps
        return False, self.episodes if self.episodes is not None else EPISODES


class ControlConfig(LearnerConfig):
    """A learner of Q* that explores as it learns."""

    exploration: Exploration = Field(
        EpsilonGreedy.model_validate({"kind": "epsilon_greedy"}),
        description="{kind: epsilon_greedy, epsilon}, {kind: softmax, temperature} or "
                    "{kind: ucb, c}; default ε-greedy with ε = 0.1.")


class TraceConfig(ControlConfig):
    """A learner with eligibility traces (Sutton & Barto 2018 ch. 12)."""

    trace_decay: Annotated[Real, Field(ge=0.0, le=1.0)] = Field(
        0.9, description="λ ∈ [0, 1]: 0 is the one-step method, 1 approaches Monte Carlo.")
    traces: Literal["accumulating", "replacing"] = Field(
        "accumulating",
        description="e(x, u) += 1 on a visit (accumulating) or e(x, u) = 1 (replacing).")
