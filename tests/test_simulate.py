"""``rlcli simulate``: Monte Carlo returns with a 95% CI beside the exact V^π(x0).

Statistical checks are deterministic (fixed seeds), and their tolerances follow from the
sampling distribution; see ``test_ci_coverage_is_about_95_percent`` for the coverage band.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats
from typer.testing import CliRunner

import rlcli
from rlcli import api
from rlcli.api import simulate
from rlcli.cli import app
from rlcli.continuous import Z95, confidence_interval

SPECS = Path(__file__).resolve().parents[1] / "specs"
FROZEN_LAKE = SPECS / "frozen_lake_4x4.yaml"  # γ = 0.99, start at cell 0
GAMBLE = SPECS / "tabular_outcomes.yaml"  # outcome lists with random rewards, γ = 1
INVENTORY = SPECS / "finite_horizon.yaml"  # horizon N = 3 with terminal rewards
FOREST_CUT = SPECS / "policy_evaluation.yaml"  # a deterministic `policy:` in the spec

# The gamble under the uniform policy, by hand from the outcome lists (not by rlcli's solver):
#   V(one)   = 0.4·V(two) − 0.6
#   V(two)   = ½·2 + ½·(0.4·V(three) + 0.6·V(one))
#   V(three) = ½·3 + ½·(0.4·10 + 0.6·V(two))
# Substituting gives V(two) = 1.52 / 0.82, and x0 = one.
GAMBLE_UNIFORM_VALUE = 0.4 * (1.52 / 0.82) - 0.6  # 0.14146341463414...

KEYS = ["rlcli_version", "name", "problem", "policy_source", "seed", "episodes", "max_steps",
        "discount", "horizon", "mean_return", "return_ci95", "mean_undiscounted_return",
        "undiscounted_return_ci95", "mean_length", "truncated_fraction", "horizon_fraction",
        "terminal_frequencies", "exact_value", "wall_time_s"]


@pytest.fixture
def runner(monkeypatch) -> CliRunner:
    monkeypatch.delenv("RLCLI_DEBUG", raising=False)  # it would let tracebacks through
    return CliRunner()


def run(runner: CliRunner, *args: object):
    result = runner.invoke(app, [str(a) for a in args])
    assert "Traceback" not in result.output, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        f"unexpected {type(result.exception).__name__}: {result.exception}"
    )
    return result


def ok(result) -> None:
    assert result.exit_code == 0, f"exit {result.exit_code}\n{result.stdout}\n{result.stderr}"


def simulate_json(runner: CliRunner, spec: Path, *extra: object) -> dict:
    result = run(runner, "simulate", spec, "--json", *extra)
    ok(result)
    return json.loads(result.stdout)


def solve_json(runner: CliRunner, spec: Path, *extra: object) -> dict:
    result = run(runner, "solve", spec, "--json", *extra)
    ok(result)
    return json.loads(result.stdout)


def covers(data: dict) -> bool:
    lo, hi = data["return_ci95"]
    return lo <= data["exact_value"] <= hi


@pytest.fixture(scope="module")
def optimal_policy(tmp_path_factory) -> Path:
    """Frozen Lake's optimal policy, written by `rlcli solve --output` as a user would."""
    out = tmp_path_factory.mktemp("results") / "frozen_lake.json"
    result = CliRunner().invoke(app, ["solve", str(FROZEN_LAKE), "--quiet", "--output", str(out)])
    assert result.exit_code == 0, result.output
    return out


# --- help ---------------------------------------------------------------------------------


def test_help_lists_the_options(runner: CliRunner) -> None:
    assert "simulate" in run(runner, "--help").stdout
    result = run(runner, "simulate", "--help")
    ok(result)
    for word in ("SPEC", "--policy", "--episodes", "--seed", "--max-steps", "--render", "--json",
                 "--output", "--set"):
        assert word.lower() in result.stdout.lower(), word


# --- the estimate against the exact value ---------------------------------------------------


def test_exact_value_of_the_optimal_policy_is_v_star(runner: CliRunner, optimal_policy: Path
                                                     ) -> None:
    """p(x0)·V^π of the solver's own policy is V*(x0) (x0 is cell 0), to the solver's bound."""
    solved = json.loads(optimal_policy.read_text(encoding="utf-8"))
    data = simulate_json(runner, FROZEN_LAKE, "--policy", optimal_policy, "--episodes", 10)
    assert data["exact_value"] == pytest.approx(solved["values"][0], abs=1e-7)
    assert data["policy_source"] == f"file:{optimal_policy}"


