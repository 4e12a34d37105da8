"""``jaxwheel fit --model 3d``: the slip-angle model fitted by :func:`optimize.fit_3d`.

The wheel, data and ``--set``/``--guess-soil`` options are the 2-D path's; the start is
:data:`optimize.START_3D` unless ``--guess-soil`` names a library soil, the fitted fields
:data:`optimize.DEFAULT_PARAMS_3D` unless ``--params``, the options
:data:`optimize.RECOMMENDED_OPTIONS_3D` (with ``--torque`` and ``--braking-model``).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os

import numpy as np

import jaxwheel as jw
from jaxwheel import optimize as opt

from ._common import UsageError


def _case(args):
    """Data, wheel, starting soil, fitted names and options of a 3-D fit."""
    from .fit import _parse_set

    params = tuple(opt.DEFAULT_PARAMS_3D if args.params is None else args.params)
    for name in params:
        if name not in opt.BOUNDS_3D:
            raise UsageError(f"--params: unknown parameter {name!r}; valid: {' '.join(opt.BOUNDS_3D)}")
    if args.plot:
        raise UsageError("--plot is not available with --model 3d (docs/scripts/cmu_3d_validation.py plots)")
    if args.steps < 1:
        raise UsageError(f"--steps = {args.steps!r} must be at least 1")
    grousers = dict(grouser_height=args.grouser_height, grouser_count=args.grousers)
    if (args.grousers > 0) != (args.grouser_height > 0):
        raise UsageError(
            f"--grousers = {args.grousers} and --grouser-height = {args.grouser_height!r} m: "
            "give both (a count >= 1 and a height in (0, r)) or neither"
        )
    if args.rigid:
        wheel = jw.Wheel.rigid_wheel(D=args.D, b=args.b, **grousers)
    else:
        wheel = jw.Wheel(D=args.D, b=args.b, P_w=args.pressure, h=args.h, k_e=args.k_e, **grousers)
    data = opt.read_csv(args.data, load_N=args.load)
    soil = opt.start_soil_3d() if args.guess_soil is None else jw.soil_preset(args.guess_soil)
    changes = _parse_set(args.set, tuple(opt.BOUNDS_3D))
    if changes:
        soil = soil.replace(**changes)
    braking = "kinematic" if args.braking_model is None else args.braking_model
    options = dataclasses.replace(opt.RECOMMENDED_OPTIONS_3D, torque=args.torque, braking=braking)
    return data, wheel, soil, params, options


def _report(fit) -> str:
    units = fit.to_json()["units"]
    lines = [f"{'param':<7}{'value':>14}  unit"]
    for name, v in fit.params.items():
        lines.append(f"{name:<7}{v:14.6g}  {units[name]}")
        if name == "phi":
            lines.append(f"{'':<7}{math.degrees(v):14.6g}  deg")
    lines.append("RMS (model - measured) over the rows the model solves:")
    for q, v in fit.rms.items():
        scale, unit = (1e3, "mm") if q == "sinkage_m" else (1.0, "N·m" if q == "torque_Nm" else "N")
        lines.append(f"  {q:<11}{scale * v:10.4g} {unit}")
    lines.append(
        f"loss {fit.loss:.6g} after {fit.steps} steps; {fit.n_invalid} of {fit.n_rows} rows unsolved"
    )
    lines += [f"warning: {w}" for w in fit.warnings]
    return "\n".join(lines)


def run_3d(args) -> int:
    data, wheel, soil, params, options = _case(args)
    print(f"jaxwheel fit: {data.n_rows} rows from {args.data} (3-D model, {args.steps} steps)", flush=True)
    fit = opt.fit_3d(data, wheel, soil, params=params, options=options, steps=args.steps)
    print(_report(fit))
    if args.json:
        record = {**fit.to_json(), "data": os.fspath(args.data)}
        text = json.dumps(record, indent=2, allow_nan=False)
        with open(args.json, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
        print(f"wrote {args.json}")
    return 0 if np.isfinite(fit.loss) else 1
