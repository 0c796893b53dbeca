"""The ``tictactoe`` kind: the game, its MDP, and what the exact solvers make of it.

Everything is checked against a referee written here, independently of
``rlcli.problems.tictactoe``: positions by brute force over all 3^9 boards, game values by
negamax, and the agent's optimal value by expectimax in exact rational arithmetic. Published
facts anchor the referee:

* 5478 legal positions, by number of marks 1, 9, 72, 252, 756, 1260, 1520, 1140, 390, 78
  (play stops at a win); 958 of them final, 626 won by X — the UCI Tic-Tac-Toe Endgame data set
  (Aha 1991: "the complete set of possible board configurations at the end of tic-tac-toe
  games", 958 instances, 65.3% "win for x").
* Perfect play draws (Sutton & Barto 2018 §1.5; von Neumann & Morgenstern 1944); O must answer
  a corner opening in the centre and a centre opening in a corner, and an edge opening with the
  centre, a corner next to X or the opposite edge (Wikipedia, "Tic-tac-toe", Strategy).
* Two uniformly random players: X wins 737/1260, O 121/420, draw 8/63
  (math.stackexchange.com/q/4045893).

Outcome probabilities are computed by pushing p(x0) through P^μ of the model, never by sampling.
"""

from __future__ import annotations

import functools
import itertools
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

import rlcli
from rlcli.api import build_model, load
from rlcli.errors import SpecError
from rlcli.problems import tictactoe as ttt
from rlcli.problems.tictactoe import TictactoeProblem
from rlcli.render.board import board_picture, game_summary

ROOT = Path(__file__).resolve().parents[1]
EMPTY = "........."
ROWS = [(0, 1, 2), (3, 4, 5), (6, 7, 8), (0, 3, 6), (1, 4, 7), (2, 5, 8), (0, 4, 8), (2, 4, 6)]
POSITIONS_BY_MARKS = [1, 9, 72, 252, 756, 1260, 1520, 1140, 390, 78]
DEFAULT_REWARDS = {"win": 1, "loss": -1, "draw": 0, "move": 0}


# ---------------------------------------------------------------------------------------------
# The referee
# ---------------------------------------------------------------------------------------------
def three(board: str, mark: str) -> bool:
    return any(all(board[i] == mark for i in row) for row in ROWS)


def put(board: str, cell: int, mark: str) -> str:
    return board[:cell] + mark + board[cell + 1:]


def empty_cells(board: str) -> list[int]:
    return [i for i, c in enumerate(board) if c == "."]


@functools.cache
def legal_positions() -> frozenset[str]:
    """All 3^9 boards filtered by the rules: X moves first, play stops at a win."""
    out = set()
    for cells in itertools.product("XO.", repeat=9):
        b = "".join(cells)
        x, o = b.count("X"), b.count("O")
        wx, wo = three(b, "X"), three(b, "O")
        if x - o not in (0, 1) or (wx and wo) or (wx and x != o + 1) or (wo and x != o):
            continue
        out.add(b)
    return frozenset(out)


def final(board: str) -> bool:
    return three(board, "X") or three(board, "O") or "." not in board


def side(board: str) -> str:
    return "X" if board.count("X") == board.count("O") else "O"


@functools.cache
def negamax(board: str) -> int:
    """Game value for the side to move: +1 it wins, 0 draw, −1 it loses (perfect play)."""
    mover = side(board)
    if three(board, "O" if mover == "X" else "X"):
        return -1
    if "." not in board:
        return 0
    return max(-negamax(put(board, c, mover)) for c in empty_cells(board))


def value_for_x(board: str) -> int:
    return negamax(board) if side(board) == "X" else -negamax(board)


def replies(board: str, opponent: str, epsilon: Fraction = Fraction(0)) -> dict[int, Fraction]:
    """The opponent's reply distribution, in exact arithmetic."""
    cells = empty_cells(board)
    uniform = {c: Fraction(1, len(cells)) for c in cells}
    if opponent == "random":
        return uniform
    mover = side(board)
    best = max(-negamax(put(board, c, mover)) for c in cells)
    optimal = [c for c in cells if -negamax(put(board, c, mover)) == best]
    weight = Fraction(1) if opponent == "minimax" else 1 - epsilon
    out = {c: Fraction(0) for c in cells}
    for c in optimal:
        out[c] += weight / len(optimal)
    if opponent == "epsilon_minimax":
        for c in cells:
            out[c] += epsilon * uniform[c]
    return {c: p for c, p in out.items() if p}


