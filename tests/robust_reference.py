"""An independent numpy/scipy implementation of the static and vertical-force equations.

Written from the seed paper and docs/model.md (not from jaxwheel's code) to check the
library's flags and balances: eqs 1–4 (static load F_z0 of a flexible wheel), Bekker's
rigid-wheel sinkage, and eqs 5–13 (vertical force F_z of the dynamic contact patch, with
``braking="paper"``). Everything is float64 numpy; quadrature is either scipy's adaptive
``quad`` (one θ_f at a time) or a high-order Gauss–Legendre rule with a square-root
substitution at the stress edges (vectorised over many θ_f).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy import integrate, optimize

RIGID_CUT = math.radians(0.5)


def static_load(theta_t, c, phi, k_c, k_phi, n, D, b, P_w):
    """F_z0(θ_t) = P_w b l_t + 2 F_s [N] (eqs 1–4, eq 2 with its prefactor corrected)."""
    theta_t = np.asarray(theta_t, float)
    r = D / 2
    delta = r * (1 - np.cos(theta_t))
    l_t = 2 * np.sqrt(D * delta - delta**2)
    L = np.minimum(l_t, b)
    z0 = (P_w / (k_c / L + k_phi)) ** (1 / n)
    zd = z0 + delta
    bracket = ((3 - n) * (zd**1.5 - delta**1.5) - 3 * z0 * np.sqrt(delta)) / 3
    F_s = b * (k_c / l_t + k_phi) * np.sqrt(D) * zd ** (n - 1) * bracket
    return P_w * b * l_t + 2 * F_s


def rigid_sinkage(W, k_c, k_phi, n, D, b):
    """2 F_s(z0, δ = 0) = W solved for z0 (both arcs loaded at rest) [m]."""
    k = k_c / b + k_phi
    return (3 * W / (2 * (3 - n) * b * k * math.sqrt(D))) ** (2 / (2 * n + 1))


def rigid_max_load(k_c, k_phi, n, D, b):
    """The load that sinks a rigid wheel at rest to its axle, z0 = r [N]."""
    k = k_c / b + k_phi
    return 2 * (3 - n) * b * k * math.sqrt(D) * (D / 2) ** ((2 * n + 1) / 2) / 3


def flexible_static(W, c, phi, k_c, k_phi, n, D, b, P_w, grid=4001):
    """Independent static solve of a flexible wheel on a fine θ_t grid plus brentq.

    Returns a dict: ``rigid`` (F_z0(0.5°) ≥ W), ``F_cut``, ``max_load`` (max of F_z0: the
    grid's, refined around its best point, and F_z0 at the kink l_t = b),
    ``theta_t``/``delta_t`` (smallest root, NaN if none), ``feasible`` (a root exists and
    its static sinkage z0 + δ_t is above the axle) and ``margin``: the smallest relative
    distance of W to the quantities the flags compare it with, so a test can skip draws
    too close to a decision boundary.
    """
    args = (c, phi, k_c, k_phi, n, D, b, P_w)
    thetas = np.linspace(RIGID_CUT, math.pi / 2, grid)
    F = static_load(thetas, *args)
    F_cut = float(F[0])
    # The grid maximum is a lower bound; refine it between the neighbouring grid points.
    k = int(F.argmax())
    lo, hi = thetas[max(k - 1, 0)], thetas[min(k + 1, grid - 1)]
    best = optimize.minimize_scalar(
        lambda t: -static_load(t, *args), bounds=(lo, hi), method="bounded", options=dict(xatol=1e-13)
    )
    F_max = max(float(F[k]), -float(best.fun))
    if b < D:  # F_z0 has a kink at l_t = b (eq 4 switches L), where its maximum may sit
        F_max = max(F_max, float(static_load(math.asin(b / D), *args)))
    out = dict(rigid=F_cut >= W, F_cut=F_cut, max_load=F_max, theta_t=math.nan, delta_t=math.nan)
    margins = [abs(F_cut - W) / W, abs(F_max - W) / W]
    if out["rigid"]:
        W_rigid = rigid_max_load(k_c, k_phi, n, D, b)
        out["feasible"] = W < W_rigid
        margins.append(abs(W_rigid - W) / W)
    else:
        above = np.flatnonzero(F >= W)
        out["feasible"] = F_max >= W
        if above.size:
            i = above[0]
            theta = optimize.brentq(lambda t: static_load(t, *args) - W, thetas[i - 1], thetas[i], xtol=1e-15)
            out["theta_t"] = theta
            out["delta_t"] = D / 2 * (1 - math.cos(theta))
            # The static sinkage of the circle, z0 + δ_t, must stay above the axle.
            L = min(D * math.sin(theta), b)
            z0 = (P_w / (k_c / L + k_phi)) ** (1 / n)
            out["feasible"] = z0 + out["delta_t"] < D / 2
            margins.append(abs(z0 + out["delta_t"] - D / 2) / (D / 2))
    out["margin"] = min(margins)
    return out


# --- dynamic vertical force (eqs 5–13) ------------------------------------------------


def _stresses(
    theta, theta_f, theta_r, theta_m, theta_t, z, delta_t, l_t, slip, soil, D, b, section, braking="paper"
):
    c, phi, k_c, k_phi, n, k = soil
    r = D / 2
    sigma_m = r**n * (k_c / b + k_phi)
    if section == "front_peak":  # σ_f on [θ_m, θ_f]
        sigma = sigma_m * np.maximum(np.cos(theta) - np.cos(theta_f), 0.0) ** n
    else:  # σ_r (Wong–Reece), on the front arc below the peak and on the rear arc
        equiv = theta_f - (theta - theta_r) * (theta_f - theta_m) / (theta_m - theta_r)
        sigma = sigma_m * np.maximum(np.cos(equiv) - np.cos(theta_f), 0.0) ** n
    if braking == "kinematic" and slip < 0:  # docs/model.md: j = r[(1 + s)(θ_f − θ) − (sin θ_f − sin θ)]
        j = r * ((1 + slip) * (theta_f - theta) - (np.sin(theta_f) - np.sin(theta)))
    else:
        j = r * ((theta_f - theta) - (1 - slip) * (np.sin(theta_f) - np.sin(theta)))
    tau = np.sign(j) * (c + sigma * np.tan(phi)) * (1 - np.exp(-np.abs(j) / k))
    return sigma, tau


def contact_angles(theta_f, lam, a_0, a_1, slip, D):
    r = D / 2
    z = r * (1 - np.cos(theta_f))
    theta_r = -np.arccos(np.clip(1 - lam * z / r, -1, 1))
    theta_m = (a_0 + a_1 * slip) * theta_f
    return z, theta_r, theta_m


def patch_forces_quad(
    theta_f,
    soil,
    lam,
    a_0,
    a_1,
    D,
    b,
    theta_t,
    delta_t,
    l_t,
    slip,
    braking="paper",
    rut=None,
    kinds=("Fz", "H", "R_c"),
):
    """F_z (eq 13), H (eq 14) and R_c (eq 15) [N] at entry angle θ_f, scipy adaptive quadrature.

    ``soil`` is (c, φ, k_c, k_φ, n, k). One case at a time (Python floats). ``rut``: the
    flat section's rut depth z − δ_t [m] where it lies below the resolution of z (stiff
    clays: ~1e-20 m); by default r(1 − cos θ_f) − δ_t. ``kinds`` may also name
    ``"Fz_abs"``: the arcs' r b ∫(|τ sin θ| + |σ cos θ|) dθ, the size of the terms F_z
    sums (F_z can be a small difference of them: braking on a cohesive soil).
    """
    r = D / 2
    z, theta_r, theta_m = contact_angles(theta_f, lam, a_0, a_1, slip, D)
    tm = min(max(theta_m, theta_t), theta_f)
    geo = (theta_f, theta_r, theta_m, theta_t, z, delta_t, l_t, slip, soil, D, b)

    def piece(lo, hi, section, kind):
        if hi <= lo:
            return 0.0

        def f(t):
            s, tau = _stresses(t, *geo, section, braking)
            if kind == "Fz":
                return tau * math.sin(t) + s * math.cos(t)
            if kind == "Fz_abs":
                return abs(tau * math.sin(t)) + abs(s * math.cos(t))
            if kind == "H":
                return tau * math.cos(t) - (s * math.sin(t) if t < 0 else 0.0)
            return s * math.sin(t)  # R_c

        # quad may warn that 1e-10 is not reached at the (θ_f − θ)^n edge; the checks
        # that use these values allow 1e-4, orders of magnitude above its error.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", integrate.IntegrationWarning)
            val, _ = integrate.quad(f, lo, hi, epsabs=0.0, epsrel=1e-10, limit=200)
        return val

    out = {}
    for kind in kinds:
        out[kind] = (
            r * b * (piece(tm, theta_f, "front_peak", kind) + piece(theta_t, tm, "rear_formula", kind))
        )
        if theta_r < -theta_t and kind != "R_c":
            out[kind] += r * b * piece(theta_r, -theta_t, "rear_formula", kind)
    if l_t > 0 and {"Fz", "H"} & set(kinds):
        c, phi, k_c, k_phi, n, k = soil
        sigma_t = (k_c / min(l_t, b) + k_phi) * max(z - delta_t if rut is None else rut, 0.0) ** n
        if "Fz" in out:
            out["Fz"] += sigma_t * b * l_t
        # Flat section shear (eq 14, second term): x = (r − δ_t) tan θ along the flat.
        j_t = r * ((theta_f - theta_t) - (1 - slip) * (math.sin(theta_f) - math.sin(theta_t)))

        def flat(t):
            j = j_t + slip * (r * math.sin(theta_t) - (r - delta_t) * math.tan(t))
            return np.sign(j) * (c + sigma_t * math.tan(phi)) * (1 - math.exp(-abs(j) / k)) / math.cos(t) ** 2

        if "H" in out:
            out["H"] += (
                (r - delta_t) * b * integrate.quad(flat, -theta_t, theta_t, epsrel=1e-10, limit=200)[0]
            )
    return out


def vertical_force_quad(
    theta_f, soil, lam, a_0, a_1, D, b, theta_t, delta_t, l_t, slip, braking="paper", rut=None
):
    """F_z [N] (eq 13) at entry angle θ_f by scipy adaptive quadrature (one case); the
    shear displacement of ``braking="kinematic"`` for s < 0 on request (F_z has no flat
    shear term, so only the arcs' j matters)."""
    args = (theta_f, soil, lam, a_0, a_1, D, b, theta_t, delta_t, l_t, slip, braking, rut)
    return patch_forces_quad(*args)["Fz"]


def _gl(order=64):
    x, w = np.polynomial.legendre.leggauss(order)
    return (x + 1) / 2, w / 2


def _nodes(lo, hi, u, w, singular):
    """Nodes on [lo, hi] (arrays), squared substitution toward a singular end ('hi'/'lo')."""
    span = (hi - lo)[..., None]
    if singular == "hi":
        return hi[..., None] - span * u**2, 2 * span * u * w
    if singular == "lo":
        return lo[..., None] + span * u**2, 2 * span * u * w
    return lo[..., None] + span * u, span * w


def vertical_force_grid(
    theta_f, soil, lam, a_0, a_1, D, b, theta_t, delta_t, l_t, slip, order=64, braking="paper"
):
    """F_z [N] for an array of θ_f (one design), Gauss–Legendre with edge substitution
    (``braking`` as in :func:`patch_forces_quad`)."""
    theta_f = np.asarray(theta_f, float)
    r = D / 2
    u, w = _gl(order)
    z, theta_r, theta_m = contact_angles(theta_f, lam, a_0, a_1, slip, D)
    tm = np.clip(theta_m, theta_t, theta_f)
    t_t = np.full_like(theta_f, theta_t)

    def piece(lo, hi, section, singular):
        th, wt = _nodes(lo, np.maximum(hi, lo), u, w, singular)
        geo = (theta_f[..., None], theta_r[..., None], theta_m[..., None], theta_t, z[..., None])
        s, tau = _stresses(th, *geo, delta_t, l_t, slip, soil, D, b, section, braking)
        return np.sum(wt * (tau * np.sin(th) + s * np.cos(th)), axis=-1)

    Fz = r * b * (piece(tm, theta_f, "front_peak", "hi") + piece(t_t, tm, "rear_formula", None))
    if l_t > 0:
        c, phi, k_c, k_phi, n, k = soil
        Fz = Fz + (k_c / min(l_t, b) + k_phi) * np.maximum(z - delta_t, 0.0) ** n * b * l_t
    rear_lo = np.minimum(theta_r, -t_t)
    Fz = Fz + r * b * piece(rear_lo, -t_t, "rear_formula", "lo")
    return Fz


def sign_changes(theta_f, F, W):
    """θ_f of the grid cells where F_z − W changes sign (left ends): the roots a fine scan
    resolves, smallest first."""
    g = np.sign(np.asarray(F) - W)
    return np.asarray(theta_f)[np.flatnonzero(g[:-1] != g[1:])]
