"""The jaxwheel benchmark suite: jaxwheel against a SciPy reference and a NumPy peer.

    python -m benchmarks.run [--quick] [--cli] [--json PATH] [--only NAMES]
    python -m benchmarks.report          # benchmarks/RESULTS.md from the JSON

Measurements (one module each; every timing is a ratio taken in this process, the
timings of jaxwheel and its baseline interleaved and the best of several repeats kept,
since the machine may be shared):

1. ``throughput`` (:mod:`benchmarks.throughput`): slip points per second (a point is the
   dynamic sinkage solve plus all forces) against both baselines, each batch gated by
   agreement to 1e-6 on the very points timed (:mod:`benchmarks.agree`);
2. ``gradients`` (:mod:`benchmarks.gradient_cost`): value_and_grad of Σ η over a slip
   curve with respect to every soil and wheel field, against the forward pass and
   against central finite differences;
3. ``compile`` (:mod:`benchmarks.compile_cost`): compile time of a sweep and of one optax
   step, and that second calls do not recompile (asserted);
4. ``accuracy`` (:mod:`benchmarks.accuracy`, :mod:`benchmarks.float32_accuracy`): error
   against ``quad_order`` versus SciPy quad at 1e-12, on braking lanes, and float32
   against float64 over the soil library;
5. ``memory`` (:mod:`benchmarks.memory`): peak resident memory of a fresh process against
   batch size and ``chunk_size``;
6. ``devices`` (:mod:`benchmarks.devices`): one sweep sharded over 1 and 2 CPU devices;
7. ``cost_3d`` (:mod:`benchmarks.cost_3d`): a 3-D point (slip angle, lateral shear,
   bulldozing, slip-sinkage, grousers) against a 2-D point;
8. ``cli`` (:mod:`benchmarks.cli_startup`, only with ``--cli``): ``jaxwheel paper``,
   ``jaxwheel optimize-pressure`` and ``jaxwheel sweep`` (3 wheels × 21 slips, rover
   figures on) cold and warm against a bare ``import jaxwheel``.

``--quick`` runs every section on smaller batches (about 2–3 minutes on 2 cores); the
full run takes about 15. The JSON (default ``benchmarks/results.json``) records the
commit, date, machine, load average before and after, and library versions.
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

from . import cli_startup, cost_3d, float32_accuracy  # noqa: E402
from ._harness import conditions  # noqa: E402
from .accuracy import accuracy, accuracy_braking  # noqa: E402
from .compile_cost import optimiser_step, sweep_recompile_check  # noqa: E402
from .devices import multi_device  # noqa: E402
from .gradient_cost import gradients  # noqa: E402
from .memory import FULL_CONFIGS, QUICK_CONFIGS, memory, million_point_row  # noqa: E402
from .report import DEFAULT_JSON  # noqa: E402
from .throughput import FULL_BATCHES, QUICK_BATCHES, throughput  # noqa: E402

SCHEMA = "jaxwheel-bench/2"
SECTIONS = ("throughput", "gradients", "compile", "accuracy", "memory", "devices", "cost_3d", "cli")


def _throughput(res: dict, quick: bool, reps: int) -> None:
    res["throughput"] = throughput(QUICK_BATCHES if quick else FULL_BATCHES, quick, reps)


def _gradients(res: dict, quick: bool, reps: int) -> None:
    res["gradients"] = gradients(reps)


def _compile(res: dict, quick: bool, reps: int) -> None:
    res["compile"] = dict(optimiser_step=optimiser_step(), sweep_second_call=sweep_recompile_check())


def _accuracy(res: dict, quick: bool, reps: int) -> None:
    res["accuracy"] = dict(
        quad_order=accuracy(quick),
        braking=accuracy_braking((8, 24, 64) if quick else (8, 12, 16, 24, 32, 48, 64), 3 if quick else 6),
        float32=float32_accuracy.summary(8 if quick else 28),
    )


def _memory(res: dict, quick: bool, reps: int) -> None:
    res["memory"] = memory(QUICK_CONFIGS if quick else FULL_CONFIGS)
    big = next((r for r in res["memory"] if r["points"] == 1_000_000), None)
    if big is not None and "throughput" in res:
        res["throughput"].append(million_point_row(big, res["throughput"][-1]))


def _devices(res: dict, quick: bool, reps: int) -> None:
    res["devices"] = multi_device(2_000 if quick else 10_000, 2 if quick else 3)


def _cost_3d(res: dict, quick: bool, reps: int) -> None:
    res["cost_3d"] = cost_3d.cost_3d(50, 21, 3 if quick else 7)


def _cli(res: dict, quick: bool, reps: int) -> None:
    res["cli"] = cli_startup.measure()


_RUNNERS = dict(
    zip(
        SECTIONS,
        (_throughput, _gradients, _compile, _accuracy, _memory, _devices, _cost_3d, _cli),
        strict=True,
    )
)


def _parse(argv) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.run", description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="smaller batches and fewer repeats (2-3 min)")
    parser.add_argument(
        "--cli", action="store_true", help="also the CLI start-up section (slow: fresh processes)"
    )
    parser.add_argument(
        "--json", metavar="PATH", default=str(DEFAULT_JSON), help="where to write the results"
    )
    parser.add_argument("--only", metavar="NAMES", help=f"comma-separated subset of {','.join(SECTIONS)}")
    parser.add_argument("--reps", type=int, default=None, help="timing repeats (default 3 quick, 5 full)")
    args = parser.parse_args(argv)
    names = args.only.split(",") if args.only else [s for s in SECTIONS if s != "cli" or args.cli]
    unknown = sorted(set(names) - set(SECTIONS))
    if unknown:
        parser.error(f"--only: unknown sections {unknown}; valid: {', '.join(SECTIONS)}")
    args.sections = [s for s in SECTIONS if s in names]
    return args


def _header(quick: bool) -> dict:
    dev = jax.devices()[0]
    res = dict(schema=SCHEMA, mode="quick" if quick else "full") | conditions()
    res |= dict(
        device=f"{dev.platform}:{dev.device_kind} ×{jax.device_count()}",
        dtype="float64",
        options=dataclasses.asdict(jw.ModelOptions()),
        load_before=list(os.getloadavg()),
        section_s={},
    )
    print(f"jaxwheel benchmarks ({res['mode']}) at {res['commit']}, device {res['device']},"
          f" load average {res['load_before'][0]:.1f}", flush=True)  # fmt: skip
    return res


def main(argv: list[str] | None = None) -> int:
    args = _parse(argv)
    reps = args.reps or (3 if args.quick else 5)
    t_start = time.perf_counter()
    res = _header(args.quick)
    for k, name in enumerate(args.sections, 1):
        print(f"{k}. {name}", flush=True)
        t0 = time.perf_counter()
        _RUNNERS[name](res, args.quick, reps)
        res["section_s"][name] = time.perf_counter() - t0
    res["load_after"] = list(os.getloadavg())
    res["wall_s"] = time.perf_counter() - t_start
    print(
        f"done in {res['wall_s']:.0f} s, load average {res['load_after'][0]:.1f}; wrote {args.json}",
        flush=True,
    )
    with open(args.json, "w") as fh:
        json.dump(res, fh, indent=1)
        fh.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
