"""rlcli.workers: jobs on worker processes fed one at a time — results back in the parent, a
job's exception raised there, a worker that dies failing only its job, and idle workers gone
as soon as the jobs are done (not after a timeout)."""

from __future__ import annotations

import os
import time

import pytest

from rlcli import workers
from rlcli.errors import Issue, SpecError


def square(x: int) -> int:
    return x * x


def test_every_job_is_done_once_and_the_workers_leave_at_once() -> None:
    got: dict[int, int] = {}
    started = time.monotonic()
    workers.run(list(range(6)), 2, square, got.__setitem__)
    assert got == {i: i * i for i in range(6)}
    assert time.monotonic() - started < 4.0  # an idle worker waited 5 s for an EOF before


def refuses(x: int) -> int:
    if x == 2:
        raise SpecError([Issue(("solver", "steps"), "too many")], lines=["f:1:2: too many"])
    return x


def test_a_jobs_exception_is_raised_in_the_parent_whole() -> None:
    """A deep learner's seed that raises a located error (no JAX, a model too large) must
    reach the user as that error, not as "the worker died"."""
    with pytest.raises(SpecError) as caught:
        workers.run(list(range(4)), 2, refuses, lambda i, d: None)
    assert caught.value.issues == [Issue(("solver", "steps"), "too many")]
    assert caught.value.lines == ["f:1:2: too many"]


def dies_at_one(x: int) -> int:
    if x == 1:
        os._exit(9)  # as the kernel's out-of-memory killer would
    return x


def test_a_worker_that_dies_fails_its_job_only_and_is_replaced() -> None:
    got: dict[int, object] = {}
    workers.run(list(range(5)), 2, dies_at_one, got.__setitem__)
    assert sorted(got) == [0, 1, 2, 3, 4]
    assert got[1] == workers.Died(9) and all(got[i] == i for i in (0, 2, 3, 4))


def test_a_hold_inside_a_hold_leaves_the_signals_held() -> None:
    """signals_held restores the mask it found: an inner hold's end does not end the outer."""
    import signal

    from rlcli.workers import signals_held

    if not hasattr(signal, "pthread_sigmask"):
        pytest.skip("the system cannot hold signals")
    with signals_held():
        with signals_held():
            pass
        assert signal.SIGTERM in signal.pthread_sigmask(signal.SIG_BLOCK, [])
    assert signal.SIGTERM not in signal.pthread_sigmask(signal.SIG_BLOCK, [])
