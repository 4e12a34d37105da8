"""Stress profiles σ(θ), τ(θ) over the contact patch of one solved case (for plots).

The profile is read off a :func:`jaxwheel.performance` result: its entry angle θ_f and
static state fix the contact geometry (eqs 6–8), and the stress functions of
:mod:`jaxwheel._model.stress` give σ and τ on each contact section exactly as the force
integrals use them (Table 1 read as one field, docs/model.md):

    rear arc   θ_r ≤ θ < −θ_t : σ_r, j from eq 11   (only when θ_r < −θ_t)
    flat       −θ_t ≤ θ < θ_t : σ_t, j from eq 12   (only for a flexible wheel)
    front arc  θ_t ≤ θ < θ_m  : σ_r, j from eq 11   (only when θ_m > θ_t)
               θ_m ≤ θ ≤ θ_f  : σ_f, j from eq 11

Nothing here is a second implementation of the physics: the section limits and the
stress law of each section come from :func:`jaxwheel._model.stress.contact_sections` and
:func:`jaxwheel._model.stress.section_stress`, exactly as the force integrals use them. The
helper runs eagerly on concrete values (it samples each section that has non-zero
length), so it is meant for plotting and inspection, not for use inside ``jax.jit``.
"""

from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import numpy as np
from jax.typing import ArrayLike

from ._batched import performance
from ._compile import Runner, direct_call, jit
from ._model.dynamic import Performance
from ._model.stress import (
    SECTION_NAMES,
    SECTION_ORDER,
    contact_geometry,
    contact_sections,
    section_stress,
    shear_stress,
)
from ._numerics.trig import functions
from ._params.load import Load
from ._params.options import DEFAULT_OPTIONS, ModelOptions
from ._params.soil import Soil
from ._params.wheel import Wheel


@dataclasses.dataclass(frozen=True)
class StressProfile:
    """Normal and shear stress along the contact patch of one case (numpy, SI units).

    Attributes:
        theta: contact angle θ [rad], increasing from the rear end of contact to θ_f.
            Empty when the case has no solution (see ``result.validity``).
        sigma: normal stress σ(θ) [Pa].
        tau: shear stress τ(θ) [Pa].
        j: shear displacement j(θ) [m].
        section: index into :data:`SECTION_NAMES` for each point.
        theta_r: exit angle θ_r [rad] (negative; the rear arc exists only if θ_r < −θ_t).
        theta_t: half-angle of the flat section θ_t [rad] (0 for a rigid wheel).
        theta_m: angle of the normal-stress peak θ_m [rad] (eq 8, unclipped).
        theta_f: entry angle θ_f [rad].
        has_rear_arc: whether a rear arc is in contact (λz > δ_t).
        result: the :class:`Performance` the profile was read from.
    """

    theta: np.ndarray
    sigma: np.ndarray
    tau: np.ndarray
    j: np.ndarray
    section: np.ndarray
    theta_r: float
    theta_t: float
    theta_m: float
    theta_f: float
    has_rear_arc: bool
    result: Performance

    @property
    def solved(self) -> bool:
        """Whether a static and a dynamic equilibrium exist (the profile is non-empty)."""
        return self.theta.size > 0


