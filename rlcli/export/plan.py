"""What an exported policy computes, read from a result the way ``rlcli simulate`` reads it.

The result's own problem (its ``problem`` kind and ``parameters``) is rebuilt and prepared for
simulation with the result as its policy (``api.prepare(..., simulating=True)``), so the
export starts from the very controller ``rlcli simulate`` runs and the same checks refuse
what does not fit. A ``Plan`` then holds that controller as plain arrays, for a writer
(``python.py``, ``c.py``) to turn into code:

- ``Table``: a finite MDP's stationary policy, state index -> action index (the greedy one of
  a stochastic policy, its probabilities kept as data);
- ``Linear``: u = u_ref − K·(x − x_ref), each periodic component of x − x_ref wrapped into
  [−p/2, p/2) as d − p·⌊d/p + ½⌋ (an lqr gain has x_ref = 0, u_ref = 0);
- ``Grid``: a discretized DP policy: Q(x, ·) interpolated multilinearly from the grid's 2^n
  corners of x's cell (periodic axes wrap, the others are clamped into the grid), the first
  argmax, its input vector;
- ``Network``: the trained network on the features of x ((cos θ, sin θ) for an angle), then
  the argmax's action (``logits``, ``q``), the mean clipped into the box (``mean``) or
  centre + half-width·tanh (``tanh``).

The system then applies the input as ``System.input_of`` does: clipped into the input box,
or, for discrete actions, the nearest action (the exported function returns its index).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import Issue, RlcliError, SpecError
from ..files import Unreadable, read_json
from ..networks import NetworkPolicy

# A result written by rlcli solve: its largest are discretized Q tables (a 101×101 grid with
# 5 inputs is ~1 MB of JSON); result policies are read up to the same bound elsewhere.
RESULT_BYTES = 1 << 30


@dataclass(frozen=True)
class Table:
    """state index -> action index; -1 where the result has no action (a terminal state)."""

    choice: np.ndarray  # (|X|,) int
    probabilities: np.ndarray | None  # (|X|, |U|) of a stochastic policy, else None


@dataclass(frozen=True)
class Linear:
    """u = u_ref − K·(x − x_ref), the components with a period wrapped (module docstring)."""

    K: np.ndarray  # (m, n)
    x_ref: np.ndarray  # (n,)
    u_ref: np.ndarray  # (m,)
    period: np.ndarray  # (n,): the period of a periodic component, 0 for the others


@dataclass(frozen=True)
class Grid:
    """A discretized DP policy: the grid's axes, Q at its points, each action's input."""

    low: np.ndarray  # (n,)
    high: np.ndarray  # (n,)
    points: tuple[int, ...]
    periodic: tuple[bool, ...]
    spacing: np.ndarray  # (n,) between neighbouring points
    q: np.ndarray  # (size, k): Q at each grid point (the last axis fastest), per action
    values: np.ndarray  # (k, m): each action's input vector


@dataclass(frozen=True)
class Plan:
    """An exported policy: its function, what it maps (``states`` -> ``inputs`` or an
    action index) and where it came from."""

    source: str  # the result file's name
    problem: str  # the result's problem kind
    algorithm: str
    states: tuple[str, ...]
    inputs: tuple[str, ...]  # a finite MDP's: () — it returns an action index
    policy: Table | Linear | Grid | NetworkPolicy
    low: np.ndarray | None = None  # (m,) the input box the output is clipped into
    high: np.ndarray | None = None
    actions: np.ndarray | None = None  # (k, m) discrete actions: the nearest one is chosen
    action_names: tuple[str, ...] = ()
    state_low: np.ndarray | None = None  # (n,) the system's state box, for the header
    state_high: np.ndarray | None = None


FLOAT32_MAX = float(np.finfo(np.float32).max)


def beyond_float32(values: Any) -> bool:
    """Whether a finite number among ``values`` is too large for float32 (±inf is not: an
    open bound stays open), which the float32 formats cannot hold."""
    array = np.asarray(values, float)
    return bool(np.any(np.isfinite(array) & (np.abs(array) > FLOAT32_MAX)))


def _refuse(message: str) -> SpecError:
    return SpecError([Issue((), message)])


def read_plan(path: Path) -> Plan:
    """The ``Plan`` of the result JSON at ``path``; a SpecError (exit 2) says why not."""
    try:
        data = read_json(path, RESULT_BYTES)
    except Unreadable as why:
        raise _refuse(f"no such result file {str(path)!r}" if why.missing else
                      f"{str(path)!r} is not a result JSON written by rlcli solve: it "
                      f"{why.reason}") from None
    if not isinstance(data, dict) or not isinstance(data.get("problem"), str) \
            or not isinstance(data.get("parameters", {}), dict):
        raise _refuse(f"{str(path)!r} is not a result JSON written by rlcli solve")
    common = {"source": path.name, "problem": data["problem"],
              "algorithm": data.get("solver") if isinstance(data.get("solver"), str) else "?"}
    if "discretization" in data and "q_values" in data:
        plan = _grid(data, common)
    elif "parameters" in data and _family(data["problem"]) == "continuous":
        plan = _system(_prepared(data, path), common)  # rebuilt, read as simulate reads it
    elif "state_dimension" in data:
        plan = _lq(data, common)
    else:
        plan = _finite(data, common)
    _check_numbers(plan)
    return plan


def _family(kind: str) -> str | None:
    from ..problems import PROBLEMS

    return PROBLEMS[kind].family if kind in PROBLEMS else None


def _check_numbers(plan: Plan) -> None:
    """Every number of the policy finite (input bounds may be open: ±inf), so the code
    written from them is what rlcli runs (a tampered grid's NaN input would be a NaN here)."""
    p = plan.policy
    arrays = _numbers_of(p)
    if plan.actions is not None:
        arrays.append(plan.actions)
    if not all(np.isfinite(np.asarray(a, float)).all() for a in arrays):
        raise _refuse(f"{plan.source}: its policy holds numbers that are not finite")


def _numbers_of(p: Table | Linear | Grid | NetworkPolicy) -> list[np.ndarray]:
    if isinstance(p, Table):
        return []
    if isinstance(p, Linear):
        return [p.K, p.x_ref, p.u_ref, p.period]
    if isinstance(p, Grid):
        return [p.low, p.high, p.spacing, p.q, p.values]
    return [a for layer in p.layers for a in layer]


UNBUILT = "its 'problem' and 'parameters' are not a problem this rlcli builds"


def _prepared(data: dict[str, Any], path: Path) -> Any:
    """The result's problem (with the solver that wrote it), prepared for ``rlcli simulate
    --policy path``."""
    from .. import api
    from ..solvers.registry import SOLVERS

    problem = {**data["parameters"], "kind": data["problem"]}
    spec: dict[str, Any] = {"problem": problem}
    if data.get("solver") in SOLVERS:
        spec["solver"] = {"algorithm": data["solver"]}
    try:
        return api.prepare(api.load(spec), simulating=True, policy_file=path)
    except SpecError as exc:
        # The problem's own messages would quote the file's values: only say whose they are.
        messages = list(dict.fromkeys(
            UNBUILT if i.path[:1] in (("problem",), ("solver",)) or not i.path else i.message
            for i in exc.issues))
        raise _refuse(f"cannot export {path.name}: " + "; ".join(messages)) from None
    except RlcliError:  # the model cannot be built (too large, ...): the file's, not rlcli's
        raise _refuse(f"cannot export {path.name}: {UNBUILT}") from None


def _finite(data: dict[str, Any], common: dict[str, Any]) -> Plan:
    """A finite MDP's policy, from the result's own ``states``, ``actions`` and ``policy``
    (and ``policy_probabilities``), each checked; no file value is echoed."""
    states, actions, names = data.get("states"), data.get("actions"), data.get("policy")
    if not (isinstance(states, list) and isinstance(actions, list) and isinstance(names, list)):
        raise _refuse(f"{common['source']} holds no policy rlcli can export (a finite MDP's "
                      "'states', 'actions' and 'policy', a system's gain, grid or network)")
    if names and isinstance(names[0], list):
        raise _refuse("a finite-horizon result's policy changes with the stage; rlcli exports "
                      "stationary policies")
    index = {str(a): i for i, a in enumerate(actions)}
    if len(names) != len(states) or len(index) != len(actions) \
            or any(a is not None and str(a) not in index for a in names):
        raise _refuse(f"{common['source']}: its 'policy' is not one action of 'actions' per "
                      "state")
    choice = np.array([-1 if a is None else index[str(a)] for a in names], np.int64)
    if not len(choice) or not index:
        raise _refuse(f"{common['source']}: its policy has no states or no actions")
    probabilities = None
    if data.get("policy_probabilities") is not None:
        rows = data["policy_probabilities"]
        try:
            probabilities = np.array([[np.nan] * len(actions) if row is None else row
                                      for row in rows], float)
        except (TypeError, ValueError, OverflowError):
            probabilities = np.zeros(0)
        if probabilities.shape != (len(states), len(actions)) or not (
                (probabilities >= 0) & (probabilities <= 1) | np.isnan(probabilities)).all():
            raise _refuse(f"{common['source']}: its 'policy_probabilities' are not one "
                          "probability per state and action")
        # A state where π randomizes has no `policy` name (an evaluated policy's): its most
        # probable action (the first of equals), as a softmax learner's greedy one.
        weights = np.nan_to_num(probabilities, nan=0.0)
        choice = np.where(weights.sum(axis=1) > 0, np.argmax(weights, axis=1), -1)
    return Plan(states=tuple(str(s) for s in states), inputs=(),
                policy=Table(choice, probabilities),
                action_names=tuple(str(a) for a in actions), **common)


def _lq(data: dict[str, Any], common: dict[str, Any]) -> Plan:
    """An lqr result's gain: u = −Kx, or u = u* − K(x − x*) about the operating point of an
    lqr spec ``rlcli linearize`` wrote (no angle wrapped, no input clipped: an lqr result
    knows no system; export the system's own result for that)."""
    if "gain" not in data and "gains" in data:
        raise _refuse("a finite-horizon result's gains change with the stage; rlcli exports "
                      "stationary policies")
    K = _matrix(data.get("gain"))
    dimensions = (data.get("input_dimension"), data.get("state_dimension"))
    if K.shape != dimensions or 0 in K.shape or any(isinstance(d, bool) for d in dimensions):
        raise _refuse(f"{common['source']}: its 'gain' is not an input_dimension × "
                      "state_dimension matrix of finite numbers")
    m, n = np.shape(K)
    x_ref, u_ref = np.zeros(n), np.zeros(m)
    point = data.get("operating_point")
    if point is not None:
        try:
            x_ref, u_ref = (_matrix(point[key]) for key in ("x", "u"))
        except (KeyError, TypeError):
            x_ref = np.zeros(0)
        if x_ref.shape != (n,) or u_ref.shape != (m,):
            raise _refuse(f"{common['source']}: its operating point is not {n} states and "
                          f"{m} inputs")
    return Plan(states=tuple(f"x{i + 1}" for i in range(n)),
                inputs=tuple(f"u{i + 1}" for i in range(m)),
                policy=Linear(K, x_ref, u_ref, np.zeros(n)), **common)


def _matrix(value: Any) -> np.ndarray:
    """A file's array as floats, or an empty array (which fits no shape asked for)."""
    try:
        return np.asarray(value, float)
    except (TypeError, ValueError, OverflowError):
        return np.zeros(0)


def _grid(data: dict[str, Any], common: dict[str, Any]) -> Plan:
    """A discretized result's policy, from its own grid: its inputs are the grid's input
    vectors, which lie in the system's input box (or are its actions) already."""
    from ..problems.control import grid_policy

    try:
        controller = grid_policy(data, None)
    except SpecError as exc:
        raise _refuse(f"cannot export {common['source']}: "
                      + exc.issues[0].message.replace(" does not fit this system", " is not valid"))\
            from None
    g = controller.grid
    policy = Grid(np.asarray(g.low, float), np.asarray(g.high, float), tuple(g.points),
                  tuple(g.periodic), np.asarray(g.spacing, float),
                  np.asarray(controller.q_by_state, float), np.asarray(g.values, float))
    return Plan(states=tuple(g.states), inputs=tuple(g.inputs), policy=policy,
                state_low=policy.low, state_high=policy.high, **common)


def _system(prepared: Any, common: dict[str, Any]) -> Plan:
    from ..problems.control import LinearController

    system, controller = prepared.model, prepared.controller
    n = len(system.states)
    periodic = tuple(getattr(system, "periodic", (False,) * n))
    state_low = np.asarray(getattr(system, "state_low", np.full(n, -np.inf)), float)
    state_high = np.asarray(getattr(system, "state_high", np.full(n, np.inf)), float)
    policy: Linear | NetworkPolicy
    if isinstance(controller, LinearController):
        period = np.where(periodic, state_high - state_low, 0.0)
        policy = Linear(np.asarray(controller.K, float), np.asarray(controller.x_ref, float),
                        np.asarray(controller.u_ref, float), period)
    elif isinstance(controller, NetworkPolicy):
        policy = controller
    else:  # a system's result holds a gain or a network (a grid is read without the system)
        raise _refuse(f"{common['source']}: its policy has no exported form")
    actions = None if system.actions is None else np.asarray(system.actions, float)
    names = (tuple(str(a) for a in getattr(system, "action_names", None) or ())
             or tuple(str(i) for i in range(0 if actions is None else len(actions))))
    return Plan(states=tuple(system.states), inputs=tuple(system.inputs), policy=policy,
                low=np.asarray(system.input_low, float), high=np.asarray(system.input_high, float),
                actions=actions, action_names=names if actions is not None else (),
                state_low=state_low, state_high=state_high, **common)


_SAFE = re.compile(r"[^A-Za-z0-9 _.,:;=+\-()\[\]<>#%&!?]")


def safe(text: object, limit: int = 60) -> str:
    """A name from the result file as the comments and docstrings of the code may hold it:
    its characters outside a plain set as ``?`` (no quote, backslash, ``*/`` or control
    character could end a comment or a string there), at most ``limit`` of them."""
    out = _SAFE.sub("?", str(text))
    return out if len(out) <= limit else out[:limit - 1] + "…"


def header_lines(plan: Plan, name: str, version: str, language: str) -> list[str]:
    """What the exported code says of itself: the result, the mapping, units and bounds;
    every name from the file through ``safe``."""
    p = plan.policy
    kind = {Table: "a finite MDP's stationary policy", Linear: "a linear state feedback",
            Grid: "a discretized DP policy (Q interpolated on the grid, its argmax)"}.get(
        type(p), f"a trained network ({getattr(p, 'head', '')} head)")
    lines = [f"{name}: {kind}, exported by rlcli {version} ({language}) from "
             f"{safe(plan.source)}",
             f"(problem '{safe(plan.problem)}', solver {safe(plan.algorithm)}); rlcli simulate "
             "runs the same policy.", ""]
    if isinstance(p, Table):
        lines += [f"state: the index of one of the {len(plan.states)} states, in the "
                  "result's order; returns the index of the action, -1 in a terminal state.",
                  "actions: " + ", ".join(safe(a) for a in plan.action_names)]
        return lines
    lines.append("state, in the result's order and units:")
    lines += _listed(plan.states, plan.state_low, plan.state_high, " in [{:.6g}, {:.6g}]")
    if plan.actions is not None:
        lines.append("returns the index of the action (the nearest to the policy's input):")
        lines += [f"  [{i}] {safe(a_name)} = {list(map(float, plan.actions[i]))}"
                  for i, a_name in enumerate(plan.action_names)]
    else:
        lines.append("input, in the result's order:")
        lines += _listed(plan.inputs, plan.low, plan.high, ", clipped into [{:.6g}, {:.6g}]")
    return lines


def _listed(names: tuple[str, ...], low: np.ndarray | None, high: np.ndarray | None,
            bounds: str) -> list[str]:
    """One line per name, with its bounds where they are known."""
    return [f"  [{i}] {safe(name)}"
            + ("" if low is None or high is None else bounds.format(low[i], high[i]))
            for i, name in enumerate(names)]
