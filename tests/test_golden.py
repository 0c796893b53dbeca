"""rlcli's exact DP solvers against independently computed golden values.

``tests/data/golden.json`` (made by ``tests/data/make_golden.py``, see ``tests/data/README.md``)
holds V*, Q*, the optimal actions and, where needed, the model of problems taken from Gymnasium,
pymdptoolbox, QuantEcon's test suite and Sutton & Barto (2018), all solved in exact rational
arithmetic and rounded once to float64. Each test id quotes the entry's ``source``.

What is asserted, and why the comparisons are as tight as they are:

* A solver's ``error_bound`` is a *certificate*: ‖V − V*‖∞ ≤ error_bound. It is derived in exact
  arithmetic from one computed backup BV (MacQueen's bounds, see ``rlcli.solvers.kernels``). A
  computed backup carries rounding error δ, and the certificate multiplies the error of
  Δ = BV − V by κ (γ/(1−γ), or ‖h‖∞ − 1 for γ = 1), so the honest floating-point statement is
  ‖V − V*‖∞ ≤ error_bound + (1 + κ)·δ, plus the golden value's own single rounding. ``fp_slack``
  computes exactly that; it is 1e-16 … 1e-12 here, at least 100× below the tolerance, so a wrong
  value (or a bound that is not a bound) still fails. Without it a solver that stops on an exact
  fixed point (Cliff Walking: Δ = 0 in floats, bound 0) would "fail" by 2 ulps.
* The policy equals the golden lowest-index optimal action wherever the optimum is unique, and is
  one of the optimal actions where it is not; terminal states have no action (-1).
* Undiscounted Cliff Walking has policies that never terminate; rlcli certifies it by value
  iteration only and refuses the other solvers with a message saying so: those cases skip
  (with rlcli's message as the reason) rather than fail; any other error fails.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rlcli
from rlcli.errors import SpecError

GOLDEN: dict[str, Any] = json.loads(
    (Path(__file__).parent / "data" / "golden.json").read_text(encoding="utf-8")
)["entries"]

EPS = float(np.finfo(float).eps)
TOLERANCE = 1e-10  # asked of every iterative solver; ≥ 100× the float slack below
# rlcli.solvers.kernels.TIE_TOLERANCE: actions within this relative distance of the best are tied.
RLCLI_TIE_TOLERANCE = 1e-9

OPTIMAL_SOLVERS = {
    "value_iteration": {"algorithm": "value_iteration"},
    "policy_iteration_exact": {"algorithm": "policy_iteration", "evaluation": "exact"},
    "policy_iteration_iterative": {"algorithm": "policy_iteration", "evaluation": "iterative"},
    "modified_policy_iteration": {"algorithm": "modified_policy_iteration"},
}
GRID_PRESETS = {"frozen_lake_4x4", "frozen_lake_8x8", "cliff_walking"}
QUANTECON = {"quantecon_puterman_2state", "quantecon_beta_0", "quantecon_inventory_finite_horizon"}


# ---------------------------------------------------------------------------------------------
# Specs rebuilt from the golden entries
# ---------------------------------------------------------------------------------------------
def tabular_from_arrays(e: dict[str, Any], form: str) -> dict[str, Any]:
    """A tabular problem from the entry's P[x][u][x'] / r(x, u) arrays (null = unavailable)."""
    S, A = e["states"], e["actions"]
    T, R = e["transitions"], e["rewards"]
    problem: dict[str, Any] = {
        "kind": "tabular",
        "states": S,
        "actions": A,
        "discount": e["discount"],
        "rewards": {
            S[x]: {A[u]: r for u, r in enumerate(R[x]) if r is not None} for x in range(len(S))
        },
    }
    if e.get("available_actions") is not None:
        problem["available_actions"] = {
            S[x]: [A[u] for u in acts] for x, acts in enumerate(e["available_actions"])
        }
    if form == "transitions":
        problem["transitions"] = {
            S[x]: {
                A[u]: {S[y]: p for y, p in enumerate(row) if p != 0}
                for u, row in enumerate(T[x])
                if row is not None
            }
            for x in range(len(S))
        }
    else:
        assert form == "transition_matrices"
        # One row-stochastic matrix per action; the row of an unavailable action is arbitrary
        # (QuantEcon's own test puts (0, 1) there) and must be ignored: a self-loop here.
        problem["transition_matrices"] = {
            A[u]: [
                T[x][u] if T[x][u] is not None else [float(y == x) for y in range(len(S))]
                for x in range(len(S))
            ]
            for u in range(len(A))
        }
    if e["horizon"] != "infinite":
        problem["horizon"] = e["horizon"]
        problem["terminal_rewards"] = {S[x]: v for x, v in enumerate(e["terminal_rewards"])}
    return problem


def problem_spec(key: str, form: str = "transitions") -> dict[str, Any]:
    """The rlcli ``problem:`` section that describes golden entry ``key``."""
    e = GOLDEN[key]
    name, gamma = e["problem"], e["discount"]
    if name in GRID_PRESETS:
        return {"kind": "gridworld", "preset": name, "discount": gamma}
    if name == "frozen_lake_4x4_deterministic":  # is_slippery=False
        return {
            "kind": "gridworld",
            "preset": "frozen_lake_4x4",
            "success_rate": 1,
            "discount": gamma,
        }
    if name in ("forest", "forest_s10"):
        return {"kind": "forest", "states": len(e["states"]), "discount": gamma}
    if name in QUANTECON:
        return tabular_from_arrays(e, form)
    assert name.startswith("sutton_barto"), name
    return {
        "kind": "tabular",
        "states": e["states"],
        "actions": e["actions"],
        "discount": gamma,
        "outcomes": e["outcomes"],
        "terminal_states": [e["states"][x] for x in e["terminal_states"]],
    }


def action_map(e: dict[str, Any], model: Any) -> np.ndarray:
    """rlcli's index of each golden action, by name (the same order for the grid presets)."""
    return np.array([list(model.actions).index(a) for a in e["actions"]])


