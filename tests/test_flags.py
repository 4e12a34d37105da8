"""Flags inside jit/vmap: one batch mixing valid and invalid designs.

Each lane of a batched call must return exactly what an unbatched call returns for that
lane, and the lanes the model cannot answer must come back NaN with the flag (and the
``Validity.reasons()`` text) that explains why, never an exception and never a number
flagged valid. The cases are the seed paper's (Table 2, g = 9.81) plus a stiff wheel and
a traced slip outside [−1, 1].
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import robust_reference as ref

import jaxwheel as jw
from jaxwheel._model.dynamic import efficiency_and_flags

G = 9.81
W_PAPER = 5.0 * G

# name, P_w [Pa], h [m], W [N], slip, expected flags (static, dynamic, bottomed, eta>1, slip ok, braking),
# a fragment of each expected reason.
LANES = [
    ("valid flexible", 5000.0, 0.05, W_PAPER, 0.3, (1, 1, 0, 0, 1, 0), []),
    ("no static equilibrium", 1250.0, 0.05, W_PAPER, 0.3, (0, 0, 0, 0, 1, 0), ["no static equilibrium"]),
    ("bottomed out, eta > 1", 2500.0, 0.05, W_PAPER, 0.3, (1, 1, 1, 1, 1, 0), ["bottomed out", "eta > 1"]),
    # P_w = 1e6 Pa lies above the tested domain (300 Pa–100 kPa): reported as information.
    (
        "no dynamic equilibrium",
        1e6,
        0.05,
        1200.0,
        0.3,
        (1, 0, 0, 0, 1, 0),
        ["no dynamic equilibrium", "tests cover"],
    ),
    ("eta > 1 only", 2500.0, 0.10, W_PAPER, 0.3, (1, 1, 0, 1, 1, 0), ["eta > 1"]),
    ("slip outside [-1, 1]", 5000.0, 0.05, W_PAPER, 1.3, (1, 1, 0, 0, 0, 0), ["slip outside [-1, 1]"]),
    ("braking", 5000.0, 0.05, W_PAPER, -0.4, (1, 1, 0, 0, 1, 1), ["braking slip"]),
    ("valid, nearly rigid", 10000.0, 0.05, W_PAPER, 0.6, (1, 1, 0, 0, 1, 0), []),
    ("valid, rigid by the 0.5 deg cut", 1e6, 0.05, 600.0, 0.3, (1, 1, 0, 0, 1, 0), ["tests cover"]),
]
#: Information only: these reasons do not make a lane invalid.
INFORMATION = ("braking", "tests cover")
VALID = [not any(r for r in reasons if not any(i in r for i in INFORMATION)) for *_, reasons in LANES]
FLAG_NAMES = (
    "static_equilibrium",
    "dynamic_equilibrium",
    "bottomed_out",
    "eta_exceeds_one",
    "slip_in_range",
    "braking",
)

SOIL = jw.paper_soil()
WHEELS = jw.Wheel(
    D=np.full(len(LANES), 0.2),
    b=np.full(len(LANES), 0.1),
    P_w=np.array([lane[1] for lane in LANES]),
    h=np.array([lane[2] for lane in LANES]),
    k_e=np.full(len(LANES), 7.0),
)
LOADS = jw.Load(W=np.array([lane[3] for lane in LANES]))
SLIPS = np.array([lane[4] for lane in LANES])


def _lane(tree, i):
    return jax.tree_util.tree_map(lambda x: x[i], tree)


@jax.jit
def _unbatched(P_w, h, W, slip):
    # Traced slip: the out-of-range lane must not raise, so the reference is jitted too.
    wheel = jw.Wheel(D=0.2, b=0.1, P_w=P_w, h=h, k_e=7.0)
    return jw.performance(SOIL, wheel, jw.Load(W), slip)


@pytest.fixture(scope="module")
def reference():
    return [_unbatched(*lane[1:5]) for lane in LANES]


@pytest.fixture(scope="module")
def vmapped():
    # Fields left at their scalar defaults (e.g. grouser_height = 0) are not mapped.
    axes = jax.tree_util.tree_map(lambda x: 0 if np.ndim(x) else None, WHEELS)
    run = jax.vmap(lambda w, ld, s: jw.performance(SOIL, w, ld, s), in_axes=(axes, 0, 0))
    return run(WHEELS, LOADS, jnp.asarray(SLIPS))


def _numbers(p: jw.Performance) -> dict[str, np.ndarray]:
    fields = {f.name: getattr(p, f.name) for f in dataclasses.fields(p) if f.name not in ("validity",)}
    leaves = jax.tree_util.tree_leaves_with_path(fields)
    return {jax.tree_util.keystr(k): np.asarray(v) for k, v in leaves}


@pytest.mark.parametrize("i", range(len(LANES)), ids=[lane[0] for lane in LANES])
def test_lane_matches_unbatched_call(vmapped, reference, i):
    out = _lane(vmapped, i)
    ref = reference[i]
    got, want = _numbers(out), _numbers(ref)
    assert got.keys() == want.keys()
    for key in want:
        # Bit-for-bit equality is not promised across batch shapes (XLA fuses a vmapped
        # reduction differently: F_z differs by 1 ulp); 1e-13 relative is far below physics.
        np.testing.assert_allclose(got[key], want[key], rtol=1e-13, atol=0, equal_nan=True, err_msg=key)
    for f in dataclasses.fields(jw.Validity):
        assert bool(getattr(out.validity, f.name)) == bool(getattr(ref.validity, f.name)), f.name


@pytest.mark.parametrize("i", range(len(LANES)), ids=[lane[0] for lane in LANES])
def test_lane_flags_and_reasons(vmapped, i):
    name, _, _, W, slip, expected, fragments = LANES[i]
    p = _lane(vmapped, i)
    v = p.validity
    got = tuple(int(bool(getattr(v, f))) for f in FLAG_NAMES)
    assert got == expected, (name, dict(zip(FLAG_NAMES, got, strict=True)))
    assert bool(p.valid) == VALID[i]
    reasons = v.reasons()
    assert len(reasons) == len(fragments), reasons
    for fragment, reason in zip(fragments, reasons, strict=True):
        assert fragment in reason
    answered = bool(v.static_equilibrium) and bool(v.dynamic_equilibrium)
    for value in (p.z, p.DP, p.T, p.H, p.R, p.Fz, p.theta_f):
        # Numbers exist exactly where both equilibria exist; elsewhere NaN, explained above.
        assert bool(np.isfinite(value)) == answered, name
    if answered:
        # F_z recomputed at the returned θ_f by adaptive quad (tests/robust_reference.py),
        # not the library's own residual: measured ≤ 1.3e-15 relative on the lanes reached.
        soil_t = tuple(float(getattr(SOIL, k)) for k in ("c", "phi", "k_c", "k_phi", "n", "k"))
        st = p.static
        Fz = ref.vertical_force_quad(
            float(p.theta_f), soil_t, float(SOIL.lam), float(SOIL.a_0), float(SOIL.a_1), 0.2, 0.1,
            float(st.theta_t), float(st.delta_t), float(st.l_t), slip,
        )  # fmt: skip
        assert abs(Fz - W) <= 1e-10 * W, (Fz, W)
    # η is reported for driving slips only.
    assert bool(np.isfinite(p.eta)) == (answered and slip >= 0 and not bool(v.eta_undefined))
    if bool(v.static_equilibrium):
        assert np.isfinite(float(p.static.z0))
    else:
        # The message points at max_load: it must be below the load for a lane it calls infeasible.
        assert float(p.static.max_load) < W


def _validity(**flags) -> jw.Validity:
    base = dict(
        static_equilibrium=True,
        dynamic_equilibrium=True,
        rigid=False,
        bottomed_out=False,
        eta_exceeds_one=False,
        slip_in_range=True,
        braking=False,
    )
    return jw.Validity(**{k: np.asarray(v) for k, v in {**base, **flags}.items()})


def test_reasons_for_a_wheel_rigid_by_the_cut_without_equilibrium():
    """A rigid lane has no static equilibrium only when Bekker's sinkage reaches the axle."""
    reasons = _validity(static_equilibrium=False, dynamic_equilibrium=False, rigid=True).reasons()
    assert reasons == ["no static equilibrium: as a rigid wheel it would sink to its axle (z0 >= r)"]
    reasons = _validity(static_equilibrium=False, dynamic_equilibrium=False).reasons()
    assert reasons[0].startswith("no static equilibrium: the wheel cannot carry the load")


