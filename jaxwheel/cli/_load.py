"""The load options every wheel-evaluating sub-command shares: a wheel's load, or a rover.

- ``--mass KG`` (per wheel) or ``--load N``, under ``--gravity`` (a body or m/s²);
- or a rover: ``--rover-mass KG --wheels N --slope DEG``, which puts on each wheel
  W = M·g·cos θ / N and asks of it the drawbar pull DP = M·g·sin θ / N
  (:class:`optimize.Rover`). The rover options exclude ``--mass`` and ``--load``.

A single wheel's load counts as a rover of one wheel on flat ground (M = W/g), so the
rover-level figures (operating slip, energy per metre, steepest slope) exist for every
case.
"""

from __future__ import annotations

import dataclasses
import math

import jaxwheel as jw

from ._common import UsageError, add_gravity


def add_load(parser, *, default_mass: float = 5.0) -> None:
    """The load options; ``default_mass`` [kg per wheel] applies when none is given."""
    g = parser.add_argument_group("load (one wheel, or a rover)")
    add_gravity(g, "W = mass x g")
    g.add_argument(
        "--mass",
        type=float,
        default=None,
        metavar="KG",
        help=f"mass per wheel [kg] (default: {default_mass:g})",
    )
    g.add_argument("--load", type=float, default=None, metavar="N", help="load per wheel W [N]")
    g.add_argument("--rover-mass", type=float, default=None, metavar="KG", help="rover mass M [kg]")
    g.add_argument("--wheels", type=int, default=None, metavar="N", help="the rover's driven wheels N")
    g.add_argument(
        "--slope",
        type=float,
        default=None,
        metavar="DEG",
        help="slope θ [deg], 0 <= θ < 90: W = M g cos θ / N, DP = M g sin θ / N (default 0)",
    )
    parser.set_defaults(default_mass=default_mass)


@dataclasses.dataclass(frozen=True)
class LoadCase:
    """The per-wheel load, the required drawbar pull and the rover they come from."""

    load: jw.Load
    W: float
    drawbar_required: float
    rover: object  # optimize.Rover
    slope: float  # rad
    is_rover: bool
    record: dict

    def describe(self) -> str:
        """The load in one line."""
        r = self.rover
        if self.is_rover:
            return (
                f"rover {r.mass:g} kg on {r.wheels} wheels, slope {math.degrees(self.slope):g} deg, "
                f"g = {r.gravity:g} m/s^2: W = {self.W:.6g} N and DP_req = "
                f"{self.drawbar_required:.6g} N per wheel"
            )
        return f"W = {self.W:.6g} N ({r.mass:g} kg x {r.gravity:g} m/s^2)"


def _positive(flag: str, v: float | None, unit: str) -> None:
    if v is not None and not (math.isfinite(v) and v > 0):
        raise UsageError(f"{flag} = {v!r} {unit} must be a positive finite number")


def load_from_args(args) -> LoadCase:
    """The load case of the options (UsageError on a bad or contradictory one)."""
    from jaxwheel import optimize as opt

    g = jw.gravity_value(args.gravity)
    rover_given = [
        f
        for f, v in (("--rover-mass", args.rover_mass), ("--wheels", args.wheels), ("--slope", args.slope))
        if v is not None
    ]
    for flag, v, unit in (
        ("--mass", args.mass, "kg"),
        ("--load", args.load, "N"),
        ("--rover-mass", args.rover_mass, "kg"),
    ):
        _positive(flag, v, unit)
    if args.mass is not None and args.load is not None:
        raise UsageError("give --mass or --load, not both")
    if rover_given:
        wheel_opts = [f for f, v in (("--mass", args.mass), ("--load", args.load)) if v is not None]
        if wheel_opts:
            raise UsageError(f"{' and '.join(rover_given)} (a rover) exclude {' and '.join(wheel_opts)}")
        if args.rover_mass is None or args.wheels is None:
            raise UsageError("a rover needs --rover-mass KG and --wheels N (and optionally --slope DEG)")
        if args.wheels < 1:
            raise UsageError(f"--wheels = {args.wheels!r} must be at least 1")
        slope = 0.0 if args.slope is None else args.slope
        if not (math.isfinite(slope) and 0.0 <= slope < 90.0):
            raise UsageError(f"--slope = {slope!r} deg is outside the valid range [0, 90)")
        rover = opt.Rover(mass=float(args.rover_mass), wheels=int(args.wheels), gravity=g)
        theta = math.radians(slope)
        W, dp = rover.wheel_load(theta), rover.drawbar_required(theta)
        record = {
            "rover_mass_kg": rover.mass,
            "wheels": rover.wheels,
            "slope_deg": slope,
            "gravity_m_s2": g,
            "W_N": W,
            "drawbar_required_N": dp,
        }
        return LoadCase(jw.Load(W=W), W, dp, rover, theta, True, record)
    if args.load is not None:
        W, mass = float(args.load), float(args.load) / g
    else:
        mass = args.default_mass if args.mass is None else float(args.mass)
        W = mass * g
    rover = opt.Rover(mass=mass, wheels=1, gravity=g)
    record = {"mass_kg": mass, "gravity_m_s2": g, "W_N": W, "drawbar_required_N": 0.0}
    return LoadCase(jw.Load(W=W), W, 0.0, rover, 0.0, False, record)
