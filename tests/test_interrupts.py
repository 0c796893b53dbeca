"""Anytime results: Ctrl-C (SIGINT), SIGTERM and ``solver.time_limit`` / ``--time-limit`` stop an
iterative solver or a learner at its next safe point with the answer so far — printed and written
atomically, ``"converged": false``, ``"interrupted": true`` for a signal — and the exit codes of
the contract: 130 for an interrupt, 3 for a time limit. Real subprocesses, real signals."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # real processes, real signals, seconds each

CLI = [sys.executable, "-c", "from rlcli.cli import main; main()"]
# Value iteration on a large deterministic random MDP (one successor: no mixing speeds the
# bounds up) with γ close to 1: the bound shrinks by γ per sweep of milliseconds, so reaching the
# tolerance (well above the rounding floor, about 3e-6 here) takes millions of sweeps — far longer
# than the tests wait.
SLOW_EXACT = """name: slow
problem: {kind: random, states: 200000, actions: 4, successors: 1, discount: 0.99999}
solver: {algorithm: value_iteration, tolerance: 1.0e-3, max_iterations: 10000000}
"""
# Q-learning with a budget of ten million episodes: minutes of work.
SLOW_LEARNER = """name: slow-learner
problem: {kind: gridworld, preset: frozen_lake_8x8, discount: 0.99}
solver: {algorithm: q_learning, episodes: 10000000, seeds: 2}
"""


def start(tmp_path: Path, text: str, *extra: str) -> tuple[subprocess.Popen[str], Path]:
    spec = tmp_path / "spec.yaml"
    spec.write_text(text, encoding="utf-8")
    out = tmp_path / "result.json"
    process = subprocess.Popen([*CLI, "solve", str(spec), "--quiet", "--output", str(out), *extra],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return process, out


def stop_after(process: subprocess.Popen[str], seconds: float, sig: int) -> tuple[int, str]:
    time.sleep(seconds)
    assert process.poll() is None, "the run ended before it could be interrupted"
    process.send_signal(sig)
    try:
        _, err = process.communicate(timeout=60)
    except subprocess.TimeoutExpired:  # pragma: no cover - the failure being tested for
        process.kill()
        raise
    return process.returncode, err


def only_result_file(tmp_path: Path) -> None:
    """No temporary file is left beside the result (atomic writes rename into place)."""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json", "spec.yaml"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_exact_solve_writes_its_certified_bound(tmp_path: Path, sig: int) -> None:
    process, out = start(tmp_path, SLOW_EXACT)
    code, err = stop_after(process, 4.0, sig)
    assert code == 130, err
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["converged"] is False and data["interrupted"] is True
    assert data["stop_reason"] == "interrupted" and data["message"].startswith("interrupted; ")
    # the bound is the one certified at the last sweep, as in every trace row
    assert data["error_bound"] == data["trace"][-1]["error_bound"] > 1e-3
    assert data["iterations"] == len(data["trace"]) >= 1
    assert "Traceback" not in err and "interrupted" in err
    only_result_file(tmp_path)


def test_an_interrupted_learner_writes_the_tables_so_far(tmp_path: Path) -> None:
    process, out = start(tmp_path, SLOW_LEARNER)
    code, err = stop_after(process, 6.0, signal.SIGINT)
    assert code == 130, err
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["converged"] is False and data["interrupted"] is True
    assert data["stop_reason"] == "interrupted"
    assert 0 < data["episodes"] < 10_000_000
    assert data["seeds"]["count"] == 2 and len(data["q_values"]) == 64
    assert data["policy_value"] is None or data["policy_value"] <= data["optimal_value"] + 1e-9
    only_result_file(tmp_path)


def test_a_second_interrupt_stops_at_once(tmp_path: Path) -> None:
    """The second Ctrl-C does not wait for a safe point: with a budget whose checkpoints are
    seconds of compiled work apart, the process is gone within a second or two of it — with no
    result (none was reached) and no half-written file."""
    huge = SLOW_LEARNER.replace("episodes: 10000000", "episodes: 1000000000")
    process, out = start(tmp_path, huge)
    time.sleep(6.0)
    process.send_signal(signal.SIGINT)
    time.sleep(0.5)
    second = time.monotonic()
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert time.monotonic() - second < 5.0, err
    assert process.returncode == 130, err
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spec.yaml"]
    assert not out.exists()


@pytest.mark.parametrize("how", ["option", "spec"])
def test_a_time_limit_stops_with_the_result_so_far(tmp_path: Path, how: str) -> None:
    text = SLOW_EXACT.replace("max_iterations: 10000000}", "max_iterations: 10000000, "
                              "time_limit: 1.5}") if how == "spec" else SLOW_EXACT
    extra = ("--time-limit", "1.5") if how == "option" else ()
    process, out = start(tmp_path, text, *extra)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 3, err
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["converged"] is False and "interrupted" not in data
    assert data["stop_reason"] == "time_limit"
    assert data["message"].startswith("stopped at time_limit=1.5 s; ")
    assert "not converged: stopped at time_limit=1.5 s" in err
    only_result_file(tmp_path)


def test_a_learner_time_limit(tmp_path: Path) -> None:
    process, out = start(tmp_path, SLOW_LEARNER, "--time-limit", "2")
    _, err = process.communicate(timeout=120)
    assert process.returncode == 3, err
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["converged"] is False and data["stop_reason"] == "time_limit"
    assert data["message"].startswith("stopped at time_limit=2 s")
    assert 0 < data["episodes"] < 10_000_000


# ---------------------------------------------------------------------------------------------
# Several processes (issue 19 §2): the workers leave signals to the parent
# ---------------------------------------------------------------------------------------------
DEEP_SEEDS = """name: slow-deep
problem: {kind: cartpole}
solver: {algorithm: ppo, steps: 20000000, seeds: 2}
"""
SLOW_COMPARISON = """name: slow-comparison
seeds: 4
runs:
  - {spec: spec.yaml}
