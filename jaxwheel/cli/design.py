"""``jaxwheel design``: the joint search over P_w, D, b and h (:func:`optimize.optimal_design`).

The case comes from the shared options (:mod:`._case`, :mod:`._load`), the objective and
limits from :mod:`._search`; ``--vary FIELD=LO:HI`` names the box. Prints the optimum,
its objective, the active constraints and bounds, the operating slip, the objective at
the box's log-centre and the rover figures; ``--json`` writes ``jaxwheel-optimum/2``
(its ``wheel`` is the optimum's whole wheel record, readable by ``--wheel``); ``--plot``
draws the objective over the first two varied fields
(:func:`jaxwheel.apps.design_summary.plot_design`).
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
    wheel_record,
    wheels_from_args,
)
from ._common import UsageError
from ._load import add_load, load_from_args
from ._search import (
    OBJECTIVES_HELP,
    UNITS,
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

DESCRIPTION = f"""\\
Design a wheel: optimise any of P_w [Pa], D [m], b [m] and h [m] jointly within a box
(--vary FIELD=LO:HI ..., SI units), the other fields fixed by the wheel options, by
seeded random samples, then a projected optax loop on the logarithms with exact
implicit gradients and a quadratic penalty on the constraint margins.

{OBJECTIVES_HELP}

Prints the optimum, the objective there, the active constraints and bounds
(FIELD_min/FIELD_max), the operating slip, the objective at the box's log-centre, and
the rover figures (energy per metre, steepest slope). Exit status: 0 with an optimum, 1
when no sample of the box is admissible, 2 on bad input.

example:
  jaxwheel design --soil fit.json --rover-mass 20 --wheels 4 --gravity mars --slope 15 \\
      --vary P_w=1000:30000 D=0.1:0.3 --b 0.05 --json design.json --plot design.png"""

FIELDS = ("P_w", "D", "b", "h")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "design",
        help="optimise P_w, D, b and h jointly for a soil and a rover (gradient search)",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--vary",
        nargs="+",
        default=None,
        metavar="FIELD=LO:HI",
        help="the box: FIELD one of P_w D b h, 0 < LO < HI (SI; default P_w=1000:20000)",
    )
    add_wheel(p)
    add_soil(p)
    add_load(p)
    add_readings(p)
    add_objective(p)
    p.add_argument("--samples", type=int, default=64, metavar="N", help="random start samples (default: 64)")
    p.add_argument(
        "--starts", type=int, default=2, metavar="K", help="starts of the gradient loop (default: 2)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the samples (default: 0)")
    p.add_argument("--json", metavar="PATH", help="write the optimum (schema jaxwheel-optimum/2)")
    p.add_argument("--plot", metavar="PATH", help="the objective over the first two varied fields")
    p.add_argument(
        "--plot-points",
        type=int,
        default=24,
        metavar="N",
        help="grid points per axis of the plot (default: 24)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=run)


def parse_vary(items: list[str] | None) -> dict[str, tuple[float, float]]:
    """``FIELD=LO:HI`` items as the search box (UsageError on a bad one)."""
    box: dict[str, tuple[float, float]] = {}
    for item in items or ["P_w=1000:20000"]:
        name, sep, rng = item.partition("=")
        lo_s, sep2, hi_s = rng.partition(":")
        if not sep or not sep2 or name.strip() not in FIELDS:
            raise UsageError(f"--vary {item!r}: expected FIELD=LO:HI with FIELD one of {' '.join(FIELDS)}")
        try:
            lo, hi = float(lo_s), float(hi_s)
        except ValueError:
            raise UsageError(f"--vary {item!r}: LO and HI must be numbers") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise UsageError(f"--vary {item!r}: need finite 0 < LO < HI")
        if name.strip() in box:
            raise UsageError(f"--vary: {name.strip()} given twice")
        box[name.strip()] = (lo, hi)
    return box


def _case(args):
    box = parse_vary(args.vary)
    if args.plot and len(box) < 2:
        raise UsageError("--plot draws the first two varied fields: give --vary with at least two")
    if args.plot_points < 4:
        raise UsageError(f"--plot-points = {args.plot_points!r} must be at least 4")
    sc = soil_from_args(args)
    options = options_from_args(args, sc.file_options)
    lc = load_from_args(args)
    (wheel,) = wheels_from_args(args, need_pressure="P_w" not in box)
    if wheel.rigid and "P_w" in box:
        raise UsageError("--vary P_w: a rigid wheel (--rigid) has no pressure")
    if wheel.rigid and "h" in box:
        raise UsageError("--vary h: a rigid wheel (--rigid) has no deformable height")
    return box, sc, wheel, lc, options


def _centre(sc, wheel, lc, options, objective, box, limits, lanes, runner) -> dict:
    """The objective at the box's log-centre (√(LO·HI) per field)."""
    from jaxwheel import optimize as opt

    centre = {f: math.sqrt(lo * hi) for f, (lo, hi) in box.items()}
    g = opt.objective_grid(
        sc.soil,
        wheel,
        lc.load,
        objective,
        {f: [v] for f, v in centre.items()},
        options=options,
        lanes=lanes,
        runner=runner,
        **limits,
    )
    value = float(g[objective.quantity][0])
    violated = [c for c in opt.CONSTRAINTS if not bool(g[c][0])]
    return {
        "design": centre,
        objective.quantity: value if math.isfinite(value) else None,
        "admissible": bool(g["admissible"][0]),
        "violated": violated,
    }