# ---------------------------------------------------------------------------------------------
# Floating-point slack of a certificate (see the module docstring)
# ---------------------------------------------------------------------------------------------
def policy_matrix(model: Any, policy: np.ndarray) -> np.ndarray:
    """π(u | x), (|X|, |U|), of a deterministic policy (rlcli action indices; terminal: 0)."""
    pi = np.zeros((model.n_states, model.n_actions))
    live = ~model.terminal
    pi[np.flatnonzero(live), policy[live]] = 1.0
    return pi


def kappa(model: Any, pi: np.ndarray) -> float:
    """κ of the certificates: γ/(1−γ), or for γ = 1 the longest expected time to termination
    under π, minus one (π: a proper policy of the problem — the optimal or the evaluated one)."""
    gamma = model.discount
    if gamma < 1.0:
        return gamma / (1.0 - gamma)
    n, live = model.n_states, ~model.terminal
    P = model.P.dense().reshape(model.n_actions, n, n)
    P_pi = np.einsum("xu,uxy->xy", pi, P)[np.ix_(live, live)]
    h = np.linalg.solve(np.eye(live.sum()) - P_pi, np.ones(live.sum()))
    return float(h.max(initial=1.0)) - 1.0


def backup_rounding(model: Any, V: np.ndarray) -> float:
    """δ: first-order bound on the rounding error of one computed backup r + γ·Σ_y p(y)·V(y).

    A k-term dot product errs by at most k·ε·Σ|p·V| ≤ k·ε·‖V‖∞ (Higham 2002, §3.1); scaling by
    γ and adding r adds 2 more roundings, forming Δ = BV − V and the midpoint shift 2 more.
    """
    k = int(np.diff(model.P.indptr).max(initial=0))
    return (
        (k + 4)
        * EPS
        * (
            float(np.abs(model.R).max(initial=0.0))
            + model.discount * float(np.abs(V).max(initial=0.0))
        )
    )


