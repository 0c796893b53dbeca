"""The Python API: load → validate → build → solve. The CLI is a thin layer over this.

>>> import rlcli
>>> result = rlcli.solve("specs/forest.yaml")           # doctest: +SKIP
>>> result.solution.values, result.policy_names()        # doctest: +SKIP
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import ValidationError

from .errors import Issue, SolverError, SpecError
from .loader import Source, apply_overrides, did_you_mean, load_spec_file
from .models import FiniteMDP, LQModel
from .problems import build
from .problems import policy as policies
from .result import Result
from .solvers.kernels import Progress, avoiding_states, ensure_well_posed, initial_values
from .solvers.registry import SOLVERS
from .spec import PROBLEMS, RunSpec, with_default_solver
from .validation import issues_from

if TYPE_CHECKING:
    from .simulate import Simulation


@dataclass(frozen=True)
class Loaded:
    """A validated spec with the source it came from (for locating later errors)."""

    spec: RunSpec
    source: Source
    directory: Path | None


def load(
    spec: str | Path | dict[str, Any],
    *,
    overrides: list[str] | None = None,
    solver: str | None = None,
    seed: int | None = None,
) -> Loaded:
    """Read (if a path), override and validate a spec; raise ``SpecError`` with locations."""
    if isinstance(spec, dict):
        data, source, directory = _copy(spec), Source("<spec>"), None
        apply_overrides(data, source, overrides or [])
    else:
        data, source = load_spec_file(spec, overrides)
        directory = Path(spec).parent
    if solver is not None:
        _replace_solver(data, source, solver)
    if seed is not None:
        data["seed"] = seed
        source.overrides[("seed",)] = f"--seed {seed}"
    run = validate_spec(with_default_solver(data), source)
    _check_solver_fits(run, source)
    return Loaded(run, source, directory)


def validate_spec(data: dict[str, Any], source: Source) -> RunSpec:
    """The spec's top level, then ``problem`` by its kind and ``solver`` by its algorithm —
    reporting every error of all three at once."""
    issues: list[Issue] = []
    try:
        run = RunSpec.model_validate(data)
    except ValidationError as exc:
        run = None
        issues += issues_from(exc, data, RunSpec)
    if data.get("problem", ...) is None:  # `problem:` with nothing after it
        issues.append(Issue(("problem",), "must be a mapping with a 'kind' key, not empty"))
    problem = _section(data, "problem", "kind", lambda kind: PROBLEMS[kind], list(PROBLEMS), issues)
    solver = _section(
        data, "solver", "algorithm", lambda name: SOLVERS[name].config, list(SOLVERS), issues
    )
    if issues or run is None:
        raise source.error(issues)
    return run.model_copy(update={"problem": problem, "solver": solver})


def _section(
    data: dict[str, Any], key: str, tag: str, model_of: Any, tags: list[str], issues: list[Issue]
) -> Any:
    """Validate ``data[key]`` with the model its ``tag`` names; issues are appended, located."""
    section = data.get(key)
    if section is None:
        return None  # reported by the top level as missing (problem) or defaulted (solver)
    if not isinstance(section, dict):
        issues.append(Issue((key,), f"must be a mapping with a '{tag}' key"))
        return None
    if tag not in section:
        issues.append(Issue((key, tag), f"required key is missing (one of: {', '.join(tags)})"))
        return None
    value = section[tag]
    if not isinstance(value, str) or value not in tags:
        issues.append(
            Issue(
                (key, tag),
                f"unknown {tag} '{value}'{did_you_mean(value, tags)} (one of: {', '.join(tags)})",
            )
        )
        return None
    model = model_of(value)
    try:
        return model.model_validate(section)
    except ValidationError as exc:
        issues += [
            Issue((key, *i.path), i.message, i.key) for i in issues_from(exc, section, model)
        ]
        return None


def _copy(data: Any) -> Any:
    if isinstance(data, dict):
        return {k: _copy(v) for k, v in data.items()}
    if isinstance(data, list):
        return [_copy(v) for v in data]
    return data


def _replace_solver(data: dict[str, Any], source: Source, algorithm: str) -> None:
    """``--solver ALG``: a new algorithm keeps only the spec's solver keys it also accepts."""
    old = data.get("solver") if isinstance(data.get("solver"), dict) else {}
    entry = SOLVERS.get(algorithm)
    keep = {k: v for k, v in old.items() if entry is not None and k in entry.config.model_fields}
    data["solver"] = {**keep, "algorithm": algorithm}
    source.overrides[("solver", "algorithm")] = f"--solver {algorithm}"