def referee(agent: str = "X", opponent: str = "minimax", epsilon: Fraction = Fraction(0),
            rewards: dict[str, Any] | None = None, discount: Fraction = Fraction(1),
            moves: int | None = None) -> tuple[Fraction, dict[str, Fraction]]:
    """(optimal value at p(x0), V* by board) by expectimax, with at most ``moves`` agent moves."""
    rw = {k: Fraction(v) for k, v in {**DEFAULT_REWARDS, **(rewards or {})}.items()}
    other = "O" if agent == "X" else "X"
    values: dict[str, Fraction] = {}

    @functools.cache
    def V(board: str, left: int | None) -> Fraction:
        if left == 0:
            return Fraction(0)
        best = None
        for u in empty_cells(board):
            after = put(board, u, agent)
            q = rw["move"]
            if three(after, agent):
                q += rw["win"]
            elif "." not in after:
                q += rw["draw"]
            else:
                for c, p in replies(after, opponent, epsilon).items():
                    reply = put(after, c, other)
                    if three(reply, other):
                        q += p * rw["loss"]
                    elif "." not in reply:
                        q += p * rw["draw"]
                    else:
                        q += p * discount * V(reply, None if left is None else left - 1)
            best = q if best is None or q > best else best
        assert best is not None
        if left == moves:
            values[board] = best
        return best

    start = {EMPTY: Fraction(1)} if agent == "X" else {
        put(EMPTY, c, "X"): p for c, p in replies(EMPTY, opponent, epsilon).items()}
    total = sum((p * V(b, moves) for b, p in start.items()), Fraction(0))
    if moves is None:  # V* of every position, not only those reachable from the start
        for b in legal_positions():
            if not final(b) and side(b) == agent:
                V(b, None)
    return total, values


def outcomes(model: Any, policy: np.ndarray) -> dict[str, float]:
    """P(win), P(loss), P(draw) and the mass still playing, from p(x0) under μ (or μ_k)."""
    stages = policy.reshape(-1, model.n_states)
    d = model.initial.copy()
    got = {name: 0.0 for name in ("win", "loss", "draw")}
    idx = {name: list(model.states).index(name) for name in got}
    steps = model.horizon if model.horizon is not None else 9
    for k in range(steps + 1):
        for name, i in idx.items():
            got[name] += d[i]
        if k == steps:
            break
        mu = stages[min(k, len(stages) - 1)]
        P_mu = model.P.select_rows(model.policy_rows(np.where(mu < 0, 0, mu)))  # terminal: empty
        d = P_mu.rmatvec(d)
    got["playing"] = float(d[~model.terminal].sum())
    return got


# ---------------------------------------------------------------------------------------------
# Solving through rlcli (cached: each solve of a 2426-state game takes a moment)
# ---------------------------------------------------------------------------------------------
@functools.cache
def _solve(key: str) -> Any:
    return rlcli.solve(json.loads(key))


def solve(solver: dict[str, Any] | None = None, **problem: Any) -> Any:
    spec: dict[str, Any] = {"problem": {"kind": "tictactoe", **problem}}
    if solver is not None:
        spec["solver"] = solver
    return _solve(json.dumps(spec, sort_keys=True))


def start_value(result: Any) -> float:
    V = result.solution.values
    return float(result.model.initial @ (V if V.ndim == 1 else V[0]))


def model(**problem: Any) -> Any:
    return ttt.build(TictactoeProblem(kind="tictactoe", **problem))


