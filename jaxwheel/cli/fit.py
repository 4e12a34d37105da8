"""``jaxwheel fit``: soil parameters from a single-wheel test CSV (format: :func:`optimize.read_csv`).

``--model 2d`` (default): the fit is :func:`optimize.fit_soil`; its text report and figure
are :func:`jaxwheel.apps.fit_summary.report` and :func:`jaxwheel.apps.fit_summary.plot_fits`.
``--model 3d``: the slip-angle model, fitted by :func:`optimize.fit_3d` (:mod:`._fit3d`).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import warnings

import numpy as np

import jaxwheel as jw
from jaxwheel import optimize as opt

from ._common import UsageError, add_braking_model, add_torque
from ._fit3d import run_3d

_EPILOG = """\
Units: SI everywhere (m, N, Pa, N·m), except --set phi=DEG in degrees. Parameters:
  k_c [N/m^(n+1)]  k_phi [N/m^(n+2)]  n [-]  c [Pa]  phi [deg on the command line]
  k [m]  lam [-]  a_0 [-]  a_1 [-]
The CSV needs a header: slip (required), load_N (or --load), any of drawbar_N,
torque_Nm, sinkage_m (or sinkage_mm, in mm), optional sigma_drawbar_N, sigma_torque_Nm,
sigma_sinkage_m. Empty cell = missing measurement. Test data whose s = -1 is a locked
wheel are read correctly only with --braking-model kinematic.
A rigid wheel of one width sees k_c and k_phi only as k_c/b + k_phi: fit one of them.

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
      --params k_phi n c phi k a_0 a_1 --set k_c=0 phi=29 --braking-model kinematic
  jaxwheel fit data/cmu_smooth_wheel_3d.csv --model 3d --D 0.116 --b 0.05 --rigid \
      --steps 150 --json fit3d.json
"""


def _parse_set(items: list[str], names: tuple[str, ...] = opt.PARAM_NAMES) -> dict[str, float]:
    out: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or name not in names:
            raise UsageError(f"--set {item!r}: expected NAME=VALUE with NAME one of {' '.join(names)}")
        try:
            v = float(value)
        except ValueError:
            raise UsageError(f"--set {item!r}: {value!r} is not a number") from None
        out[name] = math.radians(v) if name == "phi" else v
    return out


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
    p.add_argument("--D", type=float, required=True, help="wheel diameter D [m]")
    p.add_argument("--b", type=float, required=True, help="wheel width b [m]")
    kind = p.add_mutually_exclusive_group(required=True)
    kind.add_argument("--rigid", action="store_true", help="rigid wheel")
    kind.add_argument("--pressure", type=float, metavar="PA", help="flexible wheel of pressure P_w [Pa]")
    p.add_argument(
        "--h", type=float, default=0.05, help="deformable section height h [m] (flexible; default 0.05)"
    )
    p.add_argument("--k-e", type=float, default=7.0, help="flexing parameter k_e [-] (flexible; default 7)")
    p.add_argument("--load", type=float, metavar="N", help="load W [N] for rows without load_N")
    p.add_argument(
        "--grouser-height",
        type=float,
        default=0.0,
        metavar="M",
        help="grouser height h_g [m], 0 < h_g < r (--model 3d; r = D/2 is the rim under the grousers)",
    )
    p.add_argument(
        "--grousers", type=int, default=0, metavar="N", help="number of grousers (--model 3d; default none)"
    )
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
    add_braking_model(p, default=None, default_text="paper; --model 3d: kinematic")
    add_torque(p)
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


def build_case(args):
    """Data, wheel, starting soil and options from parsed arguments (ValueError on bad input)."""
    args.params = list(opt.DEFAULT_PARAMS) if args.params is None else args.params
    args.guess_soil = "paper" if args.guess_soil is None else args.guess_soil
    args.braking_model = "paper" if args.braking_model is None else args.braking_model
    for name in args.params:
        if name not in opt.PARAM_NAMES:
            raise UsageError(f"--params: unknown parameter {name!r}; valid: {' '.join(opt.PARAM_NAMES)}")
    if args.rigid:
        wheel = jw.Wheel.rigid_wheel(D=args.D, b=args.b)
    else:
        wheel = jw.Wheel(D=args.D, b=args.b, P_w=args.pressure, h=args.h, k_e=args.k_e)
    data = opt.read_csv(args.data, load_N=args.load)
    soil = jw.soil_preset(args.guess_soil)
    changes = _parse_set(args.set)
    if changes:
        soil = soil.replace(**changes)  # validated by Soil
    options = opt.FitOptions(n_starts=args.starts, seed=args.seed)
    model_options = jw.ModelOptions(torque=args.torque, braking=args.braking_model)
    return data, wheel, soil, options, model_options


def run(args) -> int:
    from jaxwheel.apps.fit_summary import plot_fits, report

    if args.model == "3d":
        return run_3d(args)
    if args.stress != "wong-reece" or args.ploughing != "none":
        raise UsageError("--stress and --ploughing need --model 3d")
    if args.grousers or args.grouser_height:
        raise UsageError("--grousers and --grouser-height need --model 3d (the 2-D fit has no grousers)")
    data, wheel, soil, options, model_options = build_case(args)
    say = (lambda _m: None) if args.quiet else (lambda m: print(f"  {m}", flush=True))
    print(f"jaxwheel fit: {data.n_rows} rows from {args.data}", flush=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # printed below from the result
        fit = opt.fit_soil(
            data,
            wheel,
            soil,
            params=tuple(args.params),
            options=options,
            model_options=model_options,
            progress=say,
        )
    print(report(fit))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(
                {**fit.to_json(), "data": os.fspath(args.data), "wheel": _wheel_json(wheel)}, fh, indent=2
            )
        print(f"wrote {args.json}")
    if args.plot:
        plot_fits([fit], wheel, args.plot, title=os.path.basename(args.data))
        print(f"wrote {args.plot}")
    return 0 if fit.converged else 1


def _wheel_json(wheel) -> dict:
    out = {"D": float(np.asarray(wheel.D)), "b": float(np.asarray(wheel.b)), "rigid": bool(wheel.rigid)}
    if not wheel.rigid:
        out.update(
            P_w=float(np.asarray(wheel.P_w)), h=float(np.asarray(wheel.h)), k_e=float(np.asarray(wheel.k_e))
        )
    return out
