"""Mutated shipped specs never crash ``rlcli validate`` or ``rlcli solve`` (issue 7, §3).

The mutation engine, the worker process and the rules for what is allowed are in
``tests/fuzzing.py``, shared with ``benchmarks/fuzz.py``, which runs many more cases. Here a
few hundred, derandomized so every run tries the same ones.
"""

from __future__ import annotations

import random

import fuzzing
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

EXAMPLES = 500


@pytest.fixture(scope="module")
def worker(tmp_path_factory):
    w = fuzzing.Worker(tmp_path_factory.mktemp("fuzz"), timeout=10.0)
    yield w
    w.stop()


@pytest.mark.slow
def test_every_shipped_spec_runs_unmutated(worker) -> None:
    """The starting points are good specs, so what the mutations break is the mutation's doing."""
    for name, data in fuzzing.CORPUS.items():
        verdict = fuzzing.check(worker, fuzzing.Case(name, data, ["none"]))
        second = "simulate" if name in fuzzing.SIMULATED else "solve"
        assert verdict.outcomes == ["validate exit 0", f"{second} exit 0"], verdict.describe()


@pytest.mark.slow
@settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(spec=st.sampled_from(sorted(fuzzing.CORPUS)), rng=st.randoms(use_true_random=False))
def test_mutated_specs_are_refused_cleanly_or_solved(worker, spec: str, rng: random.Random) -> None:
    verdict = fuzzing.check(worker, fuzzing.mutate(rng, spec))
    event(", ".join(verdict.outcomes))  # pytest --hypothesis-show-statistics counts them
    assert not verdict.findings, verdict.describe()


def test_the_judge_catches_a_crash(worker) -> None:
    """A case that reaches the CLI's last-resort handler is a finding (the fuzzer can fail)."""
    case = fuzzing.Case("bad.yaml", b"problem: {kind: forest}\n", ["none"])
    run = fuzzing.Run(["validate", "bad.yaml"], 1, "", "error: KeyError: 'x' (set RLCLI_DEBUG=1 "
                      "for a traceback)", ["KeyError"])
    assert fuzzing.judge(case, run, "bad.yaml")
    unlocated = fuzzing.Run(["validate", "bad.yaml"], 2, "", "bad.yaml: something", ["SpecError"])
    assert fuzzing.judge(case, unlocated, "bad.yaml")


def test_the_fuzz_benchmark_counts_a_finding_without_a_command_prefix() -> None:
    """benchmarks/fuzz.py summarized its findings by ``command: text`` and crashed (IndexError)
    on one without the colon, before ``--save`` wrote anything."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "fuzz.py"
    spec = importlib.util.spec_from_file_location("fuzz_benchmark", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.finding_kind("validate accepted what solve refuses with exit 2") == \
        "validate accepted what solve refuses with exit 2"
    assert module.finding_kind("solve: " + "x" * 100) == "solve: " + "x" * 59
