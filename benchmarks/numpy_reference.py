"""Vectorised NumPy reference: the fair fast peer of jaxwheel.

The same model as :mod:`benchmarks.scipy_reference` (see its docstring for the
equations), written the way a careful NumPy user would: every quantity an array over
points, every contact section integrated with the same fixed Gauss–Legendre rule as
jaxwheel (nodes of shape (N, Q), clustered by θ = b − (b − a)v² at the ends where
σ ~ (distance)^n; jaxwheel's row table, ``jaxwheel._model.rows``: the front arc cut at θ_m and,
under braking, the front arc, the flat and the rear arc cut at the zeros of the shear
displacement j, with the same orders per row, and the flat's normal-stress moment as its
closed form 0), and the same root finders (:mod:`benchmarks._np_root`), in the same
variables (θ_t for the static solve: 2 × 128-point scans split at the kink l_t = b, then
``refine_steps`` Illinois steps; x ∈ [0, 1] with rut depth z − δ_t = (r − δ_t) x⁴ for the
dynamic one). The dynamic solve is ``Options.solver``: ``"secant"`` (jaxwheel's default:
a ``scan_points`` scan and ``secant_coarse_steps`` safeguarded secant steps at
``coarse_order``, ``secant_steps`` at ``quad_order``, plain evaluations only),
``"newton"`` (the scan and ``coarse_steps`` safeguarded Newton steps at ``coarse_order``,
``newton_steps`` at ``quad_order``, dg/dx by forward-mode dual numbers,
:mod:`benchmarks._dual`) or ``"illinois"`` (scan + ``refine_steps`` Illinois steps at
``quad_order``). Every lane does the same work (no lane stops early), as under ``vmap``.
It imports nothing from jaxwheel.

Only arrays of shape (N,) and (N, Q) are formed (the scan loops over its points), so
memory stays ~ N·Q·8 bytes times a few dozen temporaries (twice that for dual numbers);
:func:`sweep` takes ``chunk_size`` to bound it.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping

import numpy as np

from ._dual import value_and_derivative
from ._np_root import first_root, first_root_newton, first_root_secant
from .common import DEFAULT_OPTIONS, RIGID_CUT, SOIL_FIELDS, WHEEL_FIELDS, Options

_HALF_PI = np.pi / 2
#: Scan points per bracket of the static solve (jaxwheel ``STATIC_SCAN_POINTS``): the
#: static solve runs once per design and ignores ``Options.scan_points``, as jaxwheel's does.
STATIC_SCAN_POINTS = 128


@functools.cache
def _gauss_legendre(order: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(order)
    return (x + 1) / 2, w / 2


def _pow(x: np.ndarray, p) -> np.ndarray:
    """x^p where x > 0, else 0."""
    pos = x > 0
    return np.where(pos, np.power(np.where(pos, x, 1.0), p), 0.0)


def _sqrt0(x):
    """√x for x > 0, 0 else; a zero tangent at 0 when x is a dual number."""
    pos = x > 0
    return np.where(pos, np.sqrt(np.where(pos, x, 1.0)), 0.0)


def _div(num, den, fill=0.0):
    nz = den != 0
    return np.where(nz, num / np.where(nz, den, 1.0), fill)


def _nodes(a: np.ndarray, b: np.ndarray, order: int, singular_end: str | None = None):
    """Gauss–Legendre nodes (N, Q) on [a, b]; ``singular_end`` clusters them at a limit
    where σ ~ (distance)^n, by θ = b − (b − a) v² (or a + (b − a) v²), as jaxwheel does."""
    u, w = _gauss_legendre(order)
    d = (b - a)[:, None]
    if singular_end == "b":
        return b[:, None] - d * u**2, 2 * d * u * w
    if singular_end == "a":
        return a[:, None] + d * u**2, 2 * d * u * w
    return a[:, None] + d * u, d * w


def _broadcast(soil: Mapping, wheel: Mapping, W, *extra):
    arrays = [np.asarray(soil[f], float) for f in SOIL_FIELDS]
    arrays += [np.asarray(wheel[f], float) for f in WHEEL_FIELDS]
    arrays += [np.asarray(W, float)] + [np.asarray(e, float) for e in extra]
    arrays = [a.ravel() if a.ndim else a for a in arrays]
    n = max(a.size for a in arrays)
    arrays = [np.broadcast_to(a, (n,)) for a in arrays]
    s = dict(zip(SOIL_FIELDS, arrays[: len(SOIL_FIELDS)], strict=True))
    w = dict(zip(WHEEL_FIELDS, arrays[len(SOIL_FIELDS) : len(SOIL_FIELDS) + len(WHEEL_FIELDS)], strict=True))
    w["rigid"] = bool(wheel.get("rigid", False))
    rest = arrays[len(SOIL_FIELDS) + len(WHEEL_FIELDS) :]
    return s, w, rest


def static_load(theta_t, soil, wheel):
    """F_z0 [N] at θ_t (eqs 1–4), elementwise."""
    D, b, P_w = wheel["D"], wheel["b"], wheel["P_w"]
    k_c, k_phi, n = soil["k_c"], soil["k_phi"], soil["n"]
    r = D / 2
    delta = 2 * r * np.sin(0.5 * theta_t) ** 2  # r(1 − cos θ_t) without cancellation
    l_t = 2 * r * np.sin(theta_t)
    L = np.minimum(l_t, b)
    z0 = _pow(_div(P_w, _div(k_c, L) + k_phi), 1 / n)
    zd = z0 + delta
    bracket = ((3 - n) * (_pow(zd, 1.5) - _pow(delta, 1.5)) - 3 * z0 * np.sqrt(delta)) / 3
    F_s = b * (_div(k_c, l_t) + k_phi) * np.sqrt(D) * _pow(zd, n - 1) * bracket
    return P_w * b * l_t + 2 * F_s


def solve_static(soil, wheel, W, options: Options = DEFAULT_OPTIONS) -> dict:
    """Static state for every design (arrays (N,)), Sec 3.1."""
    soil, wheel, (W,) = _broadcast(soil, wheel, W)
    D, b, n = wheel["D"], wheel["b"], soil["n"]
    r = D / 2
    k = soil["k_c"] / b + soil["k_phi"]
    z_rigid = (3 * W / (2 * (3 - n) * b * k * np.sqrt(D))) ** (2 / (2 * n + 1))
    zeros = np.zeros_like(W)
    if wheel["rigid"]:
        return dict(theta_t=zeros, delta_t=zeros, l_t=zeros, z0=z_rigid, rigid=np.ones(W.shape, bool),
                    feasible=z_rigid < r)  # fmt: skip
    g = lambda t: static_load(t, soil, wheel) - W  # noqa: E731
    cut = np.full_like(W, RIGID_CUT)
    rigid = g(cut) >= 0
    # Two brackets split at the kink of F_z0 where l_t = b (eq 4), as jaxwheel does: the
    # smallest root is the first bracket's if it has one.
    kink = np.clip(np.arcsin(np.clip(b / D, 0.0, 1.0)), RIGID_CUT, _HALF_PI)
    kink = np.broadcast_to(kink, W.shape)
    steps = options.refine_steps
    theta_1, found_1 = first_root(g, cut, kink, STATIC_SCAN_POINTS, steps)
    theta_2, found_2 = first_root(g, kink, np.full_like(W, _HALF_PI), STATIC_SCAN_POINTS, steps)
    theta = np.where(found_1, theta_1, theta_2)
    flexible = ~rigid & (found_1 | found_2)
    theta = np.where(flexible, theta, 0.0)
    delta_t = 2 * r * np.sin(0.5 * theta) ** 2
    l_t = 2 * r * np.sin(theta)
    z0_flex = _pow(_div(wheel["P_w"], _div(soil["k_c"], np.minimum(l_t, b)) + soil["k_phi"]), 1 / n)
    z0 = np.where(flexible, z0_flex, z_rigid)
    feasible = (flexible & (z0_flex + delta_t < r)) | (rigid & (z_rigid < r))
    return dict(theta_t=theta, delta_t=delta_t, l_t=l_t, z0=z0, rigid=rigid, feasible=feasible)


def _cos_difference(a, b):
    """cos a − cos b = 2 sin((a+b)/2) sin((b−a)/2), free of cancellation for a ≈ b."""
    return 2 * np.sin(0.5 * (a + b)) * np.sin(0.5 * (b - a))


class _Patch:
    """Geometry and stress field at rut depths u = z − δ_t (N,) (eqs 5–12), vectorised.

    As in jaxwheel, the angles use 1 − cos θ = 2 sin²(θ/2) (θ_f = 2 asin √(z/2r)) and
    cos a − cos b = 2 sin((a+b)/2) sin((b−a)/2), which keep precision at small sinkage."""

    def __init__(self, z_flat, soil, wheel, static, slip, options):
        self.soil, self.options, self.slip = soil, options, slip
        r = self.r = wheel["D"] / 2
        self.b = wheel["b"]
        self.z_flat = z_flat
        self.z = static["delta_t"] + z_flat
        theta_f = self.theta_f = 2 * np.arcsin(np.sqrt(np.clip(self.z / (2 * r), 0, 1)))
        # √ with a zero tangent at 0 (jaxwheel safe_sqrt: λz = 0 gives θ_r = 0 and no NaN)
        self.theta_r = -2 * np.arcsin(_sqrt0(np.clip(soil["lam"] * self.z / (2 * r), 0, 1)))
        self.theta_m = (soil["a_0"] + soil["a_1"] * slip) * theta_f
        self.theta_t, self.delta_t, self.l_t = static["theta_t"], static["delta_t"], static["l_t"]
        self.n = soil["n"][:, None]
        self.sigma_m = (r ** soil["n"] * (soil["k_c"] / self.b + soil["k_phi"]))[:, None]
        self.sin_f = np.sin(theta_f)[:, None]
        self.span = _div(theta_f - self.theta_m, self.theta_m - self.theta_r)[:, None]
        self.tan_phi = np.tan(soil["phi"])[:, None]
        L = np.minimum(self.l_t, self.b)
        modulus = np.where(self.l_t > 0, _div(soil["k_c"], L) + soil["k_phi"], 0.0)
        self.sigma_t = modulus * _pow(self.z_flat, soil["n"])
        self.rates = self.shear_rates()
        self.j_t = self.j_arc(self.theta_t[:, None])[:, 0]

    def sigma_f(self, th):
        return self.sigma_m * _pow(_cos_difference(th, self.theta_f[:, None]), self.n)

    def sigma_r(self, th):
        equiv = self.theta_f[:, None] - (th - self.theta_r[:, None]) * self.span
        return self.sigma_m * _pow(_cos_difference(equiv, self.theta_f[:, None]), self.n)

    def j_arc(self, th):
        r, s = self.r[:, None], self.slip[:, None]
        d_th = self.theta_f[:, None] - th
        d_sin = self.sin_f - np.sin(th)
        j = r * (d_th - (1 - s) * d_sin)
        if self.options.braking == "kinematic":
            j = np.where(s < 0, r * ((1 + s) * d_th - d_sin), j)
        return j

    def j_flat(self, th):
        r = self.r[:, None]
        return self.j_t[:, None] + self.slip[:, None] * (
            r * np.sin(self.theta_t)[:, None] - (r - self.delta_t[:, None]) * np.tan(th)
        )

    def tau(self, sigma, j):
        k = self.soil["k"][:, None]
        # sign(j)(1 − exp(−|j|/k)), one expm1 of −|j|/k ≤ 0 for both signs (jaxwheel
        # shear_mobilisation; the same values as one expm1 per sign, to the bit)
        pos = j >= 0
        mobilised = -np.expm1(-np.where(pos, j, -j) / k)
        mob = np.where(pos, mobilised, -mobilised)
        return (self.soil["c"][:, None] + sigma * self.tan_phi) * mob

    def shear_rates(self):
        """(α, β) of j/r = α(θ_f − θ) − β(sin θ_f − sin θ) (eq 11): (1, 1 − s), or (1 + s, 1)
        for s < 0 under ``braking="kinematic"`` (jaxwheel ``shear_rates``)."""
        s = self.slip
        if self.options.braking == "kinematic":
            return np.where(s < 0, 1.0 + s, 1.0), np.where(s < 0, 1.0, 1.0 - s)
        return np.ones_like(s), 1.0 - s

    def _j_over_r(self, th):
        """j_arc / r (eq 11) at angles th (N,), sin θ_f − sin θ free of cancellation."""
        alpha, beta = self.rates
        tf = self.theta_f
        return alpha * (tf - th) - beta * 2.0 * np.cos(0.5 * (tf + th)) * np.sin(0.5 * (tf - th))

    def _newton(self, start, lo, hi, sign):
        """8 Newton steps on j/r from ``start``, clipped to [lo, hi], none where the slope
        has not the branch's ``sign`` (jaxwheel ``_rows._newton``)."""
        alpha, beta = self.rates
        th = start
        for _ in range(8):
            slope = beta * np.cos(th) - alpha
            ok = sign * slope > 0
            th = np.clip(th - np.where(ok, self._j_over_r(th) / np.where(ok, slope, 1.0), 0.0), lo, hi)
        return th

    def front_shear_reversal(self):
        """θ_j ∈ (θ_t, θ_f) where j (eq 11) changes sign on the front arc, and a flag
        (jaxwheel ``front_shear_reversal``): braking (β > α) when α > β cos θ_f and
        j(θ_t) < 0, by Newton from θ_t; θ_f and False where there is none."""
        alpha, beta = self.rates
        tf, tt = self.theta_f, self.theta_t
        reverses = (beta > alpha) & (alpha > beta * np.cos(tf)) & (self._j_over_r(tt) < 0) & (tf > tt)
        return np.where(reverses, self._newton(tt, tt, tf, 1.0), tf), reverses

    def rear_shear_reversals(self, lo, hi):
        """Cuts q₁ ≤ q₂ of the rear arc [lo, hi] = [θ_r', −θ_t] at the zeros of j (eq 11)
        (jaxwheel ``rear_shear_reversals``): j/r is convex on θ < 0 with its minimum at
        −acos(α/β), one zero at most on each side of it; a missing zero is −θ_t."""
        alpha, beta = self.rates
        brakes = beta > alpha
        ratio = np.where(brakes, alpha / np.where(brakes, beta, 1.0), 0.0)
        t_min = np.clip(-np.arccos(ratio), lo, hi)
        f_min = self._j_over_r(t_min)
        falls = brakes & (self._j_over_r(lo) > 0) & (f_min < 0)
        rises = brakes & (self._j_over_r(hi) > 0) & (f_min < 0)
        z_fall = self._newton(lo, lo, t_min, -1.0)
        z_rise = self._newton(hi, t_min, hi, 1.0)
        q1 = np.where(falls, z_fall, np.where(rises, z_rise, hi))
        q2 = np.where(falls & rises, z_rise, hi)
        return q1, q2

    def flat_shear_reversal(self):
        """θ₀ ∈ [−θ_t, θ_t] where j (eq 12) changes sign on the flat, in closed form
        (jaxwheel ``flat_shear_reversal``): j = j_t + m (r sin θ_t − (r − δ_t) tan θ),
        m = α − β, vanishes at atan((j_t + m r sin θ_t)/(m (r − δ_t))); θ_t where not."""
        alpha, beta = self.rates
        r, tt = self.r, self.theta_t
        m = alpha - beta
        j_t = r * self._j_over_r(tt)
        lever = r - self.delta_t
        reverses = (m < 0) & (j_t > 0) & (j_t + m * (r * np.sin(tt) + lever * np.tan(tt)) < 0)
        theta_0 = np.arctan((j_t + m * r * np.sin(tt)) / np.where(reverses, m * lever, 1.0))
        return np.where(reverses, np.clip(theta_0, -tt, tt), tt)

    def arc_rows(self, order):
        """(θ_lo, θ_hi, σ law, clustered end, Gauss–Legendre order) of the seven arc rows,
        in θ order (jaxwheel ``quadrature_rows``): rear [θ_r', q₁] (clustered at θ_r'),
        [q₁, q₂], [q₂, −θ_t]; front [θ_t, c₁], [c₁, θ_m'] (σ_r), [θ_m', c₂], [c₂, θ_f]
        (σ_f, clustered at θ_f), c₁ = min(cut, θ_m'), c₂ = max(cut, θ_m'), the cut at the
        front zero θ_j of j, else at the middle of [θ_m', θ_f]. The rows only a reversal
        opens take max(4, order // 3) points (jaxwheel ``reversal_order``)."""
        tt, tf = self.theta_t, self.theta_f
        tm = np.clip(self.theta_m, tt, tf)
        rear_lo, rear_hi = np.minimum(self.theta_r, -tt), -tt  # zero length when no rear arc
        q1, q2 = self.rear_shear_reversals(rear_lo, rear_hi)
        theta_j, reverses = self.front_shear_reversal()
        cut = np.where(reverses, theta_j, 0.5 * (tm + tf))
        c1, c2 = np.minimum(cut, tm), np.maximum(cut, tm)
        low = max(4, order // 3)
        return [
            (rear_lo, q1, self.sigma_r, "a", order),
            (q1, q2, self.sigma_r, None, low),
            (q2, rear_hi, self.sigma_r, None, low),
            (tt, c1, self.sigma_r, None, order),
            (c1, tm, self.sigma_r, None, low),
            (tm, c2, self.sigma_f, None, order),
            (c2, tf, self.sigma_f, "b", order),
        ]

    def flat_rows(self, order):
        """(θ_lo, θ_hi) of the two flat rows [−θ_t, θ₀], [θ₀, θ_t], ``order`` points each."""
        theta_0 = self.flat_shear_reversal()
        return [(-self.theta_t, theta_0), (theta_0, self.theta_t)]


#: Arc rows of :meth:`_Patch.arc_rows` on the rear arc (the rest are the front arc's).
N_REAR_ROWS = 3


def _vertical(p: _Patch, order: int):
    """F_z [N] (eq 13) of the patch at quadrature order ``order``."""
    total = p.sigma_t * p.b * p.l_t
    for a, b, sig, end, q in p.arc_rows(order):
        th, w = _nodes(a, b, q, end)
        s = sig(th)
        total = total + p.r * p.b * np.sum(w * (p.tau(s, p.j_arc(th)) * np.sin(th) + s * np.cos(th)), axis=1)
    return total


def _solve_rut_variable(soil, wheel, W, static, slip, options: Options):
    """x ∈ [0, 1] of the smallest root of F_z = W (rut depth u = (r − δ_t) x⁴), found flag.

    ``solver="secant"``: scan and ``secant_coarse_steps`` secant steps at ``coarse_order``,
    then ``secant_steps`` at ``quad_order``; ``"newton"``: scan and ``coarse_steps`` Newton
    steps at ``coarse_order``, then ``newton_steps`` at ``quad_order``, derivatives by dual
    numbers; ``"illinois"``: scan and ``refine_steps`` Illinois steps at ``quad_order``
    (jaxwheel ``_solve_rut_variable``)."""
    # x ∈ [0, 1] with rut depth u = (r − δ_t) x⁴ (jaxwheel's solver variable; the first
    # root in x is the first in z, the map being monotone).
    span = wheel["D"] / 2 - static["delta_t"]

    def residual(order):
        return lambda x: _vertical(_Patch(span * x**4, soil, wheel, static, slip, options), order) - W

    def with_slope(order):
        return lambda x: value_and_derivative(residual(order), x)

    lo, hi, q = np.zeros_like(W), np.ones_like(W), options.quad_order
    if options.solver == "illinois":
        return first_root(residual(q), lo, hi, options.scan_points, options.refine_steps)
    qc = min(options.coarse_order, q)
    if options.solver == "secant":
        return first_root_secant(
            residual(q), lo, hi, options.scan_points, options.secant_steps,
            residual(qc), options.secant_coarse_steps,
        )  # fmt: skip
    return first_root_newton(
        with_slope(q), lo, hi, options.scan_points, options.newton_steps,
        residual(qc), with_slope(qc), options.coarse_steps,
    )  # fmt: skip


def _points(soil, wheel, W, static, slip, options: Options) -> dict:
    """Dynamic solve and forces at N points with their static states (arrays (N,))."""
    order = options.quad_order
    x, found = _solve_rut_variable(soil, wheel, W, static, slip, options)
    span = wheel["D"] / 2 - static["delta_t"]
    p = _Patch(span * x**4, soil, wheel, static, slip, options)
    theta_f = p.theta_f
    r, b = p.r, p.b
    acc = []
    for a, bb, sig, end, q in p.arc_rows(order):
        th, w = _nodes(a, bb, q, end)
        s = sig(th)
        tau = p.tau(s, p.j_arc(th))
        sn, cs = np.sin(th), np.cos(th)
        acc.append([np.sum(w * f, axis=1) for f in (tau * sn + s * cs, tau * cs, s * sn, tau)])
    # Sums over the rear rows and over the front ones: ∫(τ sinθ + σ cosθ), ∫τ cosθ, ∫σ sinθ, ∫τ.
    rr = [sum(row[i] for row in acc[:N_REAR_ROWS]) for i in range(4)]
    fr = [sum(row[i] for row in acc[N_REAR_ROWS:]) for i in range(4)]
    flat_shear = 0.0
    for a, bb in p.flat_rows(order):
        th, w = _nodes(a, bb, order)
        flat_shear = flat_shear + np.sum(
            w * p.tau(p.sigma_t[:, None], p.j_flat(th)) / np.cos(th) ** 2, axis=1
        )
    # The flat's normal-stress moment ∫σ_t tanθ/cos²θ dθ over [−θ_t, θ_t] is σ_t [tan²θ/2] = 0
    # exactly (σ_t uniform), taken as 0 as jaxwheel takes it.
    lever = r - p.delta_t
    lever_shear = r if options.torque == "tread" else lever
    Fz = r * b * (fr[0] + rr[0]) + p.sigma_t * b * p.l_t
    H = r * b * fr[1] + lever * b * flat_shear + r * b * (rr[1] - rr[2])
    R_c = r * b * fr[2]
    R_w = flexing_resistance(wheel, static["theta_t"], static["delta_t"])
    T = r * r * b * (fr[3] + rr[3]) + lever_shear * lever * b * flat_shear
    DP = H - (R_c + R_w)
    # A root whose force balance misses W by more than √ε·W is reported as not found.
    found = found & (np.abs(Fz - W) <= np.sqrt(np.finfo(float).eps) * W)
    ok = static["feasible"] & found
    eta = np.where(ok & (slip >= 0), _div(DP * (1 - slip) * r, T), np.nan)
    out = dict(z=p.z, theta_f=theta_f, theta_r=p.theta_r, theta_m=p.theta_m, Fz=Fz, H=H, R_c=R_c, R_w=R_w,
               R=R_c + R_w, DP=DP, T=T)  # fmt: skip
    out = {key: np.where(ok, v, np.nan) for key, v in out.items()}
    out.update(eta=eta, dynamic_equilibrium=found, static_equilibrium=static["feasible"])
    for key in ("theta_t", "delta_t", "l_t", "z0"):
        out[key] = np.where(static["feasible"], static[key], np.nan)
    return out


def flexing_resistance(wheel, theta_t, delta_t):
    """R_w [N] (eq 16, Wong's form), elementwise; 0 for rigid wheels."""
    deg = np.degrees(theta_t)
    eps = 1 - np.exp(-wheel["k_e"] * delta_t / wheel["h"])
    num = 3.581 * wheel["b"] * wheel["D"] ** 2 * wheel["P_w"] * eps * (0.0349 * deg - np.sin(2 * theta_t))
    if wheel["rigid"]:
        return np.zeros_like(theta_t)
    return np.where(theta_t > 0, _div(num, deg * (wheel["D"] - 2 * delta_t)), 0.0)


def performance(soil, wheel, W, slip, options: Options = DEFAULT_OPTIONS) -> dict:
    """Elementwise over broadcast points: static solve per point, then the dynamic one."""
    soil, wheel, (W, slip) = _broadcast(soil, wheel, W, slip)
    static = solve_static(soil, wheel, W, options)
    return _points(soil, wheel, W, static, slip, options)


def sweep(soil, wheel, W, slips, options: Options = DEFAULT_OPTIONS, chunk_size: int | None = None) -> dict:
    """Designs (leading axis of the fields, broadcast) × a 1-D slip vector: arrays (D, S).

    The static state is solved once per design, as jaxwheel.sweep does."""
    soil, wheel, (W,) = _broadcast(soil, wheel, W)
    slips = np.asarray(slips, float)
    n_d, n_s = W.shape[0], slips.shape[0]
    static = solve_static(soil, wheel, W, options)
    rep = lambda x: np.repeat(x, n_s)  # noqa: E731
    soil_p = {k: rep(v) for k, v in soil.items()}
    wheel_p = {k: (rep(v) if k != "rigid" else v) for k, v in wheel.items()}
    static_p = {k: rep(v) for k, v in static.items()}
    W_p, slip_p = rep(W), np.tile(slips, n_d)
    n = n_d * n_s
    step = n if chunk_size is None else chunk_size
    parts = []
    for i in range(0, n, step):
        sl = slice(i, i + step)
        parts.append(
            _points({k: v[sl] for k, v in soil_p.items()},
                    {k: (v[sl] if k != "rigid" else v) for k, v in wheel_p.items()},
                    W_p[sl], {k: v[sl] for k, v in static_p.items()}, slip_p[sl], options)
        )  # fmt: skip
    return {k: np.concatenate([p[k] for p in parts]).reshape(n_d, n_s) for k in parts[0]}
