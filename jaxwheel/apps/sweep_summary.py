"""``jaxwheel sweep --plot``: the sweep's curves over slip, in the style of the paper's figures.

Four panels (drawbar pull, torque, η, sinkage) with one curve per wheel (the Okabe–Ito
colours, line styles and markers of :mod:`jaxwheel.apps.paper.plots`), invalid points
circled as there. With slip angles, the first slip angle is drawn. matplotlib is
imported only when a figure is drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

PANELS = (
    ("drawbar_N", 1.0, "drawbar pull DP [N]"),
    ("torque_Nm", 1.0, "torque T [N m]"),
    ("eta", 100.0, "tractive efficiency η [%]"),
    ("sinkage_m", 1e3, "sinkage z [mm]"),
)


def _series(res: dict, q: str, angled: bool) -> np.ndarray:
    y = res[q][0] if angled else res[q]
    return np.array([np.nan if v is None else v for v in y], float)


def plot_sweep(path: str | Path, record: dict) -> None:
    """The ``jaxwheel-sweep/2`` record ``record`` as a figure at ``path`` (PNG/PDF/SVG)."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from jaxwheel.apps.paper.plots import FLAG_COLOR, _style

    angled = "slip_angle_deg" in record
    s = np.asarray(record["slip"], float)
    fig = Figure(figsize=(10.0, 7.0))
    axes = fig.subplots(2, 2).ravel()
    for ax, (q, scale, label) in zip(axes, PANELS, strict=True):
        for i, res in enumerate(record["results"]):
            y = _series(res, q, angled) * scale
            ok = np.asarray(res["valid"][0] if angled else res["valid"], bool)
            w = res["wheel"]
            name = f"D {w['D']:g} m, b {w['b']:g} m, " + ("rigid" if w["rigid"] else f"P_w {w['P_w']:g} Pa")
            ax.plot(s, y, label=name, **_style(i))
            if (~ok).any():
                ax.plot(s[~ok], y[~ok], ls="none", marker="o", ms=10, mfc="none", mec=FLAG_COLOR, mew=1.2)
        ax.set_xlabel("slip ratio s [-]")
        ax.set_ylabel(label)
        ax.grid(True, color="0.9")
    handles, labels = axes[0].get_legend_handles_labels()
    any_invalid = any(not all(np.ravel(r["valid"])) for r in record["results"])
    if any_invalid:
        handles.append(
            Line2D(
                [],
                [],
                ls="none",
                marker="o",
                ms=10,
                mfc="none",
                mec=FLAG_COLOR,
                label="circled: not valid (see the reasons)",
            )
        )
    axes[0].legend(handles=handles, fontsize=7, loc="best", framealpha=0.9)
    load = record["case"]["load"]
    title = f"W = {load['W_N']:.4g} N per wheel, readings {record['case']['readings']['name']}"
    if angled:
        title += f", slip angle {record['slip_angle_deg'][0]:g} deg"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
