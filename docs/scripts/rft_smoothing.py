"""The effect of the RFT model's smoothing on its forces (docs/model.md, "Resistive-force theory").

    python docs/scripts/rft_smoothing.py [--eps-s 0.05 0.02 0.01]

The CMU smooth wheel (D = 0.116 m, b = 0.05 m) on ρ = 1330 kg/m³, φ = 29°, μ_s = 0.3
at W = 20 N. For each (s, β) the sinkage balancing W is found by brentq with the
smoothed stress (jaxwheel's SMOOTHING) and with the sharp one (every ε = 0: the
reference code's switches), both at 256 Gauss–Legendre points a rim panel and a face
axis; printed: both sinkages and the changes of F_x, F_y and T at equilibrium.

``--eps-s`` compares choices of the orientation sign's ε_s (the other ε as SMOOTHING):
per value, the largest |z − z_sharp| for β ≤ 60° and for β = 85°, 89.5°, and the error of
the fixed rule at 12 and 24 points (the held-out study's and the default order) against
256 points: max |ΔF| / max |F| at the smoothed equilibrium of every (s, β).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

import jaxwheel as jw  # noqa: E402
from jaxwheel._model.rft import SMOOTHING  # noqa: E402
from jaxwheel._model.rft_wheel import rft_forces  # noqa: E402

SOIL = jw.Soil(
    c=0.0, phi=math.radians(29.0), k_c=0.0, k_phi=5e5, n=1.0, k=0.02, lam=0.1, a_0=0.4, a_1=0.0,
    gamma=1330.0 * 9.81, mu_surf=0.3,
)  # fmt: skip
WHEEL = jw.Wheel.rigid_wheel(0.116, 0.05)
ORDER = 256
SLIPS = (-1.0, -0.5, 0.0, 0.3, 0.7)
BETAS_DEG = (0.0, 30.0, 60.0, 85.0, 89.5, 90.0)
SHARP = (0.0, 0.0, 0.0, 0.0)


def _forces(order, smoothing):
    return jax.jit(lambda z, s, b: rft_forces(z, SOIL, WHEEL, s, b, order, smoothing))


def _balance(f, s, b):
    g = lambda z: float(f(jnp.asarray(z), s, b).F[2]) - 20.0  # noqa: E731
    return brentq(g, 1e-4, 0.116, xtol=1e-10)


def eps_s_study(values) -> None:
    """The ``--eps-s`` table of the module docstring."""
    sharp = _forces(ORDER, SHARP)
    z0 = {(s, bd): _balance(sharp, s, math.radians(bd)) for s in SLIPS for bd in BETAS_DEG}
    print(f"{'eps_s':>6}{'|dz| b<=60':>12}{'|dz| 85':>9}{'|dz| 89.5':>10}{'quad 12':>10}{'quad 24':>10}")
    for e in values:
        sm = (SMOOTHING[0], e, *SMOOTHING[2:])
        fine, f12, f24 = _forces(ORDER, sm), _forces(12, sm), _forces(24, sm)
        dz = {60.0: 0.0, 85.0: 0.0, 89.5: 0.0}
        err = [0.0, 0.0]
        for s in SLIPS:
            for bd in BETAS_DEG:
                b = math.radians(bd)
                z = _balance(fine, s, b)
                key = 60.0 if bd <= 60.0 else bd
                if key in dz:
                    dz[key] = max(dz[key], abs(z - z0[(s, bd)]))
                ref = fine(jnp.asarray(z), s, b).F
                for k, f in enumerate((f12, f24)):
                    got = f(jnp.asarray(z), s, b).F
                    err[k] = max(err[k], float(jnp.max(jnp.abs(got - ref)) / jnp.max(jnp.abs(ref))))
        print(
            f"{e:6.3f}{1e3 * dz[60.0]:10.2f}mm{1e3 * dz[85.0]:7.2f}mm{1e3 * dz[89.5]:8.2f}mm"
            f"{err[0]:10.1e}{err[1]:10.1e}",
            flush=True,
        )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--eps-s", type=float, nargs="+", default=None)
    args = ap.parse_args()
    if args.eps_s:
        eps_s_study(args.eps_s)
        return
    smooth = jax.jit(lambda z, s, b: rft_forces(z, SOIL, WHEEL, s, b, ORDER, SMOOTHING))
    sharp = jax.jit(lambda z, s, b: rft_forces(z, SOIL, WHEEL, s, b, ORDER, (0.0, 0.0, 0.0, 0.0)))
    print(f"smoothing (eps_c, eps_s, eps_m, eps_a) = {SMOOTHING}; W = 20 N, {ORDER} points")
    print(f"{'s':>6}{'beta':>6}{'z smooth':>10}{'z sharp':>9}{'dF_x':>8}{'dF_y':>8}{'dT':>9}  (N, N, N m)")
    worst = [0.0] * 4
    for s in SLIPS:
        for bdeg in BETAS_DEG:
            b = math.radians(bdeg)
            out = []
            for f in (smooth, sharp):
                g = lambda z, f=f, s=s, b=b: float(f(jnp.asarray(z), s, b).F[2]) - 20.0  # noqa: E731
                z = brentq(g, 1e-4, 0.116, xtol=1e-10)
                r = f(jnp.asarray(z), s, b)
                out.append((z, float(r.F[0]), float(r.F[1]), float(r.T)))
            (z1, x1, y1, t1), (z0, x0, y0, t0) = out
            d = (1e3 * (z1 - z0), x1 - x0, y1 - y0, t1 - t0)
            worst = [max(w, abs(v)) for w, v in zip(worst, d, strict=True)]
            print(f"{s:6.2f}{bdeg:6.1f}{1e3 * z1:9.2f}mm{1e3 * z0:7.2f}mm{d[1]:8.3f}{d[2]:8.3f}{d[3]:9.4f}")
    z, x, y, t = worst
    print(f"largest |change|: z {z:.2f} mm, F_x {x:.3f} N, F_y {y:.3f} N, T {t:.4f} N m")


if __name__ == "__main__":
    main()
