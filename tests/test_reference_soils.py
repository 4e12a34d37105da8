"""jaxwheel against the independent SciPy reference on soils with n ≠ 1.

benchmarks/scipy_reference.py (adaptive ``quad`` per contact section at 1e-12, ``brentq``
roots, one point at a time, no jaxwheel import) is the check of the core: here on three
soils of the library with n = 1.1, 0.79 and 0.7, a flexible wheel at a shallow and a deep
sinkage (two designs), a rigid wheel at a light and a heavy load, driving and braking slip,
under both torque readings and both braking readings (two option sets that together cover
all four). One vectorised ``jw.sweep`` per (soil, wheel, options); 3 × 2 × 2 × 2 × 5 = 120
points in all.

Measured (float64, quad_order = 24): z, DP, T, η agree to ≤ 2e-10 relative (agree.errors:
relative, with a floor of 1e-3 of the natural scale for values crossing zero) on every lane
but braking on the deep flexible row, ≤ 9e-9 there (lete_sand, kinematic braking; the other
five ≤ 3e-12); all held to 1e-7. On that row the shear displacement changes sign on the
flat section [−θ_t, θ_t] (asserted below): the quadrature rows are cut at that zero
(jaxwheel._model.rows); a rule run across it puts DP and T off by up to 8.7e-6
(wong_dry_sand), 2.6e-6 (lete_sand), 3.1e-7 (sandy_loam).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import jaxwheel as jw
from benchmarks import agree, cases
from benchmarks import scipy_reference as spref

TOL = 1e-7
SLIPS = np.array([-0.5, -0.1, 0.1, 0.4, 0.8])
SOILS = ("wong_dry_sand", "lete_sand", "sandy_loam")
OPTIONS = {
    "paper-paper": jw.ModelOptions(braking="paper", torque="paper"),
    "kinematic-tread": jw.ModelOptions(braking="kinematic", torque="tread"),
}
#: Flexible designs (P_w [Pa], W [N]): shallow (stiff tyre, light load) then deep (soft tyre,
#: a load near what it carries at rest); rigid: a light and a heavy load.
FLEX = {
    "wong_dry_sand": ((8000.0, 4000.0), (60.0, 70.0)),
    "lete_sand": ((30000.0, 20000.0), (150.0, 380.0)),
    "sandy_loam": ((30000.0, 8000.0), (150.0, 140.0)),
}
RIGID_W = {"wong_dry_sand": (12.0, 320.0), "lete_sand": (300.0, 4000.0), "sandy_loam": (140.0, 1500.0)}


def _wheel_and_load(soil_name, kind):
    if kind == "rigid":
        return jw.Wheel.rigid_wheel(D=0.2, b=0.1), np.array(RIGID_W[soil_name])
    P_w, W = FLEX[soil_name]
    return jw.Wheel(D=0.2, b=0.1, P_w=np.array(P_w), h=0.05, k_e=7.0), np.array(W)


def _reference(soil, wheel, W, options):
    s = {k: float(v) for k, v in cases.plain_soil(soil).items()}
    w = cases.plain_wheel(wheel)
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # quad's roundoff notes at its 1e-12 tolerance
        for i in range(W.size):
            wi = {k: (v if k == "rigid" else float(np.broadcast_to(v, W.shape)[i])) for k, v in w.items()}
            rows.append(spref.sweep(s, wi, float(W[i]), SLIPS, cases.ref_options(options)))
    return {f: np.array([[p[f] for p in row] for row in rows]) for f in rows[0][0]}


_CACHE: dict = {}


def _case(soil_name, kind, opt):
    """jaxwheel's sweep and the reference for one configuration (computed once)."""
    key = (soil_name, kind, opt)
    if key not in _CACHE:
        soil = jw.SOILS[soil_name].soil()
        wheel, W = _wheel_and_load(soil_name, kind)
        out = jw.sweep(soil, wheel, jw.Load(W=W), SLIPS, OPTIONS[opt])
        _CACHE[key] = (soil, wheel, W, out, _reference(soil, wheel, W, OPTIONS[opt]))
    return _CACHE[key]


