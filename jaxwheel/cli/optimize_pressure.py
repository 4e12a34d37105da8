"""``jaxwheel optimize-pressure``: the wheel pressure that maximises tractive efficiency.

Builds the case (the seed paper's soil and wheel, a load under a gravity), runs
:func:`optimize.optimal_pressure` with a progress line on stderr, prints a final table,
and optionally writes the ``jaxwheel-optimum/1`` JSON and a plot of the objective over
P_w across the bounds (:func:`jaxwheel.apps.pressure_summary.plot_objective`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import jaxwheel as jw

from ._common import UsageError, add_gravity, add_torque

DESCRIPTION = """\
Find the wheel pressure P_w [Pa] in --bounds that maximises the tractive efficiency eta
(eq 18) of the seed paper's wheel (D = 0.20 m, b = 0.10 m, h = 0.05 m, k_e = 7) on a
soil (Table 2's by default) under W = MASS x g [N], by a coarse scan, bisection to the
constraint boundaries and a projected gradient loop (optax) on log P_w with exact
implicit gradients. Objectives (choose one; default --slip 0.2):

  --slip S            eta at slip S (0 <= S <= 1)
  --slip-band S0 S1   mean eta over slips S0..S1 (Gauss-Legendre, 8 nodes)
  --drawbar N         eta at the slip where the drawbar pull DP equals N [N]

Constraints: static equilibrium exists (W <= max load), no bottoming out (delta_t <= h),
eta <= 1 (power balance; torque 'paper' breaks it for strongly deflected wheels), the
drawbar pull is reachable. The table names those active at the optimum. Exit status:
0 with an optimum, 1 when no design in the bounds is admissible, 2 on bad input."""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "optimize-pressure",
        help="find the wheel pressure P_w that maximises tractive efficiency (gradient search)",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--preset", choices=("paper",), default="paper", help="wheel and load case (default: paper)"
    )
    p.add_argument(
        "--soil",
        choices=sorted(jw.SOILS),
        default=None,
        help="soil from the library (default: the preset's, Table 2)",
    )
    add_gravity(p)
    p.add_argument("--mass", type=float, default=5.0, metavar="KG", help="mass per wheel [kg] (default: 5.0)")
    obj = p.add_mutually_exclusive_group()
    obj.add_argument("--slip", type=float, metavar="S", help="objective: eta at slip S, 0 <= S <= 1")
    obj.add_argument(
        "--slip-band", type=float, nargs=2, metavar=("S0", "S1"), help="objective: mean eta over slips S0..S1"
    )
    obj.add_argument(
        "--drawbar", type=float, metavar="N", help="objective: eta where the drawbar pull is N [N]"
    )
    add_torque(p)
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
        "--json", metavar="PATH", default=None, help="write the result (schema jaxwheel-optimum/1)"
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


def _objective(args):
    from jaxwheel import optimize as opt

    if args.slip_band is not None:
        return opt.MeanEtaOverBand(*args.slip_band)
    if args.drawbar is not None:
        return opt.EtaAtDrawbar(args.drawbar)
    return opt.EtaAtSlip(0.2 if args.slip is None else args.slip)


class _ProgressLine:
    """One progress line on stderr, rewritten in place on a terminal; elsewhere one
    line per finished stage."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self.t0 = time.perf_counter()
        self.stage = None
        self.last = ""

    def __call__(self, stage: str, done: int, total: int, best: float | None) -> None:
        if not self.enabled:
            return
        best_s = f"  best {best:.6f}" if best is not None else ""
        line = f"optimize-pressure: {stage} {done}/{total}{best_s}  ({time.perf_counter() - self.t0:.1f} s)"
        if self.tty:
            sys.stderr.write("\r" + line.ljust(len(self.last)))
        elif self.stage not in (None, stage):
            sys.stderr.write(self.last + "\n")
        self.stage, self.last = stage, line
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled and self.last:
            sys.stderr.write("\n" if self.tty else self.last + "\n")


def _case(args) -> tuple:
    """Soil, wheel, load, objective, options and the case record from the arguments."""
    if args.mass <= 0 or not math.isfinite(args.mass):
        raise UsageError(f"--mass = {args.mass!r} kg must be a positive finite number")
    if args.plot_points < 8:
        raise UsageError(f"--plot-points = {args.plot_points!r} must be at least 8")
    g = jw.gravity_value(args.gravity)
    soil = jw.paper_soil() if args.soil is None else jw.soil_preset(args.soil)
    wheel = jw.paper_wheel(5000.0)  # P_w is the search variable
    load = jw.Load(W=args.mass * g)
    case = {
        "preset": args.preset,
        "soil": args.soil or "paper (Table 2)",
        "gravity_m_s2": g,
        "mass_kg": args.mass,
        "W_N": args.mass * g,
        "wheel": {"D_m": 0.20, "b_m": 0.10, "h_m": 0.05, "k_e": 7.0},
    }
    return soil, wheel, load, _objective(args), jw.ModelOptions(torque=args.torque), case


def _write_json(path: Path, res, case: dict, elapsed: float) -> None:
    record = res.to_json()
    record["case"] = case
    record["seconds"] = elapsed
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record, indent=2, allow_nan=False) + "\n")
    print(f"wrote {path}")


