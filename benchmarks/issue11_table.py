"""Issue 11's table in one run: solvers × dtypes against both baselines, value_and_grad
against forward, and the CLI cold and warm against a bare import.

    python -m benchmarks.issue11_table [--points 10000] [--reps 2] [--json PATH]
                                       [--skip gradients] [--skip cli]

One process (the CLI figures are child processes started from it, see
:mod:`benchmarks.cli_startup`). Solvers: "before" = ``ModelOptions(solver="illinois",
scan_points=32)`` (32-point scan + 12 Illinois steps at quadrature order 24, the solver
before issue 11), "newton" = ``ModelOptions(solver="newton")`` (12-point scan + 6
safeguarded Newton steps with JVP derivatives at order 8, then 2 at order 24) and "after"
= the default ``ModelOptions()`` (``solver="secant"``: 12-point scan + 6 safeguarded
secant steps at order 8, then 3 at order 24, plain evaluations). Each is timed against
the vectorised NumPy peer running the same algorithm (:func:`benchmarks.cases.ref_options`:
the Newton peer takes its derivatives by dual numbers) and gated first: float64 against
the SciPy reference (driving lanes 1e-6, braking lanes 1e-4, as
:mod:`benchmarks.throughput`) and against its NumPy peer on every point
(agree.NUMPY_TOLERANCE), float32 reported as its largest relative difference from
float64. Prints Markdown.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import jax

jax.config.update("jax_enable_x64", True)  # before any array exists (also done by _harness)

import numpy as np  # noqa: E402

import jaxwheel as jw  # noqa: E402

from . import agree, cases, cli_startup  # noqa: E402
from ._harness import block, interleaved  # noqa: E402
from .baselines import run_numpy, run_scipy, scipy_rows  # noqa: E402
from .gradient_cost import gradients  # noqa: E402
from .throughput import numpy_agreement  # noqa: E402

SOLVERS = {
    'before: `ModelOptions(solver="illinois", scan_points=32)`': jw.ModelOptions(
        solver="illinois", scan_points=32
    ),
    'newton: `ModelOptions(solver="newton")`': jw.ModelOptions(solver="newton"),
    "after: `ModelOptions()`": jw.ModelOptions(),
}
DTYPES = {"float64": np.float64, "float32": np.float32}
POINTS = 10_000
SCIPY_POINTS = 100


def evaluations(o: jw.ModelOptions) -> str:
    """Residual (F_z) evaluations per dynamic solve by kind and quadrature order: the scan,
    the refinement (a JVP is one forward-mode evaluation), and the final forces."""
    q = o.quad_order
    if o.solver == "illinois":
        return f"{o.scan_points} + {o.refine_steps} + 1 at q={q}"
    qc = min(o.coarse_order, q)
    if o.solver == "secant":
        return f"{o.scan_points} + {o.secant_coarse_steps} at q={qc}, {o.secant_steps} + 1 at q={q}"
    coarse = f"{o.scan_points} + {o.coarse_steps} JVP" if o.coarse_steps else f"{o.scan_points}"
    return f"{coarse} at q={qc}, {o.newton_steps} JVP + 1 at q={q}"


def _cast(tree, dtype):
    return jax.tree_util.tree_map(lambda x: np.asarray(x, dtype), tree)


def _sweeps(b: cases.Batch) -> tuple[dict, dict]:
    """Compiled callables per (solver, dtype) and their outputs (first calls)."""
    fns, outs = {}, {}
    for sname, o in SOLVERS.items():
        for dname, dtype in DTYPES.items():
            soil, wheel, load = (_cast(x, dtype) for x in (b.soil, b.wheel, b.load))
            slips = b.slips.astype(dtype)

            def f(soil=soil, wheel=wheel, load=load, slips=slips, o=o):
                return block(jw.sweep(soil, wheel, load, slips, o))

            outs[(sname, dname)] = f()
            fns[(sname, dname)] = f
    return fns, outs


def _gates(b: cases.Batch, outs: dict, ref_sp: dict, rows) -> dict:
    """Agreement of each float64 column with SciPy; float32's largest difference from float64."""
    W = np.asarray(b.load.W, float)[rows]
    drive = b.slips >= 0
    gate = {}
    for (sname, dname), out in outs.items():
        if dname == "float64":
            sub = jax.tree_util.tree_map(lambda x: np.asarray(x)[rows], out)
            e_d = agree.check(f"scipy {sname}", agree.errors(sub, ref_sp, W, 0.1, None, drive))
            e_b = agree.check(
                f"scipy {sname} braking",
                agree.errors(sub, ref_sp, W, 0.1, None, ~drive),
                agree.BRAKING_TOLERANCE,
            )
            gate[(sname, dname)] = f"SciPy {e_d:.0e} / braking {e_b:.0e}"
        else:
            f64 = outs[(sname, "float64")]
            ref = {f: np.asarray(getattr(f64, f)) for f in agree.OUTPUT_FIELDS}
            ref |= {f: np.asarray(getattr(f64.static, f)) for f in agree.STATIC_FIELDS}
            f32 = jax.tree_util.tree_map(lambda x: np.asarray(x, float), out)
            try:
                errs = agree.errors(f32, ref, np.asarray(b.load.W, float), 0.1)
            except AssertionError as e:  # NaN in other lanes than float64: say so
                gate[(sname, dname)] = f"vs float64: {e}"
                continue
            worst = max(errs, key=errs.get)
            gate[(sname, dname)] = f"vs float64 {errs[worst]:.0e} ({worst})"
    return gate