def fp_slack(model: Any, V_golden: np.ndarray, pi: np.ndarray) -> float:
    """(1 + κ)·δ for the certificate, plus ε·‖V*‖∞ for the golden value's own rounding."""
    V_golden = np.asarray(V_golden, float)
    return (1.0 + kappa(model, pi)) * backup_rounding(model, V_golden) + EPS * float(
        np.abs(V_golden).max(initial=0.0)
    )


def source_id(key: str, what: str) -> str:
    return f"{key}|{what}|source: {GOLDEN[key]['source']}"


# ---------------------------------------------------------------------------------------------
# Optimal control, infinite horizon: V*, Q*, the optimal policy
# ---------------------------------------------------------------------------------------------
OPTIMAL_KEYS = [k for k, e in GOLDEN.items() if "policy" in e and e["horizon"] == "infinite"]
OPTIMAL_CASES = [
    pytest.param(key, solver, form, id=source_id(key, f"{solver}|{form}"))
    for key in OPTIMAL_KEYS
    for form in (
        ("transitions", "transition_matrices")
        if GOLDEN[key]["problem"] in QUANTECON
        else ("builtin",)
    )
    for solver in OPTIMAL_SOLVERS
    if not (GOLDEN[key]["discount"] == 1.0 and solver != "value_iteration")  # see below
]


def test_optimal_keys_cover_the_expected_entries() -> None:
    """Guards the parametrization: every optimal-control entry of golden.json is exercised."""
    assert set(OPTIMAL_KEYS) == {
        "frozen_lake_4x4@0.99",
        "frozen_lake_4x4@0.9",
        "frozen_lake_8x8@0.99",
        "frozen_lake_4x4_deterministic@0.9",
        "cliff_walking@0.99",
        "cliff_walking@1",
        "forest@0.96",
        "forest@0.9",
        "forest_s10@0.96",
        "forest_s10@0.9",
        "quantecon_puterman_2state@0.95",
        "quantecon_beta_0@0",
        "sutton_barto_gridworld_optimal@0.9",
    }


@functools.cache
def solved(key: str, solver: str, form: str) -> Any:
    """One rlcli run per case, shared by the tests below (values, Q, policy are checked apart so
    that one failing aspect does not hide the others)."""
    return rlcli.solve(
        {
            "problem": problem_spec(key, form),
            "solver": {**OPTIMAL_SOLVERS[solver], "tolerance": TOLERANCE},
        }
    )


def refused_by_design(key: str, solver: str) -> bool:
    """With γ = 1 and policies that never terminate (Cliff Walking), rlcli certifies only value
    iteration (from V = 0, a negative model) and refuses the other solvers; see
    ``test_undiscounted_negative_model_refuses_other_solvers``."""
    return GOLDEN[key]["discount"] == 1.0 and solver != "value_iteration"


@pytest.mark.parametrize("solver", [s for s in OPTIMAL_SOLVERS if s != "value_iteration"])
def test_undiscounted_negative_model_refuses_other_solvers(solver: str) -> None:
    with pytest.raises(SpecError, match="only value_iteration certifies") as info:
        solved("cliff_walking@1", solver, "builtin")
    assert info.value.exit_code == 2


def solved_certified(key: str, solver: str, form: str) -> Any:
    """``solved`` for the cases rlcli certifies (the parametrization leaves out the others)."""
    assert not refused_by_design(key, solver)
    return solved(key, solver, form)


@dataclass(frozen=True)
class Golden:
    """An optimal-control entry in rlcli's indexing, with the float slack of its comparisons."""

    V: np.ndarray  # V*
    Q: np.ndarray  # Q*, (|X|, |U|) in rlcli's action order; nan where golden has null
    policy: np.ndarray  # lowest-index optimal action, rlcli's action indices
    optimal: list[set[int]]  # every optimal action, rlcli's indices
    slack: float


