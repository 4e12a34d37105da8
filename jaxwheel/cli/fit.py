"""``jaxwheel fit``: soil parameters from a single-wheel test CSV (format: :func:`optimize.read_csv`).

``--model 2d`` (default): the fit is :func:`optimize.fit_soil`; its text report and figure
are :func:`jaxwheel.apps.fit_summary.report` and :func:`jaxwheel.apps.fit_summary.plot_fits`.
``--model 3d``: the slip-angle model, fitted by :func:`optimize.fit_3d` (:mod:`._fit3d`).
"""

from __future__ import annotations

import argparse
import json
import os
import warnings

import numpy as np

import jaxwheel as jw
from jaxwheel import optimize as opt

from ._case import (
    NO_SIZE,
    PAPER_WHEEL,
    add_readings,
    add_wheel,
    options_from_args,
    parse_set,
    readings_text,
    wheel_record,
    wheels_from_args,
)
from ._common import UsageError
from ._fit3d import run_3d

_EPILOG = """\
Units: SI everywhere (m, N, Pa, N·m), except --set phi=DEG in degrees. Parameters:
  k_c [N/m^(n+1)]  k_phi [N/m^(n+2)]  n [-]  c [Pa]  phi [deg on the command line]
  k [m]  lam [-]  a_0 [-]  a_1 [-]
The CSV needs a header: slip (required), load_N (or --load), any of drawbar_N,
torque_Nm, sinkage_m (or sinkage_mm, in mm), optional sigma_drawbar_N, sigma_torque_Nm,
sigma_sinkage_m. Empty cell = missing measurement. Test data whose s = -1 is a locked
wheel are read correctly only with --braking-model kinematic.
Data of several wheels: per-row wheel columns D_m [m], b_m [m] and pressure_Pa [Pa]
(an empty cell or a missing column: the wheel options). A rigid wheel of one width sees
k_c and k_phi only as k_c/b + k_phi: fit one of them, or give runs of two widths.
Readings: --readings consistent (torque tread, braking kinematic; the default) or paper.

--model 3d fits the slip-angle model (optimize.fit_3d) to rows with slip_angle_deg
[deg, -90..90] and lateral_N [N] too, with its recommended options (Ishigami lateral
shear, bulldozing, slip-sinkage, kinematic braking), from optimize.START_3D (or
--guess-soil), fitting k_phi n c phi k a_0 n_1 unless --params; two more fields:
  n_1 [-] (slip-sinkage)  gamma [N/m^3] (unit weight, bulldozing)
--model 3d --stress rft fits resistive-force theory (rigid wheels): phi mu_surf unless
--params; gamma = rho g from --set gamma=... (default 1.33e3 x 9.81), mu_surf [-] the
wheel-soil friction. --torque and --braking-model are Wong-Reece readings: not used.

example:
  jaxwheel fit data/cmu_smooth_wheel_beta0.csv --D 0.116 --b 0.05 --rigid \\
      --params k_phi n c phi k a_0 a_1 --set k_c=0 phi=29
  jaxwheel fit data/cmu_smooth_wheel_3d.csv --model 3d --D 0.116 --b 0.05 --rigid \
      --steps 150 --json fit3d.json
"""


def _parse_set(items: list[str], names: tuple[str, ...] = opt.PARAM_NAMES) -> dict[str, float]:
    return parse_set(items, names)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "fit",
        help="fit soil parameters to single-wheel test data (CSV)",
        description="Fit soil parameters (weighted nonlinear least squares, exact gradients, "
        "multi-start optax Adam then Levenberg-Marquardt) to measured drawbar pull, torque and "
        "sinkage over slip; report values, standard errors, correlations and identifiability.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("data", metavar="DATA.csv", help="test data (format: see below)")
    p.add_argument(
        "--model",
        choices=("2d", "3d"),
        default="2d",
        help="'2d': the seed model at slip angle 0 (fit_soil); '3d': the slip-angle model (fit_3d) "
        "(default: 2d)",
    )
    add_wheel(p)
    p.add_argument("--load", type=float, metavar="N", help="load W [N] for rows without load_N")
    p.add_argument(
        "--params",
        nargs="+",
        default=None,
        metavar="NAME",
        help=f"parameters to fit (default: {' '.join(opt.DEFAULT_PARAMS)}; --model 3d: "
        f"{' '.join(opt.DEFAULT_PARAMS_3D)}; any of {' '.join(opt.PARAM_NAMES)}, and n_1 gamma for 3d)",
    )
    p.add_argument(
        "--guess-soil",
        default=None,
        metavar="NAME",
        help="library soil to start from (default paper; --model 3d: optimize.START_3D)",
    )
    p.add_argument(
        "--set",
        nargs="+",
        action="extend",
        default=[],
        metavar="NAME=VALUE",
        help="fix a parameter that is not fitted, or start a fitted one there (SI; phi in degrees)",
    )
    p.add_argument(
        "--stress",
        choices=("wong-reece", "rft"),
        default="wong-reece",
        help="soil model of --model 3d: 'wong-reece' (default) or 'rft', resistive-force theory on a "
        "rigid wheel (fits phi mu_surf unless --params; --torque and --braking-model do not apply)",
    )
    p.add_argument(
        "--ploughing",
        choices=("none", "heave-friction"),
        default="none",
        help="the RFT model's ploughing-face mechanism (--stress rft; default none)",
    )
    add_readings(p)
    p.add_argument(
        "--starts", type=int, default=opt.FitOptions.n_starts, help="multi-start points (2d; default 6)"
    )
    p.add_argument(
        "--steps", type=int, default=150, help="optimiser (Adam) steps of --model 3d (default 150)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the start perturbations")
    p.add_argument("--json", metavar="PATH", help="write the result (schema jaxwheel-fit/1)")
    p.add_argument("--plot", metavar="PATH", help="plot measured and fitted quantities over slip")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=run)


