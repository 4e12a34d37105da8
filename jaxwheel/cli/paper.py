"""``jaxwheel paper``: the seed paper's simulation study (Sec 4, Table 2), end to end.

Runs Table 2 (P_w = 1250, 2500, 5000, 10000 Pa; W = 5.0 kg × g) over slip 0.00 … 1.00
in steps of 0.05 (and −1.00 … −0.05 with ``--braking``) through the public API, prints
a progress line per stage and the static table, and writes into ``--out``: the figures
fig3…fig8 (not with ``--no-figures``), ``static.csv``, ``sweep.csv``, the JSON (schema
``jaxwheel-sweep/1``) and ``paper_report.md``, which sets each claim of Sec 4.2 beside
what the numbers give.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import jaxwheel as jw

from ._common import UsageError, add_braking_model, add_gravity, add_torque

DESCRIPTION = """\
Run the seed paper's simulation study (Sec 4, Table 2): four wheels with wheel pressure
P_w = 1250, 2500, 5000, 10000 Pa (D = 0.20 m, b = 0.10 m, h = 0.05 m, k_e = 7) on Table 2's
soil under W = 5.0 kg x g, slip s = 0.00 ... 1.00 in steps of 0.05. Prints the static
table (deflection delta_t and flat length l_t in mm, angle theta_t in degrees, static
depth z0 in mm, largest load in N) and writes into DIR:

  fig3_stress.png        sigma(theta), tau(theta) [kPa] over the contact angle [deg] at --stress-slip
  fig4_deflection.png    each wheel to scale [mm]: deformed shape, contact patch, surface, rut
  fig5_sinkage.png       sinkage z and rut depth z - delta_t [mm] over slip
  fig6_drawbar_pull.png  drawbar pull DP [N] over slip
  fig7_torque.png        driving torque T [N m] over slip
  fig8_efficiency.png    tractive efficiency eta [%] over driving slip
  static.csv, sweep.csv  the numbers, SI units (m, N, N m, rad; theta_t in degrees)
  paper_sweep.json       schema jaxwheel-sweep/1 (or --json PATH); null where a value
                         does not exist, with a note saying why
  paper_report.md        each claim of the paper's Sec 4.2 beside the computed numbers,
                         with a verdict decided by code

Cases the model cannot solve (no static equilibrium, bottomed out, eta > 1) keep their
legend entry and table row with the reason."""


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "paper",
        help="run the seed paper's Table 2 study: figures, CSV, JSON and a report on its claims",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", metavar="DIR", default="paper", help="output folder (created; default: paper/)")
    add_gravity(p, load="the load is W = 5.0 kg × g")
    p.add_argument("--readings", choices=("paper", "consistent"), default="paper",
                   help="'paper' = the paper as printed (the default here); 'consistent' = torque tread "
                        "+ braking kinematic; --torque and --braking-model override a part")  # fmt: skip
    add_torque(p, default=None)
    p.add_argument("--braking", action="store_true", help="also sweep braking slips s = −1.00 … −0.05")
    add_braking_model(p, default=None, default_text="from --readings")
    p.add_argument(
        "--json", metavar="PATH", default=None, help="JSON output path (default: DIR/paper_sweep.json)"
    )
    p.add_argument(
        "--stress-slip",
        type=float,
        default=0.3,
        metavar="S",
        help="slip ratio s ∈ [−1, 1] of the stress profiles (fig 3) and of the wheel drawings (fig 4) "
        "(default: 0.3)",
    )
    p.add_argument(
        "--slip-step",
        type=float,
        default=0.05,
        metavar="DS",
        help="slip grid spacing, must divide 1 (default: 0.05, as in the paper; coarser is faster)",
    )
    p.add_argument(
        "--no-figures",
        action="store_true",
        help="write the tables, CSV, JSON and report only, not Figs 3-8 (matplotlib: most of a warm run)",
    )
    p.set_defaults(func=run)


def _command_line(args) -> str:
    parts = ["jaxwheel paper", f"--out {args.out}", f"--gravity {args.gravity}", f"--torque {args.torque}"]
    if args.braking:
        parts.append("--braking")
    parts.append(f"--braking-model {args.braking_model}")
    if args.json:
        parts.append(f"--json {args.json}")
    parts.append(f"--stress-slip {args.stress_slip:g}")
    if args.slip_step != 0.05:
        parts.append(f"--slip-step {args.slip_step:g}")
    if args.no_figures:
        parts.append("--no-figures")
    return " ".join(parts)


def _say(line: str) -> None:
    print(f"jaxwheel paper: {line}", flush=True)


def _write_files(study, out: Path, json_path: Path, command: str, figures: bool) -> None:
    """The figures (unless ``figures`` is False), the CSV and JSON files and the report,
    with a progress line each."""
    from jaxwheel.apps.paper import export, report
    from jaxwheel.apps.paper.checks import FAILS, HOLDS, UNKNOWN, verdict_counts
    from jaxwheel.apps.paper.claims import judge

    if figures:
        from jaxwheel.apps.paper import plots  # matplotlib: imported only to draw

        t0 = time.perf_counter()
        written = plots.make_figures(study, out)
        _say(f"figures: {len(written)} PNG files  {time.perf_counter() - t0:.1f} s")

    t0 = time.perf_counter()
    export.write_static_csv(study, out / "static.csv")
    export.write_sweep_csv(study, out / "sweep.csv")
    json_path.parent.mkdir(parents=True, exist_ok=True)
    export.write_json(study, json_path, command)
    claims = judge(study)
    (out / "paper_report.md").write_text(report.render(study, claims, command), encoding="utf-8")
    counts = verdict_counts(claims)
    _say(
        f"report: {len(claims)} claims of Sec 4.2: {counts[HOLDS]} hold, "
        f"{counts[FAILS]} do not hold, {counts[UNKNOWN]} cannot be evaluated  "
        f"{time.perf_counter() - t0:.1f} s"
    )


def run(args) -> int:
    from jaxwheel.apps.paper.study import run_study
    from jaxwheel.apps.paper.tables import format_static_table

    from ._runtime.program_store import cached_call

    t_start = time.perf_counter()
    jw.gravity_value(args.gravity)  # a bad --gravity fails before any work
    if not (-1.0 <= args.stress_slip <= 1.0):
        raise UsageError(f"--stress-slip = {args.stress_slip!r} is outside the valid range [-1, 1]")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    json_path = Path(args.json) if args.json else out / "paper_sweep.json"
    paired = {"paper": ("paper", "paper"), "consistent": ("tread", "kinematic")}[args.readings]
    args.torque = args.torque or paired[0]
    args.braking_model = args.braking_model or paired[1]
    _say(f"readings: torque {args.torque}, braking {args.braking_model}")
    command = _command_line(args)
    study = run_study(
        gravity=args.gravity,
        torque=args.torque,
        braking=args.braking,
        braking_model=args.braking_model,
        stress_slip=args.stress_slip,
        slip_step=args.slip_step,
        progress=_say,
        runner=cached_call,
    )
    print()
    print(format_static_table(study))
    print()
    _write_files(study, out, json_path, command, figures=not args.no_figures)
    what = (
        "static.csv, sweep.csv, paper_report.md"
        if args.no_figures
        else "figures, static.csv, sweep.csv, paper_report.md"
    )
    _say(f"wrote {out}/ ({what}) and {json_path}")
    _say(f"done in {time.perf_counter() - t_start:.1f} s")
    return 0