def golden_for(key: str, model: Any) -> Golden:
    e = GOLDEN[key]
    amap = action_map(e, model)
    policy = amap[np.asarray(e["policy"])]
    Q = np.full((model.n_states, model.n_actions), np.nan)
    for x, row in enumerate(e["q_values"]):
        for g, q in enumerate(row):
            if q is not None:
                Q[x, amap[g]] = q
    V = np.asarray(e["values"], float)
    return Golden(
        V,
        Q,
        policy,
        [set(amap[a].tolist()) for a in e["optimal_actions"]],
        fp_slack(model, V, policy_matrix(model, policy)),
    )


@pytest.mark.parametrize(("key", "solver", "form"), OPTIMAL_CASES)
def test_optimal_values(key: str, solver: str, form: str) -> None:
    e = GOLDEN[key]
    src = e["source"]
    result = solved_certified(key, solver, form)
    sol, model = result.solution, result.model
    assert model.discount == e["discount"]
    assert model.n_states == len(e["states"]) and model.n_actions == len(e["actions"])
    np.testing.assert_array_equal(np.flatnonzero(model.terminal), e["terminal_states"])
    g = golden_for(key, model)

    # The certificate: converged, bound within the tolerance asked for, and true.
    assert sol.converged, (src, sol.message)
    assert 0.0 <= sol.error_bound <= TOLERANCE, (src, sol.error_bound)
    err = float(np.abs(sol.values - g.V).max())
    assert err <= sol.error_bound + g.slack, (
        f"{src}: ‖V − V*‖∞ = {err:.3g} > error_bound {sol.error_bound:.3g} + fp slack {g.slack:.2g}"
    )
    assert np.all(sol.values[model.terminal] == 0.0)

    # Published numbers quoted by the entry's source.
    tol = sol.error_bound + g.slack
    if "published_values" in e:  # QuantEcon's v_star
        assert np.abs(sol.values - e["published_values"]).max() <= tol, src
    if "published_values_rounded" in e:  # a book figure, to one decimal: ± half a unit of 0.1
        pub = np.asarray(e["published_values_rounded"])
        assert np.abs(sol.values - pub).max() <= 0.05 + tol, src
    for name, pub in e.get("published", {}).items():
        if pub.get("reproduced_by") == "values (exact V*)":  # mdptoolbox PolicyIteration docstring
            dev = float(pub["max_abs_difference"])  # the published float's recorded deviation
            assert np.abs(sol.values - pub["values"]).max() <= tol + dev, name
    if "start_value" in e:
        start = e["start_state"]
        assert model.initial[start] == 1.0
        assert abs(sol.values[start] - e["start_value"]) <= tol, src
    if "published_start_value" in e:  # Sutton & Barto Example 6.6: 13 steps of −1
        assert abs(sol.values[e["start_state"]] - e["published_start_value"]) <= tol, src


