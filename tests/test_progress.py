"""Progress a user can watch: every learner family reports its steps or episodes done of the
budget over all its seeds (``advance``), and the command line draws it as a rich bar with the
rate, the time elapsed and left and the latest training return or objective — never an exact
solver's "bound nan"."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from rich.console import Console

import rlcli
from rlcli.cli import _ProgressBar

ROOT = Path(__file__).resolve().parents[1]
FROZEN_LAKE = {"kind": "gridworld", "preset": "frozen_lake_4x4", "discount": 0.99}

Call = tuple[float, float, str, "str | None"]


def advances(spec: dict[str, Any]) -> list[Call]:
    calls: list[Call] = []
    rlcli.solve(spec, advance=lambda *call: calls.append(call))
    return calls


def check_reaches_the_budget(calls: list[Call], total: float, unit: str) -> None:
    assert calls, "no progress was reported"
    done = [c[0] for c in calls]
    assert done == sorted(done)
    assert all(c[1] == total and c[2] == unit for c in calls)
    assert done[-1] == total


def test_a_tabular_learner_counts_the_episodes_of_every_seed() -> None:
    calls = advances({"problem": FROZEN_LAKE,
                      "solver": {"algorithm": "q_learning", "episodes": 500, "seeds": 3}})
    check_reaches_the_budget(calls, 1500, "episodes")
    assert calls[-1][3] is not None and calls[-1][3].startswith("return ")


def test_a_policy_gradient_learner_reports_its_exact_objective() -> None:
    calls = advances({"problem": FROZEN_LAKE,
                      "solver": {"algorithm": "reinforce", "episodes": 256, "batch": 64,
                                 "seeds": 2}})
    check_reaches_the_budget(calls, 512, "episodes")
    assert calls[-1][3] is not None and "J(θ)" in calls[-1][3] and "J*" in calls[-1][3]


def test_a_deep_learner_reports_after_each_compiled_chunk() -> None:
    pytest.importorskip("jax")
    calls = advances({"problem": {"kind": "cartpole"},
                      "solver": {"algorithm": "ppo", "steps": 4096, "envs": 4,
                                 "rollout_steps": 64, "seeds": 2}})
    check_reaches_the_budget(calls, 2 * 4096, "steps")
    assert len(calls) >= 4  # several chunks a seed, not one line per seed
    assert calls[-1][3] is not None and calls[-1][3].startswith("training return ")


@pytest.mark.slow
def test_seeds_in_worker_processes_report_to_the_main_process(tmp_path: Path) -> None:
    """Several deep seeds train in forked workers (a fresh process, JAX not yet imported):
    their progress reaches the main process's callback through shared memory."""
    pytest.importorskip("jax")
    script = tmp_path / "run.py"
    script.write_text(
        "import json, rlcli\n"
        "calls = []\n"
        "r = rlcli.solve({'problem': {'kind': 'cartpole'}, 'solver': {'algorithm': 'ppo',\n"
        "    'steps': 4096, 'envs': 4, 'rollout_steps': 64, 'seeds': 2}},\n"
        "    advance=lambda *c: calls.append(c))\n"
        "print(json.dumps({'processes': r.solution.extras['timing']['processes'],\n"
        "                  'last': calls[-1], 'count': len(calls)}))\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    got = json.loads(done.stdout)
    assert got["processes"] == 2
    assert got["last"][:3] == [8192, 8192, "steps"]
    assert got["count"] >= 2


def test_the_bar_shows_done_of_budget_rate_times_and_the_latest_return() -> None:
    out = io.StringIO()
    bar = _ProgressBar(Console(file=out, force_terminal=True, width=160))
    bar.start = 0.0  # the clock below is past the one second before a bar appears
    clock = iter([10.0, 10.0, 12.0, 12.0])
    bar.clock = lambda: next(clock)
    bar.advance(1000, 8000, "steps", None)
    bar.advance(5000, 8000, "steps", "training return 212.5")
    bar.bar.refresh()
    bar.stop()
    text = out.getvalue()
    assert "5000/8000" in text
    assert "2,000 steps/s" in text  # 4000 more steps in 2 s
    assert "training return 212.5" in text
    assert "left" in text
    assert "nan" not in text


def test_a_short_solve_shows_no_bar() -> None:
    out = io.StringIO()
    bar = _ProgressBar(Console(file=out, force_terminal=True))
    bar.advance(10, 100, "steps", None)  # within the first second
    bar.stop()
    assert bar.bar is None and out.getvalue() == ""


def test_a_learners_bar_replaces_the_spinner_of_its_exact_reports() -> None:
    """The policy-gradient learners report both (``progress`` with the exact gap, for the
    Python API) and ``advance``: once a learner has advanced, the bar is the learner's."""
    out = io.StringIO()
    bar = _ProgressBar(Console(file=out, force_terminal=True, width=160))
    bar.start = 0.0
    bar.clock = lambda: 5.0
    bar.report(1, 0.5)
    bar.advance(64, 512, "episodes", "J(θ) 0.1 (J* 0.5)")
    bar.report(2, 0.4)
    bar.bar.refresh()
    bar.stop()
    text = out.getvalue()
    assert bar.learner and "64/512" in text and "J(θ) 0.1" in text
    assert "iteration 2" not in text
