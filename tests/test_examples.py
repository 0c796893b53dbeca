"""Every shipped example spec solves end to end, through the installed ``rlcli`` command in a
real subprocess, and says what it solved: exit code 0 and a JSON result with its own name."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
SPECS = sorted((ROOT / "specs").glob("*.yaml"))
# The examples that take more than 2 s each here (they train networks, or are large): marked
# slow, so `pytest -m "not slow"` stays quick.
SLOW_EXAMPLES = {"pendulum_sac", "pendulum_td3", "pendulum_ddpg", "pendulum_ppo",
                 "cartpole_ppo", "cartpole_dqn", "random_large"}


def examples(specs: list[Path]) -> list[Any]:
    return [pytest.param(p, id=p.stem, marks=[pytest.mark.slow] if p.stem in SLOW_EXAMPLES
                         else []) for p in specs]


def rlcli_command() -> list[str]:
    installed = shutil.which("rlcli")
    return [installed] if installed else [sys.executable, "-m", "rlcli.cli"]


def test_there_are_examples() -> None:
    assert len(SPECS) >= 12


def needs_gymnasium(spec: Path) -> bool:
    return "kind: gymnasium" in spec.read_text(encoding="utf-8")


def gymnasium_missing() -> bool:
    import importlib.util

    return importlib.util.find_spec("gymnasium") is None


def is_simulator(spec: Path) -> bool:
    """A spec shipped to be simulated, not solved: a Gymnasium environment without a model
    (nothing solves it), or a continuous system without an equilibrium (the mountain car, the
    acrobot) and without a solver section or a discretization (its default, local_lqr, needs a
    point to design about: `rlcli solve` says so)."""
    from rlcli.api import load
    from rlcli.problems import PROBLEMS

    loaded = load(spec)
    if loaded.spec.solver is None:
        return True
    text = spec.read_text(encoding="utf-8")
    if loaded.spec.discretize is not None or "\nsolver:" in text:
        return False
    model = PROBLEMS[loaded.spec.problem.kind].build(loaded.spec.problem, 0)
    return getattr(model, "equilibrium", False) is None


def systems_with_policies() -> list[Path]:
    """Continuous-system specs with a `policy:`: `rlcli simulate` runs each as shipped."""
    import yaml

    from rlcli.problems import PROBLEMS

    out = []
    for spec in SPECS:
        data = yaml.safe_load(spec.read_text(encoding="utf-8"))
        kind = PROBLEMS.get(data["problem"]["kind"])
        if data.get("policy") and kind is not None and (kind.family == "continuous"
                                                        or data["problem"]["kind"] == "gymnasium"):
            out.append(spec)
    return out


@pytest.mark.parametrize("spec", examples(SPECS))
def test_shipped_example_solves(spec: Path, tmp_path: Path) -> None:
    if needs_gymnasium(spec) and gymnasium_missing():
        pytest.skip('needs the gym extra: pip install "rlcli[gym]"')
    if is_simulator(spec):
        pytest.skip("a simulator: nothing solves it (test_shipped_system_simulates runs it)")
    out = tmp_path / "result.json"
    done = subprocess.run([*rlcli_command(), "solve", str(spec), "--quiet", "--output", str(out)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600,
                          env={**os.environ, "COLUMNS": "100"})
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    result = json.loads(out.read_text(encoding="utf-8"))
    text = spec.read_text(encoding="utf-8")
    if result["name"] is not None:
        assert f"name: {result['name']}" in text
    assert result["converged"] is True
    assert result["problem"] in text


SYSTEMS = systems_with_policies()


@pytest.mark.parametrize("spec", SYSTEMS, ids=[p.stem for p in SYSTEMS])
def test_shipped_system_simulates(spec: Path, tmp_path: Path) -> None:
    """Every continuous system shipped with a policy runs it through `rlcli simulate`."""
    if needs_gymnasium(spec) and gymnasium_missing():
        pytest.skip('needs the gym extra: pip install "rlcli[gym]"')
    out = tmp_path / "simulation.json"
    done = subprocess.run([*rlcli_command(), "simulate", str(spec), "--episodes", "20",
                           "--render", "--output", str(out)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=600, env={**os.environ, "COLUMNS": "100"})
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr and "first episode" in done.stdout
    result = json.loads(out.read_text(encoding="utf-8"))
    assert result["episodes"] == 20 and result["problem"] in spec.read_text(encoding="utf-8")


@pytest.mark.parametrize("spec", examples([p for p in SPECS if p.stem in {
    "frozen_lake_4x4", "forest", "finite_horizon", "lqr_pendulum", "pendulum_ppo"}]))
def test_human_output_of_an_example(spec: Path) -> None:
    done = subprocess.run([*rlcli_command(), "solve", str(spec)], capture_output=True, text=True,
                          timeout=120, env={**os.environ, "COLUMNS": "100"})
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() and "Traceback" not in done.stdout + done.stderr


@pytest.mark.slow
def test_the_shipped_study_compares_the_seven_tabular_learners_from_one_command(
        tmp_path: Path) -> None:
    """specs/studies/tabular_frozen_lake.yaml with a reduced budget: 7 learners × 16 seeds."""
    out = tmp_path / "comparison.json"
    done = subprocess.run([*rlcli_command(), "compare",
                           str(ROOT / "specs" / "studies" / "tabular_frozen_lake.yaml"),
                           "--set", "solver.episodes=1500", "--quiet", "--output", str(out)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert "Traceback" not in done.stderr
    data = json.loads(out.read_text(encoding="utf-8"))
    assert [r["solver"] for r in data["runs"]] == [
        "monte_carlo", "sarsa", "expected_sarsa", "q_learning", "double_q_learning",
        "sarsa_lambda", "q_lambda"]
    assert len(data["results"]) == 7 * 16
    assert all(r["status"] == "ok" for r in data["results"])
    assert {a["measure"] for a in data["aggregates"]} == {
        "optimality_ratio", "optimal_fraction", "q_error", "final_return", "wall_time_s"}
    # The study's gate (optimality_ratio at least 0.8 on average) decides the exit code.
    failed = [v for v in data["expectations"] if not v["passed"]]
    assert len(data["expectations"]) == 7
    assert done.returncode == (4 if failed else 0), done.stderr