def run(args) -> int:
    from jaxwheel import optimize as opt

    from ._runtime.program_store import cached_call

    box, sc, wheel, lc, options = _case(args)
    objective = objective_from_args(args, lc)
    limits = limits_from_args(args)
    progress = ProgressLine("design", not args.quiet)
    t0 = time.perf_counter()
    try:
        res = opt.optimal_design(
            sc.soil,
            wheel,
            lc.load,
            objective,
            box,
            options=options,
            n_samples=args.samples,
            n_starts=args.starts,
            seed=args.seed,
            callback=progress,
            runner=cached_call,
            **limits,
        )
    finally:
        progress.close()
    centre = _centre(sc, wheel, lc, options, objective, box, limits, args.starts, cached_call)
    elapsed = time.perf_counter() - t0
    best = optimum_wheel(wheel, res)
    max_slip = 0.6 if args.max_slip is None else args.max_slip
    rover = rover_at(sc, best, lc, options, max_slip, cached_call) if res.valid else None
    _print(res, sc, lc, best, centre, rover, elapsed)
    if args.json:
        write_record(
            args.json,
            res,
            best,
            case_record(sc, lc, options),
            {"centre": centre, "rover": rover, "seconds": elapsed},
        )
    if args.plot:
        from jaxwheel.apps.design_summary import plot_design

        fields = list(box)[:2]
        axes = {f: np.geomspace(*box[f], args.plot_points) for f in fields}
        mesh = np.meshgrid(axes[fields[0]], axes[fields[1]], indexing="ij")
        grid = opt.objective_grid(
            sc.soil,
            wheel,
            lc.load,
            objective,
            {f: m.ravel() for f, m in zip(fields, mesh, strict=True)},
            options=options,
            lanes=args.starts,
            runner=cached_call,
            **limits,
        )
        fixed = ", ".join(
            f"{k} = {v:g}"
            for k, v in wheel_record(wheel).items()
            if k not in box and k != "rigid" and not (wheel.rigid and k in ("P_w", "h", "k_e"))
        )
        plot_design(
            args.plot, grid, fields, (args.plot_points, args.plot_points), res, f"{fixed}; {lc.describe()}"
        )
        print(f"wrote {args.plot}")
    return 0 if res.valid else 1


def _print(res, sc, lc, wheel, centre, rover, elapsed) -> None:
    soil = sc.record.get("name") or sc.record.get("file")
    print(f"case: soil {soil}; {lc.describe()}; readings {readings_text(res.torque, res.braking)}")
    box = ", ".join(f"{f} in [{lo:g}, {hi:g}] {UNITS[f]}" for f, (lo, hi) in res.bounds.items())
    print(f"objective: {res.objective_description}; {box}")
    rows = [("valid", "yes" if res.valid else "NO")]
    if res.valid:
        rows += [(f"{f}*", f"{v:.6g} {UNITS[f]}") for f, v in res.design.items()]
        rows.append(("wheel", describe_wheel(wheel)))
    rows.append((res.quantity, quantity_text(res)))
    if res.quantity != "eta":
        rows.append(("eta", "-" if res.eta is None else f"{res.eta:.6f}"))
    rows += [
        (
            "operating slip",
            "-"
            if res.operating_slip is None or res.objective_name == "mean_eta_over_band"
            else f"{res.operating_slip:.4f}",
        ),
        ("active", ", ".join(res.active_constraints) or ("none" if res.valid else "-")),
    ]
    if res.gradient:
        rows.append(
            ("gradient", ", ".join(f"d {res.quantity} / d {f} {g:.3e}" for f, g in res.gradient.items()))
        )
    at = ", ".join(f"{f} = {v:.6g}" for f, v in centre["design"].items())
    cv = centre[res.quantity]
    state = (
        "admissible"
        if centre["admissible"]
        else "not admissible: " + ", ".join(centre["violated"] or ["objective undefined"])
    )
    rows.append(("box log-centre", f"{at}: {res.quantity} {quantity_text(res, cv)} ({state})"))
    if rover is not None:
        rows += [(f"rover: {k}", v) for k, v in rover_lines(rover)]
    rows += [
        ("iterations", str(res.iterations)),
        ("model evaluations", str(res.evaluations)),
        ("time", f"{elapsed:.1f} s (with compilation)"),
    ]
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k.ljust(width)}  {v}")
    print(res.message)
