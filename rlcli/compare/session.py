"""A comparison end to end: its plan's trials, minus what the cache has, run on a backend, with
each outcome kept as it arrives (so an interrupt loses only the unfinished), then summarized."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ..models import cores
from .report import Comparison, summarize
from .runner import (
    Cache,
    OnDone,
    Outcome,
    run_in_processes,
    run_sequentially,
    split_cached,
)
from .study import Plan, Trial

BACKENDS = ("process", "ray")


def run(trials: list[Trial], *, backend: str, jobs: int, on_done: OnDone,
        address: str | None = None) -> None:
    """Run the trials on the backend; ``on_done`` sees each outcome as it arrives."""
    if backend == "ray":
        from .ray_backend import run_on_ray

        run_on_ray(trials, jobs, on_done, address)
    elif jobs <= 1 or len(trials) <= 1:
        run_sequentially(trials, on_done)
    else:
        run_in_processes(trials, min(jobs, len(trials)), on_done)


def compare(plan: Plan, *, backend: str = "process", jobs: int | None = None,
            address: str | None = None, cache: Path | None = None,
            baseline: Mapping[str, Any] | None = None,
            on_done: Callable[[Outcome], None] | None = None) -> Comparison:
    """Run every trial of ``plan`` (each an ordinary ``rlcli.solve``) and summarize them.

    ``jobs`` defaults to the machine's cores; ``cache`` is a directory of earlier results;
    ``baseline`` a comparison's JSON to check for regressions; ``on_done`` sees each outcome
    as it arrives (a progress bar). Ctrl-C stops the runs: the result has what finished, the
    rest as ``interrupted``."""
    jobs = jobs or cores()
    start = time.perf_counter()
    store = None if cache is None else Cache(cache)
    found, todo = split_cached(plan.trials, store)
    outcomes: dict[tuple[int, int], Outcome] = {}

    def keep(outcome: Outcome) -> None:
        outcomes[(outcome.trial.run, outcome.trial.index)] = outcome
        if store is not None and not outcome.cached:
            store.put(outcome)
        if on_done is not None:
            on_done(outcome)

    for outcome in found:
        keep(outcome)
    interrupted = False
    try:
        run(todo, backend=backend, jobs=jobs, on_done=keep, address=address)
    except KeyboardInterrupt:
        interrupted = True
    for trial in todo:
        if (trial.run, trial.index) not in outcomes:
            outcomes[(trial.run, trial.index)] = Outcome(trial, "interrupted", 130)
    hits = None if store is None else (store.hits, store.misses)
    return summarize(plan, list(outcomes.values()), backend=backend, jobs=jobs,
                     wall_time_s=time.perf_counter() - start, interrupted=interrupted,
                     cache=hits, baseline=baseline)
