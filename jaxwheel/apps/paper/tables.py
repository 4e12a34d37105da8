"""The static table of the paper study: one row per wheel, and its fixed-width text."""

from __future__ import annotations

import math

from .notes import static_note, static_state_name
from .study import PaperStudy


def table_rows(study: PaperStudy) -> list[dict]:
    """The static results, one dict per wheel (NaN where a value does not exist)."""
    h = study.wheel_params["h"]
    return [
        {
            "P_w": c.P_w,
            "state": static_state_name(c.static),
            **c.static,
            "note": static_note(c.static, study.W, h),
        }
        for c in study.cases
    ]


def _cell(x: float, scale: float = 1.0, fmt: str = ".2f") -> str:
    return "—" if not math.isfinite(x) else format(x * scale, fmt)


def format_static_table(study: PaperStudy) -> str:
    """The static table as fixed-width text (mm, degrees, N)."""
    head = f"{'P_w [Pa]':>9} {'δ_t [mm]':>9} {'l_t [mm]':>9} {'θ_t [°]':>8} "
    head += f"{'z0 [mm]':>8} {'max W [N]':>10}  state"
    lines = [head, "-" * len(head)]
    for r in table_rows(study):
        state = r["note"] or r["state"]  # the note names the state and says why
        lines.append(
            f"{r['P_w']:>9.0f} {_cell(r['delta_t'], 1e3, '.3f'):>9} {_cell(r['l_t'], 1e3):>9} "
            f"{_cell(r['theta_t_deg'], 1, '.3f'):>8} {_cell(r['z0'], 1e3):>8} "
            f"{_cell(r['max_load'], 1, '.1f'):>10}  {state}"
        )
    return "\n".join(lines)
