"""RFT, the 3-D Wong–Reece model and a regression on held-out slip angles of the CMU runs.

    python docs/scripts/cmu_rft_heldout.py [--wheel smooth|grouser] [--rft-steps N] [--wr-steps N]

Fixed before any result was seen, and not changed after:

- wheels: smooth D = 0.116 m; grousered as a smooth wheel at the grouser tips,
  D = 0.126 m (as docs/scripts/cmu_3d_validation.py); b = 0.05 m; rigid.
- splits (nominal β): "interpolation" fit {0, 30, 60, 90}°, predict {15, 45, 75}°;
  "leave one out" seven folds, fit six slip angles, predict the seventh (held-out RMS
  pooled over the seven folds); "extrapolation" fit {0, 15, 30, 45, 60}°, predict
  {75, 90}°.
- models:
  * regression: least squares per quantity in 1, s, s², s³, sin β, sin²β, s sin β,
    s² sin β, cos β, W (cmu_3d_validation.py's baseline);
  * Wong–Reece 3-D: optimize.fit_3d with cmu_3d_validation.py's options, start, fixed
    fields and fitted fields (k_phi, n, c, phi, k, a_0, n_1), ``--wr-steps`` Adam steps;
  * RFT published: ModelOptions(stress="rft"), ρ = 1330 kg/m³ (upstream's measured
    density), φ = 29° (its angle of repose), μ_s = tan(2φ/3): nothing fitted;
  * RFT fitted and RFT + heave friction (ploughing="heave-friction"): φ and μ_s fitted
    on the training rows, from the published soil, by fit_3d's loss (per-quantity
    variance-scaled mean squared residual of F_x, F_y, z on the solved rows + the
    unsolved fraction) and maps (φ logistic on (0, π/2), μ_s on (0, 2)), Adam(0.05),
    ``--rft-steps`` steps; the rows are padded to the wheel's 189 so that one compiled
    loss serves every fold. RFT at quad_order = 12 (coarse 8).
- compiled programs: every leave-one-out fold trains on 162 rows and predicts 27, so its
  fits and predictions rerun the first fold's programs (fit_3d's step takes the rows as
  arguments; JAX_LOG_COMPILES=1 shows no compilation after the first fold).
- quantities: drawbar pull F_x, lateral force F_y, sinkage z; each row at its own load.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import jax  # noqa: E402

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
import optax  # noqa: E402

import jaxwheel as jw  # noqa: E402
from jaxwheel import optimize  # noqa: E402

BETAS = (0, 15, 30, 45, 60, 75, 90)
SPLITS = {
    "interpolation": [((0, 30, 60, 90), (15, 45, 75))],
    "extrapolation": [((0, 15, 30, 45, 60), (75, 90))],
    "leave one out": [(tuple(b for b in BETAS if b != h), (h,)) for h in BETAS],
}
WHEELS = {"smooth": 0.116, "grouser": 0.126}
QUANT = ("drawbar_N", "lateral_N", "sinkage_m")
WR_OPTIONS = jw.ModelOptions(lateral="ishigami", bulldozing=True, slip_sinkage=True, braking="kinematic")
WR_FIXED = dict(k_c=0.0, a_1=0.0, lam=0.1, gamma=1.33e3 * 9.81)
WR_START = dict(k_phi=5e5, n=1.0, c=1000.0, phi=math.radians(29.0), k=0.02, a_0=0.4, n_1=0.3)
RFT = {
    "RFT fitted": jw.ModelOptions(stress="rft", quad_order=12, coarse_order=8),
    "RFT + heave": jw.ModelOptions(stress="rft", quad_order=12, coarse_order=8, ploughing="heave-friction"),
}
RFT_SOIL = optimize.rft_soil(1330.0, 29.0)


def features(d):
    s, b, W = d.slip, d.slip_angle, d.load_N
    sb = np.sin(b)
    return np.stack([np.ones_like(s), s, s**2, s**3, sb, sb**2, s * sb, s**2 * sb, np.cos(b), W], axis=1)


def regression(train, test):
    X, Xt = features(train), features(test)
    return {q: Xt @ np.linalg.lstsq(X, train.values[q], rcond=None)[0] for q in QUANT}


def wong_reece(wheel, train, test, steps):
    guess = optimize.start_soil_3d(**WR_START, **WR_FIXED)
    r = optimize.fit_3d(
        train, wheel, guess, params=tuple(WR_START), options=WR_OPTIONS, steps=steps, warn=False
    )
    p = optimize.predict(r.soil, wheel, test, WR_OPTIONS)
    return {q: getattr(p, q) for q in QUANT}


def _rft_rows(options, wheel):
    """(phi, mu_s, W, s, β) -> (model rows (n, 3), valid): one compiled program a variant."""

    def one(soil, W, s, b):
        load = jw.Load(W)
        st = jw.solve_static(soil, wheel, load, options)
        p = jw.solve_dynamic(soil, wheel, load, st, s, options, slip_angle=b)
        return jnp.stack([p.DP, p.Fy, p.z]), p.valid

    def rows(phi, mu, W, s, b):
        return jax.vmap(one, in_axes=(None, 0, 0, 0))(RFT_SOIL.replace(phi=phi, mu_surf=mu), W, s, b)

    return rows


def _rft_loss(rows):
    def loss(u, W, s, b, y, mask, scale):
        phi, mu = 0.5 * math.pi * jax.nn.sigmoid(u[0]), 2.0 * jax.nn.sigmoid(u[1])
        out, ok = rows(phi, mu, W, s, b)
        m = mask & ok[:, None]
        r2 = jnp.where(m, (out - y) ** 2, 0.0) / scale
        fit = jnp.mean(jnp.sum(r2, axis=0) / jnp.maximum(jnp.sum(m, axis=0), 1))
        live = mask[:, 0]
        solved = jnp.sum(ok & live) / jnp.sum(live)
        return fit + (1.0 - solved)

    return jax.jit(jax.value_and_grad(loss))


def _padded(d, n):
    y = np.stack([d.values[q] for q in QUANT], axis=1)
    pad = n - d.n_rows
    W = np.concatenate([d.load_N, np.full(pad, 20.0)])
    s = np.concatenate([d.slip, np.zeros(pad)])
    b = np.concatenate([d.slip_angle, np.zeros(pad)])
    mask = np.concatenate([np.isfinite(y), np.zeros((pad, 3), bool)])
    scale = np.array([np.var(y[np.isfinite(y[:, j]), j]) for j in range(3)])
    y = np.concatenate([np.where(np.isfinite(y), y, 0.0), np.zeros((pad, 3))])
    return tuple(jnp.asarray(a) for a in (W, s, b, y, mask, scale))


def rft_fit(value_and_grad, train, n, steps):
    """(phi, mu_s) by Adam(0.05) on the logistic coordinates; the best iterate seen."""
    logit = lambda p: math.log(p / (1.0 - p))  # noqa: E731
    u = jnp.asarray([logit(float(RFT_SOIL.phi) / (0.5 * math.pi)), logit(float(RFT_SOIL.mu_surf) / 2.0)])
    opt = optax.adam(0.05)
    state, arrays, best = opt.init(u), _padded(train, n), (math.inf, u)
    for _ in range(steps):
        val, g = value_and_grad(u, *arrays)
        if float(val) < best[0]:
            best = (float(val), u)
        upd, state = opt.update(jnp.where(jnp.isfinite(g), g, 0.0), state, u)
        u = optax.apply_updates(u, upd)
    u = best[1]
    return 0.5 * math.pi * float(jax.nn.sigmoid(u[0])), 2.0 * float(jax.nn.sigmoid(u[1]))


def rft_predict(rows, phi, mu, test):
    out, ok = rows(phi, mu, *(jnp.asarray(a) for a in (test.load_N, test.slip, test.slip_angle)))
    out = np.where(np.asarray(ok)[:, None], np.asarray(out), np.nan)
    return {q: out[:, j] for j, q in enumerate(QUANT)}, int((~np.asarray(ok)).sum())


def rms(pred, d):
    out = {}
    for q in QUANT:
        m = np.isfinite(pred[q]) & np.isfinite(d.values[q])
        out[q] = float(np.sqrt(np.mean((pred[q][m] - d.values[q][m]) ** 2)))
    return out


def run_wheel(name, args):
    D = WHEELS[name]
    wheel = jw.Wheel.rigid_wheel(D, 0.05)
    d = optimize.read_csv(ROOT / "data" / f"cmu_{name}_wheel_3d.csv")
    bdeg = np.round(np.rad2deg(d.slip_angle))
    rows = {k: jax.jit(_rft_rows(o, wheel)) for k, o in RFT.items()}
    vg = {k: _rft_loss(_rft_rows(o, wheel)) for k, o in RFT.items()}
    published = jax.jit(_rft_rows(jw.ModelOptions(stress="rft", quad_order=12, coarse_order=8), wheel))
    table, notes = {}, []
    for split, folds in ((k, SPLITS[k]) for k in args.splits):
        models = ("regression", *(() if args.no_wong_reece else ("Wong-Reece 3-D",)), "RFT published", *RFT)
        preds = {m: {q: [] for q in QUANT} for m in models}
        held = []
        for fit_b, test_b in folds:
            t0 = time.perf_counter()
            train, test = d.select(np.isin(bdeg, fit_b)), d.select(np.isin(bdeg, test_b))
            held.append(test)
            got = {"regression": regression(train, test)}
            if not args.no_wong_reece:
                got["Wong-Reece 3-D"] = wong_reece(wheel, train, test, args.wr_steps)
            got["RFT published"], bad = rft_predict(
                published, float(RFT_SOIL.phi), float(RFT_SOIL.mu_surf), test
            )
            for k in RFT:
                phi, mu = rft_fit(vg[k], train, d.n_rows, args.rft_steps)
                got[k], bad_k = rft_predict(rows[k], phi, mu, test)
                notes.append(
                    f"{split} {test_b}: {k} phi={math.degrees(phi):.2f} deg mu_s={mu:.3f}, {bad_k} unsolved"
                )
            for m, p in got.items():
                for q in QUANT:
                    preds[m][q].append(p[q])
            print(
                f"  {name} {split} predict {test_b}: {time.perf_counter() - t0:.0f} s; {notes[-2:]}",
                flush=True,
            )
        pooled = optimize.WheelData.from_arrays(
            np.concatenate([t.slip for t in held]),
            np.concatenate([t.load_N for t in held]),
            **{q: np.concatenate([t.values[q] for t in held]) for q in QUANT},
            slip_angle=np.concatenate([t.slip_angle for t in held]),
        )
        table[split] = {m: rms({q: np.concatenate(v[q]) for q in QUANT}, pooled) for m, v in preds.items()}
        for m, r in table[split].items():
            fx, fy, z = r["drawbar_N"], r["lateral_N"], 1e3 * r["sinkage_m"]
            print(f"  RESULT {name} {split:<14}{m:<16}{fx:8.2f}{fy:8.2f}{z:8.2f}", flush=True)
    return table, notes


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--wheel", choices=tuple(WHEELS), default=None)
    ap.add_argument("--rft-steps", type=int, default=25)
    ap.add_argument("--wr-steps", type=int, default=150)
    ap.add_argument("--json", default=None)
    ap.add_argument("--splits", nargs="+", choices=tuple(SPLITS), default=tuple(SPLITS))
    ap.add_argument("--no-wong-reece", action="store_true", help="leave the Wong-Reece fits out (time)")
    args = ap.parse_args()
    out = {}
    for name in (args.wheel,) if args.wheel else tuple(WHEELS):
        table, notes = run_wheel(name, args)
        out[name] = {"table": table, "notes": notes}
        print(f"\n{name} wheel: held-out RMS (F_x N, F_y N, z mm)")
        for split, models in table.items():
            for m, r in models.items():
                fx, fy, z = r["drawbar_N"], r["lateral_N"], 1e3 * r["sinkage_m"]
                print(f"  {split:<14}{m:<16}{fx:8.2f}{fy:8.2f}{z:8.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