def test_reasons_of_a_batch_asks_for_one_lane(vmapped):
    with pytest.raises(
        ValueError, match=r"explains one result; these flags have shape \(9,\): select a lane"
    ):
        vmapped.validity.reasons()


def test_traced_parameter_out_of_range_is_flagged_not_raised():
    """Inside jit a soil field cannot be checked eagerly: φ = 2 rad or λ = 2 is flagged."""
    wheel, load = jw.paper_wheel(5000.0), jw.Load(W_PAPER)

    @jax.jit
    def validity(phi, lam):
        return jw.performance(SOIL.replace(phi=phi, lam=lam), wheel, load, 0.3).validity

    bad_phi, bad_lam, good = validity(2.0, 0.1), validity(SOIL.phi, 2.0), validity(SOIL.phi, 0.1)
    for v in (bad_phi, bad_lam):
        assert not bool(v.params_in_range) and not bool(v.valid)
        assert any("outside its valid range" in r for r in v.reasons())
    assert bool(good.params_in_range) and bool(good.valid)


def test_eta_is_undefined_without_axle_power():
    """η = DP (1 − s) r / T (eq 18) only where axle power goes in: T ≤ 0 at driving slip
    gives NaN and the eta_undefined flag (information), never 0 or a ratio of roundings;
    braking gives NaN without it; η > 1 stays the fault it was."""
    DP = jnp.array([-6.6, -6.6, 2.0, 2.0, 1.0, 1.0])
    T = jnp.array([0.0, -1e-17, 4e-18, 0.5, 0.05, 0.5])
    slip = jnp.array([0.0, 0.0, 0.0, 0.2, 0.2, -0.3])
    eta, no_power, exceeds = (np.asarray(x) for x in efficiency_and_flags(DP, T, slip, 0.1))
    np.testing.assert_array_equal(no_power, [True, True, False, False, False, False])
    np.testing.assert_array_equal(exceeds, [False, False, True, False, True, False])
    assert np.isnan(eta[[0, 1, 5]]).all()
    expected = [2.0 * 0.1 / 4e-18, 2.0 * 0.8 * 0.1 / 0.5, 1.0 * 0.8 * 0.1 / 0.05]
    np.testing.assert_allclose(eta[[2, 3, 4]], expected)
    flags = _validity(eta_undefined=True)
    assert bool(flags.valid)
    assert flags.reasons() == ["no axle power (T <= 0): tractive efficiency undefined"]
    assert bool(_validity(eta_undefined=np.array([False, True])).all().eta_undefined)
