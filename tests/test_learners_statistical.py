"""Statistical tests of the model-free learners against published results and exact answers.

Every run has a fixed seed, so each test is deterministic; the tolerances say how far a
*different* seed could plausibly land, from the spread measured over many seeds during
development or from a standard error, and each is far tighter than the gap a wrong
implementation would leave (the alternative is named in each test). Most runs use the shipped
example specs (``specs/learn_*.yaml``), so the examples are what is tested.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rlcli
from rlcli.solvers.kernels import Bellman, solve_linear

pytestmark = pytest.mark.learning  # claims over several seeds; `-m "not learning"` skips them

SPECS = Path(__file__).resolve().parent.parent / "specs"
SMALL = {"kind": "tabular", "states": ["low", "high"], "actions": ["stay", "move"],
         "discount": 0.9,
         "transitions": {"low": {"stay": {"low": 1}, "move": {"high": 0.8, "low": 0.2}},
                         "high": {"stay": {"high": 1}, "move": {"low": 1}}},
         "rewards": {"high": {"stay": 1}}}


def runs(result: rlcli.Result, key: str) -> np.ndarray:
    return np.array([run[key] for run in result.solution.extras["seeds"]["runs"]], float)


# --- Frozen Lake 4×4 ---------------------------------------------------------------------------


def test_q_learning_on_frozen_lake_finds_an_optimal_policy() -> None:
    """Q-learning, 20,000 episodes, ε and α decaying linearly (specs/learn_frozen_lake_q_learning).
    Every one of the 8 seeds' greedy policies is worth at least 99% of V*(start) = 0.542: in
    development all of 64 seeds reached V* exactly. A learner that never propagated the goal
    reward back (e.g. no bootstrapping) would stay at 0."""
    r = rlcli.solve(SPECS / "learn_frozen_lake_q_learning.yaml")
    e = r.solution.extras
    assert e["optimal_value"] == pytest.approx(0.5420259, abs=1e-6)
    assert (runs(r, "policy_value") >= 0.99 * e["optimal_value"]).all(), e["seeds"]
    assert (runs(r, "optimal_fraction") >= 0.9).all()


def test_sarsa_on_frozen_lake_is_near_optimal() -> None:
    """The same budget with SARSA. It learns the value of the policy it follows, exploration
    included, so its greedy policy can be a shade more cautious: in development the worst of 64
    seeds was worth 98.0% of V*; the test asks 95% of all 8."""
    r = rlcli.solve(SPECS / "learn_frozen_lake_q_learning.yaml", solver="sarsa",
                    overrides=["solver.episodes=20000", "solver.seeds=8", "solver.max_steps=100",
                               "solver.alpha={kind: linear, start: 0.2, end: 0.01}",
                               "solver.exploration={kind: epsilon_greedy, epsilon: "
                               "{kind: linear, start: 1.0, end: 0.01, fraction: 0.8}}"])
    e = r.solution.extras
    assert (runs(r, "policy_value") >= 0.95 * e["optimal_value"]).all(), e["seeds"]


# --- Cliff Walking (Sutton & Barto 2018, Example 6.6) --------------------------------------------


CLIFF_EDGE = set(range(25, 35))  # row 2, columns 1..10: the cells along the cliff


def greedy_path(result: rlcli.Result) -> list[int]:
    """The states the greedy policy visits from S (deterministic moves), at most 100 steps."""
    x, path, ncol = 36, [36], 12
    moves = {"left": (0, -1), "down": (1, 0), "right": (0, 1), "up": (-1, 0)}
    for _ in range(100):
        action = result.policy_names()[x]
        if action is None:
            break
        r, c = divmod(x, ncol)
        dr, dc = moves[action]
        r, c = min(max(r + dr, 0), 3), min(max(c + dc, 0), 11)
        x = 36 if r == 3 and 1 <= c <= 10 else r * ncol + c  # the cliff sends you back to S
        path.append(x)
    return path


def test_q_learning_takes_the_edge_and_sarsa_the_safe_path() -> None:
    """ε = 0.1, α = 0.5, undiscounted, 500 episodes, 20 seeds (the shipped specs).

    Q-learning learns Q*: its greedy path runs along the edge, 13 steps, V* = −13, for every
    seed (all of 400 seeds in development). SARSA learns the value of its ε-greedy behaviour,
    for which a slip off the edge costs −100: its greedy path keeps off the row next to the
    cliff. In development, of 400 seeds 311 took the top row (−17, the book's "safer path"),
    25 and 4 a detour worth −19 and −21, and none the edge (−13) or the row above it (−15);
    15% had, with the constant α = 0.5, a greedy policy that bumps into the top wall for ever
    somewhere (its value is no finite sum: null). So: every SARSA policy that terminates is
    worth between 1.75·V* = −22.75 and −17, and at least 12 of the 20 terminate (8 or more
    improper out of 20 has probability 0.6% at a 15% rate)."""
    q = rlcli.solve(SPECS / "learn_cliff_walking_q_learning.yaml")
    s = rlcli.solve(SPECS / "learn_cliff_walking_sarsa.yaml")
    assert q.solution.extras["optimal_value"] == pytest.approx(-13.0)
    np.testing.assert_array_equal(runs(q, "policy_value"), -13.0)
    assert set(greedy_path(q)) >= CLIFF_EDGE
    values = runs(s, "policy_value")
    proper = values[~np.isnan(values)]
    assert len(proper) >= 12, values
    assert ((proper <= -17.0) & (proper >= 1.75 * -13.0)).all(), values
    path = greedy_path(s)
    assert path[-1] == 47 and not CLIFF_EDGE & set(path)
    assert set(path) & set(range(12))  # seed 0 walks the top row


def test_sarsa_earns_more_online_than_q_learning_on_the_cliff() -> None:
    """The book's Figure 6.4: sum of rewards per episode while learning, about −25 for SARSA
    and −50 for Q-learning (whose ε-greedy steps along the edge fall off). Averaged over
    episodes 101–500 and 20 seeds: −27.7 and −50.1 in development; the standard error of such
    an average is below 2, so a margin of 10 is over 5 standard errors."""
    q = rlcli.solve(SPECS / "learn_cliff_walking_q_learning.yaml")
    s = rlcli.solve(SPECS / "learn_cliff_walking_sarsa.yaml")
    online = {name: np.mean([row["return"] for row in r.solution.extras["learning_curve"][100:]])
              for name, r in (("q", q), ("sarsa", s))}
    assert online["sarsa"] > online["q"] + 10, online
    assert -35 < online["sarsa"] < -20 and -60 < online["q"] < -40, online


# --- Monte Carlo prediction on the random walk (Sutton & Barto 2018, Example 6.2) ----------------


def test_monte_carlo_prediction_of_the_random_walk() -> None:
    """Every-visit MC with α = 1/N, 4000 episodes from C: V(A..E) = 1/6..5/6. The returns of one
    episode are all equal (γ = 1, one reward at the end), so each state's estimate is a mean of
    Bernoulli outcomes over the ≥ 2400 episodes that visit it: standard error ≤ 0.01, and
    0.04 is 4 standard errors. The exact V^π comes from the linear solve (3.65)."""
    r = rlcli.solve(SPECS / "learn_random_walk.yaml")
    e = r.solution.extras
    np.testing.assert_allclose(e["exact_values"][1:6], np.arange(1, 6) / 6, atol=1e-12)
    np.testing.assert_allclose(r.solution.values[1:6], np.arange(1, 6) / 6, atol=0.04)
    assert e["value_error"] == pytest.approx(np.abs(r.solution.values[1:6] - np.arange(1, 6) / 6)
                                             .max())
    assert e["estimated_value"] == pytest.approx(0.5, abs=0.04)
    # Q^π too: Q(E, right) = 1 exactly (every return from there is the exit reward)
    assert r.q_table()[5, 1] == 1.0


def test_monte_carlo_prediction_over_seeds() -> None:
    """20 seeds: the mean of their ‖V − V^π‖∞ was 0.012 (std 0.0066 over 50 seeds) in
    development; 0.02 is over 5 standard errors of a 20-seed mean above it."""
    r = rlcli.solve(SPECS / "learn_random_walk.yaml", overrides=["solver.seeds=20"])
    stats = r.solution.extras["seeds"]["value_error"]
    assert stats["mean"] < 0.02 and stats["max"] < 0.05, stats


# --- maximization bias (Sutton & Barto 2018, Example 6.7, Figure 6.5) ---------------------------


def left_share(result: rlcli.Result) -> np.ndarray:
    """Per episode, the share of seeds that went left from A: left takes 2 steps, right 1."""
    return np.array([row["steps"] for row in result.solution.extras["learning_curve"]]) - 1.0


def test_double_q_learning_removes_the_maximization_bias() -> None:
    """ε = 0.1, α = 0.1, 300 episodes, 1000 seeds; B's rewards are N(−0.1, 1) as a 3-point rule.
    `left` is worth −0.1 and `right` 0, so an unbiased learner goes left only by exploring,
    ε/2 = 5% of the time. Q-learning's max over B's noisy estimates makes `left` look good: in
    the book it peaks near 70%; here its share over episodes 1–100 was 0.67 and Double
    Q-learning's 0.16, falling to 0.07 over episodes 201–300. Each share is a mean over 1000
    seeds (standard error ≤ 0.016 per episode), so the bounds below are over 6 standard errors
    from the development values."""
    double = rlcli.solve(SPECS / "learn_maximization_bias.yaml")
    q = rlcli.solve(SPECS / "learn_maximization_bias.yaml", solver="q_learning",
                    overrides=["solver.episodes=300", "solver.seeds=1000", "solver.alpha=0.1",
                               "solver.exploration={kind: epsilon_greedy, epsilon: 0.1}"])
    d, ql = left_share(double), left_share(q)
    assert len(d) == len(ql) == 300
    assert ql[:100].mean() > 0.55 and ql.max() > 0.75
    assert d[:100].mean() < 0.25
    assert d[200:].mean() < 0.1
    assert ql[:100].mean() - d[:100].mean() > 0.4


# --- every learner against dynamic programming -------------------------------------------------


def epsilon_greedy_q(model, policy: np.ndarray, epsilon: float) -> np.ndarray:
    """Q^π of the ε-greedy policy around μ, exactly (3.65): what on-policy learners converge to."""
    B = Bellman(model)
    pi = np.zeros((model.n_states, model.n_actions))
    for x in range(model.n_states):
        allowed = np.flatnonzero(model.available[:, x])
        pi[x, allowed] = epsilon / len(allowed)
        pi[x, policy[x]] += 1.0 - epsilon
    P, r = B.stochastic_system(pi)
    return B.q(solve_linear(P, r, model.discount)[0])


OFF_POLICY = ["q_learning", "double_q_learning", "q_lambda"]
ON_POLICY = ["sarsa", "expected_sarsa", "monte_carlo", "sarsa_lambda"]


@pytest.mark.parametrize("algorithm", OFF_POLICY + ON_POLICY)
def test_every_learner_against_the_exact_answer(algorithm: str) -> None:
    """SMALL (2 states, γ = 0.9, no terminal state, episodes truncated at 50 steps); 400,000
    steps with ε falling from 1 to 0.1 over the first 30% and α from 0.5 to 0.001.

    Off-policy learners converge to Q*, on-policy ones to Q^π of the ε-greedy policy they end
    with (ε = 0.1 around the optimal μ). The two differ by 0.85 or more in every entry, so each
    learner must reach its own fixed point. Tolerances: 0.1 for off-policy learners and 0.3 for
    on-policy ones (Monte Carlo's full returns and SARSA's sampled u' are noisier), about twice
    the largest error over 10 seeds in development (0.048 and 0.20). Every learner's greedy
    policy is optimal."""
    solver = {"algorithm": algorithm, "steps": 400_000, "max_steps": 50,
              "alpha": {"kind": "linear", "start": 0.5, "end": 0.001},
              "exploration": {"kind": "epsilon_greedy",
                              "epsilon": {"kind": "linear", "start": 1.0, "end": 0.1,
                                          "fraction": 0.3}}}
    if algorithm.endswith("lambda"):
        solver |= {"trace_decay": 0.5,
                   "traces": "replacing" if algorithm == "q_lambda" else "accumulating"}
    r = rlcli.solve({"problem": SMALL, "solver": solver})
    exact = rlcli.solve({"problem": SMALL, "solver": {"algorithm": "value_iteration",
                                                      "tolerance": 1e-12}}).solution
    target = exact.q_values if algorithm in OFF_POLICY else epsilon_greedy_q(
        r.model, exact.policy, 0.1)
    assert np.abs(exact.q_values - epsilon_greedy_q(r.model, exact.policy, 0.1)).min() > 0.84
    error = np.abs(r.solution.q_values - target).max()
    assert error < (0.1 if algorithm in OFF_POLICY else 0.3), error
    e = r.solution.extras
    assert e["optimal_fraction"] == 1.0
    assert e["policy_value"] == pytest.approx(e["optimal_value"], abs=1e-9)
    if algorithm in OFF_POLICY:
        assert e["q_error"] == pytest.approx(error, abs=1e-9)


def test_watkins_q_lambda_cuts_its_traces_after_exploring() -> None:
    """λ = 1 with accumulating traces and ε = 0.5: without the cut after each exploratory input,
    Q(λ) would average returns of the exploring policy — in development that left
    ‖Q − Q*‖∞ between 1.9 and 3.5 — while with it the error over 5 seeds was at most 0.06."""
    r = rlcli.solve({"problem": SMALL, "solver": {
        "algorithm": "q_lambda", "trace_decay": 1.0, "traces": "accumulating", "steps": 400_000,
        "max_steps": 50, "alpha": {"kind": "linear", "start": 0.2, "end": 0.001},
        "exploration": {"kind": "epsilon_greedy", "epsilon": 0.5}}})
    assert r.solution.extras["q_error"] < 0.15


@pytest.mark.parametrize("algorithm", OFF_POLICY)
def test_softmax_and_ucb_exploration(algorithm: str) -> None:
    """Softmax with the temperature falling from 2 to 0.5, and UCB with c = 20: its bonus
    c·sqrt(ln t / N) must outgrow SMALL's value gaps (~2) for a worse input to be tried again
    (at c = 10 double Q-learning, whose tables get half the updates each, left `move` untried
    in 2 of 6 seeds), with α = 1/N^0.6 so that rarely tried inputs still average their targets.
    Both find Q* within 0.15: at most 0.095 (softmax) and 0.072 (UCB) over 6 seeds each in
    development."""
    for exploration, alpha in (
            ({"kind": "softmax", "temperature": {"kind": "linear", "start": 2.0, "end": 0.5}},
             {"kind": "linear", "start": 0.5, "end": 0.001}),
            ({"kind": "ucb", "c": 20.0}, {"kind": "visits", "power": 0.6})):
        r = rlcli.solve({"problem": SMALL, "solver": {
            "algorithm": algorithm, "steps": 200_000, "max_steps": 50, "alpha": alpha,
            "exploration": exploration}})
        e = r.solution.extras
        assert e["q_error"] < 0.15, (exploration, e["q_error"])
        assert e["optimal_fraction"] == 1.0
