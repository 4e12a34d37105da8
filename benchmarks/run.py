"""Benchmarks of jaxwheel against the SciPy and NumPy baselines (issue #6).

    python -m benchmarks.run [--quick] [--json PATH]

Measurements, each a ratio taken in one process (timings of jaxwheel and a baseline are
interleaved and the best of several repeats is kept, because the machine is shared),
one module each:

1. :mod:`benchmarks.throughput`: slip points per second (a point is the full dynamic
   sinkage solve plus all forces) for batches of 1, 21, 10³, 10⁴, 10⁵, 10⁶ points,
   against both baselines;
2. :mod:`benchmarks.gradient_cost`: value_and_grad of Σ η over a slip curve with respect
   to every soil and wheel field (14 parameters), against the forward pass and against
   central finite differences;
3. :mod:`benchmarks.compile_cost`: compile time of a sweep and of one optax step on P_w,
   and that second calls do not recompile;
4. :mod:`benchmarks.accuracy`: accuracy against ``quad_order`` versus a tight-tolerance
   SciPy reference, for n = 1 (paper soil), n = 0.6 and n = 1.4;
5. :mod:`benchmarks.memory`: peak memory (VmHWM of a fresh subprocess) against batch size
   and ``chunk_size``, including 10⁶ points in chunks;
6. :mod:`benchmarks.devices`: one sweep sharded with ``jax.shard_map`` over 1 and 2 CPU
   devices (``XLA_FLAGS=--xla_force_host_platform_device_count=2``, subprocess).

Before any timing counts, both baselines are checked against jaxwheel to 1e-6 relative
on the very points that are timed (:mod:`benchmarks.agree`). ``--quick`` (≤ 2 minutes
here) runs 1–3 on batches of 21 and 10⁴ points and leaves 4–6 to the full run; fields
it does not measure are ``null`` in the JSON, with a note.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time

import jax

jax.config.update("jax_enable_x64", True)  # before any array exists (also done by _harness)

import jaxwheel as jw  # noqa: E402

from ._harness import machine  # noqa: E402
from .accuracy import accuracy, accuracy_braking  # noqa: E402
from .compile_cost import optimiser_step, sweep_recompile_check  # noqa: E402
from .devices import multi_device  # noqa: E402
from .gradient_cost import gradients  # noqa: E402
from .memory import memory, million_point_row  # noqa: E402
from .throughput import FULL_BATCHES, QUICK_BATCHES, throughput  # noqa: E402

SCHEMA = "jaxwheel-bench/1"


def _parse(argv) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.run", description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--quick", action="store_true", help="batches of 21 and 1e4 points, measurements 1-3 only (≤ 2 min)"
    )
    parser.add_argument("--json", metavar="PATH", help="write the results as JSON (schema jaxwheel-bench/1)")
    parser.add_argument("--reps", type=int, default=None, help="timing repeats (default 3 quick, 5 full)")
    return parser.parse_args(argv)


def _header(quick: bool) -> dict:
    dev = jax.devices()[0]
    res = dict(
        schema=SCHEMA,
        mode="quick" if quick else "full",
        device=f"{dev.platform}:{dev.device_kind} ×{jax.device_count()}",
        dtype="float64",
        machine=machine(),
        load_avg_start=os.getloadavg(),
        options=dataclasses.asdict(jw.ModelOptions()),
    )
    print(
        f"jaxwheel benchmarks ({res['mode']}), device {res['device']},"
        f" load average {res['load_avg_start'][0]:.1f}",
        flush=True,
    )
    return res


def _measure_core(res: dict, quick: bool, reps: int) -> None:
    """Measurements 1-3 (the quick run) and their headline fields."""
    print("1. throughput", flush=True)
    res["throughput"] = throughput(QUICK_BATCHES if quick else FULL_BATCHES, quick, reps)
    largest = res["throughput"][-1]
    headline = next((r for r in res["throughput"] if r["points"] == 100_000), None) or largest
    res.update(
        points_per_s=largest["jw_points_per_s"],
        points_per_s_batch=largest["points"],
        speedup_vs_scipy=headline["speedup_vs_scipy"],
        speedup_vs_numpy=headline["speedup_vs_numpy"],
        speedup_batch=headline["points"],
    )
    print("2. gradients", flush=True)
    res["gradients"] = gradients(reps)
    res["grad_over_forward"] = res["gradients"]["grad_over_forward"]
    res["fd_over_grad"] = res["gradients"]["fd_over_grad"]
    print("3. compile", flush=True)
    res["optimiser_step"] = optimiser_step()
    res["sweep_second_call"] = sweep_recompile_check()
    res["compile_s"] = next(r["compile_s"] for r in res["throughput"] if r["points"] == 21)
    res["compile_s_optimiser_step"] = res["optimiser_step"]["compile_s"]


def _measure_full(res: dict) -> None:
    """Measurements 4-6 (full run only)."""
    print("4. accuracy vs quad_order", flush=True)
    res["accuracy"] = accuracy(quick=False)
    res["accuracy_braking"] = accuracy_braking()
    print("5. peak memory", flush=True)
    res["memory"] = memory()
    big = next(r for r in res["memory"] if r["points"] == 1_000_000)
    res["peak_mem_mb_1e6"] = big["peak_rss_mb"]
    row = million_point_row(big, res["throughput"][-1])
    res["throughput"].append(row)
    res["points_per_s"] = row["jw_points_per_s"]
    res["points_per_s_batch"] = row["points"]
    print("6. multi-device", flush=True)
    res["multi_device"] = multi_device(10_000, 3)
    res["device_scaling_2"] = res["multi_device"]["scaling"]


def _summary(res: dict) -> str:
    return (
        f"done in {res['wall_s']:.0f} s: {res['points_per_s']:.0f} points/s at {res['points_per_s_batch']};"
        f" ×{res['speedup_vs_scipy']:.1f} SciPy, ×{res['speedup_vs_numpy']:.2f} NumPy"
        f" at {res['speedup_batch']};"
        f" grad/forward {res['grad_over_forward']:.2f}; FD/grad {res['fd_over_grad']:.1f};"
        f" compile {res['compile_s']:.1f} s;"
        f" peak memory at 1e6 {res['peak_mem_mb_1e6']} MB; load average {res['load_avg_end'][0]:.1f}"
    )


def main(argv: list[str] | None = None) -> int:
    args = _parse(argv)
    reps = args.reps or (3 if args.quick else 5)
    t_start = time.perf_counter()
    res = _header(args.quick)
    _measure_core(res, args.quick, reps)
    if args.quick:
        res["peak_mem_mb_1e6"] = None
        res["notes"] = [
            "quick mode: accuracy (4), memory (5) and multi-device (6) run only in the full run;"
            " peak_mem_mb_1e6 is null here, see benchmarks/RESULTS.md for the last full run.",
        ]
    else:
        _measure_full(res)
    res["load_avg_end"] = os.getloadavg()
    res["wall_s"] = time.perf_counter() - t_start
    print(_summary(res), flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
