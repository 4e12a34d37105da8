"""Compile, load and run cost of jaxwheel's compile profiles ("throughput", "latency").

    python -m benchmarks.compile_profiles [--points 10000] [--reps 3]

One process, float64, the same two programs compiled with three option sets:

* ``throughput``: :data:`jaxwheel._compile.FUSION_OPTIONS` (every library program);
* ``legacy emitters``: those plus ``xla_cpu_use_fusion_emitters=False`` alone;
* ``latency``: :func:`jaxwheel.compiler_options` ("latency"), i.e. also LLVM at -O0
  (the optimiser's and the CLI applications' programs).

The programs: (1) the optimiser's kind of program, the vmapped value and gradient of η at
s = 0.2 with respect to P_w over 2 lanes (static + dynamic solve, implicit VJPs): XLA
compile time, size and load time of its serialised executable (what a warm CLI run pays),
and run time a call; (2) a ``jw.sweep`` over :func:`benchmarks.cases.batch` (``--points``)
traced inside one jit: compile time and run time a point. The lowering is shared, so the
compile times are XLA's alone.
"""

from __future__ import annotations

import argparse
import pickle
import time

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
from jax.experimental import serialize_executable  # noqa: E402

import jaxwheel as jw  # noqa: E402
from jaxwheel import _compile  # noqa: E402

from . import cases  # noqa: E402
from ._harness import block  # noqa: E402


def option_sets() -> dict[str, dict]:
    base = _compile.compiler_options("throughput")
    return {
        "throughput": base,
        "legacy emitters": {**base, "xla_cpu_use_fusion_emitters": False},
        "latency": _compile.compiler_options("latency"),
    }


def _best(fn, reps: int) -> float:
    best = float("inf")
    for _ in range(reps):
        t0 = time.perf_counter()
        block(fn())
        best = min(best, time.perf_counter() - t0)
    return best


def gradient_program(reps: int) -> dict:
    f, x = cases.optimiser_gradient_program()
    out = {}
    for name, opts in option_sets().items():
        lowered = jax.jit(f, compiler_options=opts).lower(x)
        t0 = time.perf_counter()
        compiled = lowered.compile()
        compile_s = time.perf_counter() - t0
        blob = pickle.dumps(serialize_executable.serialize(compiled))
        load_s = float("inf")
        for _ in range(reps):
            t0 = time.perf_counter()
            loaded = serialize_executable.deserialize_and_load(*pickle.loads(blob))
            load_s = min(load_s, time.perf_counter() - t0)
        run_s = _best(lambda loaded=loaded: [loaded(x) for _ in range(20)], reps) / 20
        mb = len(blob) / 1e6
        out[name] = dict(compile_s=compile_s, executable_mb=mb, load_s=load_s, run_ms=run_s * 1e3)
    return out


def sweep_program(points: int, reps: int) -> dict:
    b = cases.batch(points)
    args = (b.soil, b.wheel, b.load, jnp.asarray(b.slips))
    out = {}
    for name, opts in option_sets().items():
        prog = jax.jit(lambda s, w, l, x: jw.sweep(s, w, l, x).z, compiler_options=opts)  # noqa: E731, E741
        lowered = prog.lower(*args)
        t0 = time.perf_counter()
        compiled = lowered.compile()
        compile_s = time.perf_counter() - t0
        run_s = _best(lambda compiled=compiled: compiled(*args), reps)
        out[name] = dict(compile_s=compile_s, us_per_point=run_s / b.n_points * 1e6, points=b.n_points)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--reps", type=int, default=3)
    args = ap.parse_args(argv)
    grad = gradient_program(args.reps)
    print("value_and_grad of eta(P_w), 2 lanes (the optimiser's kind of program):")
    print("| profile | XLA compile s | executable MB | load s | run ms/call |")
    print("|---|---:|---:|---:|---:|")
    for name, r in grad.items():
        cells = f"{r['compile_s']:.2f} | {r['executable_mb']:.1f} | {r['load_s']:.3f} | {r['run_ms']:.2f}"
        print(f"| {name} | {cells} |")
    sweep = sweep_program(args.points, args.reps)
    print(f"\njw.sweep, {next(iter(sweep.values()))['points']} points:")
    print("| profile | XLA compile s | run µs/point |")
    print("|---|---:|---:|")
    for name, r in sweep.items():
        print(f"| {name} | {r['compile_s']:.2f} | {r['us_per_point']:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