@pytest.mark.parametrize(("key", "solver", "form"), OPTIMAL_CASES)
def test_optimal_policy(key: str, solver: str, form: str) -> None:
    e = GOLDEN[key]
    src = e["source"]
    result = solved_certified(key, solver, form)
    sol, model = result.solution, result.model
    g = golden_for(key, model)
    assert sol.converged and sol.error_bound <= TOLERANCE, src
    # Precondition: the golden action gap is wider than what the value error (Q errs by at most
    # q_tol, see test_optimal_q_values) and rlcli's relative tie tolerance can blur, so a unique
    # optimum must be found exactly.
    q_tol = model.discount * (sol.error_bound + g.slack) + g.slack
    live = model.available.T
    best = float(np.abs(g.Q[live]).max(initial=1.0))
    assert e["min_action_gap"] > 2 * q_tol + RLCLI_TIE_TOLERANCE * max(1.0, best), src
    tied = set(e["tied_states"])
    for x in range(model.n_states):
        if model.terminal[x]:
            assert sol.policy[x] == -1, (src, x)
        elif x not in tied:
            assert sol.policy[x] == g.policy[x], (
                f"{src}: state {e['states'][x]}: policy {sol.policy[x]}, optimal {g.policy[x]}"
            )
        else:
            assert sol.policy[x] in g.optimal[x], (src, x, sol.policy[x], g.optimal[x])
    if "published_policy" in e:  # QuantEcon's sigma_star
        amap = action_map(e, model)
        np.testing.assert_array_equal(sol.policy, amap[np.asarray(e["published_policy"])])
    if "policy_left_down_right_up" in e:
        # Cliff Walking: rlcli numbers its actions as Gymnasium does (0 up, 1 right, 2 down,
        # 3 left), so golden's lowest-index optimal action (``policy``, Gymnasium's order) is
        # rlcli's too. On the ties (right/down in the top rows) rlcli's documented rule
        # (kernels.greedy: the lowest index among actions within 1e-9 relative of the best) must
        # pick exactly that action, since exact ties differ in rlcli by at most 2·q_tol ≪ 1e-9.
        # (``policy_left_down_right_up`` is the same in FrozenLake's order, which rlcli used for
        # Cliff Walking before; the two agree off the ties.)
        assert list(model.actions) == e["actions"] == ["up", "right", "down", "left"]
        expected = np.where(model.terminal, -1, e["policy"])
        ldru = np.array(["left", "down", "right", "up"])[e["policy_left_down_right_up"]]
        untied = np.array([x not in tied and not model.terminal[x] for x in range(model.n_states)])
        names = np.array(model.actions)[np.where(expected < 0, 0, expected)]
        np.testing.assert_array_equal(names[untied], ldru[untied])
        assert 2 * q_tol < RLCLI_TIE_TOLERANCE
        np.testing.assert_array_equal(sol.policy, expected, err_msg=src)


@pytest.mark.parametrize(("key", "solver", "form"), OPTIMAL_CASES)
def test_optimal_q_values(key: str, solver: str, form: str) -> None:
    e = GOLDEN[key]
    src = e["source"]
    result = solved_certified(key, solver, form)
    sol, model = result.solution, result.model
    g = golden_for(key, model)
    # Q = r + γ P V: errs by γ·‖V − V*‖∞ plus one more backup's rounding (≤ slack).
    Q = result.q_table()
    q_tol = model.discount * (sol.error_bound + g.slack) + g.slack
    live = model.available.T
    assert np.all(np.isneginf(Q[~live])), "unavailable actions and terminal states must be -inf"
    assert not np.isnan(g.Q[live]).any(), "golden has a q-value for every available action"
    diff = np.where(live, np.abs(Q - np.nan_to_num(g.Q)), 0.0)
    x, u = np.unravel_index(diff.argmax(), diff.shape)
    assert diff[x, u] <= q_tol, (
        f"{src}: ‖Q − Q*‖∞ = {diff[x, u]:.3g} > {q_tol:.3g} at state {model.states[x]}, action "
        f"{model.actions[u]}: rlcli {Q[x, u]!r}, golden {g.Q[x, u]!r}"
    )


# ---------------------------------------------------------------------------------------------
# Policy evaluation of the equiprobable random policy: Figures 3.2 and 4.1 of Sutton & Barto
# ---------------------------------------------------------------------------------------------
EVALUATION_KEYS = ["sutton_barto_gridworld_random@0.9", "sutton_barto_4x4_random@1"]


