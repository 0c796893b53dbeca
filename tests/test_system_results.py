"""Results of continuous systems: the two references rlcli computes (``local_lqr`` and a
``discretize:`` section) under stable JSON keys, their policies run again by ``rlcli simulate
--policy``, and the measures a comparison or an ``expect:`` gate reads from them."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import rlcli
from rlcli.api import simulate
from rlcli.cli import app
from rlcli.scores import measures_of

runner = CliRunner()
NEAR_UPRIGHT = {"kind": "uniform", "low": [-0.1, -0.1], "high": [0.1, 0.1]}


def spec(**extra: Any) -> dict[str, Any]:
    return {"name": "p", "seed": 5, "problem": {"kind": "pendulum", "initial": NEAR_UPRIGHT},
            **extra}


def discretized(points: int = 51) -> dict[str, Any]:
    return spec(discretize={"states": {"theta": points, "theta_dot": points},
                            "inputs": {"torque": 9}, "episodes": 40})


EVALUATION = ["episodes", "mean_return", "return_ci95", "mean_undiscounted_return",
              "undiscounted_return_ci95", "mean_length", "terminated_fraction",
              "success_fraction"]


@pytest.mark.parametrize("make", [spec, discretized], ids=["local_lqr", "discretized"])
def test_a_results_policy_runs_again_in_simulate_exactly(make: Any, tmp_path: Path) -> None:
    """The result's `evaluation` and `rlcli simulate --policy RESULT` with the same seed and
    episodes are the same episodes: the same stream, the same controller."""
    result = rlcli.solve(make())
    data = json.loads(result.to_json())
    evaluation = data["evaluation"]
    assert list(evaluation)[:len(EVALUATION)] == EVALUATION
    path = result.write(tmp_path / "result.json")
    again = simulate(spec(), policy=path, episodes=evaluation["episodes"]).to_dict()
    for key in EVALUATION:
        assert again[key] == evaluation[key], key
    measures = measures_of(data)
    assert measures["success_fraction"] == evaluation["success_fraction"] == 1.0
    assert measures["evaluation_return"] == evaluation["mean_return"]


def test_a_discretized_result_carries_its_grid_and_its_own_value() -> None:
    data = json.loads(rlcli.solve(discretized()).to_json())
    grid = data["discretization"]
    assert grid["states"]["theta"] == {"low": pytest.approx(-3.141592653589793),
                                       "high": pytest.approx(3.141592653589793),
                                       "points": 51, "periodic": True}
    assert grid["grid_states"] == 51 * 51 and len(data["states"]) == 51 * 51 + 1
    assert grid["inputs"]["values"][0] == [-2.0] and len(data["actions"]) == 9
    # Near upright the discretization's V* and the simulated return agree to a few per cent.
    assert data["evaluation"]["mean_return"] == pytest.approx(grid["optimal_value"], abs=0.5)
    assert data["converged"] is True


def test_expect_gates_a_systems_success(tmp_path: Path) -> None:
    import yaml

    path = tmp_path / "gate.yaml"
    hanging = {"kind": "fixed", "state": [3.141592653589793, 0.0]}
    path.write_text(yaml.safe_dump({"name": "gate", "problem": {"kind": "pendulum",
                                                                "initial": hanging},
                                    "solver": {"algorithm": "local_lqr", "episodes": 5},
                                    "expect": {"success_fraction": {"at_least": 0.5}}}))
    done = runner.invoke(app, ["solve", str(path), "--quiet"])
    assert done.exit_code == 4, done.stderr  # LQR cannot swing the pendulum up
    assert "success_fraction" in done.stderr


def test_validate_summarizes_a_continuous_spec(tmp_path: Path) -> None:
    import yaml

    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(discretized()))
    done = runner.invoke(app, ["validate", str(path)])
    assert done.exit_code == 0, done.stderr
    assert "pendulum" in done.stdout and "2602 states" in done.stdout


def write(tmp_path: Path, data: dict[str, Any], name: str = "spec.yaml") -> Path:
    import yaml

    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_result_of_another_system_is_refused_by_name(tmp_path: Path) -> None:
    result = rlcli.solve(spec()).write(tmp_path / "pendulum.json")
    cartpole = write(tmp_path, {"problem": {"kind": "cartpole"}})
    done = runner.invoke(app, ["simulate", str(cartpole), "--policy", str(result)])
    assert done.exit_code == 2 and "Traceback" not in done.stderr
    assert "--policy" in done.stderr and "not this system's" in done.stderr


@pytest.mark.parametrize("kind", ["cartpole", "rotary_pendulum", "furuta"])
def test_kinds_whose_reward_gives_no_weights_design_with_their_own(kind: str) -> None:
    """|θ| (rotary pendulum, furuta) has a kink at upright, cart-pole's reward is constant: the
    kind's documented design weights stand in for the cost's expansion, and they hold."""
    data = json.loads(rlcli.solve({"problem": {"kind": kind}}).to_json())
    assert data["linearization"]["weights"] == "system"
    start = {"rotary_pendulum": "balance", "furuta": "balance"}
    if kind in start:
        data = json.loads(rlcli.solve({"problem": {"kind": kind, "task": start[kind]}}).to_json())
    assert data["evaluation"]["success_fraction"] == 1.0


def test_an_unbounded_input_needs_a_range_to_be_discretized(tmp_path: Path) -> None:
    system = {"kind": "dynamics", "states": {"x": {"low": -1, "high": 1}}, "inputs": ["u"],
              "x_next": {"x": "x + 0.1*u"}, "reward": "-x**2", "dt": 0.1, "max_steps": 10,
              "initial": {"kind": "fixed", "state": [0.5]}}
    path = write(tmp_path, {"problem": system,
                            "discretize": {"states": {"x": 11}, "inputs": {"u": 3}}})
    done = runner.invoke(app, ["validate", str(path)])
    assert done.exit_code == 2 and "discretize.inputs.u: " in done.stderr
    assert "unbounded" in done.stderr and "spec.yaml:" in done.stderr


def test_a_discretized_spec_keeps_its_systems_policy_for_simulate(tmp_path: Path) -> None:
    data = {**discretized(21), "policy": {"kind": "zero"}}
    path = write(tmp_path, data)
    assert runner.invoke(app, ["validate", str(path)]).exit_code == 0
    assert simulate(path, episodes=3).to_dict()["policy_source"] == "spec:zero"


def test_lqr_problems_refuse_a_reference_point(tmp_path: Path) -> None:
    path = write(tmp_path, {"problem": {"kind": "lqr", "A": [[1.0]], "B": [[1.0]], "Q": [[1.0]],
                                        "R": [[1.0]], "x0": [1.0]},
                            "policy": {"kind": "linear", "K": [[0.5]], "x_ref": [1.0]},
                            "solver": {"algorithm": "policy_evaluation"}})
    done = runner.invoke(app, ["validate", str(path)])
    assert done.exit_code == 2 and "policy.x_ref" in done.stderr


def test_linearize_locates_errors_of_the_spec(tmp_path: Path) -> None:
    path = write(tmp_path, {"problem": {"kind": "pendulum",
                                        "initial": {"kind": "fixed", "state": [0.0]}}})
    done = runner.invoke(app, ["linearize", str(path)])
    assert done.exit_code == 2 and "spec.yaml:" in done.stderr
    assert "problem.initial.state" in done.stderr


def test_compare_puts_the_two_references_side_by_side(tmp_path: Path) -> None:
    lqr = write(tmp_path, spec(), "lqr.yaml")
    grid = write(tmp_path, discretized(31), "grid.yaml")
    out = tmp_path / "comparison.json"
    done = runner.invoke(app, ["compare", str(lqr), str(grid), "--seeds", "2", "--jobs", "1",
                               "--metrics", "evaluation_return,success_fraction", "--quiet",
                               "--output", str(out)])
    assert done.exit_code == 0, done.stderr
    data = json.loads(out.read_text())
    assert len({r["problem"] for r in data["runs"]}) == 1  # one problem: the same pendulum
    for run in data["results"]:
        assert {"evaluation_return", "success_fraction"} <= set(run["measures"])


def network_result(head: str, outputs: int, periodic: list[bool], states: list[str],
                   inputs: list[str], actions: list[list[float]] | None = None) -> dict[str, Any]:
    """A result holding a (random) trained network, as the deep learners write it."""
    import numpy as np

    from rlcli.networks import NetworkPolicy, feature_count, init_mlp

    layers = init_mlp(np.random.default_rng(0), [feature_count(periodic), 8, outputs], 1.0)
    policy = NetworkPolicy(head, layers, "tanh", tuple(periodic), np.full(len(inputs), -2.0),
                           np.full(len(inputs), 2.0),
                           None if actions is None else np.asarray(actions, float))
    return {"states": states, "inputs": inputs, "network": policy.to_json()}


PENDULUM = ("pendulum", lambda: network_result("mean", 1, [True, False], ["theta", "theta_dot"],
                                               ["torque"]))
CARTPOLE = ("cartpole", lambda: network_result("logits", 2, [False] * 4,
                                               ["x", "x_dot", "theta", "theta_dot"], ["force"],
                                               [[-10.0], [10.0]]))


def _last_layer(data: dict[str, Any], outputs: int) -> None:
    last = data["network"]["layers"][-1]
    last["weight"] = [row[:1] * outputs for row in last["weight"]]
    last["bias"] = last["bias"][:1] * outputs


@pytest.mark.parametrize("system, damage, message", [
    (PENDULUM, lambda d: d["network"]["layers"][0]["weight"][0].__setitem__(0, float("inf")),
     "a weight is not an array of finite numbers"),  # 1e400 in the file: JSON has no NaN
    (PENDULUM, lambda d: _last_layer(d, 3), "one output per input"),
    (PENDULUM, lambda d: _last_layer(d, 0), "with at least one output"),
    (PENDULUM, lambda d: d["network"].update(input_low=[1, 2, 3]), "bounds of one input box"),
    (PENDULUM, lambda d: d.update(states=5), "its states are not this system's"),
    (PENDULUM, lambda d: d["network"].update(head="\x1b[31mFAKE"), "network.head is not one of"),
    (PENDULUM, lambda d: d["network"].update(input_high=["\x1b[2Jsecret"]),
     "network.input_high is not an array of numbers"),
    (CARTPOLE, lambda d: d["network"].update(head="mean"), "one output per input"),
    (CARTPOLE, lambda d: (d["network"].update(head="tanh"), _last_layer(d, 1)),
     "this system's actions are discrete"),
    (CARTPOLE, lambda d: d["network"].update(actions=[[-10.0, 1.0], [10.0, 1.0]]),
     "each action is one value per input"),
    (CARTPOLE, lambda d: d["network"].update(input_low=[1, 2, 3]), "bounds of one input box"),
], ids=["infinite-weight", "3-outputs-on-1-input", "0-outputs", "3-entry-input_low", "states-5",
        "escape-in-head", "escape-in-bound", "mean-on-discrete", "tanh-on-discrete",
        "2-value-actions-on-1-input", "cartpole-3-entry-input_low"])
def test_a_broken_or_misfit_network_result_is_refused_without_echoing_it(
        system: Any, damage: Any, message: str, tmp_path: Path) -> None:
    """Each of these was exit 0 or the last-resort error line (issue 19 §1); now a located
    exit 2 at --policy that names what does not fit and never echoes the file's values."""
    kind, make = system
    data = make()
    damage(data)
    result = tmp_path / "result.json"
    result.write_text(json.dumps(data).replace("Infinity", "1e400"))  # a float that overflows
    done = runner.invoke(app, ["simulate", str(write(tmp_path, {"problem": {"kind": kind}})),
                               "--policy", str(result), "--episodes", "2"])
    assert done.exit_code == 2, done.output
    assert f"--policy {result}: cannot run this result's policy here" in done.stderr
    assert message in done.stderr
    assert "\x1b" not in done.stderr and "secret" not in done.stderr and "error:" not in done.stderr


