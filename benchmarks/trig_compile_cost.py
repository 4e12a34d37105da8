"""Compile and run cost of ``ModelOptions(trig="xla")`` against ``trig="polynomial"``.

    python -m benchmarks.trig_compile_cost [--points 10000] [--reps 3] [--skip-gradients]

Both kinds in one process (the choice is a static option, so each is its own program):

* the 21-slip curve of :func:`benchmarks.gradient_cost.gradients` (forward and
  value_and_grad: compile and run time);
* one ``jw.sweep`` over :func:`benchmarks.cases.batch` (``--points``, float64): the first
  call (trace + compile + run) and the best warm run, interleaved. The compile time is
  first − warm; the one-shot break-even batch, where the polynomials' shorter run time
  has paid for their longer compilation, is Δcompile / Δ(run time per point). It sets
  :data:`jaxwheel._params.options.POLYNOMIAL_TRIG_POINTS` (docs/model.md, "Speed of one evaluation").
"""

from __future__ import annotations

import argparse
import time

import jax

jax.config.update("jax_enable_x64", True)

import jaxwheel as jw  # noqa: E402

from . import cases  # noqa: E402
from ._harness import block, interleaved  # noqa: E402
from .gradient_cost import gradients  # noqa: E402

KINDS = ("xla", "polynomial")


def sweep_cost(points: int, reps: int) -> dict:
    """First-call and warm times of one sweep per kind, and the break-even batch size."""
    b = cases.batch(points)
    fns, first = {}, {}
    for kind in KINDS:
        o = jw.ModelOptions(trig=kind)
        f = lambda o=o: block(jw.sweep(b.soil, b.wheel, b.load, b.slips, o).z)  # noqa: E731
        t0 = time.perf_counter()
        f()
        first[kind] = time.perf_counter() - t0
        fns[kind] = f
    t = interleaved(fns, reps)
    out = {"points": b.n_points}
    for kind in KINDS:
        out[f"{kind}_first_s"] = first[kind]
        out[f"{kind}_run_s"] = t[kind]["best"]
        out[f"{kind}_compile_s"] = first[kind] - t[kind]["best"]
        out[f"{kind}_us_per_point"] = t[kind]["best"] / b.n_points * 1e6
    d_compile = out["polynomial_compile_s"] - out["xla_compile_s"]
    d_run = (out["xla_run_s"] - out["polynomial_run_s"]) / b.n_points
    out["break_even_points"] = d_compile / d_run if d_run > 0 else float("inf")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--skip-gradients", action="store_true")
    args = ap.parse_args(argv)
    if not args.skip_gradients:
        for kind in KINDS:
            r = gradients(args.reps, jw.ModelOptions(trig=kind))
            print(kind, "21-slip curve", {k: round(v, 4) for k, v in r.items() if isinstance(v, float)})
    r = sweep_cost(args.points, args.reps)
    print("sweep", {k: round(v, 4) if isinstance(v, float) else v for k, v in r.items()})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
