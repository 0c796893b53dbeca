"""What the learning tests share: many seeds of a spec trained the way a user trains them (the
command line, one process per core), and their claims stated as statistics.

A learning claim must hold on any machine, and XLA compiles different CPU code per instruction
set, so the same seed trains a different network on another CPU. So a test asserts a success
count (or a quantile) over several seeds, and ``.ci/run`` runs the deep learning tests again
under ``XLA_FLAGS=--xla_cpu_max_isa=AVX2``.

The count a test asks for comes from a measurement, by one rule (``required``): where
``benchmarks/robustness.py`` saw ``failures`` of ``measured`` seeds miss the threshold (16 seeds
under each of two instruction sets; 16 only, when both gave the same networks), a seed is taken
to fail with probability p = (failures + 1)/(measured + 2) (Laplace's rule: never 0), and the
test asks for the most passing seeds that p still reaches with probability ≥ 99 %. A test run
on another CPU then fails by chance about once in a hundred or less, while a learner that does
not learn fails it every time.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
SPECS = ROOT / "specs"


def seed_runs(spec: Path | dict[str, Any], tmp_path: Path, seeds: int,
              *sets: str) -> list[dict[str, Any]]:
    """Each seed's measures: ``solve_seeds(...)["seeds"]["runs"]``."""
    runs: list[dict[str, Any]] = solve_seeds(spec, tmp_path, seeds, *sets)["seeds"]["runs"]
    return runs


def solve_seeds(spec: Path | dict[str, Any], tmp_path: Path, seeds: int,
                *sets: str) -> dict[str, Any]:
    """``rlcli solve SPEC --set solver.seeds=N --json`` in a fresh process (so the deep seeds
    train in one worker process per core, as they do for a user): the result."""
    if isinstance(spec, dict):
        path = tmp_path / "spec.json"
        path.write_text(json.dumps(spec))
        spec = path
    command = [sys.executable, "-m", "rlcli", "solve", str(spec), "--json", "--quiet",
               "--set", f"solver.seeds={seeds}"]
    for setting in sets:
        command += ["--set", setting]
    done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, timeout=3600,
                          env=dict(os.environ))
    assert done.returncode in (0, 4), done.stderr[-2000:]
    result: dict[str, Any] = json.loads(done.stdout)
    assert len(result["seeds"]["runs"]) == seeds
    return result


def passing(runs: list[dict[str, Any]], key: str, at_least: float) -> tuple[int, list[Any]]:
    """How many seeds have ``key`` ≥ ``at_least`` (None counts as failing), and the values."""
    values = [r[key] for r in runs]
    return sum(v is not None and v >= at_least for v in values), values



def required(seeds: int, failures: int, measured: int, risk: float = 0.01) -> int:
    """How many of ``seeds`` seeds a test asks to pass, given ``failures`` of ``measured``
    seeds measured to fail: the largest k with P(fewer than k pass) ≤ ``risk`` when each seed
    fails independently with probability (failures + 1)/(measured + 2)."""
    p = (failures + 1) / (measured + 2)

    def at_least(k: int) -> float:  # P(at least k of ``seeds`` fail)
        return sum(math.comb(seeds, j) * p**j * (1 - p) ** (seeds - j)
                   for j in range(k, seeds + 1))

    allowed = next(a for a in range(seeds + 1) if at_least(a + 1) <= risk)
    return seeds - allowed