# ---------------------------------------------------------------------------------------------
# The game
# ---------------------------------------------------------------------------------------------
def test_referee_counts_the_published_positions() -> None:
    positions = legal_positions()
    by_marks = [0] * 10
    for b in positions:
        by_marks[9 - b.count(".")] += 1
    assert by_marks == POSITIONS_BY_MARKS and len(positions) == 5478
    ends = [b for b in positions if final(b)]
    assert len(ends) == 958  # UCI Tic-Tac-Toe Endgame
    assert sum(three(b, "X") for b in ends) == 626
    assert sum(three(b, "O") for b in ends) == 316
    assert sum(not three(b, "X") and not three(b, "O") for b in ends) == 16


def test_minimax_search_visits_exactly_the_legal_positions() -> None:
    values = ttt.minimax_values()
    assert set(values) == legal_positions()
    assert all(values[b] == value_for_x(b) for b in values)


def test_perfect_play_is_a_draw_and_the_known_replies() -> None:
    values = ttt.minimax_values()
    assert values[EMPTY] == 0
    assert all(values[put(EMPTY, c, "X")] == 0 for c in range(9))  # no opening loses

    def drawing_replies(opening: int) -> set[int]:
        board = put(EMPTY, opening, "X")
        return {c for c in empty_cells(board) if values[put(board, c, "O")] == 0}

    assert drawing_replies(0) == {4}  # corner opening: only the centre draws
    assert drawing_replies(4) == {0, 2, 6, 8}  # centre opening: only a corner draws
    assert drawing_replies(1) == {0, 2, 4, 7}  # edge: centre, adjacent corners, opposite edge


# ---------------------------------------------------------------------------------------------
# The model
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("agent", "boards"), [("X", 2423), ("O", 2097)])
def test_states_are_the_positions_with_the_agent_to_move(agent: str, boards: int) -> None:
    """5478 − 958 = 4520 positions are still in play; those with an even number of marks
    (1 + 72 + 756 + 1372 + 222 = 2423) have X to move, the others (2097) O; plus win/loss/draw."""
    m = model(agent=agent, opponent="random")
    expected = {b for b in legal_positions() if not final(b) and side(b) == agent}
    assert len(expected) == boards
    assert m.n_states == boards + 3 and len(set(m.states)) == m.n_states
    assert set(m.states[:-3]) == expected
    assert tuple(m.states[-3:]) == ("win", "loss", "draw")
    assert m.terminal.tolist() == [False] * boards + [True] * 3
    assert tuple(m.actions) == ("r0c0", "r0c1", "r0c2", "r1c0", "r1c1", "r1c2", "r2c0", "r2c1",
                                "r2c2")


@pytest.mark.parametrize("opponent", ["random", "minimax", "epsilon_minimax"])
@pytest.mark.parametrize("agent", ["X", "O"])
def test_model_is_a_well_formed_mdp(agent: str, opponent: str) -> None:
    m = model(agent=agent, opponent=opponent)
    n = m.n_states
    empty = np.array([[b[u] == "." for b in m.states[:-3]] + [False] * 3 for u in range(9)])
    assert (m.available == empty).all()  # occupied cells and outcome states: no action
    sums = m.P.row_sums().reshape(9, n)
    assert np.allclose(sums[m.available], 1.0, rtol=0, atol=1e-12)
    assert (sums[~m.available] == 0).all()
    assert (m.R[:, m.terminal] == 0).all() and (m.R >= -1).all() and (m.R <= 1).all()
    # Every move adds two marks (or ends the game): the chain is acyclic and ends within 5 moves.
    marks = np.array([9 - s.count(".") if s not in ttt.OUTCOMES else 99 for s in m.states])
    rows = m.P.row_ids()
    assert (marks[m.P.indices] >= marks[rows % n] + 2).all()
    assert np.isclose(m.initial.sum(), 1.0) and (m.initial[m.terminal] == 0).all()
    assert m.discount == 1.0 and m.horizon is None and m.kind == "tictactoe"


def row(m: Any, board: str, cell: int) -> dict[str, float]:
    """p(· | board, cell) by state name."""
    r = cell * m.n_states + list(m.states).index(board)
    lo, hi = m.P.indptr[r], m.P.indptr[r + 1]
    return {m.states[j]: float(p) for j, p in zip(m.P.indices[lo:hi], m.P.data[lo:hi], strict=True)}


