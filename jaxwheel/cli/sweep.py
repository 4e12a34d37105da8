"""``jaxwheel sweep``: drawbar pull, torque, η, sinkage and validity over slip, any wheels.

The wheels are the Cartesian product of the wheel options' values (:mod:`._case`), on
one soil under one load or rover (:mod:`._load`); the numbers are
:func:`jaxwheel.sweep`'s, run as one compiled program per wheel kind through the CLI's
program store. Per wheel it also prints the rover-level figures of
:mod:`optimize._rover` (operating slip, energy per metre, steepest slope); then the
sweep's points are evaluated in the rover figures' program, with its one traced copy of
the model (``optimize.rover_figures(..., slips=...)``).
Outputs: a table, ``--csv``, ``--json`` (schema ``jaxwheel-sweep/2``) and ``--plot``
(:func:`jaxwheel.apps.sweep_summary.plot_sweep`).
"""

from __future__ import annotations

import argparse
import math

import jax
import numpy as np

import jaxwheel as jw

from ._case import add_readings, add_soil, add_wheel, options_from_args, soil_from_args, wheels_from_args
from ._common import UsageError
from ._load import add_load, load_from_args
from ._sweep_output import QUANTITIES, print_table, sweep_record, write_csv, write_json

DESCRIPTION = """\
Evaluate wheels over slip: drawbar pull drawbar_N [N], torque torque_Nm [N m],
tractive efficiency eta [-], dynamic sinkage sinkage_m [m] and whether each point is
valid (with the reasons when not). Each wheel flag may take several values: the wheels
are every combination (at most 10000). With a 3-D soil (a `jaxwheel fit --model 3d`
record as --soil) --slip-angles DEG ... adds lateral_N [N] over slip angles.

Per wheel: the operating slip where DP = DP_req (0 N for one wheel's load; M g sin(theta)/N
for a rover), the energy per metre N T / (r (1 - s)) [J/m] there, and the steepest slope
climbed at slip <= --max-slip (default 0.6).

JSON (--json, schema jaxwheel-sweep/2): {"case": {soil, load, readings,
model_options}, "slip": [...], "slip_angle_deg": [...] (3-D), "results": [{"wheel":
record, "drawbar_N", "torque_Nm", "eta", "sinkage_m", "valid", "reasons" (indexed [slip],
or [slip_angle][slip]), "rover": {...}}]}.

example:
  jaxwheel sweep --D 0.2 --b 0.1 --pressure 3000 5000 10000 --slips 0 0.1 0.2 0.4
  jaxwheel sweep --wheel design.json --soil fit.json --rover-mass 20 --wheels 4 \\
      --gravity mars --slope 15 --json sweep.json --plot sweep.png"""

#: Wheels one sweep may hold (the Cartesian product of the wheel options).
MAX_WHEELS = 10_000


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="drawbar pull, torque, eta, sinkage and validity over slip for wheels of your own",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_wheel(p, multi=True)
    add_soil(p)
    add_load(p)
    add_readings(p)
    p.add_argument(
        "--slips",
        type=float,
        nargs="+",
        default=None,
        metavar="S",
        help="slip ratios in [-1, 1] (default: 0, 0.05, ..., 1)",
    )
    p.add_argument(
        "--slip-angles",
        type=float,
        nargs="+",
        default=None,
        metavar="DEG",
        help="slip angles [deg] in [-90, 90] (a 3-D soil: --soil FIT.json of --model 3d)",
    )
    p.add_argument(
        "--max-slip",
        type=float,
        default=0.6,
        metavar="S",
        help="the largest slip of the steepest-slope figure (default: 0.6)",
    )
    p.add_argument(
        "--no-rover-figures",
        action="store_true",
        help="skip the operating slip, energy and steepest slope (large sweeps)",
    )
    p.add_argument("--csv", metavar="PATH", help="write one row per wheel, slip angle and slip")
    p.add_argument("--json", metavar="PATH", help="write the sweep (schema jaxwheel-sweep/2)")
    p.add_argument("--plot", metavar="PATH", help="curves over slip, invalid points marked (PNG/PDF/SVG)")
    p.set_defaults(func=run)


@jw.jit(static_argnames=("options",), profile="latency")
def _sweep_program(soil, wheels, load, slips, betas, *, options):
    """:func:`jaxwheel.sweep` of the wheels over (slip angle, slip) pairs, as one program
    (the inputs were checked eagerly; traced, the library computes the same numbers)."""
    return jw.sweep(soil, wheels, load, slips, options, slip_angle=betas)


def _stack(wheels: list[jw.Wheel]) -> jw.Wheel:
    """One Wheel whose float fields carry the batch axis (the wheels share their kind)."""
    return jax.tree_util.tree_map(lambda *xs: np.asarray(xs, float), *wheels)


