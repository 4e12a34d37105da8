"""Do the soil fit's standard errors cover the truth about 95 % of the time at 2 SE?

    python docs/scripts/fit_coverage.py [--draws N]

Set up before any result was seen: Table 2's soil, two rigid wheels (D = 0.2 m, b = 0.1 and
0.05 m: two widths separate k_c from k_phi, eqs 2, 5), W = 49.05 N, eight slips −0.6 … 0.9,
drawbar pull, torque and sinkage with 2 % seeded Gaussian noise (σ unknown to the fit, so
estimated from the residuals); k_c, k_phi and a_1 fitted by ``optimize.fit_soil`` with
Levenberg–Marquardt only (``FitOptions(n_starts=1, adam_steps=0)``) from the truth.
Per draw and parameter the standard score z = (fit − truth)/SE.

With SE right, |z| ≤ 2 in ≈ 95.4 % of draws and mean z² ≈ 1. For 40 draws (the default)
the count within 2 SE is ≥ 33 with probability 0.9997, and mean z² (SD ≈ 0.25 over 40
draws) lies in [0.5, 1.7]: standard errors too large fail the second check, too small
fail both. The script asserts both and exits non-zero if either fails;
tests/test_fit.py runs its first draws.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # this checkout's jaxwheel and optimize

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

import numpy as np  # noqa: E402
from jaxwheel.optimize import FitOptions, IdentifiabilityWarning, fit_soil, synthetic_data  # noqa: E402

import jaxwheel as jw  # noqa: E402

SLIPS8 = np.array([-0.6, -0.3, -0.1, 0.05, 0.2, 0.4, 0.6, 0.9])
QUANTITIES = ("drawbar_N", "torque_Nm", "sinkage_m")
NAMES = ("k_c", "k_phi", "a_1")
LM_ONLY = FitOptions(n_starts=1, adam_steps=0)


def standard_scores(n_draws: int, rel_noise: float = 0.02) -> dict[str, np.ndarray]:
    """z = (fit − truth)/SE of k_c, k_phi, a_1 over ``n_draws`` seeded noisy campaigns
    (draw d uses seeds 1000 + 2d and 1001 + 2d for the two widths)."""
    soil = jw.paper_soil()
    wheels = [jw.Wheel.rigid_wheel(D=0.2, b=0.1), jw.Wheel.rigid_wheel(D=0.2, b=0.05)]
    truth = {n: float(np.asarray(getattr(soil, n))) for n in NAMES}
    z = {n: [] for n in NAMES}
    for seed in range(n_draws):
        datas = [
            synthetic_data(
                soil,
                w,
                [49.05],
                SLIPS8,
                quantities=QUANTITIES,
                rel_noise=rel_noise,
                seed=1000 + 2 * seed + i,
                with_sigma=False,
            )
            for i, w in enumerate(wheels)
        ]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IdentifiabilityWarning)
            fit = fit_soil(datas, wheels, soil, options=LM_ONLY)
        if not fit.converged:
            raise RuntimeError(f"draw {seed}: the fit did not converge ({fit.message})")
        for n in NAMES:
            z[n].append((fit.params[n] - truth[n]) / fit.stderr[n])
    return {n: np.asarray(v) for n, v in z.items()}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=40)
    n = ap.parse_args().draws
    z = standard_scores(n)
    ok = True
    print(f"{n} draws; expected: within 2 SE ≈ {0.954 * n:.1f}, mean z² ≈ 1")
    for name, zn in z.items():
        inside, mz2 = int(np.sum(np.abs(zn) <= 2.0)), float(np.mean(zn**2))
        good = inside >= 33 * n / 40 and 0.5 <= mz2 <= 1.7
        ok &= good
        print(f"  {name:6s} within 2 SE: {inside:3d}/{n}   mean z²: {mz2:.3f}   {'ok' if good else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