def test_a_winning_move_and_the_replies_to_another() -> None:
    m = model(opponent="random", rewards={"win": 2, "loss": -3, "draw": 0.5, "move": -0.1})
    board = "XX.OO...."  # X to move; r0c2 wins, anything else lets O complete the middle row
    x, n = list(m.states).index(board), m.n_states
    assert row(m, board, 2) == {"win": 1.0}
    assert m.R[2, x] == pytest.approx(2 - 0.1)
    # X plays r2c2: O replies uniformly on the 4 empty cells; r1c2 wins for O.
    assert row(m, board, 8) == pytest.approx(
        {"loss": 0.25, "XXOOO...X": 0.25, "XX.OO.O.X": 0.25, "XX.OO..OX": 0.25})
    assert m.R[8, x] == pytest.approx(-0.1 + 0.25 * -3)
    assert not m.available[0, x] and m.P.indptr[x + 1] == m.P.indptr[x]  # occupied: no row
    assert n == 2426


def test_minimax_opponent_is_uniform_over_its_best_replies() -> None:
    board, after = "XX.OO....", "XX.OO...X"  # O to move in `after`: r1c2 wins at once
    expected = replies(after, "minimax")
    assert expected and all(value_for_x(put(after, c, "O")) == -1 for c in expected)
    got = {int(c): p for c, p in ttt.opponent_moves(after, "minimax").items()}
    assert got == pytest.approx({c: float(p) for c, p in expected.items()})
    m = model(opponent="minimax")
    assert row(m, board, 8)["loss"] == pytest.approx(float(expected[5]))


@pytest.mark.parametrize("opponent", ["minimax", "epsilon_minimax", "random"])
def test_agent_o_starts_after_each_opening(opponent: str) -> None:
    """Every opening draws, so even the minimax opponent opens uniformly at random."""
    m = model(agent="O", opponent=opponent)
    start = {m.states[i]: p for i, p in enumerate(m.initial) if p > 0}
    assert start == pytest.approx({put(EMPTY, c, "X"): 1 / 9 for c in range(9)})
    assert model(agent="X", opponent=opponent).initial[0] == 1.0  # the empty board


def test_epsilon_interpolates_between_minimax_and_random() -> None:
    def same(a: Any, b: Any) -> bool:
        return (np.array_equal(a.P.indptr, b.P.indptr) and np.array_equal(a.P.indices, b.P.indices)
                and np.allclose(a.P.data, b.P.data, rtol=0, atol=1e-15))

    eps = {e: model(opponent="epsilon_minimax", epsilon=e) for e in (0.0, 0.5, 1.0)}
    assert same(eps[0.0], model(opponent="minimax"))
    assert same(eps[1.0], model(opponent="random"))
    assert not same(eps[0.5], model(opponent="random"))
    assert not same(eps[0.5], model(opponent="minimax"))


def test_epsilon_without_epsilon_minimax_is_refused() -> None:
    with pytest.raises(SpecError) as err:
        rlcli.solve({"problem": {"kind": "tictactoe", "opponent": "random", "epsilon": 0.2}})
    assert "problem.epsilon: epsilon applies only to 'opponent: epsilon_minimax'" in str(err.value)


# ---------------------------------------------------------------------------------------------
# Solutions
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("agent", ["X", "O"])
def test_against_minimax_the_value_is_zero_and_the_policy_never_loses(agent: str) -> None:
    r = solve({"algorithm": "value_iteration"}, agent=agent, opponent="minimax")
    assert abs(start_value(r)) <= max(r.solution.error_bound, 1e-12)
    got = outcomes(r.model, r.solution.policy)
    assert got["loss"] == 0.0 and got["win"] == 0.0  # no mass at all, not merely little
    assert got["draw"] == pytest.approx(1.0, abs=1e-12) and got["playing"] == 0.0