def test_exact_value_of_the_uniform_policy_matches_policy_evaluation(runner: CliRunner) -> None:
    evaluated = solve_json(runner, FROZEN_LAKE, "--solver", "policy_evaluation",
                           "--set", "policy={kind: uniform}")
    data = simulate_json(runner, FROZEN_LAKE, "--episodes", 10)
    assert data["policy_source"] == "uniform"
    assert data["exact_value"] == pytest.approx(evaluated["values"][0], abs=1e-12)


def test_exact_value_with_outcome_rewards_is_the_hand_computed_one(runner: CliRunner) -> None:
    data = simulate_json(runner, GAMBLE, "--episodes", 10)
    assert data["exact_value"] == pytest.approx(GAMBLE_UNIFORM_VALUE, abs=1e-12)


def test_set_overrides_the_spec(runner: CliRunner) -> None:
    """Starting in `two` instead: the exact value is V(two) = 1.52 / 0.82 from the hand solution."""
    data = simulate_json(runner, GAMBLE, "--set", "problem.initial={two: 1.0}", "--episodes", 2000)
    assert data["exact_value"] == pytest.approx(1.52 / 0.82, abs=1e-12)
    assert covers(data), data


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_ci_covers_the_optimal_value(runner: CliRunner, optimal_policy: Path, seed: int) -> None:
    data = simulate_json(runner, FROZEN_LAKE, "--policy", optimal_policy, "--seed", seed,
                         "--episodes", 2000)
    assert covers(data), data
    assert data["truncated_fraction"] == 0.0  # the time limit did not bias the estimate


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_ci_covers_the_uniform_value(runner: CliRunner, seed: int) -> None:
    data = simulate_json(runner, FROZEN_LAKE, "--seed", seed, "--episodes", 2000)
    assert covers(data), data


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_ci_covers_the_value_with_random_outcome_rewards(runner: CliRunner, seed: int) -> None:
    data = simulate_json(runner, GAMBLE, "--seed", seed, "--episodes", 2000)
    assert covers(data), data
    # γ = 1: the undiscounted return is the return, and the exact value applies to both
    assert data["mean_undiscounted_return"] == data["mean_return"]
    assert data["undiscounted_return_ci95"] == data["return_ci95"]


def test_outcome_rewards_are_sampled_not_averaged(runner: CliRunner) -> None:
    """Starting from `one`, the first bet ends at once with reward −1 (p = 0.6): the returns
    seen must be sums of the listed outcome rewards, never an expected reward like −0.6."""
    data = simulate_json(runner, GAMBLE, "--episodes", 1, "--render")
    possible = {-1.0, 0.0, 2.0, 3.0, 10.0}
    assert {s["reward"] for s in data["episode"]["steps"]} <= possible
    for seed in range(20):
        sim = simulate(GAMBLE, episodes=200, seed=seed)
        assert set(np.unique(sim.outcomes.undiscounted_return)) <= {-1.0, 2.0, 3.0, 10.0}


@pytest.mark.parametrize("case", ["frozen_lake_optimal", "frozen_lake_uniform", "gamble_uniform"])
def test_ci_coverage_is_about_95_percent(optimal_policy: Path, case: str) -> None:
    """Over 200 seeds × 2000 episodes the interval covers V^π(x0) in about 95% of runs.

    The runs use independent seeds, so if the coverage is 95% the number of covering runs is
    Binomial(200, 0.95) (mean 190, sd 3.1). We accept its central 99.9%: [179, 198]. A correct
    interval fails this with probability below 0.1% (and the seeds are fixed, so the test is
    deterministic). Gross mistakes cannot pass: ±z·s without the √n covers every time (200),
    s/n almost never. The normal approximation is itself only approximate: on Frozen Lake
    under the uniform policy only ~1.4% of episodes reach the goal (n·p ≈ 27), a skewed case
    where the interval covers a little less than 95% (Brown, Cai & DasGupta 2001 for the
    binomial analogue) — still well inside the band.
    """
    spec, policy = {
        "frozen_lake_optimal": (FROZEN_LAKE, optimal_policy),
        "frozen_lake_uniform": (FROZEN_LAKE, None),
        "gamble_uniform": (GAMBLE, None),
    }[case]
    runs = 200
    lo = int(stats.binom.ppf(0.0005, runs, 0.95))
    hi = int(stats.binom.isf(0.0005, runs, 0.95))
    assert (lo, hi) == (179, 198)
    covered = 0
    for seed in range(runs):
        sim = simulate(spec, policy=policy, episodes=2000, seed=seed)
        ci = sim.return_estimate()[1]
        assert ci is not None
        covered += ci[0] <= sim.exact_value <= ci[1]
    assert lo <= covered <= hi, f"{covered}/{runs} intervals cover V^π(x0)"


