"""Settings every policy-gradient solver shares (README, "Policy gradients"; reference chapter
§3.4.5–3.4.10): the budget, seeds, the batch of parallel episodes per update, the step size and
optimizer, gradient clipping, and the parameterized policy (``actor``).

The actor follows the model: ``softmax`` (3.108) on a finite MDP, ``gaussian`` (3.135)–(3.136)
on an lqr system (``dpg``: ``linear``, the deterministic u = −Kx (3.134) with Gaussian
exploration for the behaviour). An actor of the other family is a located error.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Field, field_validator

from ...defaults import MAX_STEPS
from ...schedules import ConstantSchedule, Schedule, check_range
from ...spec import FinitePolicy, Matrix, Real, Strict, Vector
from ..base import Budget, EpisodicConfig

Positive = Annotated[Real, Field(gt=0.0)]
Fraction = Annotated[Real, Field(gt=0.0, le=1.0)]


class SoftmaxActor(Strict):
    """π_θ(u | x) ∝ exp(θ_{x,u}/τ) over the available inputs of x (3.108); θ = 0 at the start
    (the uniform policy) unless ``initial`` gives a policy."""

    kind: Literal["softmax"]
    temperature: Annotated[Real, Field(ge=1e-3, le=1e3)] = Field(
        1.0, description="τ ∈ [0.001, 1000] of exp(θ/τ) (∇ ln π scales as 1/τ).")
    initial: FinitePolicy | None = Field(
        None, discriminator="kind",
        description="The policy at the start, as a `policy:` section: a policy-gradient result "
                    "goes on from its θ; any other policy π0 starts at θ = τ ln((1 − 0.001)π0 "
                    "+ 0.001·uniform). Default: θ = 0, the uniform policy.")


class GaussianActor(Strict):
    """u ~ N(−Kx, diag σ²) (3.135)–(3.136); K (and ln σ, when learned) are the parameters."""

    kind: Literal["gaussian"]
    initial_gain: Matrix | None = Field(
        None, description="K at the start, m×n (default 0: no feedback). An unstable closed "
                          "loop is allowed: episodes are cut off at max_steps.")
    std: Positive | Vector = Field(
        0.5, description="σ > 0 of each input: fixed, or the start of a learned σ.")
    learn_std: bool = Field(
        False, description="Learn ln σ with K (default: σ stays `std`). A learned σ shrinks "
                           "exploration (and biases nothing), but from an unstable start it "
                           "grows: on the linearized pendulum it reached 21 from K = 0.")


class LinearActor(Strict):
    """The deterministic u = −Kx (3.134) for dpg; the episodes add Gaussian exploration."""

    kind: Literal["linear"]
    initial_gain: Matrix | None = Field(None, description="K at the start, m×n (default 0).")
    exploration_std: Positive | Vector = Field(
        0.3, description="σ of the behaviour's noise: u = −Kx + σz, z ~ N(0, I).")


Actor = Annotated[SoftmaxActor | GaussianActor | LinearActor, Field(discriminator="kind")]


class Sgd(Strict):
    """Plain gradient ascent θ ← θ + αg (3.133)."""

    kind: Literal["sgd"]


class Adam(Strict):
    """Adam (Kingma & Ba 2015): steps of about α per parameter, whatever the gradient's scale."""

    kind: Literal["adam"]
    beta1: Annotated[Real, Field(ge=0.0, lt=1.0)] = 0.9
    beta2: Annotated[Real, Field(ge=0.0, lt=1.0)] = 0.999
    epsilon: Positive = 1e-8


def _named(value: Any) -> Any:
    """``optimizer: adam`` is ``{kind: adam}``."""
    return {"kind": value} if isinstance(value, str) else value


Optimizer = Annotated[Sgd | Adam, Field(discriminator="kind"), BeforeValidator(
    _named, json_schema_input_type=Literal["sgd", "adam"] | Sgd | Adam)]


class GradientConfig(EpisodicConfig):
    """A policy-gradient learner: episodes in batches, one gradient step (or PPO's epochs) per
    batch."""

    max_steps: Budget = Field(
        MAX_STEPS,
        description="Time limit of an episode. On a finite MDP a truncation (ppo's GAE and the TD "
                    "critic bootstrap there); on lqr the end of the max_steps-stage problem the "
                    "learners optimize.")
    batch: Annotated[int, Field(ge=1, le=100_000, strict=True)] = Field(
        64, description="Episodes sampled in parallel per update (the batch D of (3.152)). "
                        "Larger batches cost less per episode (one update each) and give "
                        "better estimates; smaller ones give more updates per budget.")
    learning_rate: Schedule = Field(
        ConstantSchedule(kind="constant", value=0.05),
        description="Step size α of the actor (3.133): a number or a schedule over the budget.")
    optimizer: Optimizer = Field(Adam(kind="adam"), description="`sgd` or `adam` (default).")
    max_grad_norm: Positive | None = Field(
        None, description="Clip each gradient estimate to this norm before the step.")
    actor: Actor | None = Field(
        None, description="The parameterized policy; default softmax on a finite MDP, "
                          "gaussian on lqr (dpg: linear).")

    @field_validator("learning_rate")
    @classmethod
    def _rate_range(cls, v: Any) -> Any:
        return check_range(v, 0.0, float("inf"), open_low=True, what="learning_rate")


class CriticRate(Strict):
    """A mixin: how fast a critic fit by regression moves (Algorithm 4, line 12)."""

    critic_rate: Fraction = Field(
        0.5, description="Each batch moves the critic this fraction of the way to the batch's "
                         "least-squares fit (1: the fit itself).")