@pytest.mark.parametrize(
    ("key", "evaluation"),
    [
        pytest.param(k, ev, id=source_id(k, f"policy_evaluation|{ev}"))
        for k in EVALUATION_KEYS
        for ev in ("exact", "iterative")
    ],
)
def test_uniform_policy_evaluation(key: str, evaluation: str) -> None:
    e = GOLDEN[key]
    src = e["source"]
    result = rlcli.solve(
        {
            "problem": problem_spec(key),
            "solver": {
                "algorithm": "policy_evaluation",
                "evaluation": evaluation,
                "tolerance": TOLERANCE,
            },
            "policy": {"kind": "uniform"},
        }
    )
    sol, model = result.solution, result.model
    pi = sol.policy_probabilities
    live = ~model.terminal
    np.testing.assert_allclose(pi[live], 0.25, rtol=0, atol=0)
    assert np.all(pi[~live] == 0)
    V_pi = np.asarray(e["values"], float)
    slack = fp_slack(model, V_pi, pi)

    assert sol.converged and 0.0 <= sol.error_bound <= TOLERANCE, (src, sol.error_bound)
    err = float(np.abs(sol.values - V_pi).max())
    assert err <= sol.error_bound + slack, f"{src}: ‖V − V^π‖∞ = {err:.3g} > {sol.error_bound:.3g}"
    assert np.all(sol.values[model.terminal] == 0.0)

    # q_π(x, u) = r + γ Σ p V^π: one more backup of a V that errs by ≤ error_bound + slack.
    Q = result.q_table()
    q_tol = model.discount * (sol.error_bound + slack) + slack
    Q_pi = np.asarray(e["q_values"], float)
    assert np.abs(Q[live] - Q_pi[live]).max() <= q_tol, src

    if "published_values_rounded" in e:  # Figure 3.2 (right), one decimal
        pub = np.asarray(e["published_values_rounded"])
        assert np.abs(sol.values - pub).max() <= 0.05 + sol.error_bound + slack, src
    if "published_values" in e:  # Figure 4.1, k = ∞: exact integers
        assert np.abs(sol.values - np.asarray(e["published_values"], float)).max() <= (
            sol.error_bound + slack
        ), src
    if "exercise_4_1" in e:  # Exercise 4.1: q_π(11, down) = −1, q_π(7, down) = −15
        down = list(model.actions).index("south")
        for label, expected in e["exercise_4_1"].items():
            state = int(label.split("(")[1].split(",")[0])  # the book numbers cells row-major
            assert abs(Q[state, down] - expected) <= q_tol, (src, label)
    if "greedy_optimal_actions" in e:  # the greedy policy w.r.t. v_π (last panel of Fig. 4.1)
        amap = action_map(e, model)
        for x in np.flatnonzero(live):
            # Every Q error is ≤ q_tol, and q-values here are integers: an action is greedy iff
            # its Q is within 2·q_tol of the max.
            near = set(np.flatnonzero(Q[x] >= Q[x].max() - 2 * q_tol).tolist())
            assert near == set(amap[e["greedy_optimal_actions"][x]].tolist()), (src, x)


# ---------------------------------------------------------------------------------------------
# Finite horizon: QuantEcon's inventory problem and Frozen Lake's TimeLimit
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "form",
    [
        pytest.param(f, id=source_id("quantecon_inventory_finite_horizon@1", f"finite_horizon|{f}"))
        for f in ("transitions", "transition_matrices")
    ],
)
def test_inventory_backward_induction(form: str) -> None:
    key = "quantecon_inventory_finite_horizon@1"
    e = GOLDEN[key]
    src = e["source"]
    result = rlcli.solve(
        {"problem": problem_spec(key, form), "solver": {"algorithm": "finite_horizon"}}
    )
    sol, model = result.solution, result.model
    N = e["horizon"]
    assert model.horizon == N and sol.values.shape == (N + 1, model.n_states)
    assert sol.converged and sol.error_bound == 0.0
    # Backward induction is exact up to rounding, and here not even that: every probability
    # (1/4, 1/2, 3/4), reward and partial sum is a small dyadic rational, so float64 arithmetic
    # is exact and the values must equal QuantEcon's vs_expected exactly.
    np.testing.assert_array_equal(sol.values, np.asarray(e["values"], float), err_msg=src)
    np.testing.assert_array_equal(sol.values, np.asarray(e["published_values"], float))
    np.testing.assert_array_equal(sol.policy, np.asarray(e["policy"]), err_msg=src)
    np.testing.assert_array_equal(sol.policy, np.asarray(e["published_policy"]))
    assert all(t == [] for t in e["tied_states"])  # no ties, so the policy is unique
    Q = result.q_table()  # (N, |X|, |U|)
    Q_star = np.array(
        [[[np.nan if q is None else q for q in row] for row in stage] for stage in e["q_values"]],
        float,
    )
    avail = ~np.isnan(Q_star)
    np.testing.assert_array_equal(Q[avail], Q_star[avail])
    assert np.all(np.isneginf(Q[~avail]))


