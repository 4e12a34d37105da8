"""``jaxwheel predict``: a fitted model on data rows (:func:`optimize.predict`).

Reads the model from a ``jaxwheel-fit/1`` record (:func:`optimize.read_fit`: soil,
wheel, model options; 2-D or 3-D) and the rows from a CSV (:func:`optimize.read_csv`),
prints the RMS per measured quantity and writes ``jaxwheel-predict/1`` with ``--json``.
Every input is read and checked before anything is written.
"""

from __future__ import annotations

import argparse
import json
import os

from jaxwheel import optimize as opt

from ._common import UsageError

DESCRIPTION = """\
Evaluate a fitted model on data rows: for each row (slip, slip_angle_deg [deg], load_N
[N]) the model's drawbar pull drawbar_N [N], lateral force lateral_N [N], sinkage
sinkage_m [m] and torque torque_Nm [N·m], whether the model solves the row (valid, and
its reasons when not), and the RMS of model - measured per measured quantity (SI).

JSON (--json, schema jaxwheel-predict/1): {"rows": [...one object per data row, in
order...], "rms": {...}, "n_used": {...}, "n_rows", "n_invalid", "fit", "data"}.

example:
  jaxwheel fit data/cmu_smooth_wheel_3d.csv --model 3d --D 0.116 --b 0.05 --rigid --json fit.json
  jaxwheel predict data/cmu_grouser_wheel_3d.csv --fit fit.json --json predict.json
  jaxwheel predict data/cmu_smooth_wheel_3d.csv --soil-density 1330 --friction-angle 29 \
      --D 0.116 --b 0.05     (RFT with its published coefficients: no fit, no test data)"""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "predict",
        help="evaluate a fitted model (jaxwheel fit --json) on data rows (CSV)",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("data", metavar="DATA.csv", help="rows to predict (format: jaxwheel fit --help)")
    p.add_argument("--fit", metavar="FIT.json", help="a jaxwheel-fit/1 record")
    p.add_argument(
        "--soil-density",
        type=float,
        metavar="KG_M3",
        help="instead of --fit: the RFT model with its published coefficients on a soil of this bulk "
        "density [kg/m^3] (needs --friction-angle, --D, --b; a rigid wheel)",
    )
    p.add_argument("--friction-angle", type=float, metavar="DEG", help="internal friction angle [deg] (RFT)")
    p.add_argument(
        "--surface-friction",
        type=float,
        metavar="MU",
        help="wheel-soil friction coefficient mu_surf [-] (RFT; default tan(2/3 friction angle))",
    )
    p.add_argument("--D", type=float, help="wheel diameter [m] (with --soil-density)")
    p.add_argument("--b", type=float, help="wheel width [m] (with --soil-density)")
    p.add_argument("--gravity", type=float, default=9.81, help="gravity [m/s^2] (RFT; default 9.81)")
    p.add_argument("--load", type=float, metavar="N", help="load W [N] for rows without load_N")
    p.add_argument("--json", metavar="PATH", help="write the prediction (schema jaxwheel-predict/1)")
    p.set_defaults(func=run)


def _unfitted_rft(args):
    """The RFT model from density and friction angle alone (no fit)."""
    import jaxwheel as jw

    missing = [f"--{k.replace('_', '-')}" for k in ("friction_angle", "D", "b") if getattr(args, k) is None]
    if missing:
        raise UsageError(f"--soil-density needs {' '.join(missing)}")
    if not 0.0 < args.friction_angle < 90.0:
        raise UsageError(f"--friction-angle = {args.friction_angle!r} deg is outside the valid range (0, 90)")
    if not args.soil_density > 0.0:
        raise UsageError(f"--soil-density = {args.soil_density!r} kg/m^3 must be > 0")
    soil = opt.rft_soil(args.soil_density, args.friction_angle, args.surface_friction, args.gravity)
    wheel = jw.Wheel.rigid_wheel(args.D, args.b)
    return opt.FittedModel(soil, wheel, opt.RECOMMENDED_OPTIONS_RFT, "3d", {})


def run(args) -> int:
    if (args.fit is None) == (args.soil_density is None):
        raise UsageError("give --fit FIT.json, or --soil-density with --friction-angle (RFT, no fit)")
    model = opt.read_fit(args.fit) if args.fit else _unfitted_rft(args)
    data = opt.read_csv(args.data, load_N=args.load)
    angled = data.slip_angle is not None and bool((data.slip_angle != 0).any())
    if (
        model.options.lateral == "none"
        and model.options.stress != "rft"
        and (angled or "lateral_N" in data.quantities)
    ):
        raise UsageError(
            f"{args.data} has slip angles or lateral_N, but {args.fit} is a fit of the 2-D model "
            "(fit with --model 3d)"
        )
    pred = opt.predict(model.soil, model.wheel, data, model.options)
    source = os.fspath(args.fit) if args.fit else "rft(density, friction angle)"
    record = {**pred.to_json(), "fit": source, "data": os.fspath(args.data)}
    text = json.dumps(record, indent=2, allow_nan=False)
    print(f"jaxwheel predict: {data.n_rows} rows from {args.data}, {model.model.upper()} model of {source}")
    for q, v in pred.rms.items():
        print(f"  rms {q:<11}{v:12.6g}  ({pred.n_used[q]} rows)")
    print(f"  {record['n_invalid']} of {data.n_rows} rows the model cannot solve")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
        print(f"wrote {args.json}")
    return 0
