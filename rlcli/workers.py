"""Worker processes for independent jobs — the seeds of a deep learner, the solves of a
comparison — each worker fed one job at a time over a pipe of its own.

Signals are the parent's to handle. A worker ignores SIGINT and SIGTERM: a Ctrl-C at the
terminal, or a SIGTERM to the whole process group (as ``timeout``, a CI runner or a container
stop sends), reaches every worker too, and a worker that died of it would take its job with it
(``multiprocessing.Pool`` then waits forever for the lost task). The parent decides what a stop
means — the deep learners ask their workers to finish early through shared memory, a
comparison kills its workers and keeps what finished — and ends every worker before it
returns: an idle one by telling it to leave, a busy one by SIGKILL. A job that raises sends
its exception back, and ``run`` raises it in the parent. On Linux a worker is also
killed by the kernel when the parent dies (``PR_SET_PDEATHSIG``), so none outlives a
``kill -9`` of the command.

A worker that dies (killed, out of memory) fails its job only (``Died``) and is replaced.
Workers are forked where the system can (one starts in milliseconds, inherits what the parent
built, and a script needs no ``if __name__ == "__main__"`` guard); elsewhere they are spawned,
and ``work`` must then be a module-level function.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import pickle
import signal
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from multiprocessing.connection import wait
from typing import Any, Generic, TypeVar

Job = TypeVar("Job")
Done = TypeVar("Done")
_PR_SET_PDEATHSIG = 1  # prctl(2)
_LEAVE = None  # what an idle worker is sent to end it (a job is never None)


@dataclass(frozen=True)
class Died:
    """A worker that died during its job, with its exit code (−N: killed by signal N)."""

    exit_code: int | None


@dataclass(frozen=True)
class _Raised:
    """A job's exception, sent back to be raised in the parent."""

    error: BaseException


def run(jobs: Sequence[Job], workers: int, work: Callable[[Job], Done],
        on_done: Callable[[int, Done | Died], None], *,
        poll: Callable[[], None] | None = None, every: float = 0.25) -> None:
    """``work(job)`` for every job on ``workers`` processes, ``on_done(index, result)`` in the
    parent as each finishes (in the order they finish); ``poll()``, if given, at least every
    ``every`` seconds while they run. Every worker is ended when this returns or raises (a
    KeyboardInterrupt in the parent: the jobs still running are abandoned)."""
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
    todo = list(reversed(range(len(jobs))))
    busy: dict[_Worker[Done], int] = {}
    started: list[_Worker[Done]] = []

    def feed(worker: _Worker[Done]) -> None:
        if todo:
            busy[worker] = todo.pop()
            with contextlib.suppress(OSError):  # it died meanwhile: its sentinel tells
                worker.conn.send(jobs[busy[worker]])

    try:
        for _ in range(min(workers, len(jobs))):
            started.append(_Worker(context, work))
            feed(started[-1])
        while busy:
            ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy],
                             timeout=None if poll is None else every))
            if poll is not None:
                poll()
            for worker in [w for w in busy if w.conn in ready or w.process.sentinel in ready]:
                index = busy.pop(worker)
                done = worker.receive()
                if isinstance(done, _Raised):
                    raise done.error
                on_done(index, done)
                if not worker.process.is_alive():  # it died: a new one takes its place
                    worker.end(busy=False)
                    started[started.index(worker)] = worker = _Worker(context, work)
                feed(worker)
    finally:
        with signals_held():  # a second Ctrl-C here must not leave a busy worker running
            for worker in sorted(started, key=lambda w: w not in busy):  # busy ones first
                worker.end(busy=worker in busy)


class _Worker(Generic[Done]):
    """A worker process and the parent's end of its pipe."""

    def __init__(self, context: Any, work: Callable[[Any], Done]):
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child, work, os.getpid()),
                                       daemon=True)
        with signals_held():  # until the child ignores them, a signal there is held
            self.process.start()
        child.close()

    def receive(self) -> Done | Died | _Raised:
        try:
            done: Done | _Raised = self.conn.recv()
            return done
        except (EOFError, OSError):  # it died mid-job
            self.process.join(timeout=1)
            return Died(self.process.exitcode)

    def end(self, busy: bool) -> None:
        """An idle worker is told to leave (its pipe's end is not enough: a worker forked
        later holds a copy of it); a busy one is killed (it ignores SIGTERM)."""
        if not busy:
            with contextlib.suppress(OSError):  # it died meanwhile
                self.conn.send(_LEAVE)
            self.process.join(timeout=5)
        self.conn.close()
        if self.process.is_alive():
            self.process.kill()
        self.process.join()


def _serve(conn: Any, work: Callable[[Any], Any], parent: int) -> None:
    """A worker's life: ``work`` each job sent until told to leave (module docstring)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    _unhold()  # held since the fork: now ignored
    _die_with_parent()
    if os.getppid() != parent:  # it died before the kernel was asked to tell
        return
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        if job is _LEAVE:
            return
        try:
            done = work(job)
        except Exception as exc:  # the parent raises it
            done = _Raised(exc)
        try:
            try:
                conn.send(done)
            except (pickle.PicklingError, TypeError, AttributeError):  # not picklable
                what = done.error if isinstance(done, _Raised) else done
                conn.send(_Raised(RuntimeError(f"a worker could not send back its "
                                               f"{type(what).__name__}: {what}")))
        except OSError:  # the parent stopped listening
            return


_HELD = {signal.SIGINT, signal.SIGTERM}


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """SIGINT and SIGTERM held in this thread (delivered when this ends, unless an enclosing
    hold goes on), where the system can hold them (not on Windows)."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    before = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)


def _unhold() -> None:
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _HELD)


def _die_with_parent() -> None:
    """Linux: the kernel kills this process when its parent dies (elsewhere: nothing)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        pass
