"""Cost of a 3-D point against a 2-D point (issue 12: "a 3-D point costs at most 2×").

One process, the same points for every case: a batch of flexible designs (P_w spread
over 2.5–20 kPa) × a vector of slips in [0.05, 0.9]; the 2-D case is the seed model
(``lateral="none"``, β = 0), the 3-D cases the recommended options (lateral shear,
bulldozing, slip-sinkage) at β ≠ 0 (one β per slip point, 10°–80°), with and without
grousers. Each case is compiled and run once (warm-up), then timed ``--repeats`` times
with the cases interleaved; the median per point is reported. No assertion: a number.

    python -m benchmarks.cost_3d [--designs 50] [--slips 21] [--repeats 7] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import time

import jax
import numpy as np

jax.config.update("jax_enable_x64", True)

import jaxwheel as jw  # noqa: E402

OPTS_3D = dict(lateral="ishigami", bulldozing=True, slip_sinkage=True)


def cases(n_designs: int, n_slips: int) -> dict:
    soil = jw.paper_soil()
    soil3 = soil.replace(n_1=0.3, gamma=1.33e3 * 9.81)
    load = jw.Load(W=jw.paper_case()[2].W)
    P_w = np.geomspace(2500.0, 20000.0, n_designs)
    wheel = jw.Wheel(D=0.2, b=0.1, P_w=P_w, h=0.05, k_e=7.0)
    grousered = wheel.replace(grouser_height=0.005, grouser_count=16)
    slips = np.linspace(0.05, 0.9, n_slips)
    betas = np.radians(np.linspace(10.0, 80.0, n_slips))
    return {
        "2d (lateral=none)": (soil, wheel, load, slips, jw.ModelOptions(), 0.0),
        "3d ishigami+bulldozing+slip_sinkage": (soil3, wheel, load, slips, jw.ModelOptions(**OPTS_3D), betas),
        "3d isotropic+bulldozing+slip_sinkage": (
            soil3,
            wheel,
            load,
            slips,
            jw.ModelOptions(**dict(OPTS_3D, lateral="isotropic")),
            betas,
        ),
        "3d ishigami + grousers": (soil3, grousered, load, slips, jw.ModelOptions(**OPTS_3D), betas),
    }


def _run(case) -> float:
    soil, wheel, load, slips, opts, beta = case
    t0 = time.perf_counter()
    out = jw.sweep(soil, wheel, load, slips, opts, slip_angle=beta)
    jax.block_until_ready(out)
    return time.perf_counter() - t0


def measure(n_designs: int = 50, n_slips: int = 21, repeats: int = 7) -> dict:
    all_cases = cases(n_designs, n_slips)
    points = n_designs * n_slips
    compile_s = {name: _run(c) for name, c in all_cases.items()}  # warm-up (compile + run)
    times: dict[str, list[float]] = {name: [] for name in all_cases}
    for _ in range(repeats):
        for name, c in all_cases.items():
            times[name].append(_run(c))
    base = statistics.median(times["2d (lateral=none)"])
    rows = {}
    for name, ts in times.items():
        med = statistics.median(ts)
        rows[name] = dict(
            median_s=med,
            us_per_point=1e6 * med / points,
            ratio_to_2d=med / base,
            min_s=min(ts),
            first_call_s=compile_s[name],
        )
    return dict(
        points=points,
        designs=n_designs,
        slips=n_slips,
        repeats=repeats,
        load_average=list(os.getloadavg()),
        jax=jax.__version__,
        devices=str(jax.devices()),
        cases=rows,
    )


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--designs", type=int, default=50)
    p.add_argument("--slips", type=int, default=21)
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--json", default=None, help="write the numbers here")
    a = p.parse_args(argv)
    res = measure(a.designs, a.slips, a.repeats)
    print(f"{res['points']} points, median of {res['repeats']}, load average {res['load_average']}")
    print(f"{'case':42s} {'us/point':>9s} {'x 2d':>6s} {'first call s':>12s}")
    for name, r in res["cases"].items():
        print(f"{name:42s} {r['us_per_point']:9.1f} {r['ratio_to_2d']:6.2f} {r['first_call_s']:12.1f}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)
    assert math.isfinite(res["cases"]["2d (lateral=none)"]["median_s"])


if __name__ == "__main__":
    main()
