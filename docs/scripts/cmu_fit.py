"""Fit the CMU smooth-wheel data (data/cmu_smooth_wheel_beta0.csv) under both braking readings.

Run from the repository root:

    python docs/scripts/cmu_fit.py            # prints the tables and residuals, writes docs/img/cmu_fit.png

The same fits from the command line (one braking reading each):

    jaxwheel fit data/cmu_smooth_wheel_beta0.csv --D 0.116 --b 0.05 --rigid \\
        --params k_phi n c phi k a_0 a_1 --set k_c=0 phi=29 --braking-model kinematic

Choices, made before fitting and not changed after: the wheel is rigid (r = 0.058 m,
b = 0.05 m, data/README.md); one rigid width sees k_c and k_phi only as k_c/b + k_phi,
so k_c = 0 and k_phi carries the modulus; lam = 0.1 (the paper's) is not fitted; the
start is the paper's soil with phi = 29° (the sand's angle of repose, data/README.md);
the multi-start and optimiser settings are the library defaults.
"""

from __future__ import annotations

import math
import os
import sys
import warnings

import jax

jax.config.update("jax_enable_x64", True)

import numpy as np  # noqa: E402
from jaxwheel.optimize import fit_soil, read_csv  # noqa: E402

import jaxwheel as jw  # noqa: E402
from jaxwheel.apps.fit_summary import plot_fits, report  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "data", "cmu_smooth_wheel_beta0.csv")
OUT = os.path.join(ROOT, "docs", "img", "cmu_fit.png")
PARAMS = ("k_phi", "n", "c", "phi", "k", "a_0", "a_1")


def split_rms(fit, q):
    res, s = fit.residuals[q], fit.data.slip
    out = {}
    for name, sel in (("braking s<0", s < 0), ("driving s>=0", s >= 0)):
        r = res[sel & np.isfinite(res)]
        out[name] = float(np.sqrt(np.mean(r**2)))
    return out


def main() -> int:
    data = read_csv(DATA)
    wheel = jw.Wheel.rigid_wheel(D=0.116, b=0.05)
    guess = jw.paper_soil().replace(k_c=0.0, phi=math.radians(29.0))
    fits = []
    for braking in ("paper", "kinematic"):
        print(f"=== braking={braking}: fit {' '.join(PARAMS)} (k_c = 0, lam = 0.1 fixed)")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the warnings are printed with the report
            fit = fit_soil(
                data,
                wheel,
                guess,
                params=PARAMS,
                model_options=jw.ModelOptions(braking=braking),
                progress=lambda m: print("  " + m),
            )
        print(report(fit))
        for q, unit, f in (("drawbar_N", "N", 1.0), ("sinkage_m", "mm", 1e3)):
            parts = ", ".join(f"{k} {f * v:.3g} {unit}" for k, v in split_rms(fit, q).items())
            print(f"rms {q} by range: {parts}")
        fits.append(fit)
    print("=== the default parameters (k_c k_phi a_1) from the same data, braking=kinematic")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = fit_soil(
            data,
            wheel,
            jw.paper_soil().replace(phi=math.radians(29.0)),
            model_options=jw.ModelOptions(braking="kinematic"),
        )
    print(report(fit))
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    plot_fits(
        fits,
        wheel,
        OUT,
        title="CMU smooth rigid wheel, dry sand (27 runs); fit of " + " ".join(PARAMS),
        labels=["braking=paper", "braking=kinematic"],
    )
    print(f"wrote {os.path.relpath(OUT, ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