def test_confidence_interval_is_the_normal_approximation_with_the_sample_sd() -> None:
    samples = np.array([0.0, 1.0, 0.0, 1.0, 1.0])
    mean, ci = confidence_interval(samples)
    s = math.sqrt(sum((x - 0.6) ** 2 for x in samples) / 4)  # n − 1 in the denominator
    assert mean == pytest.approx(0.6)
    half = 1.959964 * s / math.sqrt(5)
    assert ci == pytest.approx([0.6 - half, 0.6 + half])
    assert pytest.approx(stats.norm.ppf(0.975), abs=1e-15) == Z95
    assert confidence_interval(np.array([3.0])) == (3.0, None)  # s undefined for one sample


def test_one_episode_has_no_interval(runner: CliRunner) -> None:
    data = simulate_json(runner, GAMBLE, "--episodes", 1)
    assert data["return_ci95"] is None and data["undiscounted_return_ci95"] is None


# --- the JSON -----------------------------------------------------------------------------


def test_json_keys_and_types(runner: CliRunner) -> None:
    data = simulate_json(runner, FROZEN_LAKE, "--episodes", 500, "--seed", 4)
    assert list(data) == KEYS
    assert data["rlcli_version"] == rlcli.__version__
    assert (data["name"], data["problem"]) == ("frozen-lake-4x4", "gridworld")
    assert (data["seed"], data["episodes"], data["max_steps"]) == (4, 500, 1000)
    assert (data["discount"], data["horizon"]) == (0.99, "infinite")
    lo, hi = data["return_ci95"]
    assert lo <= data["mean_return"] <= hi
    assert 0 < data["mean_length"] <= 1000
    # Frozen Lake ends in a hole or at the goal; the terminal states are cells 5 7 11 12 15.
    assert set(data["terminal_frequencies"]) <= {"5", "7", "11", "12", "15"}
    assert data["terminal_frequencies"]["15"] == pytest.approx(data["mean_undiscounted_return"])


def test_defaults_are_1000_episodes_of_at_most_1000_steps_with_the_spec_seed(
    runner: CliRunner, tmp_path: Path
) -> None:
    spec = tmp_path / "seeded.yaml"
    spec.write_text(GAMBLE.read_text(encoding="utf-8") + "seed: 11\n", encoding="utf-8")
    data = simulate_json(runner, spec)
    assert (data["episodes"], data["max_steps"], data["seed"]) == (1000, 1000, 11)


def test_terminal_frequencies_sum_to_one_minus_truncated(runner: CliRunner) -> None:
    for max_steps in (3, 6, 1000):
        data = simulate_json(runner, FROZEN_LAKE, "--max-steps", max_steps, "--episodes", 3000)
        total = sum(data["terminal_frequencies"].values())
        assert total == pytest.approx(1.0 - data["truncated_fraction"], abs=1e-12)
        assert data["mean_length"] <= max_steps
    assert data["truncated_fraction"] == 0.0
    short = simulate_json(runner, FROZEN_LAKE, "--max-steps", 3, "--episodes", 3000)
    assert 0.0 < short["truncated_fraction"] < 1.0


def test_max_steps_1_truncates_every_episode(runner: CliRunner) -> None:
    """No terminal cell is one move from the start, so every episode hits the time limit."""
    data = simulate_json(runner, FROZEN_LAKE, "--max-steps", 1)
    assert data["truncated_fraction"] == 1.0
    assert data["terminal_frequencies"] == {}
    assert data["mean_length"] == 1.0
    assert data["mean_return"] == 0.0


def test_finite_horizon_episodes_end_at_n_with_the_terminal_reward(runner: CliRunner) -> None:
    evaluated = solve_json(runner, INVENTORY, "--solver", "policy_evaluation",
                           "--set", "policy={kind: uniform}")
    data = simulate_json(runner, INVENTORY, "--episodes", 4000, "--seed", 3)
    assert data["horizon"] == 3
    assert data["exact_value"] == pytest.approx(evaluated["values"][0][0], abs=1e-12)  # x0 = empty
    assert (data["horizon_fraction"], data["truncated_fraction"], data["mean_length"]) == (1, 0, 3)
    assert covers(data), data
    cut = simulate_json(runner, INVENTORY, "--max-steps", 2)
    assert (cut["horizon_fraction"], cut["truncated_fraction"]) == (0.0, 1.0)