@pytest.mark.parametrize(
    "key",
    [
        pytest.param(k, id=source_id(k, "finite_horizon|time_limited_success_probability"))
        for k in ("frozen_lake_4x4@0.99", "frozen_lake_8x8@0.99")
    ],
)
def test_frozen_lake_time_limit_success_probability(key: str) -> None:
    """Max P(reach G within the registered TimeLimit), undiscounted: V_0(start) of backward
    induction with horizon = the TimeLimit (Gymnasium's registry comments: 0.74 and 0.91)."""
    e = GOLDEN[key]
    tl = e["time_limited_success_probability"]
    N = tl["steps"]
    result = rlcli.solve(
        {
            "problem": {"kind": "gridworld", "preset": e["problem"], "discount": 1.0, "horizon": N},
            "solver": {"algorithm": "finite_horizon"},
        }
    )
    sol, model = result.solution, result.model
    assert sol.error_bound == 0.0
    # Exact in real arithmetic; in floats each of the N stages adds ≤ δ of rounding (values ≤ 1,
    # γ = 1, so nothing amplifies it), and the golden float its own ε.
    slack = N * backup_rounding(model, np.ones(1)) + EPS
    got = sol.values[0][e["start_state"]]
    assert abs(got - tl["value"]) <= slack, (e["source"], got, tl["value"])
    assert round(got, 2) == {100: 0.74, 200: 0.91}[N]


# ---------------------------------------------------------------------------------------------
# Certification: rlcli's tolerance bounds ‖V − V*‖∞; pymdptoolbox's stopping rule does not
# ---------------------------------------------------------------------------------------------
FOREST_KEYS = ["forest@0.96", "forest@0.9", "forest_s10@0.96", "forest_s10@0.9"]


@pytest.mark.parametrize(
    "key", [pytest.param(k, id=source_id(k, "certification")) for k in FOREST_KEYS]
)
def test_value_iteration_is_certified_where_mdptoolbox_is_not(key: str) -> None:
    e = GOLDEN[key]
    # The same ε that pymdptoolbox's ValueIteration uses by default.
    epsilon = 0.01
    result = rlcli.solve(
        {
            "problem": problem_spec(key),
            "solver": {"algorithm": "value_iteration", "tolerance": epsilon},
        }
    )
    sol = result.solution
    V_star = np.asarray(e["values"], float)
    assert sol.converged and sol.error_bound <= epsilon
    assert np.abs(sol.values - V_star).max() <= sol.error_bound + 1e-9  # ≫ any float slack here
    mdptoolbox_error = float(np.abs(np.asarray(e["mdptoolbox_vi_values"]) - V_star).max())
    assert mdptoolbox_error == pytest.approx(e["mdptoolbox_vi_max_abs_error"])
    assert mdptoolbox_error > 100 * epsilon, "pymdptoolbox stops far from V* (span rule)"
    # ... though its policy is optimal: the span rule certifies the policy, not the values.
    assert e["mdptoolbox_vi_policy"] == e["policy"]
    np.testing.assert_array_equal(sol.policy, e["policy"])
    if key == "forest@0.96":  # the ValueIteration docstring example, reproduced exactly
        assert e["published"]["ValueIteration"]["values"] == e["mdptoolbox_vi_values"]
        assert mdptoolbox_error > 68
    # pymdptoolbox's PolicyIteration values, by contrast, are V* (to ~1e-14).
    assert np.abs(np.asarray(e["mdptoolbox_pi_values"]) - V_star).max() < 1e-12


