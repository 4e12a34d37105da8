"""Do the 3-D fit's standard errors describe the spread of refits under noise?

    python docs/scripts/fit3d_refit_spread.py [--realisations N]

Set up before any result was seen: the rows of tests/test_fit3d.py (rigid wheel
D = 0.116 m, b = 0.05 m, W = 20 N, slip −0.5, 0, 0.2, 0.5 × slip angle 0, 30, 60°) at the
soil ``start_soil_3d(k_phi=6e5, phi=32°)``; seeded Gaussian noise σ = 0.3 N on DP and F_y,
0.3 mm on z; k_phi and phi fitted from ``START_3D`` by the loss and maps of
``optimize.fit_3d`` with ``adam(exponential_decay(0.05, 40, 0.5))``, 150 steps, best
iterate kept (the fit of the test; run here as one compiled scan so N refits compile
once). Per realisation the standard errors of ``_fit3d_inference.infer_3d`` at its own
fit. Prints the standard deviation of the refitted values beside the median reported
standard error, and the refits' correlation beside the median reported one.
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

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
import optax  # noqa: E402
from jaxwheel.optimize import _fit3d  # noqa: E402
from jaxwheel.optimize._fit3d_inference import infer_3d  # noqa: E402

import jaxwheel as jw  # noqa: E402
from jaxwheel import optimize as opt  # noqa: E402

WHEEL = jw.Wheel.rigid_wheel(0.116, 0.05)
OPTIONS = opt.RECOMMENDED_OPTIONS_3D
TRUE = opt.start_soil_3d(k_phi=6e5, phi=math.radians(32.0))
NOISE = {"drawbar_N": 0.3, "lateral_N": 0.3, "sinkage_m": 3e-4}
NAMES = ("k_phi", "phi")
START = opt.start_soil_3d()
OPTIMIZER = optax.adam(optax.exponential_decay(0.05, 40, 0.5))


@jax.jit
def refit(arrays):
    """fit_3d's 150 steps (same loss, maps, step rule, best iterate) as one scan."""
    loss = _fit3d._loss_fn(NAMES, START, WHEEL, OPTIONS, arrays)
    u0 = jnp.asarray(_fit3d._to_u(NAMES, START))

    def body(carry, _):
        u, state, best_v, best_u = carry
        v, g = jax.value_and_grad(loss)(u)
        g = jnp.where(jnp.isfinite(g), g, 0.0)
        upd, state = OPTIMIZER.update(g, state, u)
        better = v < best_v
        return (
            optax.apply_updates(u, upd),
            state,
            jnp.where(better, v, best_v),
            jnp.where(better, u, best_u),
        ), None

    (_, _, _, best_u), _ = jax.lax.scan(body, (u0, OPTIMIZER.init(u0), jnp.inf, u0), None, length=150)
    return best_u


def main(n: int) -> None:
    s, b = np.meshgrid([-0.5, 0.0, 0.2, 0.5], np.radians([0.0, 30.0, 60.0]))
    s, b = s.ravel(), b.ravel()
    rows = opt.WheelData.from_arrays(s, 20.0, drawbar_N=np.zeros_like(s), slip_angle=b)
    clean = opt.predict(TRUE, WHEEL, rows, OPTIONS)
    rng = np.random.default_rng(123)
    values, stderr, corr = [], [], []
    t0 = time.perf_counter()
    for _ in range(n):
        noisy = {q: getattr(clean, q) + sd * rng.standard_normal(s.size) for q, sd in NOISE.items()}
        d = opt.WheelData.from_arrays(s, 20.0, slip_angle=b, **noisy)
        u = np.asarray(refit(_fit3d._arrays(d, jnp.float64)))
        soil = _fit3d._to_soil(u, START, NAMES)
        soil = jw.Soil(**{f: float(np.asarray(getattr(soil, f))) for f in _fit3d.SOIL_FIELDS})
        inf = infer_3d(
            d, WHEEL, soil, START, NAMES, OPTIONS, tuple(NOISE), _fit3d.BOUNDS_3D, opt.FitOptions()
        )
        values.append([float(getattr(soil, k)) for k in NAMES])
        stderr.append([inf.stderr[k] for k in NAMES])
        corr.append(inf.correlation[0, 1])
    values, stderr = np.asarray(values), np.asarray(stderr)
    print(f"{n} realisations in {time.perf_counter() - t0:.0f} s")
    for j, k in enumerate(NAMES):
        bias = values[:, j].mean() - float(getattr(TRUE, k))
        print(
            f"{k:<6} refit spread {values[:, j].std(ddof=1):.4g}   median reported stderr "
            f"{np.median(stderr[:, j]):.4g}   mean − true {bias:.3g}"
        )
    r = np.corrcoef(values.T)[0, 1]
    print(f"correlation: of the refits {r:+.3f}, median reported {np.median(corr):+.3f}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--realisations", type=int, default=100)
    main(ap.parse_args().realisations)