def test_the_spec_policy_is_used_and_a_policy_file_overrides_it(
    runner: CliRunner, tmp_path: Path
) -> None:
    data = simulate_json(runner, FOREST_CUT, "--episodes", 2000)
    assert data["policy_source"] == "spec:deterministic"
    evaluated = solve_json(runner, FOREST_CUT)["values"]  # x0 uniform over the three states
    assert data["exact_value"] == pytest.approx(np.mean(evaluated), abs=1e-12)
    assert covers(data), data
    out = tmp_path / "forest.json"
    ok(run(runner, "solve", FOREST_CUT, "--solver", "policy_iteration", "--quiet", "--output", out))
    optimal = simulate_json(runner, FOREST_CUT, "--policy", out, "--episodes", 10)
    assert optimal["policy_source"] == f"file:{out}"
    assert optimal["exact_value"] > data["exact_value"]  # the optimal policy beats always-cut


def test_same_seed_same_json_and_render_does_not_change_the_statistics(runner: CliRunner) -> None:
    def without_time(data: dict) -> dict:
        return {k: v for k, v in data.items() if k not in ("wall_time_s", "episode")}

    a = simulate_json(runner, GAMBLE, "--seed", 5)
    b = simulate_json(runner, GAMBLE, "--seed", 5)
    c = simulate_json(runner, GAMBLE, "--seed", 5, "--render")
    assert without_time(a) == without_time(b) == without_time(c)
    assert "episode" in c and "episode" not in a
    assert simulate_json(runner, GAMBLE, "--seed", 5, "--render")["episode"] == c["episode"]
    assert without_time(simulate_json(runner, GAMBLE, "--seed", 6)) != without_time(a)


def test_output_writes_the_printed_json(runner: CliRunner, tmp_path: Path) -> None:
    out = tmp_path / "sim.json"
    result = run(runner, "simulate", GAMBLE, "--json", "--output", out)
    ok(result)
    assert out.read_text(encoding="utf-8") == result.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sim.json"], "temporary files left"
    quiet = run(runner, "simulate", GAMBLE, "--output", tmp_path / "again.json")
    ok(quiet)
    assert "discounted return" in quiet.stdout  # without --json the tables are printed
    assert json.loads((tmp_path / "again.json").read_text(encoding="utf-8"))["episodes"] == 1000


def test_the_result_object_is_frozen() -> None:
    sim = simulate(GAMBLE, episodes=10)
    with pytest.raises(dataclasses.FrozenInstanceError):
        sim.episodes = 3  # type: ignore[misc]
    assert json.loads(sim.to_json())["episodes"] == 10


# --- --render -----------------------------------------------------------------------------


def test_render_draws_the_grid_world_step_by_step(runner: CliRunner) -> None:
    result = run(runner, "simulate", FROZEN_LAKE, "--render", "--seed", 3)
    ok(result)
    out = result.stdout
    assert "[S]F F F" in out  # the start board, the agent in brackets on S
    for row in ("F H F H", "F F F H", "H F F G"):
        assert row in out
    assert "one episode from state 0" in out
    assert "exact V^π(x0)" in out


def test_render_episode_in_json_is_a_consistent_trajectory(runner: CliRunner) -> None:
    data = simulate_json(runner, FROZEN_LAKE, "--render", "--seed", 8, "--max-steps", 50)
    episode = data["episode"]
    steps = episode["steps"]
    assert steps and len(steps) <= 50
    assert steps[0]["state"] == episode["start"] == "0"
    for before, after in itertools.pairwise(steps):
        assert before["next_state"] == after["state"]
    assert episode["undiscounted_return"] == sum(s["reward"] for s in steps)
    discounted = sum(0.99**k * s["reward"] for k, s in enumerate(steps))
    assert episode["discounted_return"] == pytest.approx(discounted)
    ended_terminal = steps[-1]["next_state"] in {"5", "7", "11", "12", "15"}
    assert episode["end"] == ("terminal" if ended_terminal else "truncated")
    assert {s["action"] for s in steps} <= {"left", "down", "right", "up"}