# ---------------------------------------------------------------------------------------------
# The models themselves: rlcli's builders against the transitions recorded in golden.json
# ---------------------------------------------------------------------------------------------
# Gymnasium computes a slip as (1 − 1/3)/2 = 0.33333333333333337 and rlcli does the same, while
# golden.json reads every probability as the exact rational (1/3) rounded once. An entry of P
# merges at most three moves (intended + two slips into the same border cell), so the two differ
# by a few ulps of 1: 4ε bounds it. R(x, u) = Σ p·r adds the same few ulps times max|r|.
MODEL_ATOL = 4 * EPS
GRID_KEYS = [
    "frozen_lake_4x4@0.99",
    "frozen_lake_8x8@0.99",
    "frozen_lake_4x4_deterministic@0.9",
    "cliff_walking@0.99",
]


@pytest.mark.parametrize("key", [pytest.param(k, id=source_id(k, "model")) for k in GRID_KEYS])
def test_gridworld_model_matches_gymnasium_transitions(key: str) -> None:
    e = GOLDEN[key]
    result = rlcli.solve(
        {"problem": problem_spec(key), "solver": {"algorithm": "value_iteration", "tolerance": 1.0}}
    )
    model = result.model
    n, m = model.n_states, model.n_actions
    # Each preset numbers its actions as its Gymnasium environment (FrozenLake: left, down,
    # right, up; CliffWalking: up, right, down, left), so P lines up index for index.
    assert list(model.actions) == e["actions"], (e["source"], model.actions)
    amap = action_map(e, model)
    P = np.zeros((m * n, n))
    R = np.zeros((m, n))
    index = {s: i for i, s in enumerate(e["states"])}
    for o in e["outcomes"]:
        x, u, y = index[o["state"]], amap[e["actions"].index(o["action"])], index[o["next"]]
        P[u * n + x, y] += o["probability"]
        R[u, x] += o["probability"] * o["reward"]
    scale = max(1.0, float(np.abs(R).max()))
    np.testing.assert_allclose(model.P.dense(), P, rtol=0, atol=MODEL_ATOL, err_msg=e["source"])
    np.testing.assert_allclose(model.R, R, rtol=0, atol=MODEL_ATOL * scale, err_msg=e["source"])
    np.testing.assert_array_equal(np.flatnonzero(model.terminal), e["terminal_states"])
    live = ~model.terminal
    assert model.available[:, live].all() and not model.available[:, ~live].any()
    # Terminal states: empty rows in rlcli, no outcomes in golden.json (absorbing, value 0).
    rows = np.diff(model.P.indptr).reshape(m, n)
    assert (rows[:, ~live] == 0).all() and (rows[:, live] > 0).all()
    np.testing.assert_array_equal(model.initial, np.eye(n)[e["start_state"]])
    np.testing.assert_allclose(model.P.row_sums().reshape(m, n)[:, live], 1.0, atol=MODEL_ATOL)


@pytest.mark.parametrize("key", [pytest.param(k, id=source_id(k, "model")) for k in FOREST_KEYS])
def test_forest_model_matches_mdptoolbox(key: str) -> None:
    e = GOLDEN[key]
    result = rlcli.solve(
        {"problem": problem_spec(key), "solver": {"algorithm": "value_iteration", "tolerance": 1.0}}
    )
    model = result.model
    n = model.n_states
    assert list(model.actions) == e["actions"]
    T = np.asarray(e["transitions"], float)  # P[x][u][x']
    dense = model.P.dense().reshape(model.n_actions, n, n)
    np.testing.assert_allclose(dense, T.transpose(1, 0, 2), rtol=0, atol=MODEL_ATOL)
    np.testing.assert_array_equal(model.R, np.asarray(e["rewards"], float).T)
    assert not model.terminal.any() and model.available.all()
