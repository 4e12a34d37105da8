"""Before/after of the dynamic solver (issue 11), measured in one process.

    python -m benchmarks.solver_compare [--points 10000] [--reps 3] [--scipy-points 40]

"before" is ``ModelOptions(solver="illinois", scan_points=32)`` (the earlier 32-point
scan + 12 Illinois steps, with today's quadrature);
"newton" is ``ModelOptions(solver="newton")`` (12-point scan + 6 safeguarded Newton steps
with JVP derivatives at quadrature order 8, then 2 at order 24); "after" is the default
``ModelOptions()`` (``solver="secant"``: 12-point scan + 6 safeguarded secant steps at
order 8, then 3 at order 24, plain evaluations), whose ``trig="auto"`` takes XLA's
sin/cos below 5·10⁵ points; "after, trig=polynomial" is the same solver with the
polynomial sin/cos/tan (``ModelOptions(trig="polynomial")``, the default from 5·10⁵
points); "after, XLA default options" is that polynomial program compiled without
:func:`jaxwheel.compiler_options` (YNNPACK reduction fusions on, as before
jaxwheel.jit). All run on the same
batch (:func:`benchmarks.cases.batch`), interleaved, best of ``reps``, in float64 and in
float32 (inputs cast; the library follows the input dtype), beside the SciPy reference
(a subsample of whole slip rows) and the vectorised NumPy peer running the same
algorithm as each (dual-number derivatives for Newton). Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import time

import jax

jax.config.update("jax_enable_x64", True)  # the float64 columns (inputs are cast per column)

import numpy as np  # noqa: E402

import jaxwheel as jw  # noqa: E402

from . import cases  # noqa: E402
from . import scipy_reference as spref  # noqa: E402
from .baselines import run_numpy, run_scipy, scipy_rows  # noqa: E402
from .issue11_table import evaluations as _evals  # noqa: E402

BEFORE = jw.ModelOptions(solver="illinois", scan_points=32, refine_steps=12)
NEWTON = jw.ModelOptions(solver="newton")
AFTER = jw.ModelOptions()
POLY = jw.ModelOptions(trig="polynomial")
SOLVERS = {"before": BEFORE, "newton": NEWTON, "after": AFTER, "after, trig=polynomial": POLY}
#: The NumPy peer of each row (it has one trig: libm's).
PEERS = {"before": "before", "newton": "newton", "after": "after"}


def _cast(tree, dtype):
    return jax.tree_util.tree_map(lambda x: np.asarray(x, dtype), tree)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--scipy-points", type=int, default=40, help="SciPy subsample (whole slip rows)")
    args = ap.parse_args(argv)
    b = cases.batch(args.points)
    n = b.n_points
    fns = {}
    for dname, dtype in (("float64", np.float64), ("float32", np.float32)):
        soil, wheel, load = (_cast(x, dtype) for x in (b.soil, b.wheel, b.load))
        slips = b.slips.astype(dtype)
        for name, o in SOLVERS.items():
            f = lambda soil=soil, wheel=wheel, load=load, slips=slips, o=o: jax.block_until_ready(  # noqa: E731
                jw.sweep(soil, wheel, load, slips, o).z
            )
            f()  # compile
            fns[(name, dname)] = f
        # The default solver compiled with XLA's own options (YNNPACK reduction fusions on):
        # jw.sweep traced inside a plain jax.jit takes the outer program's options.
        g = jax.jit(
            lambda soil=soil, wheel=wheel, load=load, slips=slips: jw.sweep(soil, wheel, load, slips, POLY).z
        )
        jax.block_until_ready(g())
        fns[("after, XLA default options", dname)] = lambda g=g: jax.block_until_ready(g())
    best = {k: float("inf") for k in fns}
    for _ in range(args.reps):
        for k, f in fns.items():
            t0 = time.perf_counter()
            f()
            best[k] = min(best[k], time.perf_counter() - t0)
    us_np = {}
    for name in PEERS:
        o = SOLVERS[name]
        t0 = time.perf_counter()
        run_numpy(b, cases.ref_options(o))  # the peer running the same algorithm
        us_np[name] = (time.perf_counter() - t0) / n * 1e6
    rows = scipy_rows(b, args.scipy_points)
    _, t_sp = run_scipy(b, rows, spref.Options())
    us_sp = t_sp / (rows.size * b.slips.size) * 1e6
    print(f"{n} points; SciPy reference {us_sp:.0f} µs/point ({rows.size * b.slips.size} points), "
          "NumPy peer " + ", ".join(f"{k} {v:.1f}" for k, v in us_np.items()) + " µs/point")  # fmt: skip
    print("| solver | residual evaluations per point | dtype | µs/point | × SciPy | × NumPy peer (same) |")
    print("|---|---|---|---|---|---|")
    for (name, dname), t in best.items():
        us = t / n * 1e6
        o = SOLVERS.get(name, AFTER)
        peer = us_np[PEERS.get(name, "after")]
        print(f"| {name} | {_evals(o)} | {dname} | {us:.1f} | ×{us_sp / us:.1f} | ×{peer / us:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