def test_against_random_x_wins_191_in_192_and_never_loses() -> None:
    r = solve({"algorithm": "value_iteration"}, opponent="random")
    exact, _ = referee(opponent="random")
    assert exact == Fraction(191, 192)
    assert start_value(r) == pytest.approx(float(exact), abs=1e-12) and start_value(r) > 0
    got = outcomes(r.model, r.solution.policy)
    assert got["loss"] == 0.0
    assert got["win"] == pytest.approx(191 / 192, abs=1e-12)
    assert got["draw"] == pytest.approx(1 / 192, abs=1e-12)
    assert ttt.outcome_probabilities(r.model, r.solution.policy) == pytest.approx(got, abs=1e-12)


def test_the_json_result_has_the_outcome_probabilities() -> None:
    """They were shown in the terminal only; now ``outcome_probabilities`` is in the JSON."""
    r = solve({"algorithm": "value_iteration"}, opponent="random")
    got = json.loads(r.to_json())["outcome_probabilities"]
    assert list(got) == ["win", "draw", "loss", "playing"]
    assert got == pytest.approx({"win": 191 / 192, "draw": 1 / 192, "loss": 0.0, "playing": 0.0},
                                abs=1e-12)
    assert got["loss"] == 0.0
    # A stochastic policy's own probabilities: random against random (published odds).
    u = rlcli.solve({"problem": {"kind": "tictactoe", "opponent": "random"},
                     "solver": {"algorithm": "policy_evaluation"}, "policy": {"kind": "uniform"}})
    assert json.loads(u.to_json())["outcome_probabilities"] == pytest.approx(
        {"win": 737 / 1260, "draw": 8 / 63, "loss": 121 / 420, "playing": 0.0}, abs=1e-12)
    # A short horizon leaves games unfinished; against minimax nothing is ever won or lost.
    short = solve({"algorithm": "finite_horizon"}, opponent="random", horizon=3)
    cut = short.solution.extras["outcome_probabilities"]
    assert cut["playing"] > 0 and sum(cut.values()) == pytest.approx(1.0, abs=1e-12)
    assert cut == pytest.approx(outcomes(short.model, short.solution.policy), abs=1e-12)
    safe = json.loads(solve({"algorithm": "value_iteration"}, opponent="minimax").to_json())
    assert safe["outcome_probabilities"]["draw"] == pytest.approx(1.0, abs=1e-12)


def test_a_learners_result_has_the_outcome_probabilities_of_its_greedy_policy() -> None:
    r = solve({"algorithm": "q_learning", "episodes": 200}, opponent="random")
    got = json.loads(r.to_json())["outcome_probabilities"]
    assert got == pytest.approx(outcomes(r.model, r.solution.policy), abs=1e-12)


CONFIGS = {
    "X-random": {"opponent": "random"},
    "O-random": {"agent": "O", "opponent": "random"},
    "X-eps0.3": {"opponent": "epsilon_minimax", "epsilon": 0.3},
    "O-eps0.2-move": {"agent": "O", "opponent": "epsilon_minimax", "epsilon": 0.2,
                      "rewards": {"win": 1, "loss": -1, "draw": 0, "move": -0.01}},
}


def referee_of(problem: dict[str, Any]) -> tuple[Fraction, dict[str, Fraction]]:
    return referee(agent=problem.get("agent", "X"), opponent=problem["opponent"],
                   epsilon=Fraction(str(problem.get("epsilon", 0))), rewards=problem.get("rewards"))


@pytest.mark.parametrize("name", CONFIGS)
def test_value_iteration_matches_exact_expectimax_everywhere(name: str) -> None:
    problem = CONFIGS[name]
    r = solve({"algorithm": "value_iteration"}, **problem)
    exact, per_board = referee_of(problem)
    m, V = r.model, r.solution.values
    assert start_value(r) == pytest.approx(float(exact), abs=1e-12)
    want = np.array([float(per_board[b]) for b in m.states[:-3]] + [0.0] * 3)
    assert np.abs(V - want).max() <= 1e-12