def test_render_of_a_table_model_lists_the_steps(runner: CliRunner) -> None:
    result = run(runner, "simulate", GAMBLE, "--render", "--seed", 2)
    ok(result)
    for header in ("step", "state", "action", "reward", "next state"):
        assert header in result.stdout
    assert "one episode from state one" in result.stdout


def test_render_draws_at_most_200_steps_of_a_long_episode(runner: CliRunner) -> None:
    """The forest has no terminal state: the episode runs to --max-steps (all in the JSON)."""
    result = run(runner, "simulate", FOREST_CUT, "--render", "--episodes", 10, "--max-steps", 250)
    ok(result)
    out = " ".join(result.stdout.split())  # lines wrap at the terminal's width
    assert "250 steps" in out and "ended: truncated" in out
    assert "… 50 more steps not drawn" in out
    assert "truncated episodes are cut short" in out  # the bias warning
    data = simulate_json(runner, FOREST_CUT, "--render", "--episodes", 10, "--max-steps", 250)
    assert len(data["episode"]["steps"]) == 250 and data["episode"]["end"] == "truncated"


def test_render_draws_tictactoe_boards(runner: CliRunner, tmp_path: Path) -> None:
    pytest.importorskip("rlcli.render.board")  # the tictactoe kind and its boards
    spec = tmp_path / "ttt.yaml"
    spec.write_text("problem: {kind: tictactoe, opponent: random}\n", encoding="utf-8")
    result = run(runner, "simulate", spec, "--render", "--episodes", 200, "--seed", 4)
    ok(result)
    assert "[X]" in result.stdout  # the agent's move, highlighted on the board
    assert "1: r" in result.stdout  # step 1 names its cell, r<row>c<col>
    data = simulate_json(runner, spec, "--render", "--episodes", 200, "--seed", 4)
    assert set(data["terminal_frequencies"]) <= {"win", "loss", "draw"}
    assert sum(data["terminal_frequencies"].values()) == pytest.approx(1.0)
    assert data["episode"]["steps"][-1]["next_state"] in {"win", "loss", "draw"}


# --- bad input: exit 2, a clear message, no traceback, no output file ----------------------


def refused(runner: CliRunner, tmp_path: Path, *args: object) -> str:
    out = tmp_path / "never.json"
    result = run(runner, "simulate", *args, "--output", out)
    assert result.exit_code == 2, f"exit {result.exit_code}\n{result.stdout}\n{result.stderr}"
    assert result.stdout == ""
    assert not out.exists(), "output written for a refused run"
    return result.stderr


def test_missing_policy_file(runner: CliRunner, tmp_path: Path) -> None:
    err = refused(runner, tmp_path, FROZEN_LAKE, "--policy", tmp_path / "nosuch.json")
    assert f"--policy {tmp_path / 'nosuch.json'}: no such result file" in err, err


@pytest.mark.parametrize("content", ["not json at all", '{"values": [1, 2]}', "[1, 2, 3]",
                                     '{"states": "0", "policy": []}',
                                     '{"states": ["0"], "policy": [{"a": 1}]}',
                                     '{"states": ["one", "two", "three"], "policy": '
                                     '["bet", "bet", "bet"], "actions": ["stop", "bet"], '
                                     '"policy_probabilities": [7, 7, 7]}'])
def test_policy_file_that_is_not_a_result(runner: CliRunner, tmp_path: Path, content: str) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(content, encoding="utf-8")
    spec = GAMBLE if "one" in content else FROZEN_LAKE
    err = refused(runner, tmp_path, spec, "--policy", bad)
    assert "is not a result JSON written by rlcli solve" in err, err
    assert err.count("\n") == 1, err  # one line


@pytest.mark.parametrize("probabilities", ["[[-1, 1], [0.5, 0.5], [0.5, 0.5]]",
                                           "[[NaN, 1], [0.5, 0.5], [0.5, 0.5]]",
                                           "[[1], [0.5, 0.5], [0.5, 0.5]]"])
def test_result_probabilities_that_are_not_a_policy(runner: CliRunner, tmp_path: Path,
                                                    probabilities: str) -> None:
    """π = [−1, 1] sums to 1 but is not a distribution; NaN is not a number; a row with fewer
    entries than actions is not π(· | x): refused, not valued."""
    bad = tmp_path / "bad.json"
    bad.write_text('{"states": ["one", "two", "three"], "policy": ["bet", "bet", "bet"], '
                   f'"actions": ["stop", "bet"], "policy_probabilities": {probabilities}}}',
                   encoding="utf-8")
    err = refused(runner, tmp_path, GAMBLE, "--policy", bad)
    assert "is not a result JSON written by rlcli solve" in err, err
    assert err.count("\n") == 1, err


