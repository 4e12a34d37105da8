"""Run two lists of independent jobs at once: one in this process, one in a forked child.

Why: ``jaxwheel paper`` spends most of a warm run drawing its six figures (2–3 s of
matplotlib, one core). Python threads do
not help (matplotlib holds the GIL while it draws), and a fresh worker process would pay
Python's, numpy's and matplotlib's import again. A child forked once the study is
computed has all of that already, so it starts drawing at once, on the second core.

Why a fork is safe here, although JAX warns that ``os.fork`` and its threads may
deadlock: the child runs only the jobs given (matplotlib and numpy on NumPy arrays, in
the paper's case) and leaves with ``os._exit``; it never calls into JAX or XLA, whose
threads do not exist in the child and whose locks it never takes. glibc's ``malloc``
and CPython's own locks are reset for the child at the fork. A child that fails all the
same is not trusted: if it exits with a non-zero status, is killed, or has not finished
within ``timeout_s`` (600 s by default: a limit for a hung child, far above the seconds
a loaded machine takes to draw), its jobs are run again in this process, whose error (if
any) is the one the caller sees. Its files are rewritten then, so a half-written one never remains.

Used only where a fork exists and is cheap: Linux, at least two CPUs available to this
process, and ``JAXWHEEL_SERIAL_FIGURES`` unset (or "0"). Elsewhere every job runs here,
in order.
"""

from __future__ import annotations

import os
import sys
import time
import warnings
from collections.abc import Callable, Sequence

#: Environment variable that keeps every job in this process when set to a non-empty value other than "0".
SERIAL_ENV = "JAXWHEEL_SERIAL_FIGURES"

Job = Callable[[], object]


def fork_available() -> bool:
    """Linux, ``os.fork``, two or more CPUs for this process, ``JAXWHEEL_SERIAL_FIGURES`` unset."""
    if os.environ.get(SERIAL_ENV, "") not in ("", "0"):
        return False
    if not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return False
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    return cpus >= 2


def _fork() -> int:
    """``os.fork`` without JAX's at-fork warning, which this module's docstring answers."""
    sys.stdout.flush()  # nothing buffered here is written twice (the child never flushes: os._exit)
    sys.stderr.flush()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r"os\.fork\(\) was called", category=RuntimeWarning)
        return os.fork()


def _run_child(jobs: Sequence[Job]) -> None:
    """The child's whole life: the jobs, then ``os._exit`` (no atexit handlers, no return)."""
    status = 1  # kept if a job raises: the parent runs these jobs again and raises there
    try:
        for job in jobs:
            job()
        status = 0
    finally:
        os._exit(status)


def _wait(pid: int, deadline: float) -> bool:
    """Reap the child; True if it exited with status 0 before ``deadline`` (perf_counter seconds).

    A child still running at the deadline is killed (SIGKILL) and reaped."""
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0
        if time.perf_counter() >= deadline:
            try:
                os.kill(pid, 9)
            except ProcessLookupError:
                pass
            os.waitpid(pid, 0)
            return False
        time.sleep(0.005)


def run_in_two_processes(
    here: Sequence[Job], there: Sequence[Job], *, timeout_s: float = 600.0, split: bool | None = None
) -> bool:
    """Run ``here`` in this process and ``there`` in a forked child at the same time.

    Each job is a callable with no arguments whose effect is its files; return values
    are dropped (a child cannot hand them back). ``timeout_s``: the child's limit, in
    seconds from the fork. ``split``: None decides by :func:`fork_available`; False runs
    every job here, ``here`` first.

    Returns True when the child ran ``there``; False when ``there`` ran in this process
    (no fork, a fork that failed, or a child that failed or overran, as this module's
    docstring says).
    """
    if split is None:
        split = fork_available()
    if not split or not there:
        for job in (*here, *there):
            job()
        return False
    deadline = time.perf_counter() + timeout_s
    try:
        pid = _fork()
    except OSError:  # no process to be had (a process limit, no memory): all of it here
        for job in (*here, *there):
            job()
        return False
    if pid == 0:
        _run_child(there)  # never returns
    try:
        for job in here:
            job()
    finally:
        child_ok = _wait(pid, deadline)
    if not child_ok:
        for job in there:
            job()
    return child_ok
