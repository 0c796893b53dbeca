"""Running a comparison's tasks: one after another, on a local process pool, or on Ray.

Every task is an ordinary ``rlcli.solve`` whose result comes back as its JSON text, so any
executor gives the same bytes (apart from ``wall_time_s``). Outcomes are handed to ``on_done``
as they finish; a failed task is an outcome like any other, and an interrupt (Ctrl-C) stops the
executor, leaving the tasks that had not finished as ``interrupted``.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

from ..errors import Issue, RlcliError, SpecError
from ..result import atomic_write
from .study import Task

OnDone = Callable[["Outcome"], None]


@dataclass(frozen=True)
class Outcome:
    """What became of a task: ``ok`` (its result JSON), ``failed`` (the error, with the exit
    code ``rlcli solve`` would give) or ``interrupted`` (not finished)."""

    task: Task
    status: str
    exit_code: int
    result: str | None = None
    error: str | None = None
    cached: bool = False


def execute(task: Task) -> Outcome:
    """Solve one task (in whatever process runs it); never raises for rlcli's errors."""
    from ..api import solve

    try:
        result = solve(task.spec, overrides=list(task.overrides), solver=task.solver,
                       seed=task.seed)
    except RlcliError as exc:
        return Outcome(task, "failed", exc.exit_code, error=str(exc))
    except MemoryError:
        return Outcome(task, "failed", 1, error="out of memory")
    except Exception as exc:  # a bug: reported with the others, not a lost comparison
        return Outcome(task, "failed", 1, error=f"{type(exc).__name__}: {exc}")
    return Outcome(task, "ok", 0 if result.converged else 3, result.to_json())


def run_sequentially(tasks: list[Task], on_done: OnDone) -> None:
    for task in tasks:
        on_done(execute(task))


def _quiet_worker() -> None:
    """Workers leave Ctrl-C to the parent, which stops them all (and keeps what finished); a
    forked worker drops the parent's SIGTERM handler, so that stopping it stops it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def run_in_processes(tasks: list[Task], jobs: int, on_done: OnDone) -> None:
    """A pool of ``jobs`` worker processes fed one task at a time. They are forked where the
    system can (a worker starts in milliseconds, and a script calling ``compare`` needs no
    ``if __name__ == "__main__"`` guard); the parent runs no solver threads to inherit. A
    worker that dies fails its task, not the others'."""
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    pool = ProcessPoolExecutor(jobs, mp_context=context, initializer=_quiet_worker)
    pending: dict[Future[Outcome], Task] = {}
    try:
        for task in tasks:
            pending[pool.submit(execute, task)] = task
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                task = pending.pop(future)
                try:
                    on_done(future.result())
                except Exception as exc:  # the worker died (killed, out of memory)
                    on_done(Outcome(task, "failed", 1, error=f"the worker process died ({exc})"))
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        for child in multiprocessing.active_children():
            child.terminate()
        raise
    pool.shutdown()


def run(tasks: list[Task], *, backend: str, jobs: int, on_done: OnDone,
        address: str | None = None) -> None:
    """Run the tasks on the backend; ``on_done`` sees each outcome as it arrives."""
    if backend == "ray":
        from .ray_backend import run_on_ray

        run_on_ray(tasks, jobs, on_done, address)
    elif jobs <= 1 or len(tasks) <= 1:
        run_sequentially(tasks, on_done)
    else:
        run_in_processes(tasks, min(jobs, len(tasks)), on_done)


def cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (
        os.cpu_count() or 1)


class Cache:
    """Results kept by task key (``DIR/<key>.json``): a study run again only runs what
    changed. Writes are atomic, so an interrupted write leaves no half file."""

    def __init__(self, directory: Path):
        if directory.exists() and not directory.is_dir():
            raise SpecError([Issue((), f"--cache {directory}: not a directory")])
        directory.mkdir(parents=True, exist_ok=True)
        self.directory = directory
        self.hits = 0
        self.misses = 0

    def get(self, task: Task) -> Outcome | None:
        path = self.directory / f"{task.key}.json"
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError):
            self.misses += 1
            return None
        try:
            converged = json.loads(text).get("converged")
        except (ValueError, AttributeError):  # not a result: run the task again
            self.misses += 1
            return None
        self.hits += 1
        return Outcome(task, "ok", 0 if converged else 3, text, cached=True)

    def put(self, outcome: Outcome) -> None:
        if outcome.status == "ok" and outcome.result is not None:
            atomic_write(self.directory / f"{outcome.task.key}.json",
                         outcome.result.encode("utf-8"))


def split_cached(tasks: Iterable[Task], cache: Cache | None) -> tuple[list[Outcome], list[Task]]:
    """(outcomes found in the cache, tasks still to run)."""
    if cache is None:
        return [], list(tasks)
    found, todo = [], []
    for task in tasks:
        hit = cache.get(task)
        if hit is None:
            todo.append(task)
        else:
            found.append(hit)
    return found, todo
