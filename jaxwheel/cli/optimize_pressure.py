"""``jaxwheel optimize-pressure``: the wheel pressure that maximises tractive efficiency
(or minimises the energy per metre).

Builds the case from the shared case options (:mod:`._case`, :mod:`._load`), runs
:func:`optimize.optimal_pressure` with a progress line on stderr, prints a final table,
and optionally writes the ``jaxwheel-optimum/2`` JSON (:mod:`._search`) and a plot of
the objective over P_w across the bounds
(:func:`jaxwheel.apps.pressure_summary.plot_objective`).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from ._case import (
    add_readings,
    add_soil,
    add_wheel,
    describe_wheel,
    options_from_args,
    readings_text,
    soil_from_args,
    wheels_from_args,
)
from ._common import UsageError
from ._load import add_load, load_from_args
from ._search import (
    OBJECTIVES_HELP,
    ProgressLine,
    add_objective,
    case_record,
    limits_from_args,
    objective_from_args,
    optimum_wheel,
    quantity_text,
    rover_at,
    rover_lines,
    write_record,
)

DESCRIPTION = f"""\
Find the wheel pressure P_w [Pa] in --bounds that maximises the tractive efficiency eta
(eq 18), or minimises the energy per metre, of a wheel (the seed paper's D = 0.20 m,
b = 0.10 m, h = 0.05 m, k_e = 7 unless the wheel options say otherwise) on a soil
(Table 2's by default) under a load or a rover, by a coarse scan, bisection to the
constraint boundaries and a projected gradient loop (optax) on log P_w with exact
implicit gradients.

{OBJECTIVES_HELP}

Exit status: 0 with an optimum, 1 when no design in the bounds is admissible, 2 on bad
input."""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "optimize-pressure",
        help="find the wheel pressure P_w of best tractive efficiency or least energy (gradient search)",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--preset",
        choices=("paper",),
        default="paper",
        help="the seed paper's wheel, soil and 5 kg load where no option says otherwise",
    )
    add_wheel(p, pressure=False)
    add_soil(p)
    add_load(p)
    add_readings(p)
    add_objective(p)
    p.add_argument(
        "--bounds",
        type=float,
        nargs=2,
        default=(1000.0, 20000.0),
        metavar=("PMIN", "PMAX"),
        help="wheel pressure bounds [Pa] (default: 1000 20000)",
    )
    p.add_argument("--scan", type=int, default=32, metavar="N", help="coarse scan points (default: 32)")
    p.add_argument(
        "--starts", type=int, default=2, metavar="K", help="starts of the gradient loop (default: 2)"
    )
    p.add_argument(
        "--json", metavar="PATH", default=None, help="write the result (schema jaxwheel-optimum/2)"
    )
    p.add_argument(
        "--plot", metavar="PATH", default=None, help="plot the objective over P_w (PNG/PDF/SVG by suffix)"
    )
    p.add_argument(
        "--plot-points",
        type=int,
        default=240,
        metavar="N",
        help="pressures on the plot's curve (default: 240)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=run)


def _case(args):
    """Soil, wheel, load and options of the arguments (checked before anything runs)."""
    if args.plot_points < 8:
        raise UsageError(f"--plot-points = {args.plot_points!r} must be at least 8")
    if args.rigid:
        raise UsageError("--rigid: a rigid wheel has no pressure P_w to optimise")
    sc = soil_from_args(args)
    options = options_from_args(args, sc.file_options)
    lc = load_from_args(args)
    (wheel,) = wheels_from_args(args, need_pressure=False)  # P_w is the search variable
    return sc, wheel, lc, options


def run(args) -> int:
    from jaxwheel import optimize as opt

    from ._runtime.program_store import cached_call

    sc, wheel, lc, options = _case(args)
    objective = objective_from_args(args, lc)
    limits = limits_from_args(args)
    progress = ProgressLine("optimize-pressure", not args.quiet)
    t0 = time.perf_counter()
    try:
        res = opt.optimal_pressure(
            sc.soil,
            wheel,
            lc.load,
            objective,
            tuple(args.bounds),
            options=options,
            n_scan=args.scan,
            n_starts=args.starts,
            callback=progress,
            runner=cached_call,
            **limits,
        )
    finally:
        progress.close()
    elapsed = time.perf_counter() - t0
    best = optimum_wheel(wheel, res)
    max_slip = 0.6 if args.max_slip is None else args.max_slip
    # The rover figures (operating slip, energy per metre, steepest slope) where a rover
    # is described: they are a second stored program (about 1 s of a warm run, 17 s of
    # a cold one) for a question the pressure search does not ask
    # (``--rover-mass W/g --wheels 1`` gives them for a single wheel's load).
    rover = rover_at(sc, best, lc, options, max_slip, cached_call) if res.valid and lc.is_rover else None
    case = case_record(sc, lc, options)
    _print_table(res, sc, lc, best, rover, elapsed, grid_cost=400 * objective.cost)
    if args.json:
        write_record(args.json, res, best, case, {"rover": rover, "seconds": elapsed})
    if args.plot:
        from jaxwheel.apps.pressure_summary import plot_objective

        pressures = np.geomspace(args.bounds[0], args.bounds[1], args.plot_points)
        curve = opt.objective_curve(
            sc.soil,
            wheel,
            lc.load,
            objective,
            pressures,
            options=options,
            lanes=args.starts,
            runner=cached_call,
            **limits,
        )
        plot_objective(args.plot, curve, res, {"W_N": lc.W, "wheel": describe_wheel(wheel)})
        print(f"wrote {args.plot}")
    return 0 if res.valid else 1


def _fmt(x, spec=".6g", unit=""):
    return "-" if x is None else f"{x:{spec}}{unit}"


def _print_table(res, sc, lc, wheel, rover, elapsed, grid_cost) -> None:
    soil = sc.record.get("name") or sc.record.get("file")
    readings = readings_text(res.torque, res.braking)
    print(f"case: wheel {describe_wheel(wheel)}; soil {soil}; {lc.describe()}; readings {readings}")
    lo, hi = res.bounds["P_w"]
    print(f"objective: {res.objective_description}; P_w in [{lo:g}, {hi:g}] Pa")
    grad = None if res.gradient is None else res.gradient["P_w"]
    unit = " J/m/Pa" if res.quantity == "energy_J_per_m" else " 1/Pa"
    rows = [
        ("valid", "yes" if res.valid else "NO"),
        ("P_w*", _fmt(res.P_w_opt, ".6g", " Pa")),
        (res.quantity, quantity_text(res)),
    ]
    if res.quantity != "eta":
        rows.append(("eta", _fmt(res.eta, ".6f")))
    rows += [
        (f"d {res.quantity} / d P_w", _fmt(grad, ".3e", unit)),
        ("operating slip", _fmt(res.operating_slip, ".4f")),
        ("active constraints", ", ".join(res.active_constraints) or ("none" if res.valid else "-")),
        ("iterations", str(res.iterations)),
        ("model evaluations", f"{res.evaluations} (a 400-point grid: {grid_cost})"),
        ("time", f"{elapsed:.1f} s (with compilation)"),
    ]
    if res.static is not None:
        rows += [
            (
                "static deflection",
                f"delta_t = {res.static['delta_t'] * 1e3:.2f} mm (h = {float(wheel.h) * 1e3:g} mm)",
            ),
            (
                "deflection angle",
                f"theta_t = {math.degrees(res.static['theta_t']):.2f} deg"
                + (" (rigid)" if res.static["rigid"] else ""),
            ),
        ]
    if res.margins:
        rows.append(("margins", ", ".join(f"{k} {v:.3g}" for k, v in res.margins.items())))
    if rover is not None:
        rows += [(f"rover: {k}", v) for k, v in rover_lines(rover)]
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k.ljust(width)}  {v}")
    if res.valid and len(res.starts) and res.history:
        # Each start's end point, so that a reader sees the multi-start outcome.
        ends = res.history["x"][-1, :, 0]
        vals = res.history[res.quantity][-1]
        for k, (s, e, v) in enumerate(zip(res.starts[:, 0], ends, vals, strict=True)):
            print(
                f"  start {k + 1}: P_w {s:.6g} -> {e:.6g} Pa, {res.quantity} {quantity_text(res, v)}"
                if np.isfinite(v)
                else f"  start {k + 1}: P_w {s:.6g} -> {e:.6g} Pa, no value"
            )
    print(res.message)
    note = _power_balance_note(res)
    if note:
        print(note)


def _power_balance_note(res) -> str:
    """What an optimum on the power-balance constraint means, said where it is printed."""
    if "eta_exceeds_one" not in res.active_constraints:
        return ""
    text = (
        "note: the optimum sits on the eta_exceeds_one constraint: eta = 1 is the largest efficiency "
        "the model may report (eta > 1 would create energy), not a 100 % efficient wheel."
    )
    if res.torque == "paper":
        text += (
            " With torque 'paper' (eq 19 as printed: flat-section shear on the lever r - delta_t) "
            "eta rises past 1 as the wheel deflects; rerun with `--torque tread` (lever r, "
            "eta <= 1 by construction) for the physically consistent optimum (docs/model.md)."
        )
    return text
