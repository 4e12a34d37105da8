"""Shared measuring tools of the benchmarks: timers, a compile counter, a child process.

Importing this module turns on float64 in JAX (the benchmarks measure float64 unless a
case casts its inputs; the library itself never changes that setting).
"""

from __future__ import annotations

import datetime
import importlib.metadata
import json
import logging
import os
import platform
import statistics
import subprocess
import sys
import time

import jax

jax.config.update("jax_enable_x64", True)


def block(tree):
    """Wait for every array of ``tree`` (JAX dispatch is asynchronous)."""
    return jax.block_until_ready(tree)


def time_calls(fn, reps: int) -> list[float]:
    """Wall time of ``reps`` calls of ``fn``, seconds."""
    out = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def interleaved(fns: dict, reps: int) -> dict[str, dict]:
    """Best and median of ``reps`` runs of each callable, alternating them (shared load)."""
    times = {k: [] for k in fns}
    for _ in range(reps):
        for k, f in fns.items():
            times[k] += time_calls(f, 1)
    return {k: dict(best=min(v), median=statistics.median(v), runs=len(v)) for k, v in times.items()}


class CompileCounter(logging.Handler):
    """Counts JAX's "Finished XLA compilation" log records (jax.log_compiles)."""

    def __init__(self):
        super().__init__(level=logging.DEBUG)
        self.count = 0

    def emit(self, record):
        msg = record.getMessage().lower()
        if "compil" in msg and "finished" in msg:
            self.count += 1


def compile_counter() -> CompileCounter:
    """A CompileCounter attached to JAX's logger (remove it with ``release``)."""
    handler = CompileCounter()
    logging.getLogger("jax").addHandler(handler)
    return handler


def release(handler: logging.Handler) -> None:
    logging.getLogger("jax").removeHandler(handler)


def _version(module: str) -> str | None:
    try:
        return importlib.metadata.version(module)
    except importlib.metadata.PackageNotFoundError:
        return None


def _commit() -> str | None:
    """``git describe`` of the checkout this runs from (``-dirty`` if it has changes)."""
    try:
        proc = subprocess.run(
            ["git", "describe", "--always", "--dirty", "--abbrev=12"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return proc.stdout.strip() or None


def machine() -> dict:
    """CPU model and core count of this machine."""
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(line.split(":", 1)[1].strip() for line in fh if line.startswith("model name"))
    except (OSError, StopIteration):
        cpu = platform.processor() or cpu
    return dict(cpu=cpu, cores=os.cpu_count(), platform=platform.platform())


def conditions() -> dict:
    """What a result depends on besides the code: commit, date, machine, versions."""
    versions = dict(python=platform.python_version())
    versions |= {m: _version(m) for m in ("jax", "jaxlib", "numpy", "scipy", "optax")}
    return dict(
        commit=_commit(),
        date=datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        machine=machine(),
        versions=versions,
    )


def child(task: str, args: dict, env_extra: dict | None = None, timeout: float = 1800) -> dict:
    """Run ``python -m benchmarks._worker task args`` in a fresh process; its JSON line."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([os.getcwd(), env.get("PYTHONPATH", "")])
    env.update(env_extra or {})
    argv = [sys.executable, "-m", "benchmarks._worker", task, json.dumps(args)]
    return json_line(argv, env, f"worker {task} {args}", timeout=timeout)


def json_line(
    argv: list[str], env: dict, what: str, cwd: str | None = None, timeout: float | None = None
) -> dict:
    """Run ``argv`` in a fresh process; the JSON object on the last line of its stdout (a
    RuntimeError naming ``what``, with the end of its stderr, if it fails)."""
    proc = subprocess.run(argv, capture_output=True, text=True, env=env, cwd=cwd, timeout=timeout)
    if proc.returncode != 0:
        raise RuntimeError(f"{what} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])
