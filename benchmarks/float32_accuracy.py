"""float32 against float64 on the paper case and the soil library.

    python -m benchmarks.float32_accuracy [--slips 28] [--by-soil] [--batch 10000]

Every soil of :data:`jaxwheel.SOILS` (the paper soil among them) with every wheel of
:func:`jaxwheel.paper_case` and its load, at slips −0.4 … 0.95, solved by
:func:`jaxwheel.sweep` twice: inputs cast to float64 and to float32
(:func:`jaxwheel.cast_tree`), default ``ModelOptions()``. One batch, one compilation
per dtype. The difference of a field is |x₃₂ − x₆₄| / max(|x₆₄|, floor):

* z, F_z, θ_t, δ_t, z0: plain relative (floor 0; a rigid wheel's θ_t = δ_t = 0 in both);
* DP: floor 1e-2·W (DP = H − R is a difference of forces up to ~100 × larger, each
  carrying float32's ~1e-7; with the 1e-3·W floor of benchmarks/agree.py the figure is
  printed too), T: floor 1e-3·W·r;
* η = DP(1 − s)r/T: the DP floor carried through eq 18, 1e-2·W(1 − s)r/|T|, and only
  where |T| ≥ 1e-3·W·r (at s = 0 on clays T is zero to rounding, ~1e-11 N·m, and η
  divides by it).

"all" counts every lane with a value (static and dynamic solve found); "valid" only the
lanes with ``validity.valid`` (not bottomed out, parameters in range, …).

NaN must sit in the same lanes in both dtypes (it is reported otherwise). Prints Markdown.
"""

from __future__ import annotations

import argparse

import jax

jax.config.update("jax_enable_x64", True)  # before any array exists

import numpy as np  # noqa: E402

import jaxwheel as jw  # noqa: E402

#: Floors as fractions of each field's scale (W for DP, W·r for T, see differences()).
FLOORS = {"z": 0.0, "Fz": 0.0, "DP": 1e-2, "T": 1e-3, "eta": 1e-2}
STATIC = ("theta_t", "delta_t", "z0")


def batch() -> tuple[list[str], jw.Soil, jw.Wheel, jw.Load]:
    """All library soils (axis 0) × the paper wheels (axis 1), the paper load."""
    _, wheels, load = jw.paper_case()
    names = sorted(jw.SOILS)
    soils = [jw.soil_preset(k) for k in names]
    stack = lambda xs, ax: jax.tree_util.tree_map(  # noqa: E731
        lambda *v: np.expand_dims(np.asarray(v, float), ax), *xs
    )
    return names, stack(soils, 1), stack(wheels, 0), load