def test_the_expected_value_maximizer_as_o_risks_a_loss_against_random() -> None:
    """O can always force a draw, but against a random X the best *expected* score accepts a
    small chance of losing; a large enough loss penalty makes the optimal policy safe."""
    r = solve({"algorithm": "value_iteration"}, agent="O", opponent="random")
    assert outcomes(r.model, r.solution.policy)["loss"] > 0.001
    safe = solve({"algorithm": "finite_horizon"}, agent="O", opponent="random", horizon=4,
                 rewards={"loss": -100})
    got = outcomes(safe.model, safe.solution.policy)
    assert got["loss"] == 0.0 and got["playing"] == 0.0
    exact, _ = referee(agent="O", opponent="random", rewards={"loss": -100})
    assert start_value(safe) == pytest.approx(float(exact), abs=1e-11)
    assert start_value(safe) < start_value(r)


SOLVERS = {
    "value_iteration": {"algorithm": "value_iteration"},
    "policy_iteration_exact": {"algorithm": "policy_iteration", "evaluation": "exact"},
    "policy_iteration_iterative": {"algorithm": "policy_iteration", "evaluation": "iterative"},
    "modified_policy_iteration": {"algorithm": "modified_policy_iteration"},
}


@pytest.mark.parametrize("name", ["X-eps0.3", "O-random"])
def test_every_exact_solver_agrees_on_the_start_value(name: str, tmp_path: Path) -> None:
    problem = CONFIGS[name]
    exact = float(referee_of(problem)[0])
    values = {alg: start_value(solve(cfg, **problem)) for alg, cfg in SOLVERS.items()}
    # Backward induction over as many stages as the agent can move (5 as X, 4 as O).
    moves = 5 if problem.get("agent", "X") == "X" else 4
    values["finite_horizon"] = start_value(solve({"algorithm": "finite_horizon"}, **problem,
                                                 horizon=moves))
    # Evaluating value iteration's policy (written as a result file) gives V* again.
    path = tmp_path / "vi.json"
    solve(SOLVERS["value_iteration"], **problem).write(path)
    evaluated = rlcli.solve({"problem": {"kind": "tictactoe", **problem},
                             "solver": {"algorithm": "policy_evaluation"},
                             "policy": {"kind": "result", "path": str(path)}})
    values["policy_evaluation"] = start_value(evaluated)
    assert values == pytest.approx({alg: exact for alg in values}, abs=1e-10)


def test_two_random_players_match_the_published_odds() -> None:
    """A uniform agent against a random opponent is random against random:
    X wins 737/1260, O wins 121/420, draw 8/63 (math.stackexchange.com/q/4045893)."""
    r = rlcli.solve({"problem": {"kind": "tictactoe", "opponent": "random",
                                 "rewards": {"win": 1, "loss": 0, "draw": 0}},
                     "solver": {"algorithm": "policy_evaluation"}, "policy": {"kind": "uniform"}})
    assert start_value(r) == pytest.approx(737 / 1260, abs=1e-12)
    got = ttt.outcome_probabilities(r.model, r.solution.policy_probabilities)
    assert got == pytest.approx({"win": 737 / 1260, "loss": 121 / 420, "draw": 8 / 63,
                                 "playing": 0.0}, abs=1e-12)


@pytest.mark.parametrize(("rewards", "discount", "expected"), [
    ({}, 1.0, 0.0),
    ({"draw": 0.5}, 1.0, 0.5),  # a sure draw is worth the draw reward
    ({"move": -0.1}, 1.0, -0.5),  # ... minus five moves (a loss would cost more)
    ({"draw": 1}, 0.9, 0.9**4),  # the draw comes on X's fifth move, discounted four times
    ({"win": 5, "loss": -5}, 1.0, 0.0),  # the scale of win/loss is irrelevant to a draw
])
def test_rewards_and_discount_against_minimax(rewards: dict[str, float], discount: float,
                                             expected: float) -> None:
    r = solve({"algorithm": "finite_horizon"}, opponent="minimax", horizon=5, rewards=rewards,
              discount=discount)
    assert start_value(r) == pytest.approx(expected, abs=1e-12)
    exact, _ = referee(opponent="minimax", rewards=rewards, discount=Fraction(str(discount)))
    assert start_value(r) == pytest.approx(float(exact), abs=1e-12)


