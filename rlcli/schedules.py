"""Schedules of step sizes, exploration rates and temperatures: a number, or a value that moves
over the budget (episodes or steps) of a learner. Shared by every learner family.

``k`` counts budget units (episodes, or steps when the budget is ``steps``); ``fraction`` and
``decay`` are relative to that budget. The tabular learners' compiled loops evaluate these
(``rlcli.solvers.tabular.kernels.schedule``); their meaning is defined here, once.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BeforeValidator, Field

from .spec import Real, Strict


class ConstantSchedule(Strict):
    """A fixed value; a bare number means the same."""

    kind: Literal["constant"]
    value: Real


class LinearSchedule(Strict):
    """From ``start`` to ``end`` linearly over the first ``fraction`` of the budget, then
    ``end``."""

    kind: Literal["linear"]
    start: Real
    end: Real
    fraction: Annotated[Real, Field(gt=0.0, le=1.0)] = Field(
        1.0, description="Share of the budget (episodes or steps) over which the value moves.")


class ExponentialSchedule(Strict):
    """end + (start − end)·decay^k after k episodes (k steps with a ``steps`` budget)."""

    kind: Literal["exponential"]
    start: Real
    end: Real
    decay: Annotated[Real, Field(gt=0.0, lt=1.0)] = Field(description="Factor per episode (step).")


class VisitsSchedule(Strict):
    """α = 1/N(x, u)^power, N the visits of the pair being updated; power 1 is the running mean
    of (3.113); any power in (½, 1] meets the Robbins–Monro conditions."""

    kind: Literal["visits"]
    power: Annotated[Real, Field(gt=0.5, le=1.0)] = 1.0


def bare_number(value: Any) -> Any:
    """``epsilon: 0.1`` is ``{kind: constant, value: 0.1}``."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return {"kind": "constant", "value": value}
    if not isinstance(value, dict):
        raise ValueError("expected a number or a schedule "
                         "{kind: constant | linear | exponential, ...}")
    return value


# A number or a schedule; the JSON Schema shows both, validation turns the number into a constant.
Schedule = Annotated[
    ConstantSchedule | LinearSchedule | ExponentialSchedule,
    Field(discriminator="kind"),
    BeforeValidator(bare_number, json_schema_input_type=float | ConstantSchedule
                    | LinearSchedule | ExponentialSchedule),
]
RateSchedule = Annotated[
    ConstantSchedule | LinearSchedule | ExponentialSchedule | VisitsSchedule,
    Field(discriminator="kind"),
    BeforeValidator(bare_number, json_schema_input_type=float | ConstantSchedule
                    | LinearSchedule | ExponentialSchedule | VisitsSchedule),
]


def _positive_step(schedule: Any) -> Any:
    """A step size learns only where it is > 0: every value it takes, start and end."""
    return check_range(schedule, 0.0, float("inf"), open_low=True, what="learning_rate")


# A step size of a gradient learner (the policy gradients', the network ppo's): a number or a
# schedule, > 0 throughout.
StepSize = Annotated[Schedule, AfterValidator(_positive_step)]


def value(schedule: Any, k: float, total: float) -> float:
    """The value of a schedule after ``k`` of ``total`` budget units (the compiled loops of the
    tabular learners evaluate the same formulas). A visits schedule has no value of its own."""
    if schedule.kind == "linear":
        span = schedule.fraction * total
        done = 1.0 if span <= 0.0 else min(1.0, k / span)
        return float(schedule.start + (schedule.end - schedule.start) * done)
    if schedule.kind == "exponential":
        return float(schedule.end + (schedule.start - schedule.end) * schedule.decay**k)
    return float(schedule.value)


def check_range(schedule: Any, low: float, high: float, *, open_low: bool, what: str) -> Any:
    """Every value a schedule takes lies between its start and end: check those."""
    values = {"constant": ("value",), "linear": ("start", "end"), "exponential": ("start", "end")}
    for name in values.get(schedule.kind, ()):
        v = getattr(schedule, name)
        if not (v > low if open_low else v >= low) or v > high:
            interval = f"{'(' if open_low else '['}{low:g}, {high:g}]".replace("inf]", "∞)")
            shown = f"{name} = {v:g}" if schedule.kind != "constant" else f"{v:g}"
            raise ValueError(f"{what} must lie in {interval}, got {shown}")
    return schedule
