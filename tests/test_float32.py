"""float32 as a fast path: within 1e-5 of float64 (docs/model.md, "float32").

The model in float32 against the same model in float64 on the paper case's wheels and
load with library soils (one sweep per dtype, shared), with the floors of
:func:`benchmarks.float32_accuracy.differences` (DP: 1e-2·W, T: 1e-3·W·r, η: the DP
floor through eq 18 where |T| ≥ 1e-3·W·r; z, F_z and the static state plain relative).
The rewritten, cancellation-free forms are checked against the printed forms evaluated
in 50-digit decimal arithmetic (an independent reference, not the code's own output).
"""

from __future__ import annotations

from decimal import Decimal, getcontext

import jax
import numpy as np
import pytest

import jaxwheel as jw
from benchmarks.float32_accuracy import differences
from jaxwheel._model.static import arc_bracket
from jaxwheel._model.stress import _h_minus_sin
from jaxwheel._numerics.trig import XLA

TOL = 1e-5
#: Bottomed-out lanes (δ_t > h, flagged invalid): the documented looser bound of DP and T.
BOTTOMED_TOL = 1e-3
SLIPS = np.array([-0.4, -0.1, 0.0, 0.05, 0.2, 0.5, 0.95])
SOILS = ("paper", "lete_sand", "clayey_soil", "lunar_soil_nominal", "snow_us", "heavy_clay")


@pytest.fixture(scope="module")
def diffs():
    """Per-lane float32 − float64 differences, (soils, paper wheels, slips), and flags."""
    _, wheels, load = jw.paper_case()
    stack = lambda xs, ax: jax.tree_util.tree_map(  # noqa: E731
        lambda *v: np.expand_dims(np.asarray(v, float), ax), *xs
    )
    soil, wheel = stack([jw.soil_preset(k) for k in SOILS], 1), stack(wheels, 0)
    out = {}
    for dtype in (np.float64, np.float32):
        soil_d, wheel_d, load_d = (jw.cast_tree(t, dtype) for t in (soil, wheel, load))
        p = jw.sweep(soil_d, wheel_d, load_d, SLIPS.astype(dtype))
        assert p.z.dtype == dtype
        out[dtype] = jax.tree_util.tree_map(np.asarray, p)
    r = np.asarray(wheel.D, float)[..., None] / 2
    return differences(out[np.float32], out[np.float64], float(load.W), r), out


def test_same_lanes_have_values_and_flags(diffs):
    _, out = diffs
    v32, v64 = out[np.float32].validity, out[np.float64].validity
    np.testing.assert_array_equal(np.isnan(out[np.float32].z), np.isnan(out[np.float64].z))
    np.testing.assert_array_equal(v32.bottomed_out, v64.bottomed_out)
    # At s = 0 on heavy clay the torque is zero to rounding (T ≈ 1e-17 N·m in float64).
    # Where T ≤ 0, η is undefined (validity.eta_undefined: NaN, information only), so η's
    # fault flag cannot follow the sign of T's rounding: the valid flags agree on every
    # lane, and eta_undefined does where T resolves (|T| ≥ 1e-3·W·r).
    np.testing.assert_array_equal(v32.valid, v64.valid)
    T64 = np.abs(out[np.float64].T)
    r = np.asarray(jw.paper_case()[1][0].D) / 2
    resolved = ~(T64 < 1e-3 * float(jw.paper_case()[2].W) * r)
    np.testing.assert_array_equal(v32.eta_undefined[resolved], v64.eta_undefined[resolved])
    assert (~resolved).sum() <= 6  # only the s = 0 lanes of the clays
    for v, p in ((v32, out[np.float32]), (v64, out[np.float64])):
        assert np.array_equal(v.eta_undefined, (p.T <= 0) & (p.slip >= 0) & ~np.isnan(p.z))
        assert np.isnan(p.eta[v.eta_undefined]).all()
    assert v64.valid.sum() > 50  # the comparison below is not vacuous


def test_valid_lanes_within_1e_5(diffs):
    d, out = diffs
    valid = out[np.float64].validity.valid
    worst = {f: float(np.max(e[valid])) for f, e in d.items()}
    assert max(worst.values()) <= TOL, worst


def test_depths_forces_and_static_state_within_1e_5_in_every_lane(diffs):
    """Also where the wheel bottoms out: z, F_z, θ_t, δ_t and z0 keep 1e-5."""
    d, _ = diffs
    worst = {f: float(np.max(d[f])) for f in ("z", "Fz", "theta_t", "delta_t", "z0")}
    assert max(worst.values()) <= TOL, worst


def test_bottomed_out_lanes_within_their_documented_bound(diffs):
    """δ_t > h (flagged, ``validity.bottomed_out``): DP, T, η to 1e-3 only (docs/model.md,
    "float32": the flat moment's rounding residue and the short front arc)."""
    d, out = diffs
    bottomed = out[np.float64].validity.bottomed_out & ~np.isnan(out[np.float64].z)
    assert bottomed.any()
    worst = {f: float(np.max(d[f][bottomed])) for f in ("DP", "T", "eta")}
    assert max(worst.values()) <= BOTTOMED_TOL, worst


def _bracket_decimal(z0: float, delta: float, n: float) -> tuple[Decimal, Decimal]:
    """eq 2's bracket as printed, in 50 digits, and the size of its cancellation-free terms."""
    getcontext().prec = 50
    z, d, m = Decimal(z0), Decimal(delta), Decimal(n)
    a = z + d
    printed = ((3 - m) * (a * a.sqrt() - d * d.sqrt()) - 3 * z * d.sqrt()) / 3
    s = a.sqrt() + d.sqrt()
    size = z * (abs(3 * (1 - m) * d) + (3 - m) * z + m * d.sqrt() * z / s) / (3 * s)
    return printed, size


@pytest.mark.parametrize("n", [0.5, 1.0, 1.3])
def test_arc_bracket_is_the_printed_form_without_its_cancellation(n):
    delta = 0.05
    for ratio in (1e-6, 1e-3, 0.1, 1.0, 10.0):
        for dtype, tol in ((np.float64, 4e-16), (np.float32, 4e-7)):
            z0, dl = dtype(ratio * delta), dtype(delta)
            ref, size = _bracket_decimal(float(z0), float(dl), float(dtype(n)))
            got = float(arc_bracket(z0, dl, dtype(n)))
            assert abs(Decimal(got) - ref) <= Decimal(tol) * size, (n, ratio, dtype, got, ref)


def test_h_minus_sin_to_rounding():
    getcontext().prec = 50

    def sin(x: Decimal) -> Decimal:  # Taylor sum of sin, to 50 digits for |x| ≤ 2
        term, total, k = x, x, 1
        while abs(term) > Decimal(10) ** -60:
            term *= -x * x / ((2 * k) * (2 * k + 1))
            total += term
            k += 1
        return total

    for h in (1e-7, 1e-3, 0.2, 0.6, 0.999, 1.0, 1.4, -0.5):
        for dtype, tol in ((np.float64, 4e-16), (np.float32, 3e-7)):
            x = Decimal(float(dtype(h)))
            ref = x - sin(x)
            got = Decimal(float(_h_minus_sin(dtype(h), XLA)))
            assert abs(got - ref) <= Decimal(tol) * abs(ref), (h, dtype, got, ref)
