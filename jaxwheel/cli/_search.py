"""What ``optimize-pressure`` and ``design`` share: objectives, limits, progress, records.

Objectives (one of): ``--slip S`` (η at slip S), ``--slip-band S0 S1`` (mean η),
``--drawbar N`` (η where DP = N per wheel), ``--energy`` (the energy per metre at the
required drawbar pull, minimised; the default with a rover, else ``--slip 0.2``).
Limits: ``--max-sinkage M``, ``--max-slip S``. The record (``--json``) is
:meth:`optimize.OptimumResult.to_json`'s ``jaxwheel-optimum/2`` with the optimum's whole
wheel record (``wheel``, readable by ``--wheel``), the case and the rover figures.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import jaxwheel as jw

from ._case import readings_record, wheel_record
from ._common import UsageError

OBJECTIVES_HELP = """\
Objectives (one of; default --energy with a rover, else --slip 0.2):
  --slip S            eta at slip S (0 <= S <= 1), maximised
  --slip-band S0 S1   mean eta over slips S0..S1 (Gauss-Legendre, 8 nodes), maximised
  --drawbar N         eta at the slip where the drawbar pull DP equals N [N], maximised
  --energy            energy per metre N T / (r (1 - s)) [J/m] of the rover at the slip
                      where DP = DP_req = M g sin(theta) / N, minimised

Constraints: static equilibrium exists (W <= max load), no bottoming out (delta_t <= h),
eta <= 1 (power balance), the drawbar pull is reachable, and --max-sinkage M [m] and
--max-slip S where given. The table names those active at the optimum."""


def add_objective(parser) -> None:
    """The objective and limit options."""
    obj = parser.add_mutually_exclusive_group()
    obj.add_argument("--slip", type=float, metavar="S", help="objective: eta at slip S, 0 <= S <= 1")
    obj.add_argument(
        "--slip-band", type=float, nargs=2, metavar=("S0", "S1"), help="objective: mean eta over slips S0..S1"
    )
    obj.add_argument("--drawbar", type=float, metavar="N", help="objective: eta where DP = N [N] per wheel")
    obj.add_argument(
        "--energy",
        action="store_true",
        help="objective: energy per metre [J/m] at the required drawbar pull, minimised",
    )
    parser.add_argument(
        "--max-sinkage", type=float, default=None, metavar="M", help="constraint: dynamic sinkage z <= M [m]"
    )
    parser.add_argument(
        "--max-slip",
        type=float,
        default=None,
        metavar="S",
        help="constraint: operating slip <= S (also the steepest slope's slip limit; default 0.6)",
    )


def objective_from_args(args, lc):
    """The objective of the options (``lc``: the load case)."""
    from jaxwheel import optimize as opt

    if args.slip_band is not None:
        return opt.MeanEtaOverBand(*args.slip_band)
    if args.drawbar is not None:
        return opt.EtaAtDrawbar(args.drawbar)
    if args.energy or (args.slip is None and lc.is_rover):
        return opt.EnergyAtDrawbar(lc.drawbar_required, wheels=lc.rover.wheels)
    return opt.EtaAtSlip(0.2 if args.slip is None else args.slip)


def limits_from_args(args) -> dict:
    """``max_sinkage`` and ``max_slip`` for the searches (inf where not given)."""
    out = {}
    for name, v, unit in (("max_sinkage", args.max_sinkage, "m"), ("max_slip", args.max_slip, "")):
        if v is not None and not (math.isfinite(v) and v > 0):
            raise UsageError(f"--{name.replace('_', '-')} = {v!r} {unit} must be a positive finite number")
        out[name] = math.inf if v is None else float(v)
    if out["max_slip"] != math.inf and out["max_slip"] > 1:
        raise UsageError(f"--max-slip = {out['max_slip']!r} is outside the valid range (0, 1]")
    return out


class ProgressLine:
    """One progress line on stderr, rewritten in place on a terminal; elsewhere one
    line per finished stage."""

    def __init__(self, command: str, enabled: bool):
        self.command = command
        self.enabled = enabled
        self.tty = sys.stderr.isatty()
        self.t0 = time.perf_counter()
        self.stage = None
        self.last = ""

    def __call__(self, stage: str, done: int, total: int, best: float | None) -> None:
        if not self.enabled:
            return
        best_s = f"  best score {best:.6f}" if best is not None else ""
        line = f"{self.command}: {stage} {done}/{total}{best_s}  ({time.perf_counter() - self.t0:.1f} s)"
        if self.tty:
            sys.stderr.write("\r" + line.ljust(len(self.last)))
        elif self.stage not in (None, stage):
            sys.stderr.write(self.last + "\n")
        self.stage, self.last = stage, line
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled and self.last:
            sys.stderr.write("\n" if self.tty else self.last + "\n")


def optimum_wheel(wheel: jw.Wheel, res) -> jw.Wheel:
    """The wheel with the optimum's fields (the case's wheel when there is none)."""
    if not res.valid:
        return wheel
    return wheel.replace(**{f: float(v) for f, v in res.design.items()})


def rover_at(sc, wheel, lc, options, max_slip: float, runner) -> dict:
    """The rover-level figures of one wheel (``optimize.rover_figures``: the operating
    point and the steepest slope)."""
    from jaxwheel import optimize as opt

    op = opt.rover_figures(
        sc.soil, wheel, lc.load, lc.drawbar_required, lc.rover, options, max_slip=max_slip, runner=runner
    )
    theta = float(op["steepest_slope"][0])
    return jw.json_ready(
        {
            "drawbar_required_N": lc.drawbar_required,
            "operating_slip": float(op["slip"][0]),
            "eta": float(op["eta"][0]),
            "torque_Nm": float(op["torque_Nm"][0]),
            "energy_J_per_m": float(op["energy_J_per_m"][0]),
            "reachable": bool(op["reachable"][0]),
            "max_slip": max_slip,
            "steepest_slope_deg": math.degrees(theta) if math.isfinite(theta) else None,
        }
    )


def case_record(sc, lc, options) -> dict:
    return {
        "soil": sc.record,
        "load": lc.record,
        "readings": readings_record(options),
        "model_options": options.as_dict(),
    }


def write_record(path: str, res, wheel: jw.Wheel, case: dict, extra: dict) -> None:
    """The ``jaxwheel-optimum/2`` record with the wheel record, case and ``extra``."""
    record = res.to_json()
    record["wheel"] = wheel_record(wheel)
    record["case"] = case
    record.update(jw.json_ready(extra))
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(record, indent=2, allow_nan=False) + "\n")
    print(f"wrote {path}")


UNITS = {"P_w": "Pa", "D": "m", "b": "m", "h": "m"}


def quantity_text(res, value=None) -> str:
    """The objective's quantity at the optimum (or ``value``), with its unit."""
    v = getattr(res, res.quantity) if value is None else value
    if v is None:
        return "-"
    return f"{v:.6g} J/m" if res.quantity == "energy_J_per_m" else f"{v:.6f}"


def rover_lines(r: dict) -> list[tuple[str, str]]:
    """Table rows of the rover figures."""
    slope = r["steepest_slope_deg"]
    rows = [
        (
            "operating slip",
            "-"
            if r["operating_slip"] is None
            else f"{r['operating_slip']:.4f} (DP = DP_req = {r['drawbar_required_N']:.4g} N per wheel)",
        ),
        ("energy per metre", "-" if r["energy_J_per_m"] is None else f"{r['energy_J_per_m']:.5g} J/m"),
        ("steepest slope", "none" if slope is None else f"{slope:.2f} deg (slip <= {r['max_slip']:g})"),
    ]
    return rows
