"""Running a comparison's trials: one after another, on a local process pool, or on Ray.

Every trial is an ordinary ``rlcli.solve`` whose result comes back as its JSON text, so any
executor gives the same bytes (apart from ``wall_time_s``). Outcomes are handed to ``on_done``
as they finish; a failed trial is an outcome like any other, and an interrupt (Ctrl-C) stops the
executor, leaving the trials that had not finished as ``interrupted``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import sys
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from stat import S_ISREG

from .. import workers
from ..errors import Issue, RlcliError, SpecError, printable
from ..files import Unreadable, read_json
from ..result import atomic_write
from ..workers import Died
from .study import Trial

OnDone = Callable[["Outcome"], None]


@dataclass(frozen=True)
class Outcome:
    """What became of a trial: ``ok`` (its result JSON), ``failed`` (the error, with the exit
    code ``rlcli solve`` would give) or ``interrupted`` (not finished)."""

    trial: Trial
    status: str
    exit_code: int
    result: str | None = None
    error: str | None = None
    cached: bool = False


# The algorithms this process has run once: the first solve of each in a process pays its
# one-time start (imports, numba loading the compiled kernels: up to ~0.6 s), which is no part
# of the algorithm's speed, so that solve is run twice and the second one counts — except a
# deep learner's, whose result times its compilation and its training apart (``timing``), and
# whose second run would be a whole training again.
_WARM: set[str] = set()


def execute(trial: Trial) -> Outcome:
    """Solve one trial (in whatever process runs it); never raises for rlcli's errors."""
    outcome = _attempt(trial)
    if outcome.status == "ok" and trial.algorithm not in _WARM:
        _WARM.add(trial.algorithm)
        if not _trained_a_network(outcome):
            outcome = _attempt(trial)
    return outcome


def _trained_a_network(outcome: Outcome) -> bool:
    return outcome.result is not None and "network" in json.loads(outcome.result)


def _attempt(trial: Trial) -> Outcome:
    from ..api import solve

    try:
        result = solve(trial.spec, overrides=list(trial.overrides), solver=trial.solver,
                       seed=trial.seed)
    except RlcliError as exc:
        return Outcome(trial, "failed", exc.exit_code, error=str(exc))
    except MemoryError:
        return Outcome(trial, "failed", 1, error="out of memory")
    except Exception as exc:  # a bug: reported with the others, not a lost comparison
        return Outcome(trial, "failed", 1, error=f"{type(exc).__name__}: {exc}")
    return finished(trial, result.to_json(), result.converged)


def finished(trial: Trial, result: str, converged: bool, *, cached: bool = False) -> Outcome:
    """A trial that solved: exit code 0, or 3 where the solver did not meet its criterion (as
    ``rlcli solve`` gives)."""
    return Outcome(trial, "ok", 0 if converged else 3, result, cached=cached)


def run_sequentially(trials: list[Trial], on_done: OnDone) -> None:
    for trial in trials:
        on_done(execute(trial))


def run_in_processes(trials: list[Trial], jobs: int, on_done: OnDone) -> None:
    """``jobs`` worker processes (``rlcli.workers``), each fed one trial at a time. A worker
    that dies fails its trial, not the others', and is replaced; on an interrupt every worker
    is stopped at once and what finished is kept."""
    def done(index: int, outcome: Outcome | Died) -> None:
        if isinstance(outcome, Died):  # killed, out of memory
            outcome = Outcome(trials[index], "failed", 1, error="the worker process died "
                                                               f"(exit code {outcome.exit_code})")
        on_done(outcome)

    workers.run(trials, jobs, execute, done)


# A cache entry holds one result; one of 60,000 episodes is ~4 MB. Past this it is not read.
CACHE_ENTRY_BYTES = 256 << 20
# A cache's bound: past it, the entries used longest ago are removed, down to EVICT_TO of it.
CACHE_BYTES = 4 << 30
EVICT_TO = 0.8
ENTRY_NAME = re.compile(r"[0-9a-f]{32}\.json")  # a trial key's file (``study.cache_key``)


