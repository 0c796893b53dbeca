"""lqr through the command line: every shipped ``specs/lqr_*.yaml`` solved in a real subprocess
with the contract's JSON keys (§4), human output, ``--output``, determinism, ``validate``, and the
pendulum example checked against Gymnasium's Pendulum-v1 step function."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from rlcli.cli import app

ROOT = Path(__file__).resolve().parent.parent
LQR_SPECS = sorted((ROOT / "specs").glob("lqr_*.yaml"))
ENV = {**{k: v for k, v in os.environ.items() if k != "RLCLI_DEBUG"}, "COLUMNS": "100"}


def rlcli(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "rlcli.cli", *map(str, args)], cwd=cwd, env=ENV,
                          capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def results() -> dict[str, dict]:
    """``rlcli solve SPEC --json`` of every shipped lqr spec, each in its own process."""
    out = {}
    for path in LQR_SPECS:
        run = rlcli("solve", path.relative_to(ROOT), "--json")
        assert run.returncode == 0, f"{path.name}: exit {run.returncode}\n{run.stderr}"
        assert "Traceback" not in run.stderr
        out[path.stem] = json.loads(run.stdout)
    return out


def test_the_examples_exist() -> None:
    names = {p.stem for p in LQR_SPECS}
    assert {"lqr_double_integrator", "lqr_infinite_horizon", "lqr_stochastic", "lqr_pendulum",
            "lqr_discounted", "lqr_policy_evaluation"} <= names


@pytest.mark.parametrize("path", LQR_SPECS, ids=[p.stem for p in LQR_SPECS])
def test_shipped_spec_has_the_contract_keys(path: Path, results: dict[str, dict]) -> None:
    d = results[path.stem]
    n, m = d["state_dimension"], d["input_dimension"]
    assert d["problem"] == "lqr" and d["converged"] is True
    finite = d["horizon"] != "infinite"
    gain_key = "gains" if finite and "gains" in d else "gain"
    assert gain_key in d and "closed_loop_eigenvalues" in d and "expected_cost" in d
    value_key = "value_matrix" if d["solver"] == "policy_evaluation" else "riccati"
    assert value_key in d
    assert set(d["trajectory"]) == {"states", "inputs"}
    X, U = np.array(d["trajectory"]["states"]), np.array(d["trajectory"]["inputs"])
    assert X.shape[1] == n and U.shape[1] == m and len(X) == len(U) + 1
    if finite:
        N = d["horizon"]
        assert np.shape(d["gains"]) == (N, m, n) and np.shape(d[value_key]) == (N + 1, n, n)
        assert len(U) == N
    else:
        assert np.shape(d["gain"]) == (m, n) and np.shape(d[value_key]) == (n, n)
    pairs = d["closed_loop_eigenvalues"]
    assert len(pairs) == n and all(len(p) == 2 for p in pairs)
    assert math.isfinite(d["expected_cost"]) and d["expected_cost"] >= 0
    assert d["cost_criterion"] in {"total", "discounted_total", "average_per_stage"}
    if d["solver"] == "policy_evaluation":
        assert d["cost_gap"] >= 0 and "optimal_expected_cost" in d


@pytest.mark.parametrize("path", LQR_SPECS, ids=[p.stem for p in LQR_SPECS])
def test_shipped_spec_renders(path: Path) -> None:
    run = rlcli("solve", path.relative_to(ROOT))
    assert run.returncode == 0, run.stderr
    assert "gain" in run.stdout and "forward pass" in run.stdout
    assert "Traceback" not in run.stdout + run.stderr


def test_finite_horizon_rendering_shows_the_gain_sequence_and_its_convergence() -> None:
    run = rlcli("solve", "specs/lqr_double_integrator.yaml")
    assert run.returncode == 0, run.stderr
    assert "gains K_k by stage" in run.stdout
    assert "convergence of K_k to the stationary gain" in run.stdout
    assert "stationary gain K" in run.stdout


def test_output_npz_and_json(tmp_path: Path) -> None:
    npz, js = tmp_path / "r.npz", tmp_path / "r.json"
    for out in (npz, js):
        assert rlcli("solve", "specs/lqr_double_integrator.yaml", "--quiet", "--output", out
                     ).returncode == 0
    data = json.loads(js.read_text(encoding="utf-8"))
    with np.load(npz) as z:  # allow_pickle=False: plain arrays
        assert np.array_equal(z["gains"], np.array(data["gains"]))
        assert np.array_equal(z["riccati"], np.array(data["riccati"]))
        assert np.array_equal(z["trajectory_states"], np.array(data["trajectory"]["states"]))
        meta = json.loads(str(z["meta"]))
    assert meta["expected_cost"] == data["expected_cost"] and "gains" not in meta
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json", "r.npz"]


def test_same_spec_same_json_across_processes() -> None:
    def stable(text: str) -> dict:
        d = json.loads(text)
        d.pop("wall_time_s")
        return d

    for spec in ("specs/lqr_stochastic.yaml", "specs/lqr_double_integrator.yaml"):
        first, second = rlcli("solve", spec, "--json"), rlcli("solve", spec, "--json")
        assert stable(first.stdout) == stable(second.stdout)
        strip = [line for line in first.stdout.splitlines() if '"wall_time_s"' not in line]
        again = [line for line in second.stdout.splitlines() if '"wall_time_s"' not in line]
        assert strip == again  # byte for byte apart from wall_time_s


def test_set_turns_the_infinite_horizon_into_a_finite_one() -> None:
    run = rlcli("solve", "specs/lqr_infinite_horizon.yaml", "--json", "--set", "problem.horizon=20")
    d = json.loads(run.stdout)
    assert d["horizon"] == 20 and np.shape(d["gains"]) == (20, 1, 2)


def test_validate_and_wrong_solver() -> None:
    runner = CliRunner()
    ok = runner.invoke(app, ["validate", str(ROOT / "specs" / "lqr_pendulum.yaml")])
    assert ok.exit_code == 0 and "lqr" in ok.stdout and "riccati" in ok.stdout
    bad = runner.invoke(app, ["solve", str(ROOT / "specs" / "lqr_pendulum.yaml"),
                              "--solver", "value_iteration"])
    assert bad.exit_code == 2 and "does not solve 'lqr' problems" in bad.stderr
    assert bad.stdout == ""


def test_schema_describes_the_lqr_kind() -> None:
    run = rlcli("schema")
    schema = json.loads(run.stdout)
    defs = schema["$defs"]
    assert {"A", "Phi", "B", "Gamma", "Q", "R", "QN", "W", "x0", "horizon", "discount"} <= set(
        defs["LqrProblem"]["properties"])
    assert "K" in defs["LinearPolicy"]["properties"]


# --- the pendulum example against Gymnasium's Pendulum-v1 --------------------------------------

G, M, L, DT, MAX_TORQUE, MAX_SPEED = 10.0, 1.0, 1.0, 0.05, 2.0, 8.0


def gymnasium_step(x: np.ndarray, u: float, clip: bool = True) -> np.ndarray:
    """Pendulum-v1's step, transcribed from gymnasium/envs/classic_control/pendulum.py
    (Farama-Foundation/Gymnasium): θ = 0 upright, semi-implicit Euler."""
    th, thdot = x
    if clip:
        u = float(np.clip(u, -MAX_TORQUE, MAX_TORQUE))
    newthdot = thdot + (3 * G / (2 * L) * np.sin(th) + 3.0 / (M * L**2) * u) * DT
    if clip:
        newthdot = float(np.clip(newthdot, -MAX_SPEED, MAX_SPEED))
    return np.array([th + newthdot * DT, newthdot])


def test_pendulum_spec_is_gymnasiums_linearization(results: dict[str, dict]) -> None:
    """A, B of specs/lqr_pendulum.yaml are the Jacobians of Gymnasium's step at the upright
    equilibrium (central differences, step 1e-6: truncation error O(h²·|sin'''|) ≈ 1e-12)."""
    import yaml

    problem = yaml.safe_load((ROOT / "specs" / "lqr_pendulum.yaml").read_text())["problem"]
    h = 1e-6
    J = np.column_stack([(gymnasium_step(h * e, 0, False) - gymnasium_step(-h * e, 0, False))
                         / (2 * h) for e in np.eye(2)])
    Ju = (gymnasium_step(np.zeros(2), h, False) - gymnasium_step(np.zeros(2), -h, False)) / (2 * h)
    np.testing.assert_allclose(problem["A"], J, atol=1e-9)
    np.testing.assert_allclose(np.array(problem["B"])[:, 0], Ju, atol=1e-9)
    # Gymnasium's cost θ² + 0.1θ̇² + 0.001u² is ½(xᵀQx + uᵀRu)
    assert np.diag(problem["Q"]).tolist() == [2.0, 0.2] and problem["R"] == [[0.002]]


def test_pendulum_lqr_balances_the_nonlinear_gymnasium_pendulum(results: dict[str, dict]) -> None:
    """u = −Kx from the linear model, applied to Gymnasium's nonlinear, torque-clipped dynamics
    from θ0 = 0.1 rad for 200 steps (the TimeLimit), brings the pendulum upright; the realized
    Gymnasium cost is close to the LQR's predicted ½x0ᵀPx0 (the torque never saturates)."""
    d = results["lqr_pendulum"]
    K = np.array(d["gain"])
    x = np.array([0.1, 0.0])
    cost = 0.0
    for _ in range(200):
        u = float(-(K @ x)[0])
        assert abs(u) <= MAX_TORQUE
        cost += x[0] ** 2 + 0.1 * x[1] ** 2 + 0.001 * u**2
        x = gymnasium_step(x, u)
    assert np.abs(x).max() < 1e-8
    # sin θ = θ(1 − θ²/6 + …): for |θ| ≤ 0.1 the model's relative error is below 0.17%, which
    # bounds the cost's (observed: 6e-5)
    assert cost == pytest.approx(d["expected_cost"], rel=1e-3)


# --- failures while running: a message and exit code 1, never a traceback or a numpy warning ---


def test_numerical_breakdown_is_a_message(tmp_path: Path) -> None:
    spec = tmp_path / "huge.yaml"
    spec.write_text("problem: {kind: lqr, A: [[1e300, 0], [0, 1]], B: [[1], [1]], "
                    "Q: [[1, 0], [0, 1]], R: [[1]], x0: [1, 1]}\n")
    run = rlcli("solve", spec, "--json")
    assert run.returncode == 1 and run.stdout == ""
    assert "Riccati" in run.stderr
    assert "Traceback" not in run.stderr and "Warning" not in run.stderr, run.stderr


def test_horizon_too_large_for_memory_is_refused_before_allocating(tmp_path: Path) -> None:
    spec = tmp_path / "long.yaml"
    spec.write_text("problem: {kind: lqr, A: [[1.1]], B: [[1]], Q: [[1]], R: [[1]], x0: [1], "
                    "horizon: 100000000000}\n")
    for command in ("validate", "solve"):
        run = rlcli(command, spec)
        assert run.returncode == 1, run.stderr
        assert "horizon N = 100000000000 would need about" in run.stderr and "GiB" in run.stderr
        assert "Traceback" not in run.stderr


def test_trajectory_too_long_for_memory_is_refused_before_allocating(tmp_path: Path) -> None:
    """Found by benchmarks/fuzz.py: trajectory_steps = 10^12 passed validate, then numpy's
    MemoryError reached the last-resort handler ("error: out of memory")."""
    spec = tmp_path / "long.yaml"
    spec.write_text("problem: {kind: lqr, A: [[0.5]], B: [[1]], Q: [[1]], R: [[1]], x0: [1]}\n"
                    "solver: {algorithm: riccati, trajectory_steps: 1000000000000}\n")
    for command in ("validate", "solve"):
        run = rlcli(command, spec)
        assert run.returncode == 1, run.stderr
        assert "trajectory_steps = 1000000000000 stages would need about" in run.stderr
        assert "out of memory" not in run.stderr and "Traceback" not in run.stderr


def test_policy_cost_overflowing_is_a_message(tmp_path: Path) -> None:
    """Found by benchmarks/fuzz.py --sweep: R = 1e308 made Q + KᵀRK infinite and scipy's
    Lyapunov solver raised ValueError through the last-resort handler."""
    spec = tmp_path / "huge_r.yaml"
    spec.write_text("problem: {kind: lqr, A: [[1.0, 0.1], [0.0, 1.0]], B: [[0.005], [0.1]], "
                    "Q: [[1, 0], [0, 1]], R: [[1e308]], x0: [1, 0]}\n"
                    "policy: {kind: linear, K: [[1.0, 2.0]]}\n"
                    "solver: {algorithm: policy_evaluation}\n")
    run = rlcli("solve", spec, "--json")
    assert run.returncode == 1 and run.stdout == ""
    assert "numerical breakdown" in run.stderr and "error:" not in run.stderr, run.stderr
    assert "Traceback" not in run.stderr and "Warning" not in run.stderr, run.stderr
