"""The wheel-pressure search presented: the objective over P_w beside the optimum.

Takes the :class:`optimize.OptimumResult` of :func:`optimize.optimal_pressure` and the
curve of :func:`optimize.objective_curve`; ``jaxwheel optimize-pressure --plot`` draws
with it. matplotlib is imported only when a figure is drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_objective(path: Path, curve: dict, res, case: dict) -> None:
    """The objective over P_w with the optimum marked and the inadmissible ranges shaded.

    Args:
        path: the figure file (PNG/PDF/SVG by suffix); its folder is created.
        curve: :func:`optimize.objective_curve` over the pressures to draw.
        res: the :class:`optimize.OptimumResult` of the search.
        case: ``W_N`` (the load [N]) and ``wheel`` (the wheel in words) for the title.
    """
    from matplotlib.figure import Figure  # the object API, not pyplot (apps/paper/plots.py)

    p = curve["P_w"]
    y = curve[res.quantity]
    ok = curve["admissible"]
    # Range edges halfway (in log) between grid points.
    edges = np.sqrt(p[1:] * p[:-1])
    left = np.concatenate([[p[0]], edges])
    right = np.concatenate([edges, [p[-1]]])
    infeasible = ~(curve["static_equilibrium"] & curve["dynamic_equilibrium"])
    bottomed = ~infeasible & ~curve["bottomed_out"]
    other = ~ok & ~infeasible & ~bottomed
    fig = Figure(figsize=(7.5, 4.5))
    ax = fig.subplots()
    shades = (
        (infeasible, "0.75", "no static/dynamic equilibrium"),
        (bottomed, "tab:orange", "bottomed out (delta_t > h)"),
        (other, "tab:red", "invalid (eta > 1 or DP not reachable)"),
    )
    for mask, colour, label in shades:
        first = True
        for j in np.nonzero(mask)[0]:
            ax.axvspan(left[j], right[j], color=colour, alpha=0.3, lw=0, label=label if first else None)
            first = False
    finite = np.isfinite(y)
    ax.plot(p[finite], np.where(ok, y, np.nan)[finite], color="tab:blue", lw=1.8, label=res.quantity)
    if (finite & ~ok).any():
        ax.plot(p[finite], np.where(~ok, y, np.nan)[finite], color="tab:blue", lw=1.0, ls="--", alpha=0.6,
                label="(inadmissible)")  # fmt: skip
    rig = curve["rigid"] & curve["static_equilibrium"]
    if rig.any() and not rig.all():
        ax.axvline(p[np.argmax(rig)], color="k", ls=":", lw=1, label="rigid cut (theta_t = 0.5 deg)")
    if res.valid:
        best = getattr(res, res.quantity)
        ax.plot([res.P_w_opt], [best], marker="*", ms=14, color="k", ls="none",
                label=f"optimum {res.P_w_opt:.4g} Pa, {best:.4g}")  # fmt: skip
    if finite.any():
        # Keep the admissible curve readable: a collapsing inadmissible tail (a wheel
        # near its largest load) would otherwise set the scale.
        if res.quantity == "eta":
            ax.set_ylim(max(float(np.min(y[finite])), -0.1) - 0.03, min(float(np.max(y[finite])), 1.5) + 0.05)
    ax.set_xscale("log")
    ax.set_xlim(p[0], p[-1])
    ax.set_xlabel("wheel pressure P_w [Pa]")
    unit = "J/m" if res.quantity == "energy_J_per_m" else "-"
    ax.set_ylabel(f"{res.objective_description} [{unit}]")
    title = f"{case['wheel']}, W = {case['W_N']:.4g} N, torque {res.torque}, braking {res.braking}"
    if not res.valid:
        title += ": no admissible design"
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
