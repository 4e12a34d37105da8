"""The RFT soil model of the rigid wheel (ModelOptions(stress="rft")).

The reference is an independent evaluation of the same equations: the element stress in
the angle form of KKKobefeng/3D-RFT (``src/findAngles.m``, ``src/findAlpha.m``: β, γ, ψ
and the local frame r̂, θ̂, ẑ), with the same smoothing, integrated by SciPy's adaptive
quadrature, split at the rim's switch angles.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy import integrate, optimize

import jaxwheel as jw
from jaxwheel._model.rft import COEFFICIENTS, MONOMIALS, SMOOTHING
from jaxwheel._model.rft_wheel import rft_forces

R, B = 0.058, 0.05
WHEEL = jw.Wheel.rigid_wheel(2 * R, B)
SOIL = jw.Soil(
    c=0.0, phi=math.radians(29.0), k_c=0.0, k_phi=5e5, n=1.0, k=0.02, lam=0.1, a_0=0.4, a_1=0.0,
    gamma=1330.0 * 9.81, mu_surf=0.3,
)  # fmt: skip
OPTIONS = jw.ModelOptions(stress="rft")


# ----- the reference: angle form, numpy, one element at a time ------------------------
def _ref_stress(n, v, mu_s, eps=SMOOTHING):
    eps_c, eps_s, eps_m, eps_a = eps
    v_hat = v / np.linalg.norm(v)
    z = np.array([0.0, 0.0, 1.0])
    v_h = v_hat - v_hat[2] * z
    r = v_h / np.linalg.norm(v_h)  # every element tested moves with a horizontal part
    th = np.cross(z, r)
    nz, nr = n @ z, n @ r
    ac = math.acos(max(-1.0, min(1.0, nz)))
    beta = {(True, True): -ac, (True, False): math.pi - ac, (False, True): ac, (False, False): -math.pi + ac}[
        (nr >= 0, nz >= 0)
    ]
    gamma = math.acos(max(-1.0, min(1.0, v_hat @ r))) * (-1.0 if v_hat @ z > 0 else 1.0)
    n_h = n - nz * z
    psi = math.atan((n_h @ th) / (n_h @ r))
    x1, x2 = math.sin(gamma), math.cos(beta)
    x3 = math.cos(psi) * math.cos(gamma) * math.sin(beta) + math.sin(gamma) * math.cos(beta)
    T = np.array([x1**i * x2**j * x3**k for i, j, k in MONOMIALS])
    f1, f2, f3 = COEFFICIENTS @ T
    a_r = f1 * math.sin(beta) * math.cos(psi) + f2 * math.cos(gamma)
    a_th = f1 * math.sin(beta) * math.sin(psi)
    a_z = -f1 * math.cos(beta) - f2 * math.sin(gamma) - f3
    alpha = a_r * r + a_th * th + a_z * z
    a_n = alpha @ n
    normal = a_n * math.tanh(a_n / eps_a)
    a_t = alpha - a_n * n
    t_norm = np.linalg.norm(a_t)
    t_hat = a_t / t_norm
    orient = -math.tanh((a_t @ v_hat) / (eps_s * np.linalg.norm(alpha)))
    a, b = mu_s * normal, t_norm
    cap = 0.5 * (a + b - math.sqrt((a - b) ** 2 + 4 * eps_m**2 * a * b))
    t = min(max((n @ v_hat) / eps_c + 0.5, 0.0), 1.0)
    lead = t**3 * (10 - 15 * t + 6 * t * t)
    return lead * (-normal * n + orient * cap * t_hat)


def _velocity(p, s, beta):
    V, w = (1.0 - s, 1.0) if s >= 0 else (1.0, 1.0 + s)
    return np.array([V * math.cos(beta) + w * p[2], -V * math.sin(beta), -w * p[0]])


def _reference_forces(z, s, beta, mu_s):
    """(F, M) of the rim and both faces by scipy.integrate.quad_vec (SI)."""
    gamma, phi = 1330.0 * 9.81, math.radians(29.0)
    mu = math.tan(phi)
    xi = gamma * (894 * mu**3 - 386 * mu**2 + 89 * mu)
    cos_e = 1.0 - z / R
    te = math.acos(cos_e)

    def rim(th):
        p = np.array([math.sin(th), 0.0, -math.cos(th)])
        sig = _ref_stress(p, _velocity(p, s, beta), mu_s) * (math.cos(th) - cos_e)
        return np.concatenate([sig * R**2 * B, np.cross(p, sig) * R**3 * B])

    def c_rim(th):
        p = np.array([math.sin(th), 0.0, -math.cos(th)])
        v = _velocity(p, s, beta)
        return p @ v / np.linalg.norm(v) + 0.5 * SMOOTHING[0]

    th_eps = optimize.brentq(c_rim, -te, -1e-12) if c_rim(-te) < 0 else -te
    th_p = min(-th_eps, te)
    kw = dict(epsabs=1e-14, epsrel=1e-13)
    cuts = ((-te, th_eps), (th_eps, 0.0), (0.0, th_p), (th_p, te))
    out = sum(integrate.quad_vec(rim, a, b, **kw)[0] for a, b in cuts)

    def face(phi_, t):
        tot = np.zeros(6)
        for side in (1.0, -1.0):
            p = np.array([math.sin(phi_) * t, side * 0.5 * B / R, -math.cos(phi_)])
            sig = _ref_stress(np.array([0.0, side, 0.0]), _velocity(p, s, beta), mu_s)
            w = math.sin(phi_) ** 2 * (math.cos(phi_) - cos_e)
            tot += w * np.concatenate([sig * R**3, np.cross(p, sig) * R**4])
        return tot

    def inner(phi_):
        return integrate.quad_vec(lambda t: face(phi_, t), -1.0, 1.0, epsabs=1e-13, epsrel=1e-11)[0]

    out = out + integrate.quad_vec(inner, 0.0, te, epsabs=1e-13, epsrel=1e-11)[0]
    return xi * out[:3], xi * out[3:]


_forces = jax.jit(rft_forces, static_argnums=(5,))


@pytest.mark.parametrize(
    "z, s, beta_deg, tol",
    [
        (0.03, 0.2, 30.0, 1e-8),  # leading face H = 1, trailing H = 0 exactly: smooth integrands
        (0.02, -0.5, 60.0, 1e-8),  # braking
        (0.025, 0.7, 15.0, 1e-5),  # trailing face inside the switch band (see the note below)
    ],
)
def test_matches_adaptive_quadrature(z, s, beta_deg, tol):
    """Relative to max |F|, at 192 points a rim panel and a face axis: 1e-8 where the face
    integrands are smooth (the smoothed orientation and friction cap vary on a scale
    ε = 0.05, so the fixed rule converges geometrically but needs many points; the
    default 24 reach about 1e-5). Where a face lies partly in the band
    |n̂·v̂| < ε_c/2, the smoothstep's C² joins run along circles about the in-plane
    velocity centre, which the fixed face grid does not follow (SciPy's adaptive rule
    does): the tolerance there is the one this rule reaches."""
    F_ref, M_ref = _reference_forces(z, s, math.radians(beta_deg), 0.3)
    order = 192
    out = _forces(jnp.asarray(z), SOIL, WHEEL, s, math.radians(beta_deg), order)
    scale_F, scale_M = np.max(np.abs(F_ref)), np.max(np.abs(M_ref))
    np.testing.assert_allclose(np.asarray(out.F) / scale_F, F_ref / scale_F, rtol=0, atol=tol)
    np.testing.assert_allclose(np.asarray(out.M) / scale_M, M_ref / scale_M, rtol=0, atol=tol)


def _one(soil, W, s, beta):
    load = jw.Load(W)
    st = jw.solve_static(soil, WHEEL, load, OPTIONS)
    return jw.solve_dynamic(soil, WHEEL, load, st, s, OPTIONS, slip_angle=beta)


_batch = jax.jit(jax.vmap(_one, in_axes=(None, 0, 0, 0)))
_outputs = ("z", "DP", "Fy", "T", "Mz")


def _scalar(soil, W, s, beta):
    p = _one(soil, W, s, beta)
    return jnp.stack([getattr(p, k) for k in _outputs])


_jac = jax.jit(jax.jacrev(lambda x, W: _scalar(SOIL.replace(phi=x[0], mu_surf=x[1]), W, x[2], x[3])))
_val = jax.jit(lambda x, W: _scalar(SOIL.replace(phi=x[0], mu_surf=x[1]), W, x[2], x[3]))


def test_balance_and_symmetry():
    beta = np.radians([0.0, 30.0, -30.0, 90.0])
    p = _batch(SOIL, jnp.full(4, 20.0), jnp.asarray([0.1, 0.1, 0.1, 0.0]), jnp.asarray(beta))
    assert bool(jnp.all(p.valid))
    np.testing.assert_allclose(np.asarray(p.Fz), 20.0, rtol=1e-9)
    # F_y is odd in β, F_x, z and T even; F_y = 0 at β = 0 (the two faces mirror).
    np.testing.assert_allclose(p.Fy[1], -p.Fy[2], rtol=1e-10)
    np.testing.assert_allclose([p.z[1], p.DP[1], p.T[1]], [p.z[2], p.DP[2], p.T[2]], rtol=1e-10)
    assert abs(float(p.Fy[0])) < 1e-10 * float(p.Fz[0])
    # A wheel dragged sideways sinks deeper than one rolling straight (the model's structure).
    assert float(p.z[3]) > float(p.z[0])


def test_gradients_match_central_differences():
    x = jnp.asarray([math.radians(29.0), 0.3, 0.2, math.radians(40.0)])
    J = np.asarray(_jac(x, 20.0))
    h = np.array([1e-6, 1e-6, 1e-6, 1e-6])
    for k in range(4):
        e = np.zeros(4)
        e[k] = h[k]
        fd = (np.asarray(_val(x + e, 20.0)) - np.asarray(_val(x - e, 20.0))) / (2 * h[k])
        np.testing.assert_allclose(J[:, k], fd, rtol=2e-5, atol=1e-9)


def test_float32_runs():
    soil = jax.tree_util.tree_map(lambda a: jnp.asarray(a, jnp.float32), SOIL)
    wheel = jw.Wheel.rigid_wheel(np.float32(2 * R), np.float32(B))
    load = jw.Load(jnp.float32(20.0))
    st = jw.solve_static(soil, wheel, load, OPTIONS)
    f = jax.jit(lambda s, b: jw.solve_dynamic(soil, wheel, load, st, s, OPTIONS, slip_angle=b))
    p = f(jnp.float32(0.2), jnp.float32(0.5))
    assert p.z.dtype == jnp.float32 and bool(p.valid)
    p64 = _batch(SOIL, jnp.asarray([20.0]), jnp.asarray([0.2]), jnp.asarray([0.5]))
    np.testing.assert_allclose(float(p.z), float(p64.z[0]), rtol=1e-4)


def test_flexible_wheel_refused():
    wheel = jw.Wheel(D=2 * R, b=B, P_w=5e4)
    load = jw.Load(20.0)
    st = jw.solve_static(SOIL, wheel, load)
    with pytest.raises(ValueError, match="rigid wheel only"):
        jw.solve_dynamic(SOIL, wheel, load, st, 0.1, OPTIONS, slip_angle=0.2)


def test_options_refuse_wong_reece_3d_fields():
    with pytest.raises(ValueError, match="3-D by itself"):
        jw.ModelOptions(stress="rft", lateral="ishigami")
    with pytest.raises(ValueError, match="needs stress = 'rft'"):
        jw.ModelOptions(ploughing="heave-friction")
