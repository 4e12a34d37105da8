"""Rover-level figures: a rover's mass on N wheels, on a slope; its operating point,
energy per metre and the steepest slope it climbs.

A rover of mass M [kg] on N driven wheels, on a slope θ under gravity g, puts on each
wheel the load and asks of it the drawbar pull (quasi-static climb, the load shared
equally)

    W = M g cos θ / N,     DP_req = M g sin θ / N.

Its **operating slip** s* is the smallest s ∈ [0, 1] with DP(s) = DP_req (as
:class:`optimize.EtaAtDrawbar`); there the rover spends the energy per metre travelled
E = N·T/(r(1 − s*)) [J/m] (:func:`optimize.energy_per_metre`). The **steepest slope**
is the largest θ at which some slip s ≤ ``max_slip`` delivers DP(s) ≥ DP_req(θ) with
W(θ): found on a θ grid refined around the first sign change of the margin
max_s DP(s; W(θ)) − DP_req(θ).

References: Wong, *Theory of Ground Vehicles* (drawbar pull on a slope, tractive
performance); the seed paper (eqs 9, 17–19).
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
import numpy as np

import jaxwheel as jw
from jaxwheel import Load, ModelOptions, Runner, Soil, Wheel, direct_call

from ._objectives import EnergyAtDrawbar

#: Largest slope searched [rad] (89.9°: the load W = M g cos θ / N stays positive).
MAX_SLOPE = math.radians(89.9)


@dataclasses.dataclass(frozen=True)
class Rover:
    """A rover: total mass [kg] on ``wheels`` equal driven wheels, under ``gravity`` [m/s²].

    >>> r = Rover(mass=20.0, wheels=4, gravity=3.71)
    >>> round(r.wheel_load(0.0), 4), round(r.drawbar_required(math.pi / 6), 4)
    (18.55, 9.275)
    """

    mass: float
    wheels: int
    gravity: float = 9.81

    def __post_init__(self) -> None:
        if isinstance(self.wheels, bool) or not isinstance(self.wheels, int) or self.wheels < 1:
            raise ValueError(f"Rover.wheels = {self.wheels!r} must be an int >= 1")
        for name in ("mass", "gravity"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                unit = "kg" if name == "mass" else "m/s^2"
                raise ValueError(f"Rover.{name} = {v!r} {unit} must be a positive finite number")

    @staticmethod
    def check_slope(slope: float) -> float:
        """The slope [rad] as a float; ValueError unless 0 ≤ θ < π/2."""
        slope = float(slope)
        if not (0.0 <= slope < math.pi / 2):
            raise ValueError(f"slope = {math.degrees(slope)!r} deg is outside the valid range [0, 90) deg")
        return slope

    def wheel_load(self, slope: float = 0.0) -> float:
        """W = M g cos θ / N [N] on each wheel on the slope θ [rad]."""
        return self.mass * self.gravity * math.cos(self.check_slope(slope)) / self.wheels

    def drawbar_required(self, slope: float = 0.0) -> float:
        """DP_req = M g sin θ / N [N] of each wheel on the slope θ [rad]."""
        return self.mass * self.gravity * math.sin(self.check_slope(slope)) / self.wheels

    def load(self, slope: float = 0.0) -> Load:
        """The per-wheel :class:`jaxwheel.Load` on the slope θ [rad]."""
        return Load(W=self.wheel_load(slope))


def _batch(wheel: Wheel) -> tuple[Wheel, int]:
    """The wheel with every float field a 1-D batch (scalars: one wheel)."""
    shape = jnp.broadcast_shapes(*[np.shape(x) for x in jax.tree_util.tree_leaves(wheel)])
    if len(shape) > 1:
        raise ValueError(f"wheel fields must be scalars or 1-D (a batch of wheels), got shape {shape}")
    n = shape[0] if shape else 1
    return jax.tree_util.tree_map(lambda x: np.broadcast_to(np.asarray(x, float), (n,)), wheel), n


@jw.jit(static_argnames=("options",), profile="latency")
def _operating_core(objective, soil, wheels, load, *, options):
    """The operating point of each wheel of the batch (EnergyAtDrawbar's evaluation)."""

    def one(w):
        ev = objective.evaluate(soil, w, load, options)
        st = jw.solve_static(soil, w, load, options)
        p = jw.solve_dynamic(soil, w, load, st, ev.slip, options)
        return ev, p.T, p.DP

    return jax.vmap(one)(wheels)


def operating_point(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    drawbar_required: float,
    options: ModelOptions = jw.DEFAULT_OPTIONS,
    *,
    wheels: int = 1,
    runner: Runner = direct_call,
) -> dict[str, np.ndarray]:
    """The operating point of each wheel (a scalar wheel or a 1-D batch of wheels).

    Args:
        soil, wheel, load: the case (SI); ``load`` per wheel.
        drawbar_required: DP_req [N] per wheel (≥ 0).
        options: model options.
        wheels: N, the wheels of the rover (the energy is the rover's).
        runner: how the compiled program is run (:data:`jaxwheel.Runner`).

    Returns:
        Arrays, one entry per wheel: ``slip`` (s*, NaN where DP_req is not reached at
        s ≤ 1), ``torque_Nm``, ``eta``, ``sinkage_m``, ``energy_J_per_m`` (of the
        rover, :func:`optimize.energy_per_metre`), ``reachable``, ``valid`` (the model's
        flags at s* and reachable).
    """
    objective = EnergyAtDrawbar(float(drawbar_required), wheels=wheels)
    jw.validate_inputs(soil, wheel, load)
    batch, _ = _batch(wheel)
    args = (objective, soil, batch, load)
    ev, torque, _dp = runner(_operating_core, args, dict(options=options), repr(options))
    found = np.asarray(ev.drawbar_reachable)
    nan = np.where(found, 1.0, np.nan)
    valid = found & np.asarray(ev.validity.valid)
    return {
        "slip": np.asarray(ev.slip) * nan,
        "torque_Nm": np.asarray(torque) * nan,
        "eta": np.asarray(ev.eta) * nan,
        "sinkage_m": np.asarray(ev.sinkage) * nan,
        "energy_J_per_m": np.asarray(ev.energy_J_per_m) * nan,
        "reachable": found,
        "valid": np.asarray(valid),
    }


@jw.jit(static_argnames=("options",), profile="latency")
def _slope_margin(soil, wheels, weight, thetas, slips, *, options):
    """max over the slips (valid lanes) of DP(s; W(θ)) − DP_req(θ), per wheel and θ:
    ``weight`` = M g / N [N], ``thetas`` (wheels, K) [rad]; (wheels, K)."""
    w2 = jax.tree_util.tree_map(lambda x: x[:, None], wheels)
    load = Load(W=weight * jnp.cos(thetas))
    out = jw.sweep(soil, w2, load, slips, options)
    dp = jnp.where(out.valid, out.DP, -jnp.inf)
    return jnp.max(dp, axis=-1) - weight * jnp.sin(thetas)


def _first_crossing(theta: np.ndarray, margin: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per row: the bracket [θ_j, θ_j+1] of the first sign change (margin ≥ 0 then < 0),
    and whether the margin is ≥ 0 at the row's start."""
    ok = margin >= 0
    down = ok[:, :-1] & ~ok[:, 1:]
    j = np.where(down.any(axis=1), np.argmax(down, axis=1), theta.shape[1] - 2)
    rows = np.arange(theta.shape[0])
    return theta[rows, j], theta[rows, j + 1], ok[:, 0]


def steepest_slope(
    soil: Soil,
    wheel: Wheel,
    rover: Rover,
    options: ModelOptions = jw.DEFAULT_OPTIONS,
    *,
    max_slip: float = 0.6,
    n_slips: int = 13,
    n_theta: int = 16,
    rounds: int = 4,
    runner: Runner = direct_call,
) -> np.ndarray:
    """The steepest slope θ* [rad] each wheel (scalar or 1-D batch) climbs on ``rover``.

    θ* is the largest θ at which DP(s) ≥ M g sin θ / N for some of ``n_slips`` slips
    evenly spaced in [0, ``max_slip``] (``max_slip`` included) under W = M g cos θ / N,
    the model valid there. Found on ``n_theta`` slopes in [0, 89.9°], then ``rounds``
    times on ``n_theta`` slopes across the bracket of the first sign change (the
    bracket shrinks by n_theta + 1 a round: about 1e-4° with the defaults). NaN where
    the wheel does not reach DP ≥ 0 on flat ground; 89.9° when it climbs everything
    searched.
    """
    if not (0.0 < float(max_slip) <= 1.0):
        raise ValueError(f"max_slip = {max_slip!r} is outside the valid range (0, 1]")
    for name, v, lo in (("n_slips", n_slips, 2), ("n_theta", n_theta, 3), ("rounds", rounds, 0)):
        if not isinstance(v, int) or not lo <= v <= 256:
            raise ValueError(f"steepest_slope: {name} = {v!r} is outside the valid range [{lo}, 256]")
    jw.validate_inputs(soil, wheel, rover.load(0.0))
    batch, n = _batch(wheel)
    slips = np.linspace(0.0, float(max_slip), n_slips)
    weight = np.asarray(rover.mass * rover.gravity / rover.wheels, float)

    def margin(thetas):
        args = (soil, batch, weight, thetas, slips)
        return np.array(runner(_slope_margin, args, dict(options=options), repr(options)))

    theta = np.tile(np.linspace(0.0, MAX_SLOPE, n_theta), (n, 1))
    m = margin(theta)
    lo, hi, flat_ok = _first_crossing(theta, m)
    climbs_all = (m >= 0).all(axis=1)
    for _ in range(rounds):
        theta = np.concatenate(
            [
                lo[:, None],
                lo[:, None] + (hi - lo)[:, None] * np.linspace(0, 1, n_theta)[None, 1:-1],
                hi[:, None],
            ],
            axis=1,
        )
        m = margin(theta)
        m[:, 0] = np.maximum(m[:, 0], 0.0)  # the bracket's low end holds by construction
        lo, hi, _ = _first_crossing(theta, m)
    return np.where(~flat_ok, np.nan, np.where(climbs_all, MAX_SLOPE, lo))
