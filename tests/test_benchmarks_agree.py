"""The benchmark baselines agree with jaxwheel to 1e-6 relative.

The SciPy reference (adaptive quad per contact section, brentq roots, one point at a
time, no jaxwheel import) doubles as the core's independent check: a flexible wheel
(P_w = 5000 Pa, θ_t ≈ 25°), the paper's bottomed-out wheel (P_w = 2500 Pa, δ_t > h: DP, T, η,
H, R_c, R_w of a flagged lane), a nearly rigid flexible one (P_w = 10000 Pa, θ_t ≈ 0.59°),
an explicitly rigid wheel, driving and braking slip under both braking readings and
both torque readings. The NumPy reference uses the same Gauss–Legendre row table (the
front arc cut at θ_m and, braking, every section cut at the zeros of j) and the same root
finders as jaxwheel (the default secant solve, the Newton solve with dual-number
derivatives, and the Illinois one), so it must agree to rounding, braking lanes included.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import jaxwheel as jw
from benchmarks import agree, cases
from benchmarks import numpy_reference as npref
from benchmarks import scipy_reference as spref
from benchmarks._dual import value_and_derivative

SLIPS = np.array([-0.6, -0.2, 0.0, 0.15, 0.5, 0.9])
#: The NumPy peer runs the same row table (every section cut at the zeros of j, the same
#: orders per row) and root finders, so it agrees to rounding, braking lanes included:
#: measured (float64, every field) at most 2.0e-14 on the cases below, 2.5e-13 (T, kinematic
#: braking at s = −0.05, where T is small and the two codes' j differ by rounding) in the
#: shear-cut test. Held to the benchmark gate's peer tolerance, 1e-12 (not to its 1e-6).
NUMPY_TOLERANCE = agree.NUMPY_TOLERANCE

CASES = {
    # name: (wheel, options); each compiles one jw.sweep of (2 designs or 1) × 6 slips.
    # P_w = 2500 Pa bottoms out (δ_t > h: flagged, its numbers computed), 5000 Pa is
    # clearly flexible, 10000 Pa nearly rigid.
    "flexible": (
        jw.Wheel(D=0.2, b=0.1, P_w=np.array([2500.0, 5000.0, 10000.0]), h=0.05, k_e=7.0),
        jw.ModelOptions(),
    ),
    "rigid": (jw.Wheel.rigid_wheel(D=0.2, b=0.1), jw.ModelOptions()),
    "braking-kinematic-tread": (jw.paper_wheel(5000.0), jw.ModelOptions(braking="kinematic", torque="tread")),
}

#: The clearly flexible and the nearly rigid wheel: the peer checks of the solvers and cuts.
FLEX_PAIR = jw.Wheel(D=0.2, b=0.1, P_w=np.array([5000.0, 10000.0]), h=0.05, k_e=7.0)


def _design(wheel, i):
    w = cases.plain_wheel(wheel)
    return {
        k: (float(np.broadcast_to(v, np.shape(wheel.P_w)).ravel()[i]) if k != "rigid" else v)
        for k, v in w.items()
    }


@pytest.fixture(scope="module", params=list(CASES))
def case(request, soil, load):
    wheel, options = CASES[request.param]
    out = jw.sweep(soil, wheel, load, SLIPS, options)
    return request.param, soil, wheel, load, options, out


def test_scipy_reference_agrees(case):
    name, soil, wheel, load, options, out = case
    n_d = int(np.size(wheel.P_w))
    s = {k: float(v) for k, v in cases.plain_soil(soil).items()}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # quad's roundoff notes at its 1e-12 tolerance
        res = [
            spref.sweep(s, _design(wheel, i), float(load.W), SLIPS, cases.ref_options(options))
            for i in range(n_d)
        ]
    ref = {f: np.array([[p[f] for p in row] for row in res]).reshape(np.shape(out.z)) for f in res[0][0]}
    assert np.all(ref["dynamic_equilibrium"]) and np.all(ref["static_equilibrium"])
    if name == "flexible":  # the first design is the bottomed-out wheel
        assert np.all(np.asarray(out.validity.bottomed_out)[0]) and not np.any(out.validity.bottomed_out[1:])
    worst = agree.check(f"scipy ({name})", agree.errors(out, ref, float(load.W), 0.1))
    assert worst < agree.TOLERANCE
    # The cases exercise what they claim: η is NaN exactly for braking slip.
    assert np.array_equal(np.isnan(np.asarray(out.eta)), np.broadcast_to(SLIPS < 0, np.shape(out.eta)))


def test_numpy_reference_agrees(case):
    name, soil, wheel, load, options, out = case
    with np.errstate(all="ignore"):
        ref = npref.sweep(
            cases.plain_soil(soil), cases.plain_wheel(wheel), float(load.W), SLIPS, cases.ref_options(options)
        )
    ref = {k: v.reshape(np.shape(out.z)) for k, v in ref.items()}
    worst = agree.check(f"numpy ({name})", agree.errors(out, ref, float(load.W), 0.1), tol=NUMPY_TOLERANCE)
    assert worst < NUMPY_TOLERANCE


def test_numpy_reference_illinois_agrees(soil, load):
    """The peer's Illinois solve (``ModelOptions(solver="illinois")``) against jaxwheel's, braking
    and driving, on the flexible and the nearly rigid wheel."""
    wheel = FLEX_PAIR
    options = jw.ModelOptions(solver="illinois", scan_points=32, braking="kinematic")
    out = jw.sweep(soil, wheel, load, SLIPS, options)
    with np.errstate(all="ignore"):
        ref = npref.sweep(
            cases.plain_soil(soil), cases.plain_wheel(wheel), float(load.W), SLIPS, cases.ref_options(options)
        )
    worst = agree.check("numpy (illinois)", agree.errors(out, ref, float(load.W), 0.1), tol=NUMPY_TOLERANCE)
    assert worst < NUMPY_TOLERANCE


def _peer_cut_lengths(soil, wheel, load, slips, opts):
    """Lengths of the rows only a shear reversal opens, in the peer at its own root: the
    rear arc's second and third, the flat's second, the front's second (arrays (N,))."""
    s_b, w_b, (W, slip) = npref._broadcast(
        cases.plain_soil(soil), cases.plain_wheel(wheel), float(load.W), slips
    )
    static = npref.solve_static(s_b, w_b, W, opts)
    x, _ = npref._solve_rut_variable(s_b, w_b, W, static, slip, opts)
    p = npref._Patch((w_b["D"] / 2 - static["delta_t"]) * x**4, s_b, w_b, static, slip, opts)
    rows, flat = p.arc_rows(opts.quad_order), p.flat_rows(opts.quad_order)
    return {
        k: r[1] - r[0]
        for k, r in (("rear", rows[1]), ("rear_2", rows[2]), ("flat", flat[1]), ("front", rows[4]))
    }