def _check_solver_fits(run: RunSpec, source: Source) -> None:
    entry = SOLVERS[run.solver.algorithm]
    horizon = "infinite" if run.problem.horizon == "infinite" else "finite"
    issues = []
    if run.problem.kind not in entry.kinds:
        fits = [e.name for e in SOLVERS.values() if run.problem.kind in e.kinds]
        issues.append(
            Issue(
                ("solver", "algorithm"),
                f"{entry.name} does not solve '{run.problem.kind}' problems; "
                f"use {' or '.join(fits)}",
            )
        )
    elif horizon not in entry.horizons:
        fits = [
            e.name
            for e in SOLVERS.values()
            if horizon in e.horizons and run.problem.kind in e.kinds
        ]
        issues.append(
            Issue(
                ("solver", "algorithm"),
                f"{entry.name} solves {'/'.join(sorted(entry.horizons))}-horizon problems "
                f"but the horizon is {run.problem.horizon}; use {' or '.join(fits)}",
            )
        )
    if entry.needs_policy and run.policy is None:
        issues.append(
            Issue(
                ("solver", "algorithm"),
                f"{entry.name} evaluates a given policy: add a 'policy:' section to the spec",
            )
        )
    if issues:
        raise source.error(issues)


@dataclass(frozen=True)
class Prepared:
    """A validated spec, its model, and the spec's policy as π(u | x) — or, for an LQ model, as
    the gains K of u = −Kx — if it has one."""

    loaded: Loaded
    model: FiniteMDP | LQModel
    policy: np.ndarray | None


def build_model(loaded: Loaded) -> FiniteMDP | LQModel:
    """The model of a validated spec; semantic errors come back located in the source."""
    return prepare(loaded).model


def prepare(loaded: Loaded) -> Prepared:
    """Build the model and check all that needs it — the policy, initial values, and that a
    γ = 1 infinite-horizon problem is well posed — so ``validate`` finds what ``solve`` would."""
    spec = loaded.spec
    try:
        model = build(spec.problem, spec.seed)
        if isinstance(model, LQModel):  # no states to name and nothing finite-MDP to check
            from .problems import lqr

            return Prepared(loaded, model, lqr.prepare(spec, model))
        policy = None
        if spec.policy is not None and spec.policy.kind == "linear":
            from .problems import lqr

            lqr.refuse_linear_policy(spec.policy)
        if spec.policy is not None:
            policy = policies.probabilities(spec.policy, model, loaded.directory)
        if hasattr(spec.solver, "initial_values"):
            initial_values(model, spec.solver.initial_values)
        entry = SOLVERS[spec.solver.algorithm]
        ensure_well_posed(model, policy if entry.needs_policy else None, entry.negative_models)
        _check_learner_start(spec, model)
        if (hasattr(spec.solver, "initial_values") and entry.negative_models
                and model.discount == 1.0 and model.horizon is None and avoiding_states(model).any()
                and initial_values(model, spec.solver.initial_values).any()):
            raise SpecError([Issue(("solver", "initial_values"),
                "with discount 1 on this problem value iteration starts from V = 0 (its "
                "certificate needs that upper bound); remove initial_values")])
    except SpecError as exc:
        raise loaded.source.error(exc.issues) from None
    return Prepared(loaded, model, policy)


def _check_learner_start(spec: RunSpec, model: FiniteMDP) -> None:
    """A learner's episodes start from p(x0): refuse here, as ``learning.learn`` would, a start
    distribution with no mass on a non-terminal state (so ``validate`` finds it too)."""
    from .learning import LearnerConfig

    if not isinstance(spec.solver, LearnerConfig) or (model.initial[~model.terminal] > 0).any():
        return
    if getattr(spec.problem, "initial", None) is not None:
        path: tuple[str, ...] = ("problem", "initial")
    elif getattr(spec.problem, "terminal_states", None):  # every state terminal, p(x0) uniform
        path = ("problem", "terminal_states")
    else:
        path = ("problem",)
    raise SpecError([Issue(path, "every initial state is terminal: episodes would have no "
                                 "steps to learn from")])