@pytest.mark.parametrize("content", ["/dev/zero", "deep"])
def test_policy_file_that_would_not_end(runner: CliRunner, tmp_path: Path, content: str) -> None:
    """/dev/zero (read until memory ran out) and a 100,000-deep JSON (RecursionError on the
    last-resort line): both a located, one-line refusal."""
    bad = tmp_path / "bad.json"
    if content == "/dev/zero":
        bad.symlink_to("/dev/zero")
    else:
        bad.write_text("[" * 100_000 + "]" * 100_000, encoding="utf-8")
    err = refused(runner, tmp_path, FROZEN_LAKE, "--policy", bad)
    assert "not a result JSON written by rlcli solve" in err, err
    assert err.count("\n") == 1, err


def test_policy_file_that_is_a_directory(runner: CliRunner, tmp_path: Path) -> None:
    err = refused(runner, tmp_path, FROZEN_LAKE, "--policy", tmp_path)
    assert "is not a result JSON written by rlcli solve: it is a directory" in err, err


def test_policy_file_for_other_states(runner: CliRunner, tmp_path: Path) -> None:
    big = tmp_path / "fl8.json"
    ok(run(runner, "solve", SPECS / "frozen_lake_8x8.yaml", "--quiet", "--output", big))
    err = refused(runner, tmp_path, FROZEN_LAKE, "--policy", big)
    assert "the result is for another problem: its states '16', '17'" in err, err
    assert "and 43 more are not states of this one (16 states)" in err, err
    assert err.count("\n") == 1, err


def test_policy_file_for_other_actions(runner: CliRunner, tmp_path: Path) -> None:
    """The forest's states are 0, 1, 2 — names Frozen Lake has too — but its actions are not."""
    forest = tmp_path / "forest.json"
    ok(run(runner, "solve", SPECS / "forest.yaml", "--quiet", "--output", forest))
    err = refused(runner, tmp_path, FROZEN_LAKE, "--policy", forest)
    assert "its actions 'wait'" in err and "'left', 'down', 'right', 'up'" in err, err


def test_policy_file_missing_states(runner: CliRunner, tmp_path: Path) -> None:
    partial = tmp_path / "partial.json"
    partial.write_text(json.dumps({"states": ["one", "two"], "actions": ["stop", "bet"],
                                   "policy": ["bet", "stop"]}), encoding="utf-8")
    err = refused(runner, tmp_path, GAMBLE, "--policy", partial)
    assert "no action for this problem's non-terminal states 'three'" in err, err


def test_policy_file_with_an_unavailable_action(runner: CliRunner, tmp_path: Path) -> None:
    bad = tmp_path / "stop_at_one.json"
    bad.write_text(json.dumps({"states": ["one", "two", "three"], "actions": ["stop", "bet"],
                               "policy": ["stop", "stop", "stop"]}), encoding="utf-8")
    err = refused(runner, tmp_path, GAMBLE, "--policy", bad)
    assert "action 'stop' is not available in state 'one'" in err, err


def test_policy_file_with_a_time_varying_policy(runner: CliRunner, tmp_path: Path) -> None:
    staged = tmp_path / "staged.json"
    ok(run(runner, "solve", INVENTORY, "--quiet", "--output", staged))
    err = refused(runner, tmp_path, INVENTORY, "--policy", staged)
    assert "time-varying (finite-horizon) policy" in err, err


def test_time_varying_policy_with_n_not_the_number_of_states(
    runner: CliRunner, tmp_path: Path
) -> None:
    """N = 5 stages for 3 states: the result's policy has 5 rows, so a length check used to call
    it 'not a result JSON written by rlcli solve' before the time-varying check could speak."""
    staged = tmp_path / "staged5.json"
    ok(run(runner, "solve", INVENTORY, "--set", "problem.horizon=5", "--quiet", "--output", staged))
    err = refused(runner, tmp_path, INVENTORY, "--set", "problem.horizon=5", "--policy", staged)
    assert f"--policy {staged}: " in err, err
    assert "time-varying (finite-horizon) policy" in err, err
    assert "not a result JSON" not in err, err


