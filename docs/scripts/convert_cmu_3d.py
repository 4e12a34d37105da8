"""Convert the CMU 3-D terramechanics steady-state files into jaxwheel's fit CSV format.

    python docs/scripts/convert_cmu_3d.py [SRC_DIR]

Reads ``pavlov_{smooth,grouser}_wheel_steady_state.csv`` (default SRC_DIR:
../shared/data/cmu_3d_terramechanics, see its README for provenance and the axis
mapping) and writes ``data/cmu_{smooth,grouser}_wheel_3d.csv`` with the columns
slip, slip_angle_deg (the nominal yaw, beta_set_deg: the measured mean is within
0.4° of it and reaches 90.07°, past the model range), load_N (load_Fz_N),
drawbar_N (drawbar_Fx_N), lateral_N (lateral_Fy_N, the soil's lateral force on the
wheel, positive for positive β), sinkage_m (sinkage_mm / 1000). No value is changed
beyond the unit of sinkage; rows are sorted by nominal β, trial, slip.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
COLUMNS = ("slip", "slip_angle_deg", "load_N", "drawbar_N", "lateral_N", "sinkage_m")


def convert(src: Path, dst: Path) -> int:
    with src.open(newline="") as f:
        rows = list(csv.DictReader(f))
    rows.sort(key=lambda r: (float(r["beta_set_deg"]), int(r["trial"]), float(r["slip"])))
    with dst.open("w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow(
                [
                    r["slip"],
                    r["beta_set_deg"],
                    r["load_Fz_N"],
                    r["drawbar_Fx_N"],
                    r["lateral_Fy_N"],
                    f"{float(r['sinkage_mm']) / 1000:.7f}",
                ]
            )
    return len(rows)


def main() -> None:
    src = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT.parent.parent / "shared/data/cmu_3d_terramechanics"
    if not src.exists():
        src = Path("/work/shared/data/cmu_3d_terramechanics")
    for wheel in ("smooth", "grouser"):
        n = convert(
            src / f"pavlov_{wheel}_wheel_steady_state.csv", ROOT / "data" / f"cmu_{wheel}_wheel_3d.csv"
        )
        print(f"data/cmu_{wheel}_wheel_3d.csv: {n} rows")


if __name__ == "__main__":
    main()
