"""Design objectives: pure functions (soil, wheel, load) -> tractive efficiency η or energy.

Four objectives a wheel designer asks for, each a frozen dataclass registered as a
pytree (its numbers are leaves, so changing the slip or the drawbar pull does not
recompile; its sizes are static fields). Each names the quantity it optimises
(``quantity``: ``"eta"`` [-], maximised, or ``"energy_J_per_m"`` [J/m], minimised):

* :class:`EtaAtSlip` — η(s) at one driving slip s (eq 18);
* :class:`MeanEtaOverBand` — the mean efficiency over a slip band,

      η̄ = 1/(s₁ − s₀) ∫_{s₀}^{s₁} η(s) ds ≈ Σ_i w_i η(s_i),

  by an ``order``-point Gauss–Legendre rule over slip (the η(s_i) are vmapped; the
  static solve is shared);
* :class:`EtaAtDrawbar` — η at the operating point where the wheel delivers a required
  drawbar pull: s* is the smallest s ∈ [0, 1] with DP(s) = DP_req, found by
  :func:`jaxwheel.first_root` (a fixed-cost bracket scan and Illinois refinement) on the
  module-level residual :func:`_drawbar_residual`, and differentiated implicitly:
  ds*/dθ = −(∂DP/∂s)⁻¹ ∂DP/∂θ at s*. The total derivative of η(s*(θ), θ) then follows by
  the chain rule. Forward mode is not available through ``jax.custom_vjp``;
* :class:`EnergyAtDrawbar` — the energy a rover of N such wheels spends per metre
  travelled at that operating point, E = N·T/(r(1 − s*)) [J/m] (the axle work T·ω per
  wheel over the ground speed r·ω·(1 − s)), minimised.

The searches maximise each evaluation's ``score``: η itself, or −E/(N·W) for the
energy (dimensionless, O(1) like η, so one penalty weight serves both).

Every ``evaluate`` returns an :class:`ObjectiveEval`: the value and everything the
constraints (:mod:`optimize._constraints`) need, as data (nothing raises under jit),
with the model's flags as one :class:`jaxwheel.Validity`.

The objectives are checked by :meth:`validate` (eager; traced values pass) when they are
constructed, and again by the searches and the plain functions. They are
:func:`jaxwheel.pytree_dataclass` types, like every jaxwheel parameter and result: JAX's
tree rebuilds skip the constructor, so a cotangent or a batched placeholder of an
objective is never "validated".
The plain functions :func:`eta_at_slip`, :func:`mean_eta_over_band` and
:func:`eta_at_drawbar` return the scalar alone (``params -> scalar`` losses).

References: seed paper eqs 17–19; Wong, *Theory of Ground Vehicles* (tractive
efficiency as drawbar power over input power).
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import jax
import jax.numpy as jnp
from jax.typing import ArrayLike

from jaxwheel import (
    Load,
    ModelOptions,
    Soil,
    StaticState,
    Validity,
    Wheel,
    check_range,
    first_root,
    gauss_legendre,
    is_concrete,
    pytree_dataclass,
    solve_and_evaluate,
    solve_dynamic,
    solve_static,
)

DEFAULT_OPTIONS = ModelOptions()


@pytree_dataclass
class ObjectiveEval:
    """One evaluation of an objective, with the data its constraints need.

    Attributes:
        score: what the searches maximise: η, or −E/(N·W) for :class:`EnergyAtDrawbar`
            (NaN where the model gives no number).
        eta: η [-] at the operating slip (the band: its mean); NaN where undefined.
        energy_J_per_m: energy per metre travelled of one wheel at the operating slip,
            T/(r(1 − s)) [J/m] (NaN for a band).
        slip: the operating slip (EtaAtSlip: s; band: its midpoint; drawbar: s*).
        slip_max: the largest slip the objective used (the band: s1) [-].
        sinkage: the largest dynamic sinkage z [m] at the slips the objective used.
        eta_max: the largest η the objective used (the power-balance check η ≤ 1).
        dp_reach: DP(s=1) − DP_req [N] for :class:`EtaAtDrawbar` (positive: reachable);
            W elsewhere (no such requirement: margin 1).
        delta_t: static deflection δ_t [m] (0 rigid; finite placeholder if infeasible).
        theta_t: static deflection angle θ_t [rad] (as δ_t; for reports of the optimum).
        h: deformable section height [m] of the design.
        max_load: the most load this wheel carries at rest [N].
        W: the load [N].
        max_sinkage: the design's sinkage limit [m] (inf: none; set by the searches).
        max_slip: the design's slip limit [-] (inf: none; set by the searches).
        validity: the model's flags (:class:`jaxwheel.Validity`): static ones from the
            static solve, dynamic ones reduced over the slips the objective used (all()
            for the good flags, any() for the faults).
        drawbar_reachable: the required drawbar pull is met for some s ∈ [0, 1] (always
            true for the other objectives).
    """

    score: jax.Array
    eta: jax.Array
    energy_J_per_m: jax.Array
    slip: jax.Array
    slip_max: jax.Array
    sinkage: jax.Array
    eta_max: jax.Array
    dp_reach: jax.Array
    delta_t: jax.Array
    theta_t: jax.Array
    h: jax.Array
    max_load: jax.Array
    W: jax.Array
    max_sinkage: jax.Array
    max_slip: jax.Array
    validity: Validity
    drawbar_reachable: jax.Array


def _all(x: jax.Array) -> jax.Array:
    # jnp.all/any lower to reduce_and/or, which have no JVP rule: under jax.grad the
    # auxiliary flags would fail. A count of the failures has one.
    return jnp.sum(~jnp.asarray(x), dtype=jnp.int32) == 0


def _any(x: jax.Array) -> jax.Array:
    return jnp.sum(jnp.asarray(x), dtype=jnp.int32) > 0


def energy_per_metre(torque: ArrayLike, radius: ArrayLike, slip: ArrayLike, wheels: int = 1) -> jax.Array:
    """Energy per metre travelled, E = N·T / (r (1 − s)) [J/m].

    Each of the ``wheels`` (N) driven wheels turns at ω under the axle torque T [N·m]
    (input power T·ω) and the rover moves at v = r ω (1 − s) (eq 9), so the work per
    metre is N·T·ω / v. Infinite at s = 1 (no travel).

    >>> float(energy_per_metre(2.0, 0.1, 0.2, wheels=4))  # 4 · 2 / (0.1 · 0.8)
    100.0
    """
    return wheels * jnp.asarray(torque) / (jnp.asarray(radius) * (1.0 - jnp.asarray(slip)))


def _record(eta, slip, eta_max, dp_reach, static: StaticState, wheel, load, perf, reachable, **kw):
    v = perf.validity
    dtype = eta.dtype
    inf = jnp.asarray(jnp.inf, dtype)
    energy = kw.get("energy", energy_per_metre(perf.T, jnp.asarray(wheel.D, dtype) / 2, perf.slip))
    return ObjectiveEval(
        score=kw.get("score", eta),
        eta=eta,
        energy_J_per_m=jnp.asarray(energy, dtype),
        slip=slip,
        slip_max=kw.get("slip_max", slip),
        sinkage=jnp.max(perf.z),
        eta_max=eta_max,
        dp_reach=dp_reach,
        delta_t=static.delta_t,
        theta_t=static.theta_t,
        h=jnp.asarray(wheel.h, dtype),
        max_load=static.max_load,
        W=jnp.asarray(load.W, dtype),
        max_sinkage=inf,
        max_slip=inf,
        # Every flag of the slips used, reduced (all() for the conditions that should
        # hold, any() for the others); the static ones from the static solve.
        validity=dataclasses.replace(
            v.reduce(_all, _any),
            static_equilibrium=static.feasible,
            rigid=static.rigid,
            bottomed_out=static.bottomed_out,
        ),
        drawbar_reachable=reachable,
    )


def _check_slip(owner: str, name: str, value: ArrayLike) -> None:
    # η (eq 18) is a driving efficiency: only 0 ≤ s ≤ 1 has one.
    check_range(owner, name, value, lo=0.0, hi=1.0)


@pytree_dataclass
class EtaAtSlip:
    """η at one driving slip s ∈ [0, 1] (eq 18). Cost: one model evaluation.

    >>> import jaxwheel as jw
    >>> soil, wheels, load = jw.paper_case()
    >>> eta = eta_at_slip(soil, wheels[2], load, 0.2)   # P_w = 5000 Pa
    >>> bool(0.0 < eta < 1.0)
    True
    """

    slip: ArrayLike

    name: ClassVar[str] = "eta_at_slip"
    quantity: ClassVar[str] = "eta"

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """ValueError for a concrete slip outside [0, 1]."""
        _check_slip("EtaAtSlip", "slip", self.slip)

    @property
    def cost(self) -> int:
        """Model evaluations (one static and one dynamic solve each) per call."""
        return 1

    def describe(self) -> str:
        return f"eta at slip s = {float(self.slip):g}"

    def evaluate(
        self, soil: Soil, wheel: Wheel, load: Load, options: ModelOptions = DEFAULT_OPTIONS
    ) -> ObjectiveEval:
        static = solve_static(soil, wheel, load, options)
        p = solve_dynamic(soil, wheel, load, static, self.slip, options)
        W = jnp.asarray(load.W, p.eta.dtype)
        return _record(p.eta, p.slip, p.eta, W, static, wheel, load, p, jnp.ones((), bool))


@pytree_dataclass
class MeanEtaOverBand:
    """Mean η over the slip band [s0, s1] ⊂ [0, 1], Gauss–Legendre with ``order`` nodes.

    Cost: ``order`` model evaluations (one static solve shared). The band is valid only
    if every node is (η ≤ 1 at every node, dynamic sinkage found at every node).
    """

    s0: ArrayLike
    s1: ArrayLike
    order: int = dataclasses.field(default=8, metadata=dict(static=True))

    name: ClassVar[str] = "mean_eta_over_band"
    quantity: ClassVar[str] = "eta"

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """ValueError for a band outside [0, 1], s1 ≤ s0 or an order outside [2, 64]."""
        _check_slip("MeanEtaOverBand", "s0", self.s0)
        _check_slip("MeanEtaOverBand", "s1", self.s1)
        if is_concrete(self.s0) and is_concrete(self.s1) and not float(self.s1) > float(self.s0):
            raise ValueError(f"MeanEtaOverBand: s1 = {float(self.s1)!r} must exceed s0 = {float(self.s0)!r}")
        if not isinstance(self.order, int) or not 2 <= self.order <= 64:
            raise ValueError(f"MeanEtaOverBand.order = {self.order!r} is outside the valid range [2, 64]")

    @property
    def cost(self) -> int:
        return self.order

    def describe(self) -> str:
        return f"mean eta over slip band [{float(self.s0):g}, {float(self.s1):g}]"

    def evaluate(
        self, soil: Soil, wheel: Wheel, load: Load, options: ModelOptions = DEFAULT_OPTIONS
    ) -> ObjectiveEval:
        static = solve_static(soil, wheel, load, options)
        x, w = gauss_legendre(self.order)
        dtype = jnp.result_type(wheel.D)
        s0 = jnp.asarray(self.s0, dtype)
        s1 = jnp.asarray(self.s1, dtype)
        slips = s0 + (s1 - s0) * jnp.asarray(x, dtype)
        p = jax.vmap(lambda s: solve_dynamic(soil, wheel, load, static, s, options))(slips)
        value = jnp.sum(jnp.asarray(w, dtype) * p.eta)  # weights sum to 1: a mean
        W = jnp.asarray(load.W, dtype)
        nan = jnp.asarray(jnp.nan, dtype)
        return _record(value, 0.5 * (s0 + s1), jnp.max(p.eta), W, static, wheel, load, p,
                       jnp.ones((), bool), energy=nan, slip_max=s1)  # fmt: skip


def _drawbar_residual(slip, args, options):
    """DP(s) − DP_req [N]: the residual whose first root in s is the operating slip."""
    soil, wheel, load, static, dp_required = args
    return solve_dynamic(soil, wheel, load, static, slip, options).DP - dp_required


@pytree_dataclass
class EtaAtDrawbar:
    """η at the smallest slip s* ∈ [0, 1] with DP(s*) = ``DP_required`` [N].

    s* comes from :func:`jaxwheel.first_root` (``scan_points`` points then
    ``refine_steps`` Illinois steps, fixed cost under vmap) and is differentiated by the
    implicit function theorem, through :func:`jaxwheel.solve_and_evaluate` (the VJP of
    the evaluation at s* serves the root's gradient). If DP(0) ≥ DP_req already, s* = 0. If no s ≤ 1 reaches
    DP_req the design is flagged (``drawbar_reachable = False``) and η is NaN.

    Cost: ``scan_points + refine_steps + 2`` model evaluations (the root find, η at
    s*, and DP at s = 1 for the reachability margin).
    """

    DP_required: ArrayLike
    scan_points: int = dataclasses.field(default=16, metadata=dict(static=True))
    refine_steps: int = dataclasses.field(default=12, metadata=dict(static=True))

    name: ClassVar[str] = "eta_at_drawbar"
    quantity: ClassVar[str] = "eta"

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """ValueError for a negative DP_required or root-finder sizes out of range."""
        check_range(type(self).__name__, "DP_required", self.DP_required, unit="N")
        for field, lo in (("scan_points", 4), ("refine_steps", 2)):
            v = getattr(self, field)
            if not isinstance(v, int) or not lo <= v <= 1024:
                raise ValueError(
                    f"{type(self).__name__}.{field} = {v!r} is outside the valid range [{lo}, 1024]"
                )

    @property
    def cost(self) -> int:
        return self.scan_points + self.refine_steps + 2

    def describe(self) -> str:
        return f"eta at drawbar pull DP = {float(self.DP_required):g} N"

    def evaluate(
        self, soil: Soil, wheel: Wheel, load: Load, options: ModelOptions = DEFAULT_OPTIONS
    ) -> ObjectiveEval:
        return _at_drawbar(self, soil, wheel, load, options)


def _operating_slip(args, settings):
    """(s*, found): the smallest s ∈ [0, 1] with DP(s) = DP_req, by :func:`jaxwheel.first_root`
    (``settings`` = (options, scan_points, refine_steps); ``args`` those of
    :func:`_drawbar_residual`)."""
    options, scan_points, refine_steps = settings
    zero = jnp.zeros_like(args[4])
    return first_root(_drawbar_residual, options, scan_points, refine_steps, zero, zero + 1.0, args)


def _at_operating_slip(slip, args, settings):
    """(DP(s) − DP_req, the performances at s and at s = 1) for :func:`jaxwheel.solve_and_evaluate`:
    one vmapped call gives the residual whose root is s*, η there and DP(1) for the
    reachability margin (one traced copy of the model; its one VJP also serves the
    implicit gradient of s*)."""
    soil, wheel, load, static, dp_required = args
    both = jax.vmap(lambda s: solve_dynamic(soil, wheel, load, static, s, settings[0]))(
        jnp.stack([slip, jnp.ones_like(slip)])
    )
    return both.DP[0] - dp_required, both


def _at_drawbar(objective, soil, wheel, load, options, wheels: int = 0) -> ObjectiveEval:
    """The operating point s* of ``objective`` (DP(s*) = its DP_required) and the
    evaluation there; ``wheels`` > 0: the score is the energy's, −E/(N·W)."""
    static = solve_static(soil, wheel, load, options)
    dtype = jnp.result_type(wheel.D)
    dp_req = jnp.asarray(objective.DP_required, dtype)
    settings = (options, objective.scan_points, objective.refine_steps)
    args = (soil, wheel, load, static, dp_req)
    s_star, found, both = solve_and_evaluate(_operating_slip, _at_operating_slip, settings, args)
    p = jax.tree_util.tree_map(lambda x: x[0], both)
    return drawbar_record(static, wheel, load, s_star, found, p, both.DP[1] - dp_req, wheels)


def drawbar_record(static, wheel, load, s_star, found, p, dp_reach, wheels: int = 0) -> ObjectiveEval:
    """The evaluation at the operating point s* (``found``: DP_req met at some s ≤ 1)
    from the performance ``p`` there and ``dp_reach`` = DP(1) − DP_req [N]; ``wheels``
    > 0: the score is the energy's, −E/(N·W) (the energy is still one wheel's)."""
    dtype = jnp.result_type(wheel.D)
    nan = jnp.asarray(jnp.nan, dtype)
    eta = jnp.where(found, p.eta, nan)
    energy = jnp.where(found, energy_per_metre(p.T, jnp.asarray(wheel.D, dtype) / 2, s_star), nan)
    W = jnp.asarray(load.W, dtype)
    score = -energy / W if wheels else eta
    return _record(eta, s_star, eta, dp_reach, static, wheel, load, p, found, energy=energy,
                   score=score)  # fmt: skip


@pytree_dataclass
class EnergyAtDrawbar:
    """The energy per metre E = N·T/(r(1 − s*)) [J/m] of a rover on ``wheels`` (N) such
    wheels, at the operating slip s* where DP(s*) = ``DP_required`` [N] per wheel
    (as :class:`EtaAtDrawbar`; :func:`energy_per_metre`). Minimised: the searches
    maximise the score −E/(N·W). On flat ground (DP_required = 0) it is the energy of
    rolling resistance, where η at the operating point is 0 for every design.

    Cost: ``scan_points + refine_steps + 2`` model evaluations.
    """

    DP_required: ArrayLike
    wheels: int = dataclasses.field(default=1, metadata=dict(static=True))
    scan_points: int = dataclasses.field(default=16, metadata=dict(static=True))
    refine_steps: int = dataclasses.field(default=12, metadata=dict(static=True))

    name: ClassVar[str] = "energy_at_drawbar"
    quantity: ClassVar[str] = "energy_J_per_m"

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """ValueError for a negative DP_required, wheels < 1 or root-finder sizes out of range."""
        EtaAtDrawbar.validate(self)
        if isinstance(self.wheels, bool) or not isinstance(self.wheels, int) or self.wheels < 1:
            raise ValueError(f"EnergyAtDrawbar.wheels = {self.wheels!r} must be an int >= 1")

    @property
    def cost(self) -> int:
        return self.scan_points + self.refine_steps + 2

    def describe(self) -> str:
        return (f"energy per metre of {self.wheels} wheel(s) at drawbar pull DP = "
                f"{float(self.DP_required):g} N per wheel")  # fmt: skip

    def evaluate(
        self, soil: Soil, wheel: Wheel, load: Load, options: ModelOptions = DEFAULT_OPTIONS
    ) -> ObjectiveEval:
        ev = _at_drawbar(self, soil, wheel, load, options, wheels=self.wheels)
        return dataclasses.replace(ev, energy_J_per_m=self.wheels * ev.energy_J_per_m)


Objective = EtaAtSlip | MeanEtaOverBand | EtaAtDrawbar | EnergyAtDrawbar


def eta_at_slip(
    soil: Soil, wheel: Wheel, load: Load, slip: ArrayLike, options: ModelOptions = DEFAULT_OPTIONS
) -> jax.Array:
    """η at driving slip ``slip`` (eq 18): a pure scalar function of the design.

    Args:
        soil, wheel, load: the case (SI units; scalar fields).
        slip: slip ratio s ∈ [0, 1].
        options: model options (torque reading etc.).
    """
    objective = EtaAtSlip(slip)
    objective.validate()
    return objective.evaluate(soil, wheel, load, options).eta


def mean_eta_over_band(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    s0: ArrayLike,
    s1: ArrayLike,
    options: ModelOptions = DEFAULT_OPTIONS,
    order: int = 8,
) -> jax.Array:
    """Mean η over the slip band [s0, s1] (Gauss–Legendre, ``order`` nodes)."""
    objective = MeanEtaOverBand(s0, s1, order)
    objective.validate()
    return objective.evaluate(soil, wheel, load, options).eta


def eta_at_drawbar(
    soil: Soil, wheel: Wheel, load: Load, DP_required: ArrayLike, options: ModelOptions = DEFAULT_OPTIONS
) -> jax.Array:
    """η at the smallest slip where DP(s) = ``DP_required`` [N] (implicit root in s)."""
    objective = EtaAtDrawbar(DP_required)
    objective.validate()
    return objective.evaluate(soil, wheel, load, options).eta
