"""Fit the 3-D model on some slip angles of the CMU data, predict the others.

    python docs/scripts/cmu_3d_validation.py [--steps N]

Set up before any result was seen, and not changed after:
- split: fit on β ∈ {0, 30, 60, 90}°, predict β ∈ {15, 45, 75}° (both wheels);
- model: rigid wheel, ModelOptions(lateral="ishigami", bulldozing=True,
  slip_sinkage=True, braking="kinematic") (CMU's s = −1 is a locked wheel);
  smooth wheel D = 0.116 m; grousered wheel without a grouser model, D = 0.126 m (the
  grouser tips: an effective shear radius); b = 0.05 m;
- fitted: k_phi, n, c, phi, k, a_0, n_1 (one set per wheel); fixed: k_c = 0, a_1 = 0,
  λ = 0.1, γ = 1.33e3 kg/m³ × 9.81 (upstream's measured density);
- loss: mean squared residual of drawbar, lateral force and sinkage, each divided by the
  variance of that quantity on the fitting rows; Adam on unconstrained parameters
  (the library's ``optimize.fit_3d``, whose maps are the ranges this study set:
  n ∈ (0.2, 2.2), n_1 ∈ (0, 0.7));
- baseline: least squares, per quantity, on the same fitting rows, in the features
  1, s, s², s³, sin β, sin²β, s sin β, s² sin β, cos β, W.
Prints the held-out RMS of both next to each other; writes docs/img/cmu_3d_{wheel}.png.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))  # this checkout's jaxwheel and optimize

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

import numpy as np  # noqa: E402

import jaxwheel as jw  # noqa: E402
from jaxwheel import optimize  # noqa: E402

FIT_BETAS, HELD_OUT_BETAS = (0, 30, 60, 90), (15, 45, 75)
OPTIONS = jw.ModelOptions(lateral="ishigami", bulldozing=True, slip_sinkage=True, braking="kinematic")
WHEELS = {"smooth": 0.116, "grouser": 0.126}
QUANT = ("drawbar_N", "lateral_N", "sinkage_m")
FIXED = dict(k_c=0.0, a_1=0.0, lam=0.1, gamma=1.33e3 * 9.81)
START = dict(k_phi=5e5, n=1.0, c=1000.0, phi=math.radians(29.0), k=0.02, a_0=0.4, n_1=0.3)


def fit(wheel, d, steps):
    """The library's 3-D fit (optimize.fit_3d): same fitted fields, maps, loss and Adam(0.05)."""
    guess = optimize.start_soil_3d(**START, **FIXED)
    return optimize.fit_3d(d, wheel, guess, params=tuple(START), options=OPTIONS, steps=steps)


def features(d):
    s, b, W = d.slip, d.slip_angle, d.load_N
    sb = np.sin(b)
    return np.stack([np.ones_like(s), s, s**2, s**3, sb, sb**2, s * sb, s**2 * sb, np.cos(b), W], axis=1)


def baseline(train, test):
    X, Xt = features(train), features(test)
    return {q: Xt @ np.linalg.lstsq(X, train.values[q], rcond=None)[0] for q in QUANT}


def rms(a, b):
    m = np.isfinite(a) & np.isfinite(b)
    return float(np.sqrt(np.mean((a[m] - b[m]) ** 2)))


def figure(name, wheel, soil, d, train_mask):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    betas = sorted(set(np.round(np.rad2deg(d.slip_angle)).astype(int)))
    fig, axes = plt.subplots(3, len(betas), figsize=(2.3 * len(betas), 6.5), sharey="row", squeeze=False)
    grid = np.linspace(-1.0, 0.9, 40)
    W = float(np.mean(d.load_N))
    for j, bdeg in enumerate(betas):
        p = jw.sweep(soil, wheel, jw.Load(W), grid, OPTIONS, slip_angle=math.radians(bdeg))
        rows = np.round(np.rad2deg(d.slip_angle)) == bdeg
        held = not bool(train_mask[rows].any())
        for i, (q, attr, f) in enumerate(zip(QUANT, ("DP", "Fy", "z"), (1, 1, 1e3), strict=True)):
            ax = axes[i, j]
            ax.plot(d.slip[rows], f * d.values[q][rows], "o", ms=3, color="C1" if held else "C0")
            ax.plot(grid, f * np.asarray(getattr(p, attr)), "-", color="k", lw=1)
            if i == 0:
                ax.set_title(f"β = {bdeg}°" + (" (held out)" if held else ""), fontsize=8)
            if j == 0:
                ax.set_ylabel(("F_x [N]", "F_y [N]", "sinkage [mm]")[i])
            if i == 2:
                ax.set_xlabel("slip")
    fig.suptitle(
        f"CMU {name} wheel: measured (points) and the 3-D model fitted on β = 0, 30, 60, 90° (line)",
        fontsize=9,
    )
    fig.tight_layout()
    out = ROOT / "docs" / "img" / f"cmu_3d_{name}.png"
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=150)
    args = ap.parse_args()
    print(f"split: fit beta in {FIT_BETAS} deg, predict {HELD_OUT_BETAS} deg; options {OPTIONS.as_dict()}")
    for name, D in WHEELS.items():
        t0 = time.perf_counter()
        d = optimize.read_csv(ROOT / "data" / f"cmu_{name}_wheel_3d.csv")
        bdeg = np.round(np.rad2deg(d.slip_angle))
        train_mask = np.isin(bdeg, FIT_BETAS)
        train, test = d.select(train_mask), d.select(np.isin(bdeg, HELD_OUT_BETAS))
        wheel = jw.Wheel.rigid_wheel(D, 0.05)
        result = fit(wheel, train, args.steps)
        soil, cost = result.soil, result.loss
        pred = optimize.predict(soil, wheel, test, OPTIONS)
        fit_pred = optimize.predict(soil, wheel, train, OPTIONS)
        base = baseline(train, test)
        params = {k: float(getattr(soil, k)) for k in ("k_phi", "n", "c", "phi", "k", "a_0", "n_1")}
        print(f"\n{name} wheel (D = {D} m): fit cost {cost:.4f}, {time.perf_counter() - t0:.0f} s")
        print("  fitted:", ", ".join(f"{k}={v:.4g}" for k, v in params.items()))
        print(
            f"  invalid rows: fit {int((~fit_pred.valid).sum())}/{train.n_rows}, "
            f"held out {int((~pred.valid).sum())}/{test.n_rows}"
        )
        head = f"  {'quantity':<11}{'fit RMS':>10}{'held-out RMS':>14}{'baseline held-out':>19}"
        print(head)
        for q in QUANT:
            f = 1e3 if q == "sinkage_m" else 1.0
            unit = "mm" if q == "sinkage_m" else "N"
            print(
                f"  {q:<11}{f * fit_pred.rms[q]:>8.2f}{unit:>2}{f * pred.rms[q]:>12.2f}{unit:>2}"
                f"{f * rms(base[q], test.values[q]):>17.2f}{unit:>2}"
            )
        print("  figure:", figure(name, wheel, soil, d, train_mask).relative_to(ROOT))


if __name__ == "__main__":
    main()
