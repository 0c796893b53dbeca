"""The ``policy:`` section on a continuous system, as a controller: states (b, n) -> inputs
(b, m), checked against the system's dimensions.

- ``linear``: u = u_ref − K·(x − x_ref), the angles of x − x_ref wrapped (a gain designed at
  θ = 0 acts on θ = 2π as on θ = 0); x_ref, u_ref default the system's equilibrium, else 0.
- ``bang_bang``: each input at its upper bound where (−K(x − x_ref))_i ≥ 0, else its lower.
- ``zero``: u = 0.
- ``result``: the policy of an earlier result — a ``local_lqr`` gain about its operating
  point; an ``lqr`` gain (e.g. ``riccati`` on the spec ``rlcli linearize`` wrote) about the
  system's equilibrium; a discretized DP policy (the greedy input of the interpolated Q).

Inputs then go through the system's ``input_of``: clipped into its box, or the nearest of its
discrete actions.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..continuous import Controller, System
from ..errors import Issue, IssueList, SpecError
from ..spec import BangBangPolicy, LinearPolicy, ResultPolicy, ZeroPolicy
from .policy import read_result
from .systems import numbers

if TYPE_CHECKING:
    from ..discretize import GridController


def controller(policy: Any, system: System, spec_dir: Path | None) -> Controller:
    """The controller of a validated ``policy:`` section on ``system``."""
    if isinstance(policy, LinearPolicy):
        return linear_controller(system, _gain(policy.K, system, ("policy", "K")),
                       _reference(policy.x_ref, system, "x_ref"),
                       _reference(policy.u_ref, system, "u_ref"))
    if isinstance(policy, BangBangPolicy):
        return _bang_bang(system, _gain(policy.K, system, ("policy", "K")),
                          _reference(policy.x_ref, system, "x_ref"))
    if isinstance(policy, ZeroPolicy):
        m = _inputs(system)
        return lambda x: np.zeros((len(x), m))
    if isinstance(policy, ResultPolicy):
        return _from_result(read_result(policy, spec_dir), system)
    raise SpecError([Issue(("policy", "kind"), f"a '{policy.kind}' policy is for finite MDPs; "
                                               "a continuous system takes a linear, bang_bang, "
                                               "zero or result policy")])


def _inputs(system: System) -> int:
    return len(system.inputs)


def _equilibrium(system: System) -> tuple[np.ndarray, np.ndarray]:
    eq = system.equilibrium
    if eq is not None:
        return np.asarray(eq[0], float), np.asarray(eq[1], float)
    return np.zeros(len(system.states)), np.zeros(_inputs(system))


def _gain(K: Any, system: System, path: tuple[str | int, ...]) -> np.ndarray:
    n, m = len(system.states), _inputs(system)
    try:
        gain = np.asarray(K, float)
    except (TypeError, ValueError):
        gain = np.zeros(0)
    if gain.shape != (m, n) or not np.isfinite(gain).all():
        raise SpecError([Issue(path, f"must be an {m}×{n} matrix of finite numbers (inputs × "
                                     f"states: {', '.join(system.states)}), got shape "
                                     f"{'×'.join(map(str, np.shape(gain))) or 'none'}")])
    return gain


def _reference(value: list[Any] | None, system: System, key: str) -> np.ndarray:
    x_eq, u_eq = _equilibrium(system)
    if value is None:
        return x_eq if key == "x_ref" else u_eq
    names, what = (system.states, "state") if key == "x_ref" else (system.inputs, "input")
    issues = IssueList(("policy",))
    vector = numbers(value, names, what, (key,), issues)
    issues.raise_if_any()
    assert vector is not None
    return vector


@dataclass(frozen=True, eq=False)
class LinearController:
    """u = u_ref − K·(x − x_ref), the angles of x − x_ref wrapped (``wrapped_difference``);
    its parts are kept for ``rlcli export``."""

    system: System
    K: np.ndarray  # (m, n)
    x_ref: np.ndarray
    u_ref: np.ndarray

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.u_ref - self.system.wrapped_difference(x, self.x_ref) @ self.K.T


def linear_controller(system: System, K: np.ndarray, x_ref: np.ndarray,
                      u_ref: np.ndarray) -> Controller:
    """u = u_ref − K·(x − x_ref), the angles of x − x_ref wrapped."""
    return LinearController(system, K, x_ref, u_ref)


def _bang_bang(system: System, K: np.ndarray, x_ref: np.ndarray) -> Controller:
    low, high = np.asarray(system.input_low, float), np.asarray(system.input_high, float)
    if not (np.isfinite(low).all() and np.isfinite(high).all()):
        raise SpecError([Issue(("policy", "kind"), "a bang-bang policy puts each input at a "
                                                   "bound, and this system's inputs are "
                                                   "unbounded: use a linear policy")])
    return lambda x: np.where(-system.wrapped_difference(x, x_ref) @ K.T >= 0, high, low)


def _from_result(data: dict[str, Any], system: System) -> Controller:
    """A local_lqr or lqr result's gain, a discretized result's greedy interpolated policy, or
    a deep learner's trained network (run in numpy); refused, naming what does not fit, when
    the result is of another system."""
    if "discretization" in data and "q_values" in data:
        return grid_policy(data, system)
    for key, names in (("states", system.states), ("inputs", system.inputs)):
        if key in data and data[key] != list(names):  # the file's own names are not echoed
            raise _refuse(f"its {key} are not this system's ({', '.join(names)})")
    if "network" in data:
        return _network_policy(data["network"], system)
    gain = data.get("gain")
    if gain is None:
        raise _refuse("it has no gain (a local_lqr or lqr result), no discretized policy and "
                      "no network")
    K = _gain(gain, system, ("policy", "path"))
    linearization = data.get("linearization")
    point = ((linearization.get("at") if isinstance(linearization, dict) else None)
             or data.get("operating_point"))
    if point is None:
        x_eq, u_eq = _equilibrium(system)
        return linear_controller(system, K, x_eq, u_eq)
    x_eq, u_eq = _equilibrium(system)
    try:
        x_star, u_star = np.asarray(point["x"], float), np.asarray(point["u"], float)
        fits = x_star.shape == x_eq.shape and u_star.shape == u_eq.shape
    except (KeyError, TypeError, ValueError):
        fits = False
    if not fits or not (np.isfinite(x_star).all() and np.isfinite(u_star).all()):
        raise _refuse(f"its operating point is not {len(x_eq)} states and {len(u_eq)} inputs")
    return linear_controller(system, K, x_star, u_star)


def grid_policy(data: dict[str, Any], system: System | None) -> GridController:
    """A discretized result's greedy interpolated policy, checked against ``system`` where one
    is given (``rlcli export`` reads it without)."""
    from ..continuous import ContinuousModel
    from ..discretize import GridController, grid_from_json

    try:
        q = np.asarray([[np.nan if v is None else v for v in row]
                        for row in data["q_values"]], float)
    except (KeyError, TypeError, ValueError):  # numpy's words would quote the file
        raise _refuse("its Q-values are not a table of numbers") from None
    try:  # these ValueErrors say what does not fit without the file's values
        grid = grid_from_json(data["discretization"],
                              system if isinstance(system, ContinuousModel) else None)
        return GridController(grid, q.T)
    except ValueError as exc:
        raise _refuse(f"its discretization does not fit this system ({exc})") from None


def _network_policy(data: Any, system: System) -> Controller:
    from ..continuous import ContinuousModel
    from ..networks import network_from_json

    try:
        policy = network_from_json(data)
    except ValueError as exc:  # its messages never echo the file
        raise _refuse(f"its network is not readable ({exc})") from None
    if policy.one_hot:
        raise _refuse("its network was trained on a finite MDP's states")
    m = _inputs(system)
    if len(policy.low) != m:
        raise _refuse(f"its network acts on {len(policy.low)} inputs, this system has {m}")
    if policy.head in ("mean", "tanh") and system.actions is not None:
        raise _refuse("its network outputs continuous inputs, and this system's actions are "
                      "discrete")
    periodic = (tuple(system.periodic) if isinstance(system, ContinuousModel)
                else (False,) * len(system.states))
    if len(policy.periodic) != len(periodic):
        raise _refuse(f"its network observes {len(policy.periodic)} states, this system has "
                      f"{len(periodic)}")
    if policy.periodic != periodic:
        raise _refuse("its network observes other angles than this system has")
    return policy


def _refuse(why: str) -> SpecError:
    return SpecError([Issue(("policy", "path"), f"cannot run this result's policy here: {why}")])