class Cache:
    """Results kept by trial key (``DIR/<key>.json``): a study run again only runs what
    changed. Writes are atomic, so an interrupted write leaves no half file.

    A cache may be shared with other jobs (a CI cache restored for a pull request), so an entry
    is trusted only as far as it checks out: a regular file of bounded size holding its own key
    and the SHA-256 of its result, both matching — anything else is a miss, and the trial runs.
    A cache is an optimization: an entry that cannot be written is a warning, not a failure.
    It holds at most CACHE_BYTES: an entry's modification time is when it was last written or
    read, and past the bound the oldest go first."""

    def __init__(self, directory: Path):
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:  # a file in the way, no permission
            raise SpecError([Issue((), f"--cache {directory}: cannot make the directory "
                                       f"({exc.strerror or exc})")]) from None
        self.directory = directory
        self.hits = 0
        self.misses = 0
        self.unwritten = 0
        self.size = sum(size for _, size, _ in self._entries())

    def _entries(self) -> list[tuple[float, int, Path]]:
        """(last use, bytes, path) of each entry."""
        found = []
        for path in self.directory.glob("*.json"):
            if not ENTRY_NAME.fullmatch(path.name):  # not an entry: a file of the user's
                continue
            with contextlib.suppress(OSError):  # removed meanwhile by another job
                stat = path.lstat()
                if S_ISREG(stat.st_mode):
                    found.append((stat.st_mtime, stat.st_size, path))
        return found

    def get(self, trial: Trial) -> Outcome | None:
        path = self.directory / f"{trial.key}.json"
        entry = self._read(path, trial.key)
        if entry is None:
            self.misses += 1
            return None
        with contextlib.suppress(OSError):  # used now: the last to be evicted
            os.utime(path)
        text, converged = entry
        self.hits += 1
        return finished(trial, text, converged, cached=True)

    @staticmethod
    def _read(path: Path, key: str) -> tuple[str, bool] | None:
        """The entry's result and whether it converged, if the entry checks out."""
        try:
            entry = read_json(path, CACHE_ENTRY_BYTES)
            text = entry["result"]
            if not isinstance(text, str) or entry["key"] != key \
                    or entry["sha256"] != _digest(text):
                return None  # another trial's result, or a changed one
            converged = json.loads(text)["converged"]
        except (Unreadable, ValueError, RecursionError, KeyError, TypeError):
            return None  # not an entry of this cache: run the trial again
        return text, bool(converged)

    def put(self, outcome: Outcome) -> None:
        if outcome.status != "ok" or outcome.result is None:
            return
        key = outcome.trial.key
        entry = {"key": key, "sha256": _digest(outcome.result), "result": outcome.result}
        data = json.dumps(entry).encode("utf-8")
        try:
            atomic_write(self.directory / f"{key}.json", data)
        except (OSError, RlcliError):  # a full disk, a file size limit, a directory in the way
            self.unwritten += 1
            if self.unwritten == 1:
                print(f"warning: --cache {printable(str(self.directory))}: a result could not "
                      "be kept there; the comparison goes on without caching it",
                      file=sys.stderr)
            return
        self.size += len(data)
        if self.size > CACHE_BYTES:
            self._evict()

    def _evict(self) -> None:
        """Remove the entries used longest ago until the cache holds EVICT_TO of its bound."""
        entries = sorted(self._entries())
        self.size = sum(size for _, size, _ in entries)
        for _, size, path in entries:
            if self.size <= EVICT_TO * CACHE_BYTES:
                break
            with contextlib.suppress(OSError):
                path.unlink()
                self.size -= size


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def split_cached(trials: Iterable[Trial], cache: Cache | None) -> tuple[list[Outcome], list[Trial]]:
    """(outcomes found in the cache, trials still to run)."""
    if cache is None:
        return [], list(trials)
    found, todo = [], []
    for trial in trials:
        hit = cache.get(trial)
        if hit is None:
            todo.append(trial)
        else:
            found.append(hit)
    return found, todo