@pytest.mark.parametrize("system", [PENDULUM, CARTPOLE], ids=["pendulum", "cartpole"])
def test_an_intact_network_result_runs(system: Any, tmp_path: Path) -> None:
    """The control of the test above: the undamaged results run."""
    kind, make = system
    result = tmp_path / "result.json"
    result.write_text(json.dumps(make()))
    done = runner.invoke(app, ["simulate", str(write(tmp_path, {"problem": {"kind": kind}})),
                               "--policy", str(result), "--episodes", "2", "--json"])
    assert done.exit_code == 0, done.output


def test_a_discretized_result_whose_q_values_are_not_numbers_is_refused(tmp_path: Path) -> None:
    """All-null Q-values (issue 19 §1: accepted before, and NaN wins numpy's argmax)."""
    data = json.loads(rlcli.solve(discretized(11)).to_json())
    data["q_values"] = [[None] * len(row) for row in data["q_values"]]
    result = tmp_path / "result.json"
    result.write_text(json.dumps(data))
    done = runner.invoke(app, ["simulate", str(write(tmp_path, spec())), "--policy",
                               str(result)])
    assert done.exit_code == 2 and "not finite numbers at every grid point" in done.stderr


def test_a_linearization_that_is_not_a_mapping_is_refused_or_ignored(tmp_path: Path) -> None:
    """`"linearization": "abc"` was an AttributeError on the last-resort line (issue 19 §1)."""
    data = json.loads(rlcli.solve(spec()).to_json())
    for broken, code in (("abc", 0), ({"at": "abc"}, 2)):
        data["linearization"] = broken
        data.pop("operating_point", None)
        result = tmp_path / "result.json"
        result.write_text(json.dumps(data))
        done = runner.invoke(app, ["simulate", str(write(tmp_path, spec())), "--policy",
                                   str(result), "--episodes", "2", "--json"])
        assert done.exit_code == code, done.output
        assert "error:" not in done.stderr


def test_a_result_with_nan_infinity_or_a_400_digit_number_is_not_json(tmp_path: Path) -> None:
    """rlcli writes strict JSON; Python's parser would take NaN and Infinity, and a 400-digit
    integer that overflows where it is read as a float (an OverflowError on the last-resort
    line): each is refused as not JSON, at exit 2."""
    for text in ('{"gain": [[NaN, 1]]}', '{"gain": [[Infinity, 1]]}', '{"gain": [[' + "9" * 400
                                                                          + ', 1]]}'):
        result = tmp_path / "result.json"
        result.write_text(text)
        done = runner.invoke(app, ["simulate", str(write(tmp_path, {"problem": {"kind":
                                                                                "pendulum"}})),
                                   "--policy", str(result), "--episodes", "2"])
        assert done.exit_code == 2 and "is not JSON" in done.stderr, done.output