def relative(a, b, floor) -> np.ndarray:
    """|a − b| / max(|b|, floor), 0 where both are 0 or both NaN; inf where NaN differs."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    den = np.maximum(np.abs(b), floor)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.where(den > 0, np.abs(a - b) / np.where(den > 0, den, 1.0), np.abs(a - b))
    e = np.where(nan_a & nan_b, 0.0, e)
    return np.where(nan_a != nan_b, np.inf, e)


def differences(p32, p64, W, r, floors=FLOORS) -> dict[str, np.ndarray]:
    """Per-lane differences, fields of ``floors`` and STATIC (shape (soils, wheels, slips))."""
    T64 = np.abs(np.asarray(p64.T, float))
    with np.errstate(divide="ignore", invalid="ignore"):
        eta_scale = W * (1.0 - np.asarray(p64.slip, float)) * r / T64
    scale = {"z": 1.0, "Fz": 1.0, "DP": W, "T": W * r, "eta": eta_scale}
    out = {f: relative(getattr(p32, f), getattr(p64, f), floors[f] * scale[f]) for f in floors}
    out["eta"] = np.where(T64 >= 1e-3 * W * r, out["eta"], 0.0)
    shape = np.shape(p64.z)
    for f in STATIC:
        e = relative(getattr(p32.static, f), getattr(p64.static, f), 0.0)
        out[f] = np.broadcast_to(e.reshape(e.shape + (1,) * (len(shape) - e.ndim)), shape)
    return out


def run(n_slips: int, options: jw.ModelOptions | None = None):
    """(soil names, slips, outputs by dtype, differences, (W, r)) of the library batch."""
    options = jw.ModelOptions() if options is None else options
    names, soil, wheel, load = batch()
    slips = np.linspace(-0.4, 0.95, n_slips)
    outs = {}
    for dtype in (np.float64, np.float32):
        soil_d, wheel_d, load_d = (jw.cast_tree(t, dtype) for t in (soil, wheel, load))
        p = jw.sweep(soil_d, wheel_d, load_d, slips.astype(dtype), options)
        outs[dtype] = jax.tree_util.tree_map(np.asarray, p)
    W, r = float(load.W), np.asarray(wheel.D, float)[..., None] / 2
    return names, slips, outs, differences(outs[np.float32], outs[np.float64], W, r), (W, r)


def batch_differences(n_points: int) -> dict[str, dict[str, float]]:
    """The throughput batch (:func:`benchmarks.cases.batch`: paper soil, P_w 3–30 kPa,
    W 30–60 N, slips −0.4…0.95), float32 against float64 by the agreement metric
    (:func:`benchmarks.agree.errors`: every output and static field, floor 1e-3 of the
    field's scale), over all lanes and over the valid ones."""
    from . import agree, cases

    b = cases.batch(n_points)
    outs = {}
    for dtype in (np.float64, np.float32):
        soil_d, wheel_d, load_d = (jw.cast_tree(t, dtype) for t in (b.soil, b.wheel, b.load))
        p = jw.sweep(soil_d, wheel_d, load_d, b.slips.astype(dtype))
        outs[dtype] = jax.tree_util.tree_map(
            lambda x: np.asarray(x, float if x.dtype.kind == "f" else x.dtype), p
        )
    valid = np.asarray(outs[np.float64].validity.valid)
    result = {}
    for label, keep in (("all", np.ones_like(valid)), ("valid", valid)):
        # Lanes not kept: NaN in both dtypes, which agree.errors skips.
        f32, f64 = (
            jax.tree_util.tree_map(lambda x, k=keep: _hide(x, k), outs[d]) for d in (np.float32, np.float64)
        )
        ref = {f: getattr(f64, f) for f in agree.OUTPUT_FIELDS}
        ref |= {f: getattr(f64.static, f) for f in agree.STATIC_FIELDS}
        result[label] = agree.errors(f32, ref, np.asarray(b.load.W, float), 0.1)
    return result


def summary(n_slips: int) -> dict:
    """Largest float32 difference of each field over the library batch (:func:`run`), on
    all lanes and on the valid ones (measurement 4 of :mod:`benchmarks.run`)."""
    names, slips, outs, d, _ = run(n_slips)
    valid = np.asarray(outs[np.float64].validity.valid)
    rows = {label: {f: _max(d[f], sel) for f in d} for label, sel in (("all", slice(None)), ("valid", valid))}
    print(
        "  float32 vs float64 (valid lanes): " + ", ".join(f"{f} {v:.1e}" for f, v in rows["valid"].items())
    )
    return dict(soils=len(names), wheels=int(valid.shape[1]), slips=len(slips), lanes_valid=int(valid.sum()),
                floors=FLOORS, max_difference=rows)  # fmt: skip


def _hide(x: np.ndarray, keep: np.ndarray) -> np.ndarray:
    return np.where(keep, x, np.nan) if x.shape == keep.shape and x.dtype.kind == "f" else x


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--slips", type=int, default=28)
    ap.add_argument("--by-soil", action="store_true", help="one row per soil")
    ap.add_argument("--batch", type=int, default=0, metavar="N", help="also the N-point throughput batch")
    a = ap.parse_args()
    if a.batch:
        for label, errs in batch_differences(a.batch).items():
            worst = max(errs, key=errs.get)
            print(f"throughput batch ({a.batch} points, {label} lanes): worst {worst} {errs[worst]:.1e};")
            print("    " + ", ".join(f"{k} {v:.1e}" for k, v in errs.items()))
    names, slips, outs, d, (W, r) = run(a.slips)
    valid = outs[np.float64].validity.valid
    print(
        f"{len(names)} soils × {valid.shape[1]} wheels × {len(slips)} slips; valid lanes (f64): {valid.sum()}"
    )
    fields = list(d)
    print("| soil | " + " | ".join(fields) + " |")
    print("|---" * (len(fields) + 1) + "|")
    rows = [(k, i) for i, k in enumerate(names)] if a.by_soil else []
    for name, sel in rows + [("**all**", slice(None)), ("**valid**", valid)]:
        print(f"| {name} | " + " | ".join(f"{_max(d[f], sel):.1e}" for f in fields) + " |")
    tight = differences(outs[np.float32], outs[np.float64], W, r, FLOORS | {"DP": 1e-3, "eta": 1e-3})
    print("valid lanes with the DP floor 1e-3·W (η likewise): ", end="")
    print(", ".join(f"{f} {np.max(tight[f][valid]):.1e}" for f in ("DP", "eta")))
    print("floor each field needs for 1e-5 on valid lanes (fraction of r, W, W, W·r): ", end="")
    print(", ".join(f"{f} {v:.1e}" for f, v in needed_floors(outs, valid, 1e-5, W, r).items()))
    for label, mask in (("all", np.ones_like(valid)), ("valid", valid)):
        for f in fields:
            e = np.where(mask, d[f], -1.0)
            i, w, s = np.unravel_index(np.argmax(e), e.shape)
            print(f"worst {f} ({label}): soil {names[i]}, wheel {w}, slip {slips[s]:+.3f}: {e[i, w, s]:.2e}")


def needed_floors(outs, mask, tol: float, W: float, r: np.ndarray) -> dict[str, float]:
    """The smallest floor (a fraction of each field's scale) under which z, F_z, DP, T keep
    ``tol``: max |x₃₂ − x₆₄| / (tol · scale) over the lanes where the plain relative
    error exceeds tol (0 where none does)."""
    p32, p64 = outs[np.float32], outs[np.float64]
    out = {}
    for f, scale in (("z", r), ("Fz", W), ("DP", W), ("T", W * r)):
        a, b = np.asarray(getattr(p32, f), float), np.asarray(getattr(p64, f), float)
        diff = np.abs(a - b)
        bad = mask & (diff > tol * np.abs(b))
        sc = np.broadcast_to(scale, diff.shape)
        out[f] = float(np.max(diff[bad] / (tol * sc[bad]))) if bad.any() else 0.0
    return out


def _max(e: np.ndarray, sel) -> float:
    sub = e[sel]
    return float(np.max(sub)) if sub.size else 0.0


if __name__ == "__main__":
    main()