def test_a_move_cost_makes_x_win_sooner_against_random() -> None:
    """With a cost per move X prefers quicker wins: P(win) may drop, the value must match."""
    rewards = {"move": -0.05}
    r = solve({"algorithm": "finite_horizon"}, opponent="random", horizon=5, rewards=rewards)
    exact, _ = referee(opponent="random", rewards=rewards)
    assert start_value(r) == pytest.approx(float(exact), abs=1e-12)
    assert start_value(r) < 191 / 192 - 3 * 0.05  # every game takes at least 3 X moves


@pytest.mark.parametrize("moves", [1, 3, 4])
def test_a_short_horizon_cuts_the_game(moves: int) -> None:
    r = solve({"algorithm": "finite_horizon"}, opponent="random", horizon=moves)
    exact, _ = referee(opponent="random", moves=moves)
    assert start_value(r) == pytest.approx(float(exact), abs=1e-12)
    got = outcomes(r.model, r.solution.policy)
    assert got["playing"] > 0 if moves < 5 else got["playing"] == 0
    assert sum(got.values()) == pytest.approx(1.0, abs=1e-12)
    if moves < 3:  # X cannot complete a line before its third move
        assert start_value(r) == 0.0 and got["playing"] == 1.0


# ---------------------------------------------------------------------------------------------
# Rendering and the command line
# ---------------------------------------------------------------------------------------------
def text_of(renderable: Any, width: int = 100) -> str:
    console = Console(width=width, record=True, color_system=None)
    console.print(renderable)
    return console.export_text()


def test_board_picture_draws_marks_and_the_move() -> None:
    lines = [ln for ln in text_of(board_picture("XO.......", highlight=4)).splitlines() if ln]
    assert len(lines) == 5  # three rows and two separators
    assert lines[0].split("│") == [" X ", " O ", " · "]
    assert lines[2].split("│") == [" · ", "[X]", " · "]  # X to move: the move shows X
    assert "[O]" in text_of(board_picture("X........", highlight=8))
    with pytest.raises(ValueError):
        board_picture("XO")
    with pytest.raises(ValueError):
        board_picture(EMPTY, highlight=9)


def test_the_result_shows_the_start_boards_not_a_table() -> None:
    r = solve({"algorithm": "value_iteration"}, agent="O", opponent="minimax")
    text = text_of(game_summary(r), width=120)
    assert text.count("[O]") == 9  # one board per opening of X, each with O's move
    assert "r1c1" in text and "r0c0" in text  # centre against a corner or edge, corner vs centre
    assert "loss 0.0000%" in text and len(text.splitlines()) < 40


SHIPPED = sorted((ROOT / "specs").glob("tictactoe_*.yaml"))


def test_the_three_examples_ship() -> None:
    assert {p.stem for p in SHIPPED} >= {"tictactoe_minimax", "tictactoe_random",
                                         "tictactoe_agent_o"}


@pytest.mark.parametrize("spec", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_specs_solve_through_the_cli(spec: Path, tmp_path: Path) -> None:
    """One real process per spec: the picture on stdout, the JSON result in --output."""
    written = tmp_path / "r.json"
    done = subprocess.run([sys.executable, "-c", "from rlcli.cli import main; main()", "solve",
                           str(spec), "--output", str(written)],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Outcomes under this policy" in done.stdout and "[" in done.stdout, done.stdout
    out = json.loads(written.read_text())
    assert out["problem"] == "tictactoe" and out["converged"]
    assert out["states"][-3:] == ["win", "loss", "draw"] and out["policy"][-3:] == [None] * 3
    loaded = load(spec)
    problem = loaded.spec.problem
    exact, _ = referee(agent=problem.agent, opponent=problem.opponent,
                       epsilon=Fraction(str(problem.epsilon)), rewards=problem.rewards.model_dump(),
                       discount=Fraction(str(problem.discount)))
    initial = build_model(loaded).initial
    value = sum(p * out["values"][i] for i, p in enumerate(initial) if p)
    assert value == pytest.approx(float(exact), abs=1e-10)
    expect = {"minimax": value == 0, "random": value > 0.99, "agent_o": value > 0}
    assert expect[spec.stem.removeprefix("tictactoe_")], value