def _grid(args, options):
    """(slips, slip angles [rad] or None), checked."""
    slips = np.round(np.linspace(0.0, 1.0, 21), 12) if args.slips is None else np.asarray(args.slips, float)
    if not np.all(np.isfinite(slips)) or np.any(np.abs(slips) > 1.0):
        raise UsageError(f"--slips {' '.join(f'{s:g}' for s in slips)}: every slip must lie in [-1, 1]")
    if args.slip_angles is None:
        return slips, None
    betas = np.asarray(args.slip_angles, float)
    if not np.all(np.isfinite(betas)) or np.any(np.abs(betas) > 90.0):
        raise UsageError("--slip-angles: every slip angle must lie in [-90, 90] deg")
    if options.lateral == "none" and np.any(betas != 0):
        raise UsageError("--slip-angles needs a 3-D soil: --soil FIT.json of `jaxwheel fit --model 3d`")
    return slips, np.radians(betas)


def _kinds(wheels: list[jw.Wheel]) -> list[list[int]]:
    """The wheels' indices grouped by kind (rigid, grousers): one program each."""
    kinds: dict[tuple, list[int]] = {}
    for i, w in enumerate(wheels):
        kinds.setdefault((w.rigid, w.grouser_count), []).append(i)
    return list(kinds.values())


def evaluate(soil, wheels, lc, slips, betas, options, runner, max_slip=None) -> tuple[dict, list | None]:
    """Every quantity of :data:`QUANTITIES` with the flags, shape (wheels, [angles,] slips),
    and, with ``max_slip``, each wheel's rover figures (:func:`rover_entry`).

    With the rover figures the sweep's points are evaluated by the rover figures' own
    program (``optimize.rover_figures(..., slips=...)``, one traced copy of the model
    for both); without them by :func:`_sweep_program`."""
    from jaxwheel import optimize as opt

    n_a = 1 if betas is None else len(betas)
    flat_s = np.tile(slips, n_a)
    flat_b = np.zeros_like(flat_s) if betas is None else np.repeat(betas, len(slips))
    parts, rover = {}, [dict() for _ in wheels]
    for idx in _kinds(wheels):
        batch = _stack([wheels[i] for i in idx])
        jw.validate_inputs(soil, batch, lc.load, flat_s)
        if max_slip is None:
            args = (soil, batch, lc.load, flat_s, flat_b)
            out = runner(_sweep_program, args, dict(options=options), repr(options))
        else:
            case = (soil, batch, lc.load, lc.drawbar_required, lc.rover, options)
            op = opt.rover_figures(*case, max_slip=max_slip, slips=flat_s, slip_angle=flat_b, runner=runner)
            out = op["sweep"]
            for j, i in enumerate(idx):
                rover[i] = rover_entry(op, j, lc.drawbar_required, max_slip)
        parts.update(
            {i: jax.tree_util.tree_map(lambda x, j=j: np.asarray(x)[j], out) for j, i in enumerate(idx)}
        )
    shape = (len(slips),) if betas is None else (n_a, len(slips))

    def stacked(get):
        return np.stack([np.asarray(get(parts[i])).reshape(shape) for i in range(len(wheels))])

    res = {name: stacked(lambda p, a=attr: getattr(p, a)) for name, attr in QUANTITIES.items()}
    res["valid"] = stacked(lambda p: p.valid)
    res["flags"] = {
        f: stacked(lambda p, f=f: getattr(p.validity, f)) for f in jw.Validity.__dataclass_fields__
    }
    return res, (None if max_slip is None else rover)


def rover_entry(op: dict, j: int, drawbar_required: float, max_slip: float) -> dict:
    """Wheel j's rover figures from ``optimize.rover_figures``' output: operating slip,
    torque, η, sinkage and energy at DP_req, steepest slope."""
    theta = op["steepest_slope"][j]
    return {
        "drawbar_required_N": drawbar_required,
        "operating_slip": _num(op["slip"][j]),
        "torque_Nm": _num(op["torque_Nm"][j]),
        "eta": _num(op["eta"][j]),
        "sinkage_m": _num(op["sinkage_m"][j]),
        "energy_J_per_m": _num(op["energy_J_per_m"][j]),
        "reachable": bool(op["reachable"][j]),
        "max_slip": max_slip,
        "steepest_slope_deg": _num(math.degrees(theta) if np.isfinite(theta) else math.nan),
    }


def _num(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def run(args) -> int:
    from ._runtime.program_store import cached_call

    sc = soil_from_args(args)
    options = options_from_args(args, sc.file_options)
    lc = load_from_args(args)
    wheels = wheels_from_args(args, limit=MAX_WHEELS)
    slips, betas = _grid(args, options)
    if not 0.0 < args.max_slip <= 1.0:
        raise UsageError(f"--max-slip = {args.max_slip!r} is outside the valid range (0, 1]")
    max_slip = None if args.no_rover_figures else args.max_slip
    res, rover = evaluate(sc.soil, wheels, lc, slips, betas, options, cached_call, max_slip)
    record = sweep_record(sc, lc, options, wheels, slips, betas, res, rover)
    print_table(record)
    if args.csv:
        write_csv(args.csv, record)
    if args.json:
        write_json(args.json, record)
    if args.plot:
        from jaxwheel.apps.sweep_summary import plot_sweep

        plot_sweep(args.plot, record)
        print(f"wrote {args.plot}")
    return 0
