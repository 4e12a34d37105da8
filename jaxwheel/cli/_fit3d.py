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
import warnings

import numpy as np

import jaxwheel as jw
from jaxwheel import optimize as opt

from ._common import UsageError


def _case(args, wheel, options):
    """Data, wheel, starting soil, fitted names and options of a 3-D fit (``wheel`` and
    ``options`` from the shared case options)."""
    from ._case import parse_set

    rft = args.stress == "rft"
    if args.ploughing != "none" and not rft:
        raise UsageError(f"--ploughing {args.ploughing} needs --stress rft")
    if rft and not wheel.rigid:
        raise UsageError("--stress rft models a rigid wheel only: give --rigid, not --pressure")
    if rft and wheel.grouser_count:
        raise UsageError("--stress rft models the smooth rim only: --grousers does not apply")
    default = opt.DEFAULT_PARAMS_RFT if rft else opt.DEFAULT_PARAMS_3D
    params = tuple(default if args.params is None else args.params)
    for name in params:
        if name not in opt.BOUNDS_3D:
            raise UsageError(f"--params: unknown parameter {name!r}; valid: {' '.join(opt.BOUNDS_3D)}")
    if args.plot:
        raise UsageError("--plot is not available with --model 3d (docs/scripts/cmu_3d_validation.py plots)")
    if args.steps < 1:
        raise UsageError(f"--steps = {args.steps!r} must be at least 1")
    if (wheel.grouser_count > 0) != (float(wheel.grouser_height) > 0):
        raise UsageError(
            f"--grousers = {wheel.grouser_count} and --grouser-height = {float(wheel.grouser_height)!r} m: "
            "give both (a count >= 1 and a height in (0, r)) or neither"
        )
    data = opt.read_csv(args.data, load_N=args.load)
    soil = opt.start_soil_3d() if args.guess_soil is None else jw.soil_preset(args.guess_soil)
    if rft and args.guess_soil is None:
        soil = opt.rft_soil(1.33e3, 29.0)
    changes = parse_set(args.set, tuple(opt.BOUNDS_3D))
    if changes:
        soil = soil.replace(**changes)
    if rft:
        if args.readings is not None or args.braking_model is not None or args.torque is not None:
            print("note: --readings, --torque, --braking-model: Wong-Reece readings; RFT does not use them")
        options = dataclasses.replace(opt.RECOMMENDED_OPTIONS_RFT, ploughing=args.ploughing)
    return data, wheel, soil, params, options


def _unit(q: str) -> tuple[float, str]:
    return (1e3, "mm") if q == "sinkage_m" else (1.0, "N·m" if q == "torque_Nm" else "N")


def _table(fit) -> list[str]:
    """Values ± standard errors (phi also in degrees), as the 2-D fit's table."""
    units = fit.to_json()["units"]
    lines = [f"{'param':<7}{'value':>14} {'stderr':>12} {'rel':>10}  unit"]
    for name, v in fit.params.items():
        se = fit.stderr[name]
        rel = se / abs(v) if v != 0 else math.inf
        rel_s = f"{100 * rel:9.3g}%" if math.isfinite(rel) else f"{'inf' if rel == math.inf else 'nan':>10}"
        lines.append(f"{name:<7}{v:14.6g} {se:12.4g} {rel_s}  {units[name]}")
        if name == "phi":
            lines.append(f"{'':<7}{math.degrees(v):14.6g} {math.degrees(se):12.4g} {'':>10}  deg")
    return lines


def _correlation(fit) -> list[str]:
    names = list(fit.params)
    if len(names) < 2:
        return []
    lines = ["correlation:", " " * 7 + "".join(f"{n:>7}" for n in names)]
    for i, n in enumerate(names):
        lines.append(f"{n:<7}" + "".join(f"{x:7.3f}" for x in np.asarray(fit.correlation)[i]))
    return lines


def _report(fit) -> str:
    lines = _table(fit) + _correlation(fit)
    lines.append(
        f"condition number of JᵀWJ (scaled to unit diagonal): {fit.condition_number:.3g}; dof {fit.dof}"
    )
    lines.append("RMS (model - measured) over the rows the model solves:")
    for q, v in fit.rms.items():
        scale, unit = _unit(q)
        s = fit.sigma.get(q, math.nan)
        how = "σ given per row" if s is None else f"σ estimated {scale * s:.4g} {unit}"
        lines.append(f"  {q:<11}{scale * v:10.4g} {unit} ({how})")
    lines.append(
        f"loss {fit.loss:.6g} after {fit.steps} steps; {fit.n_invalid} of {fit.n_rows} rows unsolved"
    )
    lines += [f"warning: {w}" for w in fit.warnings]
    return "\n".join(lines)


def run_3d(args, wheel, options) -> int:
    data, wheel, soil, params, options = _case(args, wheel, options)
    label = "3-D RFT model" if options.stress == "rft" else "3-D model"
    print(f"jaxwheel fit: {data.n_rows} rows from {args.data} ({label}, {args.steps} steps)", flush=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", opt.IdentifiabilityWarning)  # printed below from the result
        fit = opt.fit_3d(data, wheel, soil, params=params, options=options, steps=args.steps)
    print(_report(fit))
    if args.json:
        record = {**fit.to_json(), "data": os.fspath(args.data)}
        text = json.dumps(record, indent=2, allow_nan=False)
        with open(args.json, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
        print(f"wrote {args.json}")
    return 0 if np.isfinite(fit.loss) else 1