@pytest.mark.parametrize("command", ["simulate", "solve"])
def test_time_varying_result_as_the_spec_policy(
    runner: CliRunner, tmp_path: Path, command: str
) -> None:
    """The same for ``policy: {kind: result}`` in a spec, located at policy.path."""
    staged = tmp_path / "staged5.json"
    ok(run(runner, "solve", INVENTORY, "--set", "problem.horizon=5", "--quiet", "--output", staged))
    spec = tmp_path / "inventory_policy.yaml"
    spec.write_text(
        INVENTORY.read_text(encoding="utf-8").replace("horizon: 3", "horizon: 5")
        + "policy: {kind: result, path: staged5.json}\n"
        + "solver: {algorithm: policy_evaluation}\n",
        encoding="utf-8",
    )
    result = run(runner, command, spec)
    assert result.exit_code == 2, result.output
    assert "policy.path: the result holds a time-varying (finite-horizon) policy" in result.stderr
    assert "not a result JSON" not in result.stderr, result.stderr


@pytest.mark.parametrize(("option", "words"), [("--episodes", "number of episodes"),
                                               ("--max-steps", "time limit")])
def test_counts_below_one(runner: CliRunner, tmp_path: Path, option: str, words: str) -> None:
    err = refused(runner, tmp_path, GAMBLE, option, 0)
    assert f"{option} 0: the {words} must be at least 1" in err, err


def test_discount_1_with_a_policy_that_never_terminates(runner: CliRunner, tmp_path: Path) -> None:
    """γ = 1 and no terminal state: the returns grow without bound, so the run is refused with
    the check policy evaluation uses (here for the default, uniform, policy)."""
    spec = tmp_path / "loop.yaml"
    spec.write_text(
        "problem:\n"
        "  kind: tabular\n"
        "  states: [a, b]\n"
        "  actions: [go]\n"
        "  discount: 1.0\n"
        "  horizon: infinite\n"
        "  transitions: {a: {go: {b: 1}}, b: {go: {a: 1}}}\n"
        "  rewards: {a: {go: 1}}\n"
        "solver: {algorithm: value_iteration, max_iterations: 10}\n",
        encoding="utf-8",
    )
    err = refused(runner, tmp_path, spec)
    assert "policy: discount 1 with an infinite horizon needs the policy to reach a terminal" in err
    assert str(spec) in err, err  # located in the spec (it has no policy: the default one)


def test_discount_1_error_points_at_the_policy_file(runner: CliRunner, tmp_path: Path) -> None:
    """Frozen Lake with γ = 1 and a policy that walks into the left wall from the start."""
    walls = tmp_path / "left.json"
    walls.write_text(json.dumps({"states": [str(i) for i in range(16)],
                                 "actions": ["left", "down", "right", "up"],
                                 "policy": [None if i in (5, 7, 11, 12, 15) else "left"
                                            for i in range(16)]}), encoding="utf-8")
    ok(run(runner, "simulate", FROZEN_LAKE, "--policy", walls, "--episodes", 5))  # γ = 0.99: fine
    spec = tmp_path / "deterministic.yaml"
    spec.write_text("problem: {kind: gridworld, preset: frozen_lake_4x4, success_rate: 1.0, "
                    "discount: 1.0}\n", encoding="utf-8")
    err = refused(runner, tmp_path, spec, "--policy", walls)
    assert err.startswith(f"--policy {walls}: policy: discount 1"), err


def test_lqr_without_a_policy_asks_for_one(runner: CliRunner, tmp_path: Path) -> None:
    spec = tmp_path / "lqr.yaml"
    spec.write_text("problem: {kind: lqr, A: [[1.0]], B: [[1.0]], Q: [[1.0]], R: [[1.0]], "
                    "x0: [1.0], horizon: 5}\n", encoding="utf-8")
    err = refused(runner, tmp_path, spec)
    assert "simulating an lqr problem needs a linear policy" in err, err
    err = refused(runner, tmp_path, spec, "--render", "--set", "policy={kind: linear, K: [[0.5]]}")
    assert "--render draws episodes of finite MDPs" in err, err


LQ_STOCHASTIC = {"problem": {"kind": "lqr", "A": [[1.0, 0.1], [0.0, 1.0]], "B": [[0.005], [0.1]],
                             "Q": [[1.0, 0.0], [0.0, 1.0]], "R": [[0.1]], "x0": [1.0, 0.0],
                             "W": [[0.0001, 0.0], [0.0, 0.01]], "horizon": "infinite"},
                 "policy": {"kind": "linear", "K": [[1.0, 2.0]]}}