def test_numpy_reference_shear_cuts_agree(soil, load):
    """Braking slips where j changes sign on the front arc (−0.07, nearly rigid wheel),
    on the rear arc (−0.05, nearly rigid) and on the flat (P_w = 5000 Pa): the peer cuts
    its rows there as jaxwheel does (the cuts checked to be open, not vacuous) and agrees
    to rounding: kinematic braking with the default secant solve and with the Newton solve,
    paper braking with Illinois."""
    wheel = FLEX_PAIR
    slips = np.array([-0.07, -0.05, -0.03])
    for kw in (
        dict(braking="kinematic"),
        dict(braking="kinematic", solver="newton"),
        dict(braking="paper", solver="illinois", scan_points=32),
    ):
        options = jw.ModelOptions(**kw)
        out = jw.sweep(soil, wheel, load, slips, options)
        with np.errstate(all="ignore"):
            ref = npref.sweep(
                cases.plain_soil(soil),
                cases.plain_wheel(wheel),
                float(load.W),
                slips,
                cases.ref_options(options),
            )
            ref = {k: v.reshape(np.shape(out.z)) for k, v in ref.items()}
            lengths = [_peer_cut_lengths(soil, wheel.replace(P_w=pw), load, slips, cases.ref_options(options))
                       for pw in (5000.0, 10000.0)]  # fmt: skip
        for key in ("rear", "flat", "front"):
            assert any(np.any(ln[key] > 1e-3) for ln in lengths), key
        errs = agree.errors(out, ref, float(load.W), 0.1)
        worst = agree.check(f"numpy (cuts, {kw})", errs, tol=NUMPY_TOLERANCE)
        assert worst < NUMPY_TOLERANCE


