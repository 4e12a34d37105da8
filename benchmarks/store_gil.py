"""How much of the GIL writing a compiled program to the CLI's store takes, against compiling one.

    python -m benchmarks.store_gil

A Python loop counts its iterations for as long as a task takes, first alone and then
with the task on a second thread. The task is either the write of the optimiser's kind
of program to a program store (``jaxwheel.cli._runtime.program_store._store``: serialising the executable
and writing the file) or XLA's compilation of the same program. A task that releases
the GIL leaves the loop its full speed; one that holds it slows the loop. This decides
where a write can run beside the command (docs/model.md, "Speed of one evaluation",
item 8): beside a compilation it is free, beside Python work it only takes turns.
"""

from __future__ import annotations

import tempfile
import threading
import time
from pathlib import Path

from benchmarks._harness import block  # noqa: F401 - float64 on, as the CLI runs
from benchmarks.cases import optimiser_gradient_program


def _loop_rate(task=None) -> tuple[float, float]:
    """(loop iterations per second, task seconds), the task on a second thread; without
    a task the loop runs 0.3 s (a timer thread ends it, so both loops are the same)."""
    done = threading.Event()
    took = [0.0]

    def run():
        t0 = time.perf_counter()
        task()
        took[0] = time.perf_counter() - t0
        done.set()

    thread = threading.Thread(target=run) if task is not None else threading.Timer(0.3, done.set)
    thread.start()
    n, t0 = 0, time.perf_counter()
    while not done.is_set():
        n += 1
    elapsed = time.perf_counter() - t0
    thread.join()
    return n / elapsed, took[0]


def main() -> int:
    import jaxwheel as jw
    from jaxwheel.cli._runtime import program_store as _program_store

    f, x = optimiser_gradient_program()
    lowered = jw.jit(f, profile="latency").lower(x)
    compiled = lowered.compile()
    folder = Path(tempfile.mkdtemp())
    alone = max(_loop_rate()[0] for _ in range(5))  # the best of five 0.3 s windows
    beside_write, write_s = _loop_rate(lambda: _program_store._store("w" * 64, compiled, folder))
    again = jw.jit(lambda p: f(p), profile="latency").lower(x)  # the same program, not yet compiled
    beside_compile, compile_s = _loop_rate(again.compile)
    size = (folder / f"{'w' * 64}.pickle").stat().st_size
    print(f"loop alone: {alone:,.0f} iterations/s")
    print(
        f"beside the write ({size / 1e6:.1f} MB, {write_s:.2f} s): {beside_write:,.0f} /s "
        f"({100 * beside_write / alone:.0f} % of alone)"
    )
    print(
        f"beside the compilation ({compile_s:.2f} s): {beside_compile:,.0f} /s "
        f"({100 * beside_compile / alone:.0f} % of alone)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
