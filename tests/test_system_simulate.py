"""``rlcli simulate`` on continuous systems: controllers from the spec's policy or a result file,
the report's keys, located errors, and the terminal pictures.

The LQR gain of Gymnasium's Pendulum-v1 about upright is the one of ``specs/lqr_pendulum.yaml``
(the Riccati solution for its Jacobians and Gymnasium's own cost weights); from within 0.2 rad
of upright its torque stays inside the 2 N·m limit, so it must hold every episode, and from
hanging down (θ = π, where the torque limit is 1/7.5 of what lifting needs) it must not.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

import rlcli
from rlcli.cli import app
from rlcli.errors import SpecError

runner = CliRunner()


def riccati_gain() -> list[list[float]]:
    result = rlcli.solve(Path(__file__).parents[1] / "specs" / "lqr_pendulum.yaml")
    return np.asarray(result.solution.policy).tolist()


def pendulum(**problem: Any) -> dict[str, Any]:
    return {"name": "pendulum", "problem": {"kind": "pendulum", **problem}}


BALANCE = {"kind": "uniform", "low": [-0.2, -0.2], "high": [0.2, 0.2]}


def test_the_lqr_gain_balances_the_pendulum_from_near_upright() -> None:
    spec = {**pendulum(initial=BALANCE), "policy": {"kind": "linear", "K": riccati_gain()}}
    sim = rlcli.api.simulate(spec, episodes=50)
    data = sim.to_dict()
    assert data["success_fraction"] == 1.0
    assert data["mean_length"] == 200  # Gymnasium's time limit; the pendulum never terminates
    assert data["terminated_fraction"] == 0.0 and data["truncated_fraction"] == 1.0
    assert data["return_ci95"][0] <= data["mean_return"] <= data["return_ci95"][1]
    first = data["first_episode"]
    assert first["states"] == ["theta", "theta_dot"] and first["inputs"] == ["torque"]
    states = np.asarray(first["trajectory"]["states"])
    assert states.shape == (201, 2) and abs(states[-1, 0]) < 1e-3


def test_the_same_gain_cannot_lift_the_hanging_pendulum() -> None:
    hanging = {"kind": "fixed", "state": [np.pi, 0.0]}
    spec = {**pendulum(initial=hanging), "policy": {"kind": "linear", "K": riccati_gain()}}
    assert rlcli.api.simulate(spec, episodes=5).to_dict()["success_fraction"] == 0.0


def test_a_gain_acts_on_the_wrapped_angle() -> None:
    """θ = 2π is upright: u = −K(x − x_ref) with the angle of x − x_ref wrapped."""
    near = {"kind": "uniform", "low": [2 * np.pi - 0.1, 0.0], "high": [2 * np.pi + 0.1, 0.0]}
    spec = {**pendulum(initial=near), "policy": {"kind": "linear", "K": riccati_gain()}}
    assert rlcli.api.simulate(spec, episodes=10).to_dict()["success_fraction"] == 1.0


def test_zero_and_bang_bang_policies() -> None:
    down = {"kind": "fixed", "state": [np.pi, 0.0]}
    zero = rlcli.api.simulate({**pendulum(initial=down), "policy": {"kind": "zero"}}, episodes=3)
    # At rest hanging down with no torque: the cost is π² per step, exactly, for 200 steps.
    assert zero.to_dict()["mean_undiscounted_return"] == pytest.approx(-200 * np.pi**2)
    bang = rlcli.api.simulate({**pendulum(initial=down),
                               "policy": {"kind": "bang_bang", "K": [[0.0, -1.0]]}},
                              episodes=3)
    inputs = np.asarray(bang.to_dict()["first_episode"]["trajectory"]["inputs"])
    assert set(np.unique(inputs)) <= {-2.0, 2.0}  # always at a torque limit


def test_simulation_is_reproducible_from_the_seed() -> None:
    spec = {**pendulum(), "policy": {"kind": "linear", "K": [[5.0, 1.0]]}}
    a = rlcli.api.simulate(spec, episodes=20, seed=3).to_dict()
    b = rlcli.api.simulate(spec, episodes=20, seed=3).to_dict()
    c = rlcli.api.simulate(spec, episodes=20, seed=4).to_dict()
    a.pop("wall_time_s"), b.pop("wall_time_s"), c.pop("wall_time_s")
    assert a == b and a != c


@pytest.mark.parametrize(("policy", "path", "message"), [
    ({"kind": "linear", "K": [[1.0, 2.0, 3.0]]}, "policy.K", "1×2 matrix"),
    ({"kind": "linear", "K": [[1.0, 2.0]], "x_ref": [0.0]}, "policy.x_ref",
     "needs 2 numbers, one per state (theta, theta_dot); got 1"),
    ({"kind": "bang_bang", "K": [[1.0]]}, "policy.K", "1×2 matrix"),
    ({"kind": "uniform"}, "policy.kind", "continuous system takes"),
])
def test_bad_policies_are_located(tmp_path: Path, policy: dict[str, Any], path: str,
                                  message: str) -> None:
    import yaml

    spec = tmp_path / "bad.yaml"
    spec.write_text(yaml.safe_dump({**pendulum(), "policy": policy}))
    result = runner.invoke(app, ["simulate", str(spec)])
    assert result.exit_code == 2
    assert "bad.yaml:" in result.stderr and f"{path}: " in result.stderr
    assert message in result.stderr and "Traceback" not in result.stderr


def test_no_policy_is_an_error_naming_both_ways_to_give_one() -> None:
    with pytest.raises(SpecError, match=r"--policy RESULT\.json"):
        rlcli.api.simulate(pendulum())


def test_the_command_draws_charts_and_frames(tmp_path: Path) -> None:
    import yaml

    spec = tmp_path / "p.yaml"
    spec.write_text(yaml.safe_dump({**pendulum(initial=BALANCE),
                                    "policy": {"kind": "linear", "K": riccati_gain()}}))
    out = tmp_path / "sim.json"
    result = runner.invoke(app, ["simulate", str(spec), "--episodes", "10", "--render",
                                 "--output", str(out)])
    assert result.exit_code == 0, result.stderr
    assert "first episode" in result.stdout and "t = 0s" in result.stdout
    assert "did the task" in result.stdout and "●" in result.stdout
    data = json.loads(out.read_text())
    assert data["episodes"] == 10 and data["problem"] == "pendulum"


def test_simulate_refuses_the_solver_section_validate_refuses(tmp_path: Path) -> None:
    """acrobot.yaml with `algorithm: td3` (a box learner on discrete actions): validate
    refused it while simulate ran it; both refuse it now, at the same place."""
    spec = tmp_path / "acrobot.yaml"
    shipped = Path(__file__).resolve().parents[1] / "specs" / "acrobot.yaml"
    spec.write_text(shipped.read_text(encoding="utf-8")
                    + "solver:\n  algorithm: td3\n", encoding="utf-8")
    outputs = [runner.invoke(app, [command, str(spec), *extra])
               for command, extra in (("validate", []), ("simulate", ["--episodes", "2"]))]
    assert [o.exit_code for o in outputs] == [2, 2], [o.output for o in outputs]
    assert outputs[0].stderr == outputs[1].stderr
    assert "td3 acts on an input box" in outputs[1].stderr


def test_a_success_expression_with_an_invalid_value_warns_nothing(tmp_path: Path) -> None:
    """`success: "sqrt(theta - 100) < 1"` takes the square root of a negative number: NaN, so
    not a success — and no numpy RuntimeWarning on stderr, which is rlcli's own channel."""
    shipped = Path(__file__).resolve().parents[1] / "specs" / "dynamics_damped_pendulum.yaml"
    text = shipped.read_text(encoding="utf-8")
    assert 'success: "abs(theta) < 0.1 and abs(omega) < 0.5"' in text
    spec = tmp_path / "spec.yaml"
    spec.write_text(text.replace('success: "abs(theta) < 0.1 and abs(omega) < 0.5"',
                                 'success: "sqrt(theta - 100) < 1"'), encoding="utf-8")
    done = runner.invoke(app, ["simulate", str(spec), "--set", "policy={kind: zero}", "--json",
                               "--episodes", "5"])
    assert done.exit_code == 0, done.output
    assert "Warning" not in done.stderr, done.stderr
    assert json.loads(done.stdout)["success_fraction"] == 0.0