def run(args) -> int:
    from jaxwheel import optimize as opt

    from ._runtime.program_store import cached_call

    soil, wheel, load, objective, options, case = _case(args)
    progress = _ProgressLine(not args.quiet)
    t0 = time.perf_counter()
    try:
        res = opt.optimal_pressure(
            soil,
            wheel,
            load,
            objective,
            tuple(args.bounds),
            options=options,
            n_scan=args.scan,
            n_starts=args.starts,
            callback=progress,
            runner=cached_call,
        )
    finally:
        progress.close()
    elapsed = time.perf_counter() - t0
    # The static state at the optimum comes with the result (the search evaluated it
    # there): no static solve of its own, which would be traced and compiled again.
    _print_table(res, case, res.static if res.valid else None, elapsed, grid_cost=400 * objective.cost)
    if args.json:
        _write_json(Path(args.json), res, case, elapsed)
    if args.plot:
        from jaxwheel.apps.pressure_summary import plot_objective

        pressures = np.geomspace(args.bounds[0], args.bounds[1], args.plot_points)
        curve = opt.objective_curve(
            soil,
            wheel,
            load,
            objective,
            pressures,
            options=options,
            lanes=2 * args.starts,
            runner=cached_call,
        )
        plot_objective(Path(args.plot), curve, res, case)
        print(f"wrote {args.plot}")
    return 0 if res.valid else 1


def _fmt(x, spec=".6g", unit=""):
    return "-" if x is None else f"{x:{spec}}{unit}"


def _print_table(res, case, static, elapsed, grid_cost) -> None:
    print(
        f"case: {case['preset']} wheel, soil {case['soil']}, W = {case['W_N']:.4g} N "
        f"({case['mass_kg']:g} kg x {case['gravity_m_s2']:g} m/s^2), torque = {res.torque}"
    )
    lo, hi = res.bounds["P_w"]
    print(f"objective: {res.objective_description}; P_w in [{lo:g}, {hi:g}] Pa")
    rows = [
        ("valid", "yes" if res.valid else "NO"),
        ("P_w*", _fmt(res.P_w_opt, ".6g", " Pa")),
        (res.objective_name, _fmt(res.objective, ".6f")),
        ("d objective / d P_w", _fmt(None if res.gradient is None else res.gradient["P_w"], ".3e", " 1/Pa")),
        ("operating slip", _fmt(res.operating_slip, ".4f")),
        ("active constraints", ", ".join(res.active_constraints) or ("none" if res.valid else "-")),
        ("iterations", str(res.iterations)),
        ("model evaluations", f"{res.evaluations} (a 400-point grid: {grid_cost})"),
        ("time", f"{elapsed:.1f} s (with compilation)"),
    ]
    if static is not None:
        rows += [
            ("static deflection", f"delta_t = {static['delta_t'] * 1e3:.2f} mm (h = 50 mm)"),
            ("deflection angle", f"theta_t = {math.degrees(static['theta_t']):.2f} deg"
             + (" (rigid)" if static["rigid"] else "")),
        ]  # fmt: skip
    if res.margins:
        rows.append(("margins", ", ".join(f"{k} {v:.3g}" for k, v in res.margins.items())))
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k.ljust(width)}  {v}")
    if res.valid and len(res.starts) and res.history:
        # Each start's end point, so that a reader sees the multi-start outcome.
        ends = res.history["x"][-1, :, 0]
        vals = res.history["objective"][-1]
        for k, (s, e, v) in enumerate(zip(res.starts[:, 0], ends, vals, strict=True)):
            print(f"  start {k + 1}: P_w {s:.6g} -> {e:.6g} Pa, objective {v:.6f}" if np.isfinite(v)
                  else f"  start {k + 1}: P_w {s:.6g} -> {e:.6g} Pa, no objective")  # fmt: skip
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