def solve(
    spec: str | Path | dict[str, Any] | Loaded,
    *,
    overrides: list[str] | None = None,
    solver: str | None = None,
    seed: int | None = None,
    progress: Progress = None,
) -> Result:
    """Solve a spec end to end and return its ``Result``.

    Args:
        spec: a path to a YAML spec, the same content as a mapping, or a ``Loaded`` spec.
        overrides: ``KEY=VALUE`` strings as for ``--set`` (the value is YAML).
        solver: replace ``solver.algorithm``. seed: replace the spec's seed.
        progress: called as ``progress(iteration, error_bound)`` while solving.

    Raises:
        SpecError: invalid input (exit code 2). ModelError, SolverError: exit code 1.
    """
    loaded = (
        spec
        if isinstance(spec, Loaded)
        else load(spec, overrides=overrides, solver=solver, seed=seed)
    )
    start = time.perf_counter()
    prepared = prepare(loaded)
    entry = SOLVERS[loaded.spec.solver.algorithm]
    rng = np.random.default_rng(loaded.spec.seed)
    policy_key = "gains" if isinstance(prepared.model, LQModel) else "probabilities"
    extra = {policy_key: prepared.policy} if entry.needs_policy else {}
    try:
        with np.errstate(over="ignore", invalid="ignore"):  # overflow is caught just below
            solution = entry.solve(prepared.model, loaded.spec.solver, rng, progress, **extra)
    except SpecError as exc:
        raise loaded.source.error(exc.issues) from None
    except np.linalg.LinAlgError as exc:
        raise SolverError(f"numerical breakdown in a linear solve ({exc}); rescale the problem "
                          "(rewards, costs, matrices, initial state)") from None
    ensure_finite(solution)
    return Result(loaded.spec, prepared.model, solution, time.perf_counter() - start)


def ensure_finite(solution: Any) -> None:
    """A numerical breakdown (overflow to ±inf or NaN) is a failure (exit 1), not an answer."""

    def finite(x: Any) -> bool:
        if isinstance(x, dict):
            return all(finite(v) for v in x.values())
        if isinstance(x, list | tuple):
            return all(finite(v) for v in x)
        if isinstance(x, np.ndarray | float):
            return bool(np.isfinite(np.asarray(x, float)).all())
        return True

    if not (finite(solution.values) and finite(solution.extras)):
        raise SolverError("numerical breakdown: the solution overflowed to non-finite numbers; "
                          "rescale the problem (rewards, costs, matrices, initial state)")


def simulate(
    spec: str | Path | dict[str, Any] | Loaded,
    *,
    policy: str | Path | None = None,
    episodes: int = 1000,
    max_steps: int = 1000,
    seed: int | None = None,
    overrides: list[str] | None = None,
    record_episode: bool = False,
) -> Simulation:
    """Roll out a policy and compare the mean return with the exact V^π(x0).

    Args:
        spec: a path to a YAML spec, the same content as a mapping, or a ``Loaded`` spec.
        policy: a result JSON written by ``rlcli solve``; default the spec's ``policy:``, else
            the uniform policy. episodes, max_steps: how many episodes, and the time limit of
            each (a truncation). seed: replace the spec's seed. overrides: as for ``--set``.
        record_episode: also record one episode step by step (for ``--render``).

    Returns:
        A frozen ``rlcli.simulate.Simulation`` (``to_json()``, ``write(path)``).

    Raises:
        SpecError: invalid input, including a bad policy file (exit code 2).
    """
    from .simulate import simulate as run

    loaded = spec if isinstance(spec, Loaded) else load(spec, overrides=overrides, seed=seed)
    return run(
        loaded,
        policy_file=policy,
        episodes=episodes,
        max_steps=max_steps,
        record_episode=record_episode,
    )
