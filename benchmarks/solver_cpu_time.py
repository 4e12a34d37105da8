"""CPU time per point of the three dynamic solvers on one batch, in one process.

    python -m benchmarks.solver_cpu_time [--designs 500] [--slips 20] [--reps 5]

``jw.sweep`` over flexible designs (P_w 4–12 kPa, paper soil and load) × slips in
[−0.5, 0.9], float64, for ``ModelOptions()`` (the default, ``solver="secant"``),
``solver="newton"`` and ``solver="illinois", scan_points=32``: compiled once each, then
``reps`` interleaved rounds; the process CPU time (``time.process_time``, every thread)
of each call, so that other work on a shared machine inflates the figures less than wall
time does. Prints the best and the median per solver and their ratios. A measurement
(benchmarks/RESULTS.md), no assertion.
"""

from __future__ import annotations

import argparse
import statistics
import time

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

import jaxwheel as jw  # noqa: E402

SOLVERS = {
    "secant (default)": jw.ModelOptions(),
    "newton": jw.ModelOptions(solver="newton"),
    "illinois, 32-point scan": jw.ModelOptions(solver="illinois", scan_points=32),
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=500)
    ap.add_argument("--slips", type=int, default=20)
    ap.add_argument("--reps", type=int, default=5)
    a = ap.parse_args(argv)
    soil, _, load = jw.paper_case()
    wheel = jw.Wheel(D=0.2, b=0.1, P_w=np.geomspace(4000.0, 12000.0, a.designs), h=0.05, k_e=7.0)
    slips = jnp.linspace(-0.5, 0.9, a.slips)
    points = a.designs * a.slips
    for o in SOLVERS.values():  # compile
        jax.block_until_ready(jw.sweep(soil, wheel, load, slips, o))
    times: dict[str, list[float]] = {k: [] for k in SOLVERS}
    for _ in range(a.reps):
        for name, o in SOLVERS.items():
            t = time.process_time()
            jax.block_until_ready(jw.sweep(soil, wheel, load, slips, o))
            times[name].append(time.process_time() - t)
    base = min(times["secant (default)"])
    print(f"{points} points, best / median of {a.reps} (CPU µs a point):")
    for name, ts in times.items():
        print(f"  {name:24s} {min(ts) / points * 1e6:8.1f} / {statistics.median(ts) / points * 1e6:8.1f}"
              f"   ×{min(ts) / base:.2f} the default")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
