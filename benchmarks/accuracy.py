"""Measurement 4: accuracy against ``quad_order`` versus a tight-tolerance SciPy reference,
for n = 1 (paper soil), n = 0.6 and n = 1.4, and on braking lanes."""

from __future__ import annotations

import warnings

import numpy as np

import jaxwheel as jw

from . import agree, cases
from . import numpy_reference as npref
from . import scipy_reference as spref
from .baselines import run_scipy

ACCURACY_ORDERS = (6, 8, 12, 16, 24, 32)
ACCURACY_SLIPS = np.array([-0.3, 0.1, 0.5, 0.9])
FIELDS = ("z", "Fz", "H", "R_c", "DP", "T", "eta")


def accuracy_soils() -> dict[str, jw.Soil]:
    paper = jw.paper_soil()
    # Same soil with other exponents; k_φ rescaled so that k_φ·(0.02 m)^n is unchanged
    # (the pressure at a 2 cm sinkage), which keeps the sinkage in a realistic range.
    soils = {"n=1 (paper)": paper}
    for n in (0.6, 1.4):
        soils[f"n={n}"] = paper.replace(
            n=n, k_phi=float(paper.k_phi) * 0.02 ** (1 - n), k_c=float(paper.k_c) * 0.02 ** (1 - n)
        )
    return soils


def _wheels() -> dict[str, jw.Wheel]:
    return {"flexible P_w=5000": jw.paper_wheel(5000.0), "rigid": jw.Wheel.rigid_wheel(0.2, 0.1)}


def _references(wheels) -> dict:
    refs = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for sname, soil in accuracy_soils().items():
            for wname, wheel in wheels.items():
                s = {k: float(v) for k, v in cases.plain_soil(soil).items()}
                w = {k: (float(v) if k != "rigid" else v) for k, v in cases.plain_wheel(wheel).items()}
                refs[(sname, wname)] = spref.sweep(s, w, 49.05, ACCURACY_SLIPS, spref.Options())
    return refs


def _scale(f: str) -> float:
    if f in ("Fz", "H", "R_c", "DP"):
        return 49.05
    return {"T": 49.05 * 0.1, "z": 0.1}.get(f, 1.0)


def _worst(out, ref) -> tuple[float, str]:
    worst, worst_field = 0.0, ""
    for f in FIELDS:
        a = np.asarray(getattr(out, f))
        bref = np.array([p[f] for p in ref])
        ok = ~np.isnan(bref)
        e = np.abs(a[ok] - bref[ok]) / np.maximum(np.abs(bref[ok]), 1e-3 * _scale(f))
        if e.size and e.max() > worst:
            worst, worst_field = float(e.max()), f
    return worst, worst_field


def accuracy(quick: bool) -> dict:
    """Largest relative error per (quad_order, soil, wheel) against SciPy quad at 1e-12."""
    wheels = _wheels()
    refs = _references(wheels)
    soils = accuracy_soils()
    table = []
    for order in (8, 24) if quick else ACCURACY_ORDERS:
        opts = jw.ModelOptions(quad_order=order)
        for (sname, wname), ref in refs.items():
            out = jw.sweep(soils[sname], wheels[wname], jw.Load(W=49.05), ACCURACY_SLIPS, opts)
            worst, field = _worst(out, ref)
            table.append(
                dict(quad_order=order, soil=sname, wheel=wname, max_rel_err=worst, worst_field=field)
            )
        here = (r for r in table if r["quad_order"] == order)
        cells = (f"{r['soil']}/{r['wheel'].split()[0]} {r['max_rel_err']:.1e}" for r in here)
        print(f"  quad_order {order:>2}: " + "  ".join(cells), flush=True)
    return dict(slips=ACCURACY_SLIPS.tolist(), fields=list(FIELDS), table=table)


class _View:
    """Attributes of a jw.Performance-like result, for :func:`agree.errors`."""


def _as_view(out: dict) -> _View:
    view, view.static = _View(), _View()
    for f, v in out.items():
        setattr(view.static if f in agree.STATIC_FIELDS else view, f, v)
    return view


def accuracy_braking(orders=(8, 12, 16, 24, 32, 48, 64), n_designs: int = 6) -> dict:
    """Quadrature error on braking lanes, where τ has a kink at the zero of j(θ).

    With braking slip, j(θ) = r[θ_f − θ − (1 − s)(sin θ_f − sin θ)] changes sign inside
    the front arc whenever (1 − s) cos θ_f > 1, so τ = sign(j)(…)(1 − e^{−|j|/k}) has a
    kink there and no fixed Gauss–Legendre rule converges spectrally. Measured with the
    NumPy peer (the same rule as jaxwheel, agreeing with it to ~1e-13, and needing no
    compile per order) against the SciPy reference, on braking lanes of the 10³ batch.
    """
    b = cases.batch(1000)
    brake = b.slips < 0
    rows = np.linspace(0, int(np.size(b.load.W)) - 1, n_designs).astype(int)
    wheel = b.wheel.replace(P_w=np.asarray(b.wheel.P_w)[rows])
    sub = cases.Batch(b.soil, wheel, jw.Load(W=np.asarray(b.load.W)[rows]), b.slips[brake])
    ref, _ = run_scipy(sub, np.arange(n_designs), spref.Options())
    W = np.asarray(sub.load.W)
    table = []
    for q in orders:
        with np.errstate(all="ignore"):
            out = npref.sweep(cases.plain_soil(sub.soil), cases.plain_wheel(sub.wheel), W, sub.slips,
                              spref.Options(quad_order=q))  # fmt: skip
        errs = agree.errors(_as_view(out), ref, W, 0.1)
        worst = max(errs, key=errs.get)
        table.append(dict(quad_order=q, max_rel_err=errs[worst], worst_field=worst))
    print(
        "  braking lanes: " + "  ".join(f"q={r['quad_order']} {r['max_rel_err']:.1e}" for r in table),
        flush=True,
    )
    return dict(points=int(ref["z"].size), slips=sub.slips.tolist(), table=table)