def test_numpy_dual_derivative_matches_finite_difference(soil, load):
    """The peer's dual-number dF_z/dx (its JVP) against a central difference of its own
    F_z, driving and braking (both braking readings), where the Newton steps run."""
    wheel = cases.plain_wheel(jw.paper_wheel(5000.0))
    s = cases.plain_soil(soil)
    for braking in ("paper", "kinematic"):
        opts = npref.Options(braking=braking)
        s_b, w_b, (W, slip) = npref._broadcast(s, wheel, float(load.W), np.array([-0.5, -0.1, 0.2, 0.8]))
        static = npref.solve_static(s_b, w_b, W, opts)
        span = w_b["D"] / 2 - static["delta_t"]

        def fz(x, s_b=s_b, w_b=w_b, static=static, slip=slip, span=span, opts=opts):
            return npref._vertical(npref._Patch(span * x**4, s_b, w_b, static, slip, opts), 24)

        for x0 in (0.15, 0.3, 0.45):
            x = np.full(4, x0)
            v, d = value_and_derivative(fz, x)
            h = 1e-6
            fd = (fz(x + h) - fz(x - h)) / (2 * h)
            np.testing.assert_allclose(v, fz(x), rtol=1e-15)
            np.testing.assert_allclose(d, fd, rtol=1e-6)


def test_scipy_reference_static_rigid_cut(soil, load):
    """P_w = 10000 Pa lies just above the 0.5° rigid cut, P_w = 20000 Pa below it."""
    s = {k: float(v) for k, v in cases.plain_soil(soil).items()}
    st = jw.static_state(soil, jw.Wheel(D=0.2, b=0.1, P_w=np.array([10000.0, 20000.0])), load)
    for i, pw in enumerate((10000.0, 20000.0)):
        ref = spref.solve_static(s, dict(D=0.2, b=0.1, P_w=pw, h=0.05, k_e=7.0), float(load.W))
        assert ref["rigid"] == bool(st.rigid[i])
        assert ref["theta_t"] == pytest.approx(float(st.theta_t[i]), rel=1e-9, abs=1e-15)
        assert ref["z0"] == pytest.approx(float(st.z0[i]), rel=1e-9)
    assert not bool(st.rigid[0]) and bool(st.rigid[1])


def test_agreement_check_can_fail():
    """The gate is not vacuous: a 1e-5 perturbation of one force is caught."""

    class Fake:
        pass

    fake = Fake()
    vals = {f: np.array([1.0, 2.0]) for f in agree.OUTPUT_FIELDS}
    for f, v in vals.items():
        setattr(fake, f, v)
    fake.static = Fake()
    for f in agree.STATIC_FIELDS:
        setattr(fake.static, f, np.array([0.01, 0.01]))
    ref = {f: v.copy() for f, v in vals.items()} | {f: np.array([0.01, 0.01]) for f in agree.STATIC_FIELDS}
    ref["DP"] = ref["DP"] * (1 + 1e-5)
    with pytest.raises(AssertionError, match="DP"):
        agree.check("fake", agree.errors(fake, ref, 10.0, 0.1))
    ref["DP"] = vals["DP"].copy()
    ref["z"] = np.array([np.nan, 2.0])
    with pytest.raises(AssertionError, match="NaN"):
        agree.errors(fake, ref, 10.0, 0.1)
