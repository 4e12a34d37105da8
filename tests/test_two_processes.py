"""``jaxwheel.cli._runtime.two_processes``: jobs split between this process and a forked child.

Each job writes the pid of the process that ran it, so a test sees which process did
what. The child's failures (an exception, a hang past the timeout) must leave the job
done by this process, and no child behind.
"""

from __future__ import annotations

import os
import sys
import time

import pytest

from jaxwheel.cli._runtime import two_processes as tp

needs_fork = pytest.mark.skipif(not tp.fork_available(), reason="no fork or a single CPU here")


def _writer(path, *, fail_in_child=False, hang_in_child=False):
    parent = os.getpid()

    def job():
        if os.getpid() != parent:
            if fail_in_child:
                raise RuntimeError("the child's job fails")
            if hang_in_child:
                time.sleep(3600.0)  # far past any timeout: it must be killed
        path.write_text(str(os.getpid()))

    return job


def _pid(path) -> int:
    return int(path.read_text())


@pytest.fixture
def forked(monkeypatch):
    """The pids of the children forked during a test."""
    pids = []
    fork = tp._fork

    def recording_fork():
        pid = fork()
        if pid:
            pids.append(pid)
        return pid

    monkeypatch.setattr(tp, "_fork", recording_fork)
    return pids


def _reaped(pid) -> bool:
    try:
        os.waitpid(pid, os.WNOHANG)
    except ChildProcessError:
        return True
    return False


@needs_fork
def test_the_child_runs_its_share_at_the_same_time(tmp_path):
    here = [_writer(tmp_path / f"here{i}") for i in range(2)]
    there = [_writer(tmp_path / f"there{i}") for i in range(2)]
    assert tp.run_in_two_processes(here, there) is True
    me = os.getpid()
    assert [_pid(tmp_path / f"here{i}") for i in range(2)] == [me, me]
    child = {_pid(tmp_path / f"there{i}") for i in range(2)}
    assert len(child) == 1 and me not in child


@needs_fork
def test_a_failing_child_has_its_jobs_run_here(tmp_path):
    there = [_writer(tmp_path / "ok"), _writer(tmp_path / "bad", fail_in_child=True)]
    assert tp.run_in_two_processes([], there) is False
    # both run again here: the one the child finished and the one it failed
    assert _pid(tmp_path / "ok") == os.getpid()
    assert _pid(tmp_path / "bad") == os.getpid()


@needs_fork
def test_a_child_past_its_timeout_is_killed_and_its_jobs_run_here(tmp_path, forked):
    t0 = time.perf_counter()
    there = [_writer(tmp_path / "slow", hang_in_child=True)]
    assert tp.run_in_two_processes([], there, timeout_s=0.5) is False
    # Killed at its 0.5 s limit, not waited for (its hour): a bound no load comes near.
    assert time.perf_counter() - t0 < 600.0
    assert _pid(tmp_path / "slow") == os.getpid()
    assert len(forked) == 1 and _reaped(forked[0])  # killed and reaped: none left behind


def test_an_error_here_is_raised_after_the_child_is_reaped(tmp_path, forked):
    def broken():
        raise ValueError("here")

    with pytest.raises(ValueError, match="here"):
        tp.run_in_two_processes([broken], [_writer(tmp_path / "there")])
    assert len(forked) == (1 if tp.fork_available() else 0)
    assert all(_reaped(pid) for pid in forked)


def test_a_fork_that_fails_leaves_every_job_here_in_order(monkeypatch):
    def no_fork():
        raise OSError(11, "Resource temporarily unavailable")

    monkeypatch.setattr(tp, "_fork", no_fork)
    order = []
    here = [lambda: order.append("a")]
    there = [lambda: order.append("b"), lambda: order.append("c")]
    assert tp.run_in_two_processes(here, there, split=True) is False
    assert order == ["a", "b", "c"]


def test_without_a_split_every_job_runs_here_in_order(tmp_path):
    order = []
    here = [lambda: order.append("a"), lambda: order.append("b")]
    there = [lambda: order.append("c")]
    assert tp.run_in_two_processes(here, there, split=False) is False
    assert order == ["a", "b", "c"]


def test_the_environment_variable_keeps_everything_here(monkeypatch):
    monkeypatch.setenv(tp.SERIAL_ENV, "1")
    assert tp.fork_available() is False
    monkeypatch.setenv(tp.SERIAL_ENV, "0")
    linux = sys.platform.startswith("linux")
    assert tp.fork_available() is (linux and len(os.sched_getaffinity(0)) >= 2)