def throughput_table(reps: int, points: int = POINTS, scipy_points: int = SCIPY_POINTS) -> dict:
    b = cases.batch(points)
    fns, outs = _sweeps(b)
    rows = scipy_rows(b, scipy_points)
    ref_sp, t_sp = run_scipy(b, rows, cases.ref_options(jw.ModelOptions()))
    gate = _gates(b, outs, ref_sp, rows)
    np_err = {}
    for sname, o in SOLVERS.items():
        opts = cases.ref_options(o)
        np_err[sname] = numpy_agreement(b, outs[(sname, "float64")], run_numpy(b, opts))
        fns[("numpy", sname)] = lambda opts=opts: run_numpy(b, opts)
    del outs
    t = interleaved(fns, reps)
    us_sp = t_sp / ref_sp["z"].size * 1e6
    us_np = {s: t[("numpy", s)]["best"] / b.n_points * 1e6 for s in SOLVERS}
    table = []
    for sname, dname in (k for k in fns if k[0] != "numpy"):
        us = t[(sname, dname)]["best"] / b.n_points * 1e6
        table.append(
            dict(
                solver=sname,
                dtype=dname,
                evaluations=evaluations(SOLVERS[sname]),
                us_per_point=us,
                numpy_us_per_point=us_np[sname],
                x_scipy=us_sp / us,
                x_numpy=us_np[sname] / us,
                agreement=gate[(sname, dname)],
            )
        )
    return dict(
        points=b.n_points,
        scipy_points=int(ref_sp["z"].size),
        scipy_us_per_point=us_sp,
        numpy_us_per_point=us_np,
        numpy_max_rel_err=np_err,
        table=table,
    )


def _markdown_throughput(th: dict) -> str:
    rows = [
        "| solver | dtype | residual evaluations per point | µs/point | NumPy peer (same"
        " algorithm) µs/point | × SciPy | × NumPy peer | agreement |",
        "|---|---|---|---:|---:|---:|---:|---|",
    ]
    for r in th["table"]:
        rows.append(
            f"| {r['solver']} | {r['dtype']} | {r['evaluations']} | {r['us_per_point']:.1f}"
            f" | {r['numpy_us_per_point']:.1f} | ×{r['x_scipy']:.1f} | ×{r['x_numpy']:.2f}"
            f" | {r['agreement']} |"
        )
    return "\n".join(rows)


def _markdown_gradients(grads: dict) -> str:
    rows = [
        "| solver | forward ms | value_and_grad ms | ratio best | ratio median | FD vs AD max rel |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for sname, g in grads.items():
        rows.append(
            f"| {sname} | {g['forward_best_s'] * 1e3:.2f} | {g['value_and_grad_best_s'] * 1e3:.2f}"
            f" | ×{g['grad_over_forward']:.2f} | ×{g['grad_over_forward_median']:.2f}"
            f" | {g['fd_vs_ad_max_rel']:.0e} |"
        )
    return "\n".join(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.issue11_table")
    ap.add_argument("--reps", type=int, default=2)
    ap.add_argument("--points", type=int, default=POINTS, help="batch size (cases.batch)")
    ap.add_argument("--scipy-points", type=int, default=SCIPY_POINTS, help="SciPy subsample")
    ap.add_argument("--skip", action="append", choices=("gradients", "cli"), default=[])
    ap.add_argument("--json", metavar="PATH")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    res = dict(load_avg_start=os.getloadavg(), jax=jax.__version__)
    print(f"load average at start {res['load_avg_start']}", flush=True)
    res["throughput"] = throughput_table(args.reps, args.points, args.scipy_points)
    res["load_avg_after_throughput"] = os.getloadavg()
    print(_markdown_throughput(res["throughput"]), flush=True)
    if "gradients" not in args.skip:
        res["gradients"] = {s: gradients(max(args.reps, 3), o) for s, o in SOLVERS.items()}
        print(_markdown_gradients(res["gradients"]), flush=True)
    if "cli" not in args.skip:
        res["cli"] = cli_startup.measure(args.reps)
        print(cli_startup.markdown(res["cli"]), flush=True)
    res["load_avg_end"] = os.getloadavg()
    res["wall_s"] = time.perf_counter() - t0
    th = res["throughput"]
    peers = ", ".join(f"{s.split(':')[0]} {us:.1f}" for s, us in th["numpy_us_per_point"].items())
    print(
        f"SciPy {th['scipy_us_per_point']:.0f} µs/point ({th['scipy_points']} points),"
        f" NumPy peer µs/point: {peers}; wall {res['wall_s']:.0f} s;"
        f" load average at end {res['load_avg_end']}"
    )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
