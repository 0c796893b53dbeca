"""``discretize:`` (rlcli/discretize.py): the interpolation weights, the finite MDP they give,
the section's checks, and the pendulum swing-up solved on a grid and run on the continuous
system.

Independent answers: scipy's ``RegularGridInterpolator`` (another implementation of
multilinear interpolation); closed-form values of linear systems with linear rewards (whose V*
is affine, so a scheme that reproduces affine functions must be exact on it); counted steps to
termination; and the continuous pendulum itself (``rlcli.continuous.rollout``), judged by its
own success predicate.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from rlcli.continuous import ContinuousModel, Noise, rollout
from rlcli.discretize import Grid, GridController, discretize, grid_from_json, grid_json
from rlcli.errors import ModelError, SpecError
from rlcli.problems.pendulum import PendulumProblem
from rlcli.problems.pendulum import build as build_pendulum
from rlcli.solvers import modified_policy_iteration, value_iteration
from rlcli.solvers.base import Task
from rlcli.spec import Discretize


def system(step: Any, *, low: list[float], high: list[float], periodic: tuple[bool, ...],
           input_low: list[float] | None = None, input_high: list[float] | None = None,
           actions: np.ndarray | None = None, discount: float = 0.9,
           noise: Noise | None = None, start: list[float] | None = None) -> ContinuousModel:
    """A hand-made system with states x0.. and inputs u0.. (no problems/ kind needed)."""
    n = len(low)
    m = 1 if actions is None else actions.shape[1]
    x0 = np.zeros(n) if start is None else np.asarray(start, float)
    return ContinuousModel(
        kind="test", states=tuple(f"x{i}" for i in range(n)), inputs=tuple(f"u{j}" for j in range(m)),
        step=step, initial=lambda rng, count: np.tile(x0, (count, 1)),
        input_low=np.array(input_low if input_low is not None else [-1.0] * m),
        input_high=np.array(input_high if input_high is not None else [1.0] * m),
        state_low=np.array(low, float), state_high=np.array(high, float), periodic=periodic,
        dt=1.0, max_steps=100, discount=discount, actions=actions, noise=noise)


def solve(model: Any, tolerance: float = 1e-10) -> Any:
    config = value_iteration.Config(algorithm="value_iteration", tolerance=tolerance)
    return value_iteration.solve(model, config, Task(rng=np.random.default_rng(0)))


def grid(points: tuple[int, ...], low: list[float], high: list[float],
         periodic: tuple[bool, ...]) -> Grid:
    n = len(points)
    return Grid(tuple(f"x{i}" for i in range(n)), np.array(low, float), np.array(high, float),
                points, periodic, ("u",), np.array([[0.0]]), ("u=0",))


# --- interpolation weights ---------------------------------------------------------------


def test_weights_sum_to_one_and_reproduce_affine_functions() -> None:
    g = grid((5, 7, 4), [-1.0, 0.0, -np.pi], [2.0, 3.0, np.pi], (False, False, True))
    rng = np.random.default_rng(0)
    x = rng.uniform([-1, 0, -10], [2, 3, 10], (2000, 3))  # the angle far outside one period
    index, weight = g.weights(x)
    assert index.shape == weight.shape == (2000, 8)
    assert (weight >= 0).all() and ((index >= 0) & (index < g.size)).all()
    np.testing.assert_allclose(weight.sum(axis=1), 1.0, rtol=0, atol=1e-14)
    corners = g.coordinates()[index]  # (b, 8, 3)
    # the bounded axes: an affine function of the corners' coordinates is reproduced exactly
    f = lambda c: 3.0 * c[..., 0] - 2.0 * c[..., 1] + 0.5  # noqa: E731
    np.testing.assert_allclose((weight * f(corners)).sum(axis=1), f(x), rtol=0, atol=1e-12)
    # the periodic axis: the coordinate, with each corner taken on x's side of the wrap
    period = 2 * np.pi
    wrapped = x[:, 2] - period * np.floor((x[:, 2] + np.pi) / period)
    near = corners[..., 2] + period * np.round((wrapped[:, None] - corners[..., 2]) / period)
    np.testing.assert_allclose((weight * near).sum(axis=1), wrapped, rtol=0, atol=1e-12)


def test_weights_match_scipys_multilinear_interpolation_and_clamp_outside() -> None:
    g = grid((4, 6), [0.0, -2.0], [1.0, 2.0], (False, False))
    rng = np.random.default_rng(1)
    table = rng.normal(size=g.size)
    reference = RegularGridInterpolator(g.axes, table.reshape(g.points), method="linear")
    x = rng.uniform([0, -2], [1, 2], (500, 2))
    np.testing.assert_allclose(g.interpolate(table, x), reference(x), rtol=0, atol=1e-12)
    outside = np.array([[-5.0, 0.3], [0.4, 9.0], [3.0, -3.0]])
    clamped = np.clip(outside, g.low, g.high)
    np.testing.assert_allclose(g.interpolate(table, outside), reference(clamped), atol=1e-12)


def test_a_periodic_axis_wraps_between_its_last_and_first_point() -> None:
    g = grid((4,), [0.0], [4.0], (True,))  # points 0, 1, 2, 3; 4 is 0 again
    index, weight = g.weights(np.array([[3.25], [-0.75], [7.25]]))
    for row_index, row_weight in zip(index, weight, strict=True):
        got = dict(zip(row_index.tolist(), row_weight.tolist(), strict=True))
        assert got == pytest.approx({3: 0.75, 0: 0.25})


# --- the finite MDP -----------------------------------------------------------------------


def affine_system(discount: float = 0.9, a: float = 0.5, b: float = 1.0, c: float = 1.0,
                  k: float = 0.3) -> ContinuousModel:
    """x' = a x + b u on [−1, 1] with |u| ≤ 0.5 (x' never leaves the range), r = c x − k u."""

    def step(ops: Any, x: Any, u: Any, w: Any) -> Any:
        return a * x + b * u, c * x[:, 0] - k * u[:, 0], ops.never(x[:, 0])

    return system(step, low=[-1.0], high=[1.0], periodic=(False,), input_low=[-0.5],
                  input_high=[0.5], discount=discount)


def test_a_linear_system_with_a_linear_reward_is_solved_exactly() -> None:
    """V*(x) = αx + C with α = c/(1 − γa) and C = max_u (γαb − k)u / (1 − γ) (substitute into
    Bellman's equation): affine, so the interpolation reproduces it and the discretization's
    V* is exact at every grid point — and, interpolated, everywhere."""
    gamma, a, b, c, k = 0.9, 0.5, 1.0, 1.0, 0.3
    model = affine_system(gamma, a, b, c, k)
    mdp = discretize(model, Discretize(states={"x0": 21}, inputs={"u0": 5}))
    solution = solve(mdp)
    alpha = c / (1 - gamma * a)
    C = abs(gamma * alpha * b - k) * 0.5 / (1 - gamma)
    g = mdp.discretization
    np.testing.assert_allclose(solution.values[:-1], alpha * g.axes[0] + C, rtol=0, atol=1e-8)
    assert solution.values[-1] == 0.0  # the terminal state, unreachable here
    controller = GridController(g, solution.q_values)
    x = np.random.default_rng(2).uniform(-1, 1, (100, 1))
    np.testing.assert_array_equal(controller(x), 0.5)  # γαb − k > 0: push up, everywhere
    np.testing.assert_allclose(g.interpolate(solution.values[:-1], x), alpha * x[:, 0] + C,
                               rtol=0, atol=1e-8)


def test_rows_have_at_most_two_to_the_n_entries_and_sum_to_one() -> None:
    def step(ops: Any, x: Any, u: Any, w: Any) -> Any:  # a rotation plus a push: off-grid
        th, v = x[:, 0], x[:, 1]
        return ops.stack([th + 0.37 * v, 0.9 * v + u[:, 0]], axis=-1), -(v**2), ops.never(th)

    model = system(step, low=[-np.pi, -2.0], high=[np.pi, 2.0], periodic=(True, False))
    mdp = discretize(model, Discretize(states={"x0": 12, "x1": 9}, inputs={"u0": 3}))
    counts = np.diff(mdp.P.indptr).reshape(3, mdp.n_states)
    assert counts[:, :-1].max() == 4 and counts[:, :-1].min() >= 1
    assert (counts[:, -1] == 0).all()  # the terminal state's rows are empty
    np.testing.assert_allclose(mdp.P.row_sums().reshape(3, -1)[:, :-1], 1.0, atol=1e-14)
    # each row's mean successor is the step's next state (clamped in x1, wrapped in x0)
    g = mdp.discretization
    X = g.coordinates()
    u = g.values[:, 0]
    for j in range(3):
        rows = mdp.P.select_rows(np.arange(g.size) + j * mdp.n_states).dense()[:, :-1]
        expected_v = np.clip(0.9 * X[:, 1] + u[j], -2, 2)
        np.testing.assert_allclose(rows @ X[:, 1], expected_v, atol=1e-12)
        np.testing.assert_allclose(mdp.R[j, :-1], -X[:, 1] ** 2)


def test_steps_onto_grid_points_give_deterministic_rows() -> None:
    def step(ops: Any, x: Any, u: Any, w: Any) -> Any:
        return x + u, -ops.abs(x[:, 0]), ops.never(x[:, 0])

    model = system(step, low=[-1.0], high=[1.0], periodic=(False,), input_low=[-0.25],
                   input_high=[0.25])
    mdp = discretize(model, Discretize(states={"x0": 9}, inputs={"u0": 3}))  # h = 0.25
    P = mdp.P.dense()
    assert set(np.unique(P)) == {0.0, 1.0}
    for j, shift in enumerate((-1, 0, 1)):
        for i in range(9):
            assert P[j * 10 + i, min(max(i + shift, 0), 8)] == 1.0
    # V*: walk to 0 at one point a step, then stay (−Σ γ^t |x_t|)
    V = solve(mdp).values[:-1]
    for i, x in enumerate(np.linspace(-1, 1, 9)):
        path = [abs(x) - 0.25 * t for t in range(round(abs(x) / 0.25) + 1)]
        assert V[i] == pytest.approx(-sum(0.9**t * d for t, d in enumerate(path)), abs=1e-8)


def test_terminated_outcomes_go_to_the_absorbing_state() -> None:
    def step(ops: Any, x: Any, u: Any, w: Any) -> Any:  # one grid point a step, +1 a step
        nxt = x + 0.25
        return nxt, ops.ones_like(x[:, 0]), ops.greater(nxt[:, 0], 0.9)

    model = system(step, low=[0.0], high=[1.0], periodic=(False,))
    mdp = discretize(model, Discretize(states={"x0": 5}, inputs={"u0": 2}))
    assert mdp.terminal.tolist() == [False] * 5 + [True]
    assert not mdp.available[:, -1].any() and (mdp.R[:, -1] == 0).all()
    P = mdp.P.dense()
    for j in range(2):  # from 0.75 and 1 the step terminates: all of p goes to the terminal
        np.testing.assert_array_equal(P[j * 6 + 3], [0, 0, 0, 0, 0, 1])
        np.testing.assert_array_equal(P[j * 6 + 4], [0, 0, 0, 0, 0, 1])
        np.testing.assert_array_equal(P[j * 6 + 1], [0, 0, 1, 0, 0, 0])
    V = solve(mdp).values
    # from x = 1 − 0.25 t (t ≥ 1) the step that reaches 1 > 0.9 is the t-th and the last;
    # from x = 1, the first
    for i, x in enumerate(np.linspace(0, 1, 5)):
        steps = max(round((1 - x) / 0.25), 1)
        assert V[i] == pytest.approx(sum(0.9**t for t in range(steps)), abs=1e-9)
    assert V[-1] == 0.0


def test_the_start_distribution_is_spread_over_the_grid_by_the_same_weights() -> None:
    model = dataclasses.replace(affine_system(), initial=lambda rng, count: np.full((count, 1),
                                                                                   0.3))
    mdp = discretize(model, Discretize(states={"x0": 5}, inputs={"u0": 2}))  # h = 0.5
    np.testing.assert_allclose(mdp.initial, [0, 0, 0.4, 0.6, 0, 0], atol=1e-12)
    uniform = dataclasses.replace(model, initial=lambda rng, count: rng.uniform(-1, 1, (count, 1)))
    p = discretize(uniform, Discretize(states={"x0": 5}, inputs={"u0": 2})).initial
    # the hat functions' integrals: h/2 at the ends, h inside, over the length 2
    np.testing.assert_allclose(p, [0.125, 0.25, 0.25, 0.25, 0.125, 0], atol=0.01)


def test_gaussian_noise_is_taken_by_sigma_points_matching_its_mean_and_variance() -> None:
    def step(ops: Any, x: Any, u: Any, w: Any) -> Any:
        return x + w, -(x[:, 0] ** 2), ops.never(x[:, 0])

    h = 0.25
    model = system(step, low=[-1.0], high=[1.0], periodic=(False,),
                   noise=Noise("gaussian", factor=np.array([[h]])))
    mdp = discretize(model, Discretize(states={"x0": 9}, inputs={"u0": 2}))
    x = mdp.discretization.axes[0]
    P = mdp.P.dense()[:9, :9]
    inner = slice(1, 8)  # x ± h stays in the range: mean x, variance h² exactly
    np.testing.assert_allclose((P @ x)[inner], x[inner], atol=1e-14)
    np.testing.assert_allclose((P @ x**2)[inner] - x[inner] ** 2, h**2, atol=1e-14)
    assert np.diff(mdp.P.indptr)[:9].max() == 2  # two sigma points, each on a grid point
    # uniform noise on ±a has variance a²/3: with a = √3·h the sigma points are again ±h
    uniform = dataclasses.replace(model, noise=Noise("uniform", half_width=np.array([3**0.5 * h])))
    same = discretize(uniform, Discretize(states={"x0": 9}, inputs={"u0": 2}))
    np.testing.assert_allclose(same.P.dense(), mdp.P.dense(), atol=1e-14)

    def linear(ops: Any, x: Any, u: Any, w: Any) -> Any:
        return 0.5 * x + w, x[:, 0], ops.never(x[:, 0])

    L = np.array([[0.1, 0.0], [0.05, 0.08]])
    noisy = system(linear, low=[-1.0, -1.0], high=[1.0, 1.0], periodic=(False, False),
                   noise=Noise("gaussian", factor=L))
    mdp2 = discretize(noisy, Discretize(states={"x0": 7, "x1": 6}, inputs={"u0": 2}))
    X = mdp2.discretization.coordinates()
    rows = mdp2.P.dense()[: len(X), : len(X)]
    np.testing.assert_allclose(rows @ X, 0.5 * X, atol=1e-14)  # the mean: affine, exact
    assert np.diff(mdp2.P.indptr).max() <= 2 * 2 * 4


# --- the section, checked -----------------------------------------------------------------


def issues_of(model: ContinuousModel, section: dict[str, Any]) -> dict[tuple[Any, ...], str]:
    with pytest.raises(SpecError) as caught:
        discretize(model, Discretize(**section))
    return {i.path: i.message for i in caught.value.issues}


def test_unknown_and_missing_names_are_located_with_did_you_mean() -> None:
    model = build_pendulum(PendulumProblem(kind="pendulum"), 0)
    found = issues_of(model, {"states": {"thetta": 11}, "inputs": {"torq": 3}})
    assert "did you mean 'theta'?" in found[("discretize", "states", "thetta")]
    assert "missing 'theta', 'theta_dot'" in found[("discretize", "states")]
    assert "did you mean 'torque'?" in found[("discretize", "inputs", "torq")]
    assert "missing 'torque'" in found[("discretize", "inputs")]
    found = issues_of(model, {"states": {"theta": 11, "theta_dot": 11}})
    assert "box input" in found[("discretize",)] and "torque: 9" in found[("discretize",)]


def test_ranges_are_checked_against_the_system() -> None:
    model = build_pendulum(PendulumProblem(kind="pendulum"), 0)
    found = issues_of(model, {
        "states": {"theta": 11, "theta_dot": 11}, "inputs": {"torque": 3},
        "ranges": {"theta": [0.0, 3.0], "theta_dot": [2.0, -2.0], "torque": [-3.0, 1.0],
                   "omega": [0.0, 1.0]}})
    assert "periodic" in found[("discretize", "ranges", "theta")]
    assert "below high" in found[("discretize", "ranges", "theta_dot")]
    assert "[-2, 2]" in found[("discretize", "ranges", "torque")]
    assert "no state or input" in found[("discretize", "ranges", "omega")]
    # a periodic range may start anywhere, one period long; an input range may narrow the box
    mdp = discretize(model, Discretize(states={"theta": 11, "theta_dot": 11},
                                       inputs={"torque": 3},
                                       ranges={"theta": (0.0, 2 * np.pi), "torque": (-1, 1)}))
    assert mdp.discretization.axes[0][0] == 0.0
    assert mdp.discretization.values[:, 0].tolist() == [-1.0, 0.0, 1.0]
    assert list(mdp.actions) == ["torque=-1", "torque=0", "torque=1"]


def test_an_unbounded_component_needs_a_range_and_discrete_actions_take_no_inputs() -> None:
    def step(ops: Any, x: Any, u: Any, w: Any) -> Any:
        return x + u, -(x[:, 0] ** 2), ops.never(x[:, 0])

    actions = np.array([[-0.5], [0.5]])
    model = system(step, low=[-np.inf], high=[np.inf], periodic=(False,), actions=actions)
    found = issues_of(model, {"states": {"x0": 11}, "inputs": {"u0": 3},
                              "ranges": {"u0": [0.0, 1.0]}})
    assert "unbounded" in found[("discretize", "ranges")]
    assert "discrete actions" in found[("discretize", "inputs")]
    assert "discrete actions" in found[("discretize", "ranges", "u0")]
    mdp = discretize(model, Discretize(states={"x0": 11}, ranges={"x0": (-2.0, 2.0)}))
    assert mdp.n_actions == 2 and mdp.discretization.values.tolist() == [[-0.5], [0.5]]


def test_a_grid_too_large_for_memory_is_refused_before_it_is_built() -> None:
    model = build_pendulum(PendulumProblem(kind="pendulum"), 0)
    with pytest.raises(ModelError, match="GiB"):
        discretize(model, Discretize(states={"theta": 100_000, "theta_dot": 100_000},
                                     inputs={"torque": 9}))


def test_a_step_that_overflows_on_the_grid_is_a_model_error() -> None:
    def step(ops: Any, x: Any, u: Any, w: Any) -> Any:
        return ops.exp(1000 * x), x[:, 0], ops.never(x[:, 0])

    model = system(step, low=[-1.0], high=[1.0], periodic=(False,))
    with pytest.raises(ModelError, match="non-finite next state at the grid point x0="):
        discretize(model, Discretize(states={"x0": 5}, inputs={"u0": 2}))


# --- the grid as JSON ---------------------------------------------------------------------


def test_the_grid_round_trips_through_json_exactly() -> None:
    model = build_pendulum(PendulumProblem(kind="pendulum"), 0)
    mdp = discretize(model, Discretize(states={"theta": 15, "theta_dot": 11},
                                       inputs={"torque": 5}))
    g = mdp.discretization
    data = json.loads(json.dumps(grid_json(g)))
    assert data["states"]["theta"] == {"low": -np.pi, "high": np.pi, "points": 15,
                                       "periodic": True}
    assert data["inputs"]["names"] == ["torque"] and data["terminal_state"] == 165
    back = grid_from_json(data, model)
    for a, b in zip(back.axes, g.axes, strict=True):
        assert np.array_equal(a, b)
    assert np.array_equal(back.values, g.values) and back.action_names == g.action_names
    q = np.random.default_rng(3).normal(size=(5, mdp.n_states))
    x = np.random.default_rng(4).uniform([-4, -8], [4, 8], (300, 2))
    assert np.array_equal(GridController(back, q)(x), GridController(g, q)(x))
    with pytest.raises(ValueError, match="states"):
        grid_from_json({"inputs": data["inputs"]})
    with pytest.raises(ValueError, match="the grid is not over the states"):
        grid_from_json({**data, "states": {"x": data["states"]["theta"],
                                           "y": data["states"]["theta_dot"]}}, model)
    with pytest.raises(ValueError, match="do not fit"):
        GridController(g, q[:, :10])


# --- the pendulum swing-up ----------------------------------------------------------------

GAMMA = 0.99


@pytest.fixture(scope="module")
def pendulum() -> ContinuousModel:
    return build_pendulum(PendulumProblem(kind="pendulum", discount=GAMMA), 0)


@pytest.fixture(scope="module")
def solved(pendulum: ContinuousModel) -> dict[int, tuple[Any, Any]]:
    """The pendulum on 51², 101² and 201² grids with 9 torques, solved by MPI."""
    out = {}
    config = modified_policy_iteration.Config(algorithm="modified_policy_iteration",
                                              tolerance=1e-6)
    for N in (51, 101, 201):
        mdp = discretize(pendulum, Discretize(states={"theta": N, "theta_dot": N},
                                              inputs={"torque": 9}))
        solution = modified_policy_iteration.solve(mdp, config,
                                                   Task(rng=np.random.default_rng(0)))
        assert solution.converged
        out[N] = (mdp, solution)
    return out


def test_pendulum_values_converge_as_the_grid_is_refined(solved: dict[int, Any]) -> None:
    """Compared at the 51² grid's points and at random states (the periodic grids are not
    nested, so V is interpolated): the mean difference between successive grids shrinks
    about as h (measured ratios 0.5–0.57), and so does V*(p(x0)). The sup difference does not
    shrink as fast: V* is nearly discontinuous where holding the pendulum up stops being
    possible (|sin θ| = 0.4, where the torque can no longer beat gravity) and those states
    jump from one swing to two; it is reported in the benchmark, not asserted."""
    points = np.concatenate([
        solved[51][0].discretization.coordinates(),
        np.random.default_rng(0).uniform([-np.pi, -8], [np.pi, 8], (5000, 2))])
    V = {N: mdp.discretization.interpolate(s.values[:-1], points) for N, (mdp, s) in solved.items()}
    coarse, fine = np.abs(V[51] - V[101]).mean(), np.abs(V[101] - V[201]).mean()
    assert fine < 0.75 * coarse, (coarse, fine)
    at_start = {N: mdp.initial @ s.values for N, (mdp, s) in solved.items()}
    assert abs(at_start[101] - at_start[201]) < 0.75 * abs(at_start[51] - at_start[101])


def test_the_interpolated_policy_swings_up_and_balances_from_every_start(
        pendulum: ContinuousModel, solved: dict[int, Any]) -> None:
    mdp, solution = solved[101]
    controller = GridController(mdp.discretization, solution.q_values)
    theta, speed = np.meshgrid(np.linspace(-np.pi, np.pi, 37), np.linspace(-8, 8, 17),
                               indexing="ij")
    starts = np.concatenate([[[np.pi, 0.0]], np.c_[theta.ravel(), speed.ravel()]])  # hanging first
    from_starts = dataclasses.replace(pendulum, initial=lambda rng, count: starts[:count])
    runs = rollout(from_starts, controller, len(starts), np.random.default_rng(0))
    assert runs.success is not None and runs.success.all(), starts[~runs.success]
    assert (runs.lengths == 200).all()
    # The policy's mean return from the start distribution is what the discretization
    # predicts, V*(p(x0)): within 3 standard errors of the sample mean plus 2% of V* for the
    # grid's own error (V*(p(x0)) moves by 1.2% from 101² to 401², benchmarks/
    # discretize_convergence.py; there the return of 10^4 starts is −122.1 ± 1.3 for −122.7).
    sampled = rollout(pendulum, controller, 5000, np.random.default_rng(1))
    assert sampled.success is not None and sampled.success.all()
    predicted = float(mdp.initial @ solution.values)
    error = sampled.returns.std(ddof=1) / np.sqrt(len(sampled.returns))
    assert abs(sampled.returns.mean() - predicted) < 3 * error + 0.02 * abs(predicted), (
        sampled.returns.mean(), predicted, error)
