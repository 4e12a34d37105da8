"""SciPy reference: the model one slip point at a time, adaptive quadrature, Brent roots.

This is the script a paper or a student would write (and the independent reference the
tests hold jaxwheel against): plain Python floats and :mod:`math`, one
``scipy.integrate.quad`` call per integrand and contact section, ``scipy.optimize.brentq``
for the roots. It imports nothing from jaxwheel; the equations are re-derived from the
seed paper as docs/model.md reads it.

Static solve (Sec 3.1, eqs 1–4, eq 2 corrected):

    F_z0(θ_t) = P_w b l_t + 2 b (k_c/l_t + k_φ) √D (z0+δ_t)^(n−1)
                × {(3−n)[(z0+δ_t)^{3/2} − δ_t^{3/2}] − 3 z0 √δ_t} / 3
    δ_t = r(1 − cos θ_t),  l_t = 2 r sin θ_t,  z0 = (P_w/(k_c/L + k_φ))^{1/n},  L = min(l_t, b)

solved for θ_t ∈ [0.5°, 90°]: a scan finds the first cell where F_z0 − W turns
non-negative, brentq refines it. F_z0 ≥ W already at 0.5° means rigid (δ_t = l_t = θ_t = 0,
z0 = [3W/(2(3−n) b k √D)]^{2/(2n+1)}, k = k_c/b + k_φ; feasible while z0 < r).

Dynamic solve (Sec 4.1): the smallest θ_f ∈ [θ_t, π/2] with F_z(θ_f) = W, again scan then
brentq. Sections (Table 1 read as one field): front arc [θ_t, θ_f] split at
θ_m' = clip(θ_m, θ_t, θ_f) (σ_f above, σ_r below), flat [−θ_t, θ_t] (σ_t), rear arc
[θ_r, −θ_t] (σ_r, only when θ_r < −θ_t). Stresses eqs 5 (Wong–Reece sign), 10–12;
forces eqs 13–15, 17, 19 with the front integrals over [θ_t, θ_f]; R_w eq 16 in Wong's
form; η = DP (1 − s) r / T (eq 18) for s ≥ 0, NaN for braking.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from scipy import integrate, optimize

from .common import DEFAULT_OPTIONS, RIGID_CUT, Options

#: Tolerances of every quad call. scipy's defaults (1.49e-8) would do for the benchmark;
#: the reference is held 1e-6 against jaxwheel, so it is made tight enough not to limit that.
EPSABS = 1e-13
EPSREL = 1e-12
QUAD_LIMIT = 200
_HALF_PI = math.pi / 2
#: Bracket scan of the reference's root finds (then brentq), fixed here rather than read
#: from ``Options.scan_points``: the reference does not follow the library's solver
#: settings, so that its cost stays the same baseline whatever they are.
SCAN_POINTS = 32


def _pow(x: float, p: float) -> float:
    """x^p for x > 0, 0 otherwise (Bekker's depth^n vanishes where the soil is unloaded)."""
    return x**p if x > 0.0 else 0.0


def _quad(f, a: float, b: float, tol: tuple[float, float]) -> float:
    if b <= a:
        return 0.0
    val, _ = integrate.quad(f, a, b, epsabs=tol[0], epsrel=tol[1], limit=QUAD_LIMIT)
    return val


# --------------------------------------------------------------------------- static


def static_load(theta_t: float, soil: Mapping, wheel: Mapping) -> float:
    """F_z0 [N] at deflection angle θ_t [rad] > 0 (eqs 1–4)."""
    D, b, P_w = wheel["D"], wheel["b"], wheel["P_w"]
    k_c, k_phi, n = soil["k_c"], soil["k_phi"], soil["n"]
    r = D / 2
    delta = r * (1 - math.cos(theta_t))
    l_t = 2 * r * math.sin(theta_t)
    L = min(l_t, b)
    z0 = (P_w / (k_c / L + k_phi)) ** (1 / n)
    zd = z0 + delta
    bracket = ((3 - n) * (zd**1.5 - delta**1.5) - 3 * z0 * math.sqrt(delta)) / 3
    F_s = b * (k_c / l_t + k_phi) * math.sqrt(D) * zd ** (n - 1) * bracket
    return P_w * b * l_t + 2 * F_s


def _first_root(g, lo: float, hi: float, scan_points: int) -> tuple[float, bool]:
    """Smallest root of g on [lo, hi]: the first scan cell where g turns ≥ 0, then brentq."""
    xs = [lo + (hi - lo) * i / (scan_points - 1) for i in range(scan_points)]
    for i, x in enumerate(xs):
        gx = g(x)
        if not math.isfinite(gx):
            return hi, False
        if gx >= 0:
            if i == 0:
                return lo, True
            if gx == 0:
                return x, True
            return optimize.brentq(
                g, xs[i - 1], x, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200
            ), True
    return hi, False


def solve_static(soil: Mapping, wheel: Mapping, W: float, options: Options = DEFAULT_OPTIONS) -> dict:
    """δ_t, l_t, θ_t, z0 [m, rad], ``rigid`` and ``feasible`` (Sec 3.1)."""
    D, b, n = wheel["D"], wheel["b"], soil["n"]
    r = D / 2
    k = soil["k_c"] / b + soil["k_phi"]
    z_rigid = (3 * W / (2 * (3 - n) * b * k * math.sqrt(D))) ** (2 / (2 * n + 1))
    rigid_state = dict(theta_t=0.0, delta_t=0.0, l_t=0.0, z0=z_rigid, rigid=True, feasible=z_rigid < r)
    if wheel.get("rigid", False):
        return rigid_state
    g = lambda t: static_load(t, soil, wheel) - W  # noqa: E731
    if g(RIGID_CUT) >= 0:  # the smallest root lies below the 0.5° cut: rigid (Sec 3.1)
        return rigid_state
    theta_t, found = _first_root(g, RIGID_CUT, _HALF_PI, SCAN_POINTS)
    if not found:
        return dict(
            theta_t=math.nan, delta_t=math.nan, l_t=math.nan, z0=math.nan, rigid=False, feasible=False
        )
    delta_t = r * (1 - math.cos(theta_t))
    l_t = 2 * r * math.sin(theta_t)
    z0 = (wheel["P_w"] / (soil["k_c"] / min(l_t, b) + soil["k_phi"])) ** (1 / n)
    return dict(theta_t=theta_t, delta_t=delta_t, l_t=l_t, z0=z0, rigid=False, feasible=True)


# --------------------------------------------------------------------------- stresses


class _Patch:
    """Contact geometry and stress field at one entry angle θ_f (eqs 5–12)."""

    def __init__(self, theta_f, soil, wheel, static, slip, options):
        self.soil, self.options = soil, options
        r = self.r = wheel["D"] / 2
        self.b = wheel["b"]
        self.slip = slip
        self.theta_f = theta_f
        self.z = r * (1 - math.cos(theta_f))
        self.theta_r = -math.acos(min(max(1 - soil["lam"] * self.z / r, -1.0), 1.0))
        self.theta_m = (soil["a_0"] + soil["a_1"] * slip) * theta_f
        self.theta_t, self.delta_t, self.l_t = static["theta_t"], static["delta_t"], static["l_t"]
        n = soil["n"]
        self.n = n
        self.sigma_m = r**n * (soil["k_c"] / self.b + soil["k_phi"])
        self.cos_f, self.sin_f = math.cos(theta_f), math.sin(theta_f)
        den = self.theta_m - self.theta_r
        self.span = (theta_f - self.theta_m) / den if den != 0 else 0.0
        self.tan_phi = math.tan(soil["phi"])
        if self.l_t > 0:
            L = min(self.l_t, self.b)
            self.sigma_t = (soil["k_c"] / L + soil["k_phi"]) * _pow(self.z - self.delta_t, n)
        else:
            self.sigma_t = 0.0
        self.j_t = self.j_arc(self.theta_t)

    def sigma_f(self, th):
        return self.sigma_m * _pow(math.cos(th) - self.cos_f, self.n)

    def sigma_r(self, th):
        equiv = self.theta_f - (th - self.theta_r) * self.span
        return self.sigma_m * _pow(math.cos(equiv) - self.cos_f, self.n)

    def j_arc(self, th):
        s = self.slip
        if self.options.braking == "kinematic" and s < 0:
            return self.r * ((1 + s) * (self.theta_f - th) - (self.sin_f - math.sin(th)))
        return self.r * (self.theta_f - th - (1 - s) * (self.sin_f - math.sin(th)))

    def j_flat(self, th):
        return self.j_t + self.slip * (
            self.r * math.sin(self.theta_t) - (self.r - self.delta_t) * math.tan(th)
        )

    def tau(self, sigma, j):
        mob = 1 - math.exp(-abs(j) / self.soil["k"])
        return math.copysign(mob, j) * (self.soil["c"] + sigma * self.tan_phi)

    # Pieces of the contact patch: (lower, upper, σ(θ)).
    def arc_pieces(self):
        tm = min(max(self.theta_m, self.theta_t), self.theta_f)
        front = [(tm, self.theta_f, self.sigma_f), (self.theta_t, tm, self.sigma_r)]
        rear = [(self.theta_r, -self.theta_t, self.sigma_r)] if self.theta_r < -self.theta_t else []
        return front, rear


def _vertical(p: _Patch, tol) -> float:
    """F_z [N] (eq 13): the dynamic residual needs only this."""
    front, rear = p.arc_pieces()
    total = 0.0
    for a, b, sig in front + rear:
        total += _quad(lambda th, sig=sig: _fz_integrand(p, th, sig), a, b, tol)
    return p.r * p.b * total + p.sigma_t * p.b * p.l_t


def _fz_integrand(p, th, sig):
    s = sig(th)
    return p.tau(s, p.j_arc(th)) * math.sin(th) + s * math.cos(th)


def performance(
    soil: Mapping,
    wheel: Mapping,
    W: float,
    slip: float,
    options: Options = DEFAULT_OPTIONS,
    static: dict | None = None,
    tol: tuple[float, float] = (EPSABS, EPSREL),
) -> dict:
    """Dynamic sinkage and forces at one slip. ``static`` may be passed in (a sweep solves it
    once per design, as jaxwheel.sweep does). Returns a dict of floats (NaN where the model
    has no answer, with ``static_equilibrium`` / ``dynamic_equilibrium`` saying why)."""
    if static is None:
        static = solve_static(soil, wheel, W, options)
    out = {key: static[key] for key in ("theta_t", "delta_t", "l_t", "z0")}
    out.update(static_equilibrium=static["feasible"], dynamic_equilibrium=False)
    nan_fields = ("z", "theta_f", "theta_r", "theta_m", "Fz", "H", "R_c", "R_w", "R", "DP", "T", "eta")
    if not static["feasible"]:
        out.update(dict.fromkeys(nan_fields, math.nan))
        return out
    theta_t = static["theta_t"]

    def residual(theta_f):
        return _vertical(_Patch(theta_f, soil, wheel, static, slip, options), tol) - W

    theta_f, found = _first_root(residual, theta_t, _HALF_PI, SCAN_POINTS)
    out["dynamic_equilibrium"] = found
    if not found:
        out.update(dict.fromkeys(nan_fields, math.nan))
        return out

    p = _Patch(theta_f, soil, wheel, static, slip, options)
    r, b = p.r, p.b
    front, rear = p.arc_pieces()
    sums = dict(fz_f=0.0, h_f=0.0, rc=0.0, t_f=0.0, fz_r=0.0, h_r=0.0, t_r=0.0)
    for a, bb, sig in front:
        sums["fz_f"] += _quad(lambda th, sig=sig: _fz_integrand(p, th, sig), a, bb, tol)
        sums["h_f"] += _quad(lambda th, sig=sig: p.tau(sig(th), p.j_arc(th)) * math.cos(th), a, bb, tol)
        sums["rc"] += _quad(lambda th, sig=sig: sig(th) * math.sin(th), a, bb, tol)
        sums["t_f"] += _quad(lambda th, sig=sig: p.tau(sig(th), p.j_arc(th)), a, bb, tol)
    for a, bb, sig in rear:
        sums["fz_r"] += _quad(lambda th, sig=sig: _fz_integrand(p, th, sig), a, bb, tol)
        sums["h_r"] += _quad(
            lambda th, sig=sig: p.tau(sig(th), p.j_arc(th)) * math.cos(th) - sig(th) * math.sin(th),
            a,
            bb,
            tol,
        )
        sums["t_r"] += _quad(lambda th, sig=sig: p.tau(sig(th), p.j_arc(th)), a, bb, tol)
    # Flat section, x = (r − δ_t) tan θ: dx = (r − δ_t) / cos²θ dθ.
    flat_shear = _quad(lambda th: p.tau(p.sigma_t, p.j_flat(th)) / math.cos(th) ** 2, -theta_t, theta_t, tol)
    flat_moment = _quad(lambda th: p.sigma_t * math.tan(th) / math.cos(th) ** 2, -theta_t, theta_t, tol)
    lever = r - p.delta_t
    lever_shear = r if options.torque == "tread" else lever

    Fz = r * b * (sums["fz_f"] + sums["fz_r"]) + p.sigma_t * b * p.l_t
    H = r * b * sums["h_f"] + lever * b * flat_shear + r * b * sums["h_r"]
    R_c = r * b * sums["rc"]
    R_w = flexing_resistance(wheel, theta_t, p.delta_t)
    R = R_c + R_w
    DP = H - R
    T = (
        r * r * b * (sums["t_f"] + sums["t_r"])
        + lever_shear * lever * b * flat_shear
        + lever**2 * b * flat_moment
    )
    if slip >= 0:
        eta = DP * (1 - slip) * r / T if T != 0 else 0.0
    else:
        eta = math.nan  # η (eq 18) is a driving efficiency
    out.update(
        z=p.z, theta_f=theta_f, theta_r=p.theta_r, theta_m=p.theta_m, Fz=Fz, H=H, R_c=R_c, R_w=R_w, R=R,
        DP=DP, T=T, eta=eta,
    )  # fmt: skip
    return out


def flexing_resistance(wheel: Mapping, theta_t: float, delta_t: float) -> float:
    """R_w [N] (eq 16, Wong's form; θ_t in degrees where multiplied by 0.0349 and below)."""
    if wheel.get("rigid", False) or theta_t <= 0:
        return 0.0
    deg = math.degrees(theta_t)
    eps = 1 - math.exp(-wheel["k_e"] * delta_t / wheel["h"])
    D, b = wheel["D"], wheel["b"]
    return (
        3.581
        * b
        * D**2
        * wheel["P_w"]
        * eps
        * (0.0349 * deg - math.sin(2 * theta_t))
        / (deg * (D - 2 * delta_t))
    )


def sweep(
    soil: Mapping, wheel: Mapping, W: float, slips, options: Options = DEFAULT_OPTIONS, **kw
) -> list[dict]:
    """One design over a list of slips, the static state solved once (a point at a time)."""
    static = solve_static(soil, wheel, W, options)
    return [performance(soil, wheel, W, float(s), options, static=static, **kw) for s in slips]
