"""The 3-D wheel in float32: within 1e-5 of float64 (docs/model.md, "float32").

Every input cast to float32 (``jw.cast_tree``) against the same call in float64, at
β = 0.5, driving and braking (kinematic), with the slip-sinkage law and bulldozing: the
Ishigami (rigid wheel) and the isotropic (grousered flexible wheel) shear laws, and the
deep-sinkage lane past the axle (z = 1.08 r at s = 0.5). Compared with the floors of
the seed model's guarantee: DP and F_y relative to max(|x|, 1e-2·W) (DP also within
4 ε of max(|H|, |R|): the deep lane's R is W/2), T and M_z to max(|x|, 1e-3·W·r), z and
F_z plain relative. One batched call per case and dtype.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxwheel as jw

SOIL, WHEELS, LOAD = jw.paper_case()
FLEX = WHEELS[2]
RIGID = jw.Wheel.rigid_wheel(FLEX.D, FLEX.b)
GAMMA = 1.33e3 * 9.81
SLIPS = np.array([-0.5, -0.1, 0.1, 0.3, 0.5])
BETA = 0.5
#: The documented float32 bound; measured z 2.4e-7, F_z 5.3e-7, F_y 6.5e-7, T 7.0e-7,
#: M_z 3.2e-6, DP 6.8e-6 (grousers).
TOL = 1e-5
#: DP = H − R is a difference of two float32 sums: its error is a few ulps of the larger,
#: which on the deep lane (R = 202 N = W/2, DP = 0.43 N) is 1e-5 of the 1e-2·W floor
#: itself (measured 1.8 ε max(H, R), 0.9e-5–1.1e-5 of the floor with XLA's code generation).
#: There DP holds to 1e-5 of its floor or to DP_ULPS ε max(|H|, |R|), whichever is larger.
DP_ULPS = 4
SOIL3 = SOIL.replace(n_1=0.3, gamma=GAMMA)
DEEP = SOIL.replace(n_1=0.5, gamma=GAMMA)
_stack = lambda *xs: jax.tree_util.tree_map(lambda *v: np.array(v, float), *xs)  # noqa: E731
#: Per case: (soils per lane, wheel, loads per lane, slips per lane, options). The rigid
#: wheel's last two lanes are the deep-sinkage lane (W = 400 N, n_1 = 0.5) at s = 0.3, 0.5.
CASES = {
    "ishigami-rigid-deep": (
        _stack(*[SOIL3] * 5, DEEP, DEEP),
        RIGID,
        np.array([49.05] * 5 + [400.0, 400.0]),
        np.append(SLIPS, [0.3, 0.5]),
        jw.ModelOptions(lateral="ishigami", bulldozing=True, slip_sinkage=True, braking="kinematic"),
    ),
    "isotropic-grousers": (
        SOIL3,
        FLEX.replace(grouser_height=0.005, grouser_count=16),
        np.full(5, 49.05),
        SLIPS,
        jw.ModelOptions(lateral="isotropic", bulldozing=True, slip_sinkage=True, braking="kinematic"),
    ),
}
FLOORS = {"z": 0.0, "Fz": 0.0, "DP": ("W", 1e-2), "Fy": ("W", 1e-2), "T": ("Wr", 1e-3), "Mz": ("Wr", 1e-3)}


def _run(soil, wheel, W, slip, opts, dtype):
    s, w = jw.cast_tree(soil, dtype), jw.cast_tree(wheel, dtype)
    return jw.performance(s, w, jw.Load(W=W.astype(dtype)), slip.astype(dtype), opts, slip_angle=dtype(BETA))


@pytest.fixture(scope="module", params=list(CASES))
def pair(request):
    soil, wheel, W, slip, opts = CASES[request.param]
    out = {}
    for dtype in (np.float64, np.float32):
        p = _run(soil, wheel, W, slip, opts, dtype)
        assert p.z.dtype == dtype and p.Mz.dtype == dtype
        out[dtype] = jax.tree_util.tree_map(np.asarray, p)
    return request.param, W, float(wheel.D) / 2, out


def test_3d_float32_within_1e_5(pair):
    name, W, r, out = pair
    p32, p64 = out[np.float32], out[np.float64]
    np.testing.assert_array_equal(p32.valid, p64.valid)
    assert p64.valid.all(), (name, p64.validity.codes())
    worst = {}
    for field, floor in FLOORS.items():
        a, b = getattr(p32, field).astype(float), getattr(p64, field)
        scale = 0.0 if not floor else floor[1] * (W if floor[0] == "W" else W * r)
        allowed = TOL * np.maximum(np.abs(b), scale)
        if field == "DP":
            terms = np.maximum(np.abs(p64.H), np.abs(p64.R))
            allowed = np.maximum(allowed, DP_ULPS * np.finfo(np.float32).eps * terms)
        worst[field] = float(np.max(np.abs(a - b) / allowed))
    assert max(worst.values()) <= 1.0, (name, worst)
    if name.endswith("deep"):
        assert p64.z[-1] > r and p32.z[-1] > r  # past the axle in both dtypes


def _objective(soil, wheel, W, slip, opts):
    """Σ over lanes of DP + F_y + M_z/r: its gradient in a per-lane soil field is that
    lane's derivative (the lanes are independent)."""
    p = _run(soil, wheel, W, slip, opts, np.float32)
    return jnp.sum(p.DP + p.Fy + p.Mz / (wheel.D / 2))


_grad32 = jax.jit(jax.grad(_objective), static_argnums=4)
GRAD_FIELDS = ("phi", "k_phi", "n_1", "c")


def test_3d_float32_gradients_match_float64_finite_differences():
    """∂/∂(φ, k_φ, n_1, c) of DP + F_y + M_z/r in float32 (implicit VJP through the 3-D
    solve, deep lanes included) against central differences of the float64 call, relative
    to each field's largest derivative over the lanes: measured at most 3.3e-6 (k_φ)."""
    soil, wheel, W, slip, opts = CASES["ishigami-rigid-deep"]
    g32 = _grad32(jw.cast_tree(soil, np.float32), jw.cast_tree(wheel, np.float32), W, slip, opts)

    def q64(s):
        p = _run(s, wheel, W, slip, opts, np.float64)
        return np.asarray(p.DP + p.Fy + p.Mz / (float(wheel.D) / 2))

    worst = {}
    for name in GRAD_FIELDS:
        x = np.asarray(getattr(soil, name), float)
        h = 1e-6 * np.maximum(np.abs(x), 1e-3)
        fd = (q64(soil.replace(**{name: x + h})) - q64(soil.replace(**{name: x - h}))) / (2 * h)
        got = np.asarray(getattr(g32, name), float)
        assert np.all(np.isfinite(got)), name
        worst[name] = float(np.max(np.abs(got - fd)) / np.max(np.abs(fd)))
    assert max(worst.values()) <= GRAD_TOL, worst


GRAD_TOL = 1e-5