def fit_wheels(args, data) -> tuple[list, list]:
    """The data set and wheel of each wheel of the rows (per-row wheel columns first,
    then the wheel options; D and b have no default)."""
    cols = data.wheels or {}
    for field, flag in (("D", "--D"), ("b", "--b")):
        given = getattr(args, field) is not None or getattr(args, "wheel", None)
        if not given and (field not in cols or np.isnan(cols[field]).any()):
            column = "D_m" if field == "D" else "b_m"
            raise UsageError(f"the wheel needs {flag} M (or a {column} column with a value on every row)")
    defaults = dict(PAPER_WHEEL)
    for field in ("D", "b"):
        if field in cols and not np.isnan(cols[field]).all():
            defaults[field] = float(cols[field][~np.isnan(cols[field])][0])
    per_row_pressure = "P_w" in cols and not np.isnan(cols["P_w"]).any()
    (wheel,) = wheels_from_args(args, defaults, need_pressure=not per_row_pressure)
    return opt.split_by_wheel(data, wheel)


def build_case(args):
    """Data sets, wheels, starting soil and options from parsed arguments (ValueError on
    bad input)."""
    args.params = list(opt.DEFAULT_PARAMS) if args.params is None else args.params
    args.guess_soil = "paper" if args.guess_soil is None else args.guess_soil
    for name in args.params:
        if name not in opt.PARAM_NAMES:
            raise UsageError(f"--params: unknown parameter {name!r}; valid: {' '.join(opt.PARAM_NAMES)}")
    data = opt.read_csv(args.data, load_N=args.load)
    datas, wheels = fit_wheels(args, data)
    soil = jw.soil_preset(args.guess_soil)
    changes = _parse_set(args.set)
    if changes:
        soil = soil.replace(**changes)  # validated by Soil
    options = opt.FitOptions(n_starts=args.starts, seed=args.seed)
    return datas, wheels, soil, options, options_from_args(args)


def run(args) -> int:
    from jaxwheel.apps.fit_summary import plot_fits, report

    if args.model == "3d":
        (wheel,) = wheels_from_args(args, NO_SIZE)
        return run_3d(args, wheel, options_from_args(args, base=opt.RECOMMENDED_OPTIONS_3D))
    if args.stress != "wong-reece" or args.ploughing != "none":
        raise UsageError("--stress and --ploughing need --model 3d")
    if args.grousers or args.grouser_height:
        raise UsageError("--grousers and --grouser-height need --model 3d (the 2-D fit has no grousers)")
    datas, wheels, soil, options, model_options = build_case(args)
    say = (lambda _m: None) if args.quiet else (lambda m: print(f"  {m}", flush=True))
    n_rows = sum(d.n_rows for d in datas)
    where = f" of {len(wheels)} wheels" if len(wheels) > 1 else ""
    print(f"jaxwheel fit: {n_rows} rows{where} from {args.data}; readings "
          f"{readings_text(model_options.torque, model_options.braking)}", flush=True)  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # printed below from the result
        fit = opt.fit_soil(
            datas if len(datas) > 1 else datas[0],
            wheels if len(wheels) > 1 else wheels[0],
            soil,
            params=tuple(args.params),
            options=options,
            model_options=model_options,
            progress=say,
        )
    print(report(fit))
    if args.json:
        record = {**fit.to_json(), "data": os.fspath(args.data), "wheel": wheel_record(wheels[0])}
        if len(wheels) > 1:
            record["wheels"] = [wheel_record(w) for w in wheels]
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(record, fh, indent=2)
        print(f"wrote {args.json}")
    if args.plot:
        plot_fits([fit], wheels[0], args.plot, title=os.path.basename(args.data))
        print(f"wrote {args.plot}")
    return 0 if fit.converged else 1
