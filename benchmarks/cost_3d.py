"""Cost of a 3-D point against a 2-D point, the same points in one process.

A batch of flexible designs (P_w over 2.5–20 kPa) × slips in [0.05, 0.9], all on one soil
(Table 2's, with n_1 = 0.3 and a unit weight for slip-sinkage and bulldozing). The 2-D
case is the seed model (``lateral="none"``, β = 0); the 3-D cases take the recommended
options (lateral shear, bulldozing, slip-sinkage) at a slip angle β ≠ 0 (one β per slip,
10°–80°), with and without grousers. Each case is compiled and run once, then timed
``repeats`` times with the cases interleaved; the median per point is kept.
"""

from __future__ import annotations

import statistics
import time

import jax
import numpy as np

import jaxwheel as jw

OPTS_3D = dict(lateral="ishigami", bulldozing=True, slip_sinkage=True)
BASE = "2-D (lateral none, β = 0)"


def cases(n_designs: int, n_slips: int) -> dict:
    """Case name → (soil, wheel, load, slips, options, slip angle [rad])."""
    soil3 = jw.paper_soil().replace(n_1=0.3, gamma=1.33e3 * 9.81)
    load = jw.Load(W=jw.paper_case()[2].W)
    wheel = jw.Wheel(D=0.2, b=0.1, P_w=np.geomspace(2500.0, 20000.0, n_designs), h=0.05, k_e=7.0)
    grousered = wheel.replace(grouser_height=0.005, grouser_count=16)
    slips = np.linspace(0.05, 0.9, n_slips)
    betas = np.radians(np.linspace(10.0, 80.0, n_slips))
    iso = jw.ModelOptions(**dict(OPTS_3D, lateral="isotropic"))
    return {
        BASE: (soil3, wheel, load, slips, jw.ModelOptions(), 0.0),
        "3-D ishigami + bulldozing + slip-sinkage": (
            soil3,
            wheel,
            load,
            slips,
            jw.ModelOptions(**OPTS_3D),
            betas,
        ),
        "3-D isotropic + bulldozing + slip-sinkage": (soil3, wheel, load, slips, iso, betas),
        "3-D ishigami + 16 grousers": (soil3, grousered, load, slips, jw.ModelOptions(**OPTS_3D), betas),
    }


def _run(case) -> float:
    soil, wheel, load, slips, opts, beta = case
    t0 = time.perf_counter()
    jax.block_until_ready(jw.sweep(soil, wheel, load, slips, opts, slip_angle=beta))
    return time.perf_counter() - t0


def cost_3d(n_designs: int, n_slips: int = 21, repeats: int = 5) -> dict:
    """Median µs per point of each case and its ratio to the 2-D case."""
    all_cases = cases(n_designs, n_slips)
    points = n_designs * n_slips
    first = {name: _run(c) for name, c in all_cases.items()}  # compile + run
    times: dict[str, list[float]] = {name: [] for name in all_cases}
    for _ in range(repeats):
        for name, c in all_cases.items():
            times[name].append(_run(c))
    base = statistics.median(times[BASE])
    rows = []
    for name, ts in times.items():
        med = statistics.median(ts)
        rows.append(
            dict(case=name, us_per_point=1e6 * med / points, over_2d=med / base, first_call_s=first[name])
        )
        print(f"  {name:44s} {rows[-1]['us_per_point']:8.1f} µs/point  ×{med / base:.2f} 2-D", flush=True)
    return dict(points=points, designs=n_designs, slips=n_slips, repeats=repeats, cases=rows)
