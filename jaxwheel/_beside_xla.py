"""Work for the time XLA spends compiling or loading a program (issue 11: CLI start-up).

XLA compiles a program, and loads a stored one, in C++ with the GIL released: for the
CLI's programs that is 0.6–4 s in which a second thread runs at full speed. Started
earlier, beside the tracing (pure Python), such a thread only shares the GIL: importing
matplotlib took 2.5 s instead of 0.7 s next to a busy Python thread. A task registered
with :func:`run_beside_xla` starts at the next compilation or load through the CLI's
program store (:mod:`jaxwheel._program_store`, :mod:`jaxwheel._vjp_pair`), which call
:func:`_start_waiting_tasks` just before XLA takes over.
"""

from __future__ import annotations

import threading
from collections.abc import Callable


class BesideXla:
    """A task that runs on a thread from the next compilation or load of a stored program
    (:func:`run_beside_xla`); :meth:`join` waits for it, or runs it here if none came."""

    def __init__(self, task: Callable[[], None]):
        self._task = task
        self._thread: threading.Thread | None = None
        self._ran_here = False
        self._lock = threading.Lock()

    def start(self) -> None:
        with self._lock:
            if self._thread is None and not self._ran_here:
                self._thread = threading.Thread(target=self._task, name="jaxwheel-beside-xla", daemon=True)
                self._thread.start()

    def join(self) -> None:
        with self._lock:
            run_here = self._thread is None and not self._ran_here
            self._ran_here = self._ran_here or run_here
        if run_here:  # no compilation or load came (no cache, or all of it in memory)
            with _WAITING_LOCK:
                if self in _WAITING:
                    _WAITING.remove(self)
            self._task()
        elif self._thread is not None:
            self._thread.join()


_WAITING: list[BesideXla] = []
_WAITING_LOCK = threading.Lock()  # compiled_vjp_pair loads its two programs on two threads


def run_beside_xla(task: Callable[[], None]) -> BesideXla:
    """Run ``task`` (no arguments; it must not raise) on a thread while the CLI's program
    store (:func:`jaxwheel.cached_call`, :func:`jaxwheel.compiled_vjp_pair`) next compiles
    or loads a program; ``join()`` the handle before using its result."""
    handle = BesideXla(task)
    with _WAITING_LOCK:
        _WAITING.append(handle)
    return handle


def _start_waiting_tasks() -> None:
    with _WAITING_LOCK:
        waiting = list(_WAITING)
        _WAITING.clear()
    for handle in waiting:
        handle.start()
