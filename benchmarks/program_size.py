"""Size, compile time and run time of the core's programs, in this checkout and baselines.

    python -m benchmarks.program_size [--reps 3] [--points 10000] [--baseline DIR ...]

Each measurement is a fresh process (``PYTHONPATH`` = the checkout, so a baseline is, e.g.,
``git archive <commit>`` unpacked in a folder), float64, and the checkouts are run
interleaved, ``--reps`` times each; the table gives each figure's best run. The programs:

* **gradient**: the optimiser's kind of program, ``vmap(value_and_grad(η))`` at s = 0.2
  with respect to P_w over 2 lanes (static and dynamic solves and their implicit VJPs),
  compiled with the "latency" profile (``jaxwheel.compiler_options``): jaxpr equations
  (sub-jaxprs counted), StableHLO characters, wall and CPU seconds to trace and lower, and
  to compile; run time a call.
* **sweep**: ``jw.sweep`` over :func:`benchmarks.cases.batch` (``--points``), the default
  options: the first call's wall time (trace and compile included) and the run time a
  point of the calls after it.
* **curve gradient**: value_and_grad of Σ η over 21 slips (paper wheel, P_w = 5 kPa) with
  respect to P_w, k_c, k_φ, n, jitted: run time against the forward pass.

CPU seconds count both threads; on this shared machine they move less with the load than
wall seconds do.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

CHILD = "--child"


def _equations(jaxpr) -> int:
    from jax.extend import core as jcore

    n = 0
    for eqn in jaxpr.eqns:
        n += 1
        for p in eqn.params.values():
            for sub in p if isinstance(p, (list, tuple)) else [p]:
                if isinstance(sub, jcore.ClosedJaxpr):
                    n += _equations(sub.jaxpr)
                elif isinstance(sub, jcore.Jaxpr):
                    n += _equations(sub)
    return n


def _best_of(fn, reps: int) -> float:
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def measure_here(points: int) -> dict:
    """The figures of the checkout this process imports (the child's task)."""
    import jax

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp

    import jaxwheel as jw  # the checkout's (PYTHONPATH), imported before benchmarks.cases

    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    from benchmarks import cases

    out = {"jaxwheel": os.path.dirname(jw.__file__)}
    soil, wheels, load = jw.paper_case()
    f, x = cases.optimiser_gradient_program()
    c0, t0 = time.process_time(), time.perf_counter()
    lowered = jax.jit(f, compiler_options=jw.compiler_options("latency")).lower(x)
    c1, t1 = time.process_time(), time.perf_counter()
    compiled = lowered.compile()
    c2, t2 = time.process_time(), time.perf_counter()
    out["gradient"] = dict(
        equations=_equations(jax.make_jaxpr(f)(x).jaxpr),
        stablehlo_chars=len(lowered.as_text()),
        trace_lower_s=t1 - t0,
        trace_lower_cpu_s=c1 - c0,
        compile_s=t2 - t1,
        compile_cpu_s=c2 - c1,
        run_ms=_best_of(lambda: jax.block_until_ready([compiled(x) for _ in range(20)]), 3) / 20 * 1e3,
    )

    b = cases.batch(points)

    def sweep():
        return jax.block_until_ready(jw.sweep(b.soil, b.wheel, b.load, b.slips).DP)

    t0 = time.perf_counter()
    sweep()
    first = time.perf_counter() - t0
    per_point = _best_of(sweep, 5) / b.n_points * 1e6
    out["sweep"] = dict(points=b.n_points, first_call_s=first, us_per_point=per_point)

    slips = jnp.linspace(0.0, 1.0, 21)

    def curve(p):
        w = wheels[2].replace(P_w=p[0])
        so = soil.replace(k_c=p[1], k_phi=p[2], n=p[3])
        st = jw.solve_static(so, w, load)
        return jnp.nansum(jax.vmap(lambda s: jw.solve_dynamic(so, w, load, st, s).eta)(slips))

    p0 = jnp.array([5000.0, soil.k_c, soil.k_phi, soil.n])
    fwd, vg = jax.jit(curve), jax.jit(jax.value_and_grad(curve))
    jax.block_until_ready((fwd(p0), vg(p0)))
    fwd_s = _best_of(lambda: jax.block_until_ready(fwd(p0)), 10)
    vg_s = _best_of(lambda: jax.block_until_ready(vg(p0)), 10)
    out["curve_gradient"] = dict(forward_ms=fwd_s * 1e3, value_and_grad_ms=vg_s * 1e3, ratio=vg_s / fwd_s)
    return out


def _child(root: str, points: int) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([root, env.get("PYTHONPATH", "")])
    env["JAXWHEEL_NO_CACHE"] = "1"
    # Imported here: the child runs this file as a script, without the package.
    from benchmarks._harness import json_line

    argv = [sys.executable, os.path.abspath(__file__), CHILD, str(points)]
    return json_line(argv, env, f"program_size in {root}", cwd=root)


def _best(runs: list[dict]) -> dict:
    """Each figure's best (least) value over the runs; the counts are the same in all."""
    return {
        k: {f: min(r[k][f] for r in runs) for f in runs[0][k]} if isinstance(runs[0][k], dict) else runs[0][k]
        for k in runs[0]
    }


def markdown(results: dict[str, dict]) -> str:
    rows = [
        ("gradient program: jaxpr equations", "gradient", "equations", "{:,.0f}"),
        ("gradient program: StableHLO characters", "gradient", "stablehlo_chars", "{:,.0f}"),
        ("gradient program: trace + lower, wall s", "gradient", "trace_lower_s", "{:.2f}"),
        ("gradient program: trace + lower, CPU s", "gradient", "trace_lower_cpu_s", "{:.2f}"),
        ("gradient program: XLA compile, wall s", "gradient", "compile_s", "{:.2f}"),
        ("gradient program: XLA compile, CPU s", "gradient", "compile_cpu_s", "{:.2f}"),
        ("gradient program: run, ms a call", "gradient", "run_ms", "{:.3f}"),
        ("sweep: first call (trace + compile + run), s", "sweep", "first_call_s", "{:.2f}"),
        ("sweep: run, µs a point", "sweep", "us_per_point", "{:.1f}"),
        ("21-slip curve: forward, ms", "curve_gradient", "forward_ms", "{:.2f}"),
        ("21-slip curve: value_and_grad, ms", "curve_gradient", "value_and_grad_ms", "{:.2f}"),
    ]
    names = list(results)
    lines = ["| figure | " + " | ".join(names) + " |", "|---|" + "---:|" * len(names)]
    for label, part, field, fmt in rows:
        lines.append(f"| {label} | " + " | ".join(fmt.format(results[n][part][field]) for n in names) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == CHILD:
        print(json.dumps(measure_here(int(argv[1]))))
        return 0
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--baseline", action="append", default=[], help="a checkout to compare (repeatable)")
    ap.add_argument("--json", help="write every run here")
    args = ap.parse_args(argv)
    roots = {os.path.basename(os.path.abspath(b)) or b: os.path.abspath(b) for b in args.baseline}
    roots["this checkout"] = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    runs: dict[str, list] = {name: [] for name in roots}
    for _ in range(args.reps):
        for name, root in roots.items():
            runs[name].append(_child(root, args.points))
    best = {name: _best(r) for name, r in runs.items()}
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(runs=runs, best=best, reps=args.reps, points=args.points), fh, indent=1)
    print(markdown(best))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