def test_lqr_simulation_agrees_with_the_exact_cost() -> None:
    """The exact expected cost of 200 stages of u = −Kx with W ≠ 0 is the moment recursion
    (rlcli.solvers.evaluation.linear_policy_cost); over the stages the cost of the deterministic
    part from x0 must also equal ½x0ᵀP_0x0 of the Lyapunov recursion (3.80) run for 200 stages,
    an independent computation, plus the noise term."""
    from rlcli.api import build_model, load
    from rlcli.solvers import lq_kernels as lq

    sims = [api.simulate(LQ_STOCHASTIC, episodes=4000, max_steps=200, seed=s).to_dict()
            for s in range(5)]
    exact = sims[0]["exact_cost"]
    covered = [lo <= exact <= hi for lo, hi in (d["cost_ci95"] for d in sims)]
    assert sum(covered) >= 4  # 95% intervals: all five cover with probability 0.98
    model = build_model(load({**LQ_STOCHASTIC, "problem": {**LQ_STOCHASTIC["problem"],
                                                           "W": [[0.0, 0.0], [0.0, 0.0]],
                                                           "horizon": 200}}))
    P = lq.evaluation_recursion(model, np.array([[1.0, 2.0]]))
    noiseless = api.simulate({**LQ_STOCHASTIC, "problem": {**LQ_STOCHASTIC["problem"],
                                                           "W": [[0.0, 0.0], [0.0, 0.0]]}},
                             episodes=1, max_steps=200).to_dict()
    # 200 stages of a finite horizon add ½x_200ᵀQ_N x_200 with Q_N = 0 by default
    assert noiseless["exact_cost"] == pytest.approx(0.5 * float(model.x0 @ P[0] @ model.x0),
                                                    rel=1e-12)
    assert noiseless["mean_cost"] == pytest.approx(noiseless["exact_cost"], rel=1e-12)


def test_a_learned_gaussian_policy_simulates_with_its_noise(tmp_path: Path) -> None:
    learned = rlcli.solve({"problem": LQ_STOCHASTIC["problem"], "seed": 2,
                           "solver": {"algorithm": "reinforce", "episodes": 128, "batch": 32,
                                      "max_steps": 50}})
    path = learned.write(tmp_path / "pg.json")
    sim = api.simulate({"problem": LQ_STOCHASTIC["problem"]}, policy=path, episodes=2000,
                       max_steps=50).to_dict()
    assert sim["policy_source"] == f"file:{path}" and sim["gain"] == learned.to_dict()["gain"]
    assert sim["std"] == learned.to_dict()["std"] and min(sim["std"]) > 0
    # the same 50 stages are the learner's objective: J_T = −(expected cost), exactly
    from rlcli.solvers.gradient.exact import gaussian_objective
    from rlcli.solvers.gradient.policies import LinearGaussian

    model = api.build_model(api.load({"problem": LQ_STOCHASTIC["problem"]}))
    theta = np.concatenate([np.ravel(sim["gain"]), np.log(sim["std"])])
    J = gaussian_objective(model, LinearGaussian(2, 1, np.array(sim["std"]), True), theta, 50)
    assert sim["exact_cost"] == pytest.approx(-J.objective, rel=1e-12)
    lo, hi = sim["cost_ci95"]
    assert lo - 0.05 * abs(hi - lo) <= sim["exact_cost"] <= hi + 0.05 * abs(hi - lo)


def test_invalid_spec_is_reported_located(runner: CliRunner, tmp_path: Path) -> None:
    spec = tmp_path / "bad.yaml"
    spec.write_text("problem: {kind: gridworld, preset: frozen_lake_4x4, discount: 1.5}\n",
                    encoding="utf-8")
    err = refused(runner, tmp_path, spec)
    assert f"{spec}:1:" in err and "problem.discount" in err, err


def test_too_many_episodes_for_memory_is_a_message(runner: CliRunner) -> None:
    """Found while probing the fuzzer's huge numbers: --episodes 10^12 was numpy's MemoryError
    (and 2^64 a ValueError) through the last-resort handler; now the memory check refuses it."""
    for episodes in (10**12, 2**64):
        result = run(runner, "simulate", FROZEN_LAKE, "--episodes", episodes)
        assert result.exit_code == 1, result.output
        assert f"simulating {episodes} episodes" in result.stderr and "memory" in result.stderr
        assert "error:" not in result.stderr, result.stderr