def _sample(pieces: list[tuple[int, float, float]], n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Exactly ``n_points`` angles over the sections, shared by angular length (≥ 2 each).

    A fixed total keeps the array shape, hence the compiled evaluator, the same for every
    case. Each section is half-open on the right except the last, which ends at θ_f.
    """
    total = sum(b - a for _, a, b in pieces)
    counts = [max(2, int(n_points * (b - a) / total)) for _, a, b in pieces]
    counts[int(np.argmax(counts))] += n_points - sum(counts)
    thetas, codes = [], []
    for i, ((code, a, b), n) in enumerate(zip(pieces, counts, strict=True)):
        if i == len(pieces) - 1:
            th = np.linspace(a, b, n)
        else:
            th = np.linspace(a, b, n + 1)[:-1]
        thetas.append(th)
        codes.append(np.full(n, code))
    return np.concatenate(thetas), np.concatenate(codes)


@jit(static_argnames=("options",), profile="latency")  # one case: compilation is the cost
def _profile_values(theta, code, z_flat, soil, wheel, static, slip, options):
    """σ, τ, j at angles θ with section codes (see :data:`SECTION_NAMES`)."""
    g = contact_geometry(z_flat, soil, wheel, static, slip)
    sigma, j = jnp.zeros_like(theta), jnp.zeros_like(theta)
    for c in range(len(SECTION_NAMES)):
        sig_c, j_c = section_stress(c, theta, g, soil, wheel, options)
        sigma, j = jnp.where(code == c, sig_c, sigma), jnp.where(code == c, j_c, j)
    return sigma, shear_stress(sigma, j, soil, functions(options.trig)), j


def _geometry_and_limits(z_flat, soil, wheel, static, slip):
    """The contact geometry and its sections' (θ_lo, θ_hi), in :data:`SECTION_ORDER`: one
    compiled program (run eagerly, each jnp operation of ``contact_sections`` would compile
    a program of its own, 0.05 s apiece in every ``jaxwheel paper`` run)."""
    g = contact_geometry(z_flat, soil, wheel, static, slip)
    return g, tuple((lo, hi) for _, lo, hi in contact_sections(g))


_geometry = jit(_geometry_and_limits, profile="latency")


def _scalar(x) -> float:
    arr = np.asarray(x)
    if arr.size != 1:
        raise ValueError(f"stress_profile: expected one case (scalar fields), got shape {arr.shape}")
    return float(arr.reshape(()))


def stress_profile(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    slip: ArrayLike,
    options: ModelOptions = DEFAULT_OPTIONS,
    n_points: int = 240,
    *,
    result: Performance | None = None,
    runner: Runner = direct_call,
) -> StressProfile:
    """σ(θ), τ(θ) and j(θ) along the contact patch at one slip, with the section limits.

    Args:
        soil: terrain (SI, radians); scalar fields (one case).
        wheel: wheel (SI); scalar fields.
        load: vertical load W [N].
        slip: slip ratio s ∈ [−1, 1] (eq 9).
        options: model options (the braking reading changes j for s < 0).
        n_points: total number of samples, shared among the sections in proportion to
            their angular length (at least 2 per section that exists).
        result: a :func:`jaxwheel.performance` (or one lane of :func:`jaxwheel.sweep`)
            result for exactly this case and slip; computed here when omitted.
        runner: how the two programs are run (:data:`jaxwheel.Runner`).

    Returns:
        A :class:`StressProfile`. If the case has no static or dynamic equilibrium the
        sample arrays are empty, the angles NaN, and ``result.validity.reasons()`` says why.

    >>> import jaxwheel as jw
    >>> soil, wheels, load = jw.paper_case()
    >>> prof = stress_profile(soil, wheels[2], load, 0.3)
    >>> prof.solved, bool(prof.theta[0] < 0 < prof.theta[-1])
    (True, True)
    """
    if not isinstance(n_points, int) or n_points < 8:
        raise ValueError(f"stress_profile: n_points = {n_points!r} must be an integer >= 8")
    if result is None:
        result = performance(soil, wheel, load, slip, options)
    slip_value = _scalar(result.slip)
    eps = float(np.finfo(np.asarray(result.slip).dtype).eps)
    if abs(slip_value - _scalar(slip)) > 8 * eps:
        raise ValueError(f"stress_profile: result is for slip {slip_value}, not for slip = {_scalar(slip)}")
    lane = (jnp.asarray(result.z_flat), soil, wheel, result.static, jnp.asarray(result.slip))
    g, limits = runner(_geometry, lane, {}, "")
    theta_r, theta_t = _scalar(g.theta_r), _scalar(g.theta_t)
    theta_m, theta_f = _scalar(g.theta_m), _scalar(g.theta_f)
    has_rear = bool(theta_r < -theta_t)
    empty = np.zeros(0)
    if not bool(np.asarray(result.validity.static_equilibrium & result.validity.dynamic_equilibrium)):
        return StressProfile(
            empty, empty, empty, empty, np.zeros(0, int), *(4 * [float("nan")]), False, result
        )

    # The sections of non-zero length; half-open on the right except the last.
    pieces = [(code, _scalar(lo), _scalar(hi)) for code, (lo, hi) in zip(SECTION_ORDER, limits, strict=True)]
    pieces = [p for p in pieces if p[2] > p[1]]
    theta_np, code_np = _sample(pieces, n_points)
    samples = (jnp.asarray(theta_np, jnp.result_type(wheel.D)), jnp.asarray(code_np))
    sigma, tau, j = runner(_profile_values, samples + lane, dict(options=options), repr(options))
    return StressProfile(
        theta=theta_np,
        sigma=np.asarray(sigma),
        tau=np.asarray(tau),
        j=np.asarray(j),
        section=code_np,
        theta_r=theta_r,
        theta_t=theta_t,
        theta_m=theta_m,
        theta_f=theta_f,
        has_rear_arc=has_rear,
        result=result,
    )