def _flat_shear_reverses(out, i, k, braking) -> bool:
    """Does j (eq 12) change sign on the flat section [−θ_t, θ_t] of lane (i, k)?"""
    r, s = 0.1, SLIPS[k]
    tf, tt, dt = (float(np.asarray(x)[i, k]) for x in (out.theta_f, out.static.theta_t, out.static.delta_t))
    if tt == 0.0:
        return False
    j_t = r * ((tf - tt) - (1 - s) * (math.sin(tf) - math.sin(tt)))  # eq 11 at θ_t
    if s < 0 and braking == "kinematic":
        j_t = r * ((1 + s) * (tf - tt) - (math.sin(tf) - math.sin(tt)))
    th = np.linspace(-tt, tt, 2001)
    j = j_t + s * (r * math.sin(tt) - (r - dt) * np.tan(th))
    return bool(j.min() < 0 < j.max())


def _errors(soil_name, kind, opt, rows, cols):
    soil, wheel, W, out, ref = _case(soil_name, kind, opt)
    if rows is not None:
        ref, W = {f: v[rows] for f, v in ref.items()}, W[rows]
    errs = agree.errors(out, ref, W, 0.1, rows=rows, cols=cols)
    return {f: errs[f] for f in ("z", "DP", "T", "eta")}


@pytest.mark.parametrize("opt", list(OPTIONS))
@pytest.mark.parametrize("kind", ["flexible", "rigid"])
@pytest.mark.parametrize("soil_name", SOILS)
def test_scipy_reference_agrees_on_other_soils(soil_name, kind, opt):
    """Every lane to 1e-7 (braking on the deep flexible row: the next test); that the shear
    displacement changes sign on the flat section there is asserted here."""
    soil, wheel, W, out, ref = _case(soil_name, kind, opt)
    b = OPTIONS[opt].braking
    assert 0.6 <= float(soil.n) <= 1.3 and float(soil.n) != 1.0
    # Every lane has an answer, in both codes, and the cases are what they claim.
    assert np.all(ref["static_equilibrium"]) and np.all(ref["dynamic_equilibrium"])
    assert np.all(np.asarray(out.validity.dynamic_equilibrium))
    rigid = np.asarray(out.static.rigid)
    assert np.all(rigid) if kind == "rigid" else not np.any(rigid)
    z = np.asarray(out.z)
    assert z[0].max() < 0.2 * 0.1 and z[1].min() > 0.25 * 0.1, z  # shallow row, deep row
    driving, braking = SLIPS >= 0, SLIPS < 0
    name = f"scipy ({soil_name}, {kind}, {opt})"
    agree.check(f"{name} driving", _errors(soil_name, kind, opt, None, driving), TOL)
    agree.check(f"{name} braking, shallow", _errors(soil_name, kind, opt, 0, braking), TOL)
    reversal = [_flat_shear_reverses(out, 1, k, b) for k in np.flatnonzero(braking)]
    if kind == "rigid":
        agree.check(f"{name} braking, heavy", _errors(soil_name, kind, opt, 1, braking), TOL)
        assert not any(reversal)
    else:
        assert any(reversal), reversal  # the lanes the next test is about
    assert not any(_flat_shear_reverses(out, 0, k, b) for k in range(SLIPS.size))


@pytest.mark.parametrize("opt", list(OPTIONS))
@pytest.mark.parametrize("soil_name", SOILS)
def test_scipy_reference_braking_shear_reversal(soil_name, opt):
    """Braking, deep flexible wheel: j changes sign on the flat section; the rows are cut
    at its zero (once an xfail: up to 8.7e-6 before the cut)."""
    errs = _errors(soil_name, "flexible", opt, 1, SLIPS < 0)
    print(soil_name, opt, {f: f"{e:.1e}" for f, e in errs.items()})
    agree.check(f"scipy ({soil_name}, deep flexible, {opt}) braking", errs, TOL)
