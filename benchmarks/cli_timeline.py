"""A CLI command's timeline: when the program store compiles, writes and returns.

    XDG_CACHE_HOME=$(mktemp -d) python -m benchmarks.cli_timeline [--jax-stages] \
        optimize-pressure --preset paper --slip 0.2

Runs ``jaxwheel <command ...>`` in this process (its printed output dropped) with the
CLI's program store on, and prints, in seconds from the start of the script, when each
compilation through the store (``_program_store._fresh_compile``, ``_vjp_pair._compile_pair``), each
load of a stored program (``_program_store._load``) and each write (``_program_store._store``) began and
ended, on which thread, and when ``cli.main`` returned; then the process's CPU seconds.
With ``--jax-stages`` first, it also prints JAX's own log of each stage that took over 0.05 s
(``Finished tracing``, ``jaxpr to MLIR module conversion`` and ``XLA compilation`` of each
program, with their durations), read at DEBUG level from the ``jax`` logger.
With an empty ``XDG_CACHE_HOME`` the run is cold. For a before/after, run it once per checkout
(``PYTHONPATH=<checkout>``), interleaved: a whole cold run scatters by ±1 s on a shared
machine, the span from the end of a compilation to ``main``'s return much less.
"""

from __future__ import annotations

import contextlib
import io
import logging
import re
import resource
import sys
import threading
import time

T0 = time.perf_counter()


_STAGE = re.compile(
    r"Finished (tracing|jaxpr to MLIR module conversion|XLA compilation) (?:of )?(\S+).* in ([0-9.e-]+) sec"
)


class _JaxStages(logging.Handler):
    """JAX's DEBUG messages on each stage's duration, as timeline entries."""

    def __init__(self, stamp):
        super().__init__(logging.DEBUG)
        self._stamp = stamp

    def emit(self, record: logging.LogRecord) -> None:
        match = _STAGE.search(record.getMessage())
        if match and float(match.group(3)) > 0.05:
            stage, program, seconds = match.groups()
            self._stamp(f"jax: {stage} {program[:48]} took {float(seconds):.2f} s")


def main(argv: list[str]) -> int:
    from jaxwheel import cli
    from jaxwheel.cli._runtime import program_store as _program_store
    from jaxwheel.cli._runtime import vjp_pair as _vjp_pair

    log: list[tuple[float, str, str]] = []

    def stamp(message: str) -> None:
        log.append((time.perf_counter() - T0, threading.current_thread().name, message))

    if argv[:1] == ["--jax-stages"]:
        argv = argv[1:]
        jax_logger = logging.getLogger("jax")
        jax_logger.setLevel(logging.DEBUG)
        jax_logger.propagate = False  # the stages only, not JAX's whole DEBUG log on stderr
        jax_logger.addHandler(_JaxStages(stamp))

    def timed(name: str, fn, label=lambda *a: ""):
        def wrapper(*args, **kwargs):
            stamp(f"{name} start {label(*args)}")
            try:
                return fn(*args, **kwargs)
            finally:
                stamp(f"{name} end {label(*args)}")

        return wrapper

    # The store's steps, wrapped where the module looks them up (module globals).
    _program_store._store = timed("write", _program_store._store, lambda key, *a: key[:8])
    _program_store._load = timed("load", _program_store._load, lambda key, *a: key[:8])
    _program_store._fresh_compile = timed("compile", _program_store._fresh_compile, lambda key, *a: key[:8])
    _vjp_pair._compile_pair = timed("compile pair", _vjp_pair._compile_pair, lambda keys, *a: keys[0][:8])
    with contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(argv)
    stamp("main returned")
    for t, thread, message in log:
        print(f"{t:7.2f}  {thread:28s} {message}")
    usage = resource.getrusage(resource.RUSAGE_SELF)
    print(f"CPU {usage.ru_utime + usage.ru_stime:.2f} s, exit status {code}")
    return code


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