"""


def in_a_group(tmp_path: Path, *args: str) -> subprocess.Popen[str]:
    """The command as the leader of a process group of its own, as a CI runner, `timeout` or
    a container stop signals it (the whole group)."""
    return subprocess.Popen([*CLI, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True, cwd=tmp_path)


def no_process_left(group: int) -> None:
    """No process of the group is alive a moment after the command exited."""
    import os

    deadline = time.monotonic() + 5
    while time.monotonic() < deadline:
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    raise AssertionError("a worker outlived the command")


def signal_after(process: subprocess.Popen[str], seconds: float, sig: int, to: str) -> None:
    """``sig`` to the command's whole process group (``to="group"``) or to it alone, once it
    has run ``seconds`` (and is still running)."""
    import os

    time.sleep(seconds)
    assert process.poll() is None, process.communicate()[1]
    if to == "group":
        os.killpg(process.pid, sig)
    else:
        process.send_signal(sig)


def ended_within(process: subprocess.Popen[str], seconds: float) -> str:
    try:
        _, err = process.communicate(timeout=seconds)
    except subprocess.TimeoutExpired:  # pragma: no cover - the failure being tested for
        import os

        os.killpg(process.pid, signal.SIGKILL)
        raise
    return err


@pytest.mark.parametrize("to", ["group", "parent"])
def test_a_signal_stops_every_seed_of_a_deep_learner(tmp_path: Path, to: str) -> None:
    """PPO with 2 seeds trains them on 2 forked workers. A SIGTERM to the process group hung
    (the workers died, and the pool waited forever for their tasks); one to the parent alone
    let the workers train their whole budget and then wrote `converged: true` beside exit 130.
    Now either stops both trainings at their next chunk, writes them, and exits 130."""
    pytest.importorskip("jax")
    (tmp_path / "spec.yaml").write_text(DEEP_SEEDS, encoding="utf-8")
    process = in_a_group(tmp_path, "solve", "spec.yaml", "--quiet", "--output", "t.json")
    # compiled and training by then
    signal_after(process, 20.0, signal.SIGTERM if to == "group" else signal.SIGINT, to)
    err = ended_within(process, 90)
    assert process.returncode == 130, err
    data = json.loads((tmp_path / "t.json").read_text(encoding="utf-8"))
    assert data["converged"] is False and data["interrupted"] is True, data["message"]
    assert data["seeds"]["count"] == 2 and 0 < data["steps"] < 20_000_000
    assert "Traceback" not in err
    no_process_left(process.pid)


def test_a_group_sigterm_stops_a_comparison_and_writes_what_finished(tmp_path: Path) -> None:
    """The comparison's workers ignore the group's SIGTERM; the parent stops them, writes the
    runs that finished and exits 130, and no worker is left."""
    (tmp_path / "spec.yaml").write_text(SLOW_LEARNER.replace("seeds: 2", "seeds: 1"),
                                        encoding="utf-8")
    (tmp_path / "study.yaml").write_text(SLOW_COMPARISON, encoding="utf-8")
    process = in_a_group(tmp_path, "compare", "study.yaml", "--jobs", "2", "--quiet",
                         "--output", "c.json")
    signal_after(process, 6.0, signal.SIGTERM, "group")
    err = ended_within(process, 30)
    assert process.returncode == 130, err
    data = json.loads((tmp_path / "c.json").read_text(encoding="utf-8"))
    assert data["interrupted"] is True
    assert "Traceback" not in err
    no_process_left(process.pid)


@pytest.mark.parametrize("to", ["group", "parent"])
def test_a_sigterm_stops_a_ray_comparison_and_writes_what_finished(tmp_path: Path,
                                                                   to: str) -> None:
    """Issue 19 §2: with --backend ray a SIGTERM lost the output in 6 of 6 runs (Ray's own
    handler dumped a stack trace and aborted; its processes outlived the command). Now Ray's
    handlers are replaced by rlcli's again after `ray.init`: exit 130, the JSON written, and
    no Ray process left in the command's group."""
    pytest.importorskip("ray")
    (tmp_path / "spec.yaml").write_text(SLOW_LEARNER.replace("seeds: 2", "seeds: 1"),
                                        encoding="utf-8")
    (tmp_path / "study.yaml").write_text(SLOW_COMPARISON, encoding="utf-8")
    process = in_a_group(tmp_path, "compare", "study.yaml", "--backend", "ray", "--jobs", "2",
                         "--quiet", "--output", "c.json")
    signal_after(process, 20.0, signal.SIGTERM, to)  # Ray started and the runs under way
    err = ended_within(process, 60)
    assert process.returncode == 130, err
    data = json.loads((tmp_path / "c.json").read_text(encoding="utf-8"))
    assert data["interrupted"] is True
    assert "Traceback" not in err and "SIGTERM received" not in err
    no_process_left(process.pid)


def test_no_worker_outlives_a_killed_comparison(tmp_path: Path) -> None:
    """kill -9 gives the command no chance to stop its workers: the kernel does
    (PR_SET_PDEATHSIG, Linux), where they would otherwise train to the end unseen."""
    if not sys.platform.startswith("linux"):
        pytest.skip("the parent-death signal is Linux's")
    (tmp_path / "spec.yaml").write_text(SLOW_LEARNER.replace("seeds: 2", "seeds: 1"),
                                        encoding="utf-8")
    (tmp_path / "study.yaml").write_text(SLOW_COMPARISON, encoding="utf-8")
    process = in_a_group(tmp_path, "compare", "study.yaml", "--jobs", "2", "--quiet")
    signal_after(process, 6.0, signal.SIGKILL, "parent")
    process.communicate(timeout=30)
    no_process_left(process.pid)
