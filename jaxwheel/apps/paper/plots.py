"""Figures of ``jaxwheel paper`` (matplotlib's object API, PNG by Agg): the paper's Figs 3–8, computed.

Every figure plots numbers of a :class:`jaxwheel.apps.paper.study.PaperStudy` (the library's
results) and nothing else. Cases the model cannot solve are never silently missing: a
wheel without a static equilibrium keeps its legend entry (with the reason, and no
curve), a bottomed-out wheel says so in its label, and slips with η > 1 are circled and
explained in the legend. Curves differ by colour, line style and marker (black-and-white
print); axes carry units.

Fig 4 draws each wheel to scale at the profile slip: soil surface at y = 0, axle at
height r − z, flat section at depth z − δ_t, rim (radius r − h) dotted. The rut behind
the wheel is drawn at the depth where the soil leaves the wheel: the rear exit point
−(1 − λ) z when a rear arc is in contact, otherwise the flat section's depth.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from .notes import slip_ranges
from .study import PaperStudy, WheelCase

#: Okabe–Ito colours (colour-blind safe), black for the stiffest wheel as in the paper.
COLORS = ("#E69F00", "#0072B2", "#009E73", "#000000", "#CC79A7", "#D55E00")
LINESTYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1)), (0, (1, 1)))
MARKERS = ("o", "s", "^", "D", "v", "P")
FLAG_COLOR = "#D55E00"
DPI = 130

FIGURES = (
    "fig3_stress.png",
    "fig4_deflection.png",
    "fig5_sinkage.png",
    "fig6_drawbar_pull.png",
    "fig7_torque.png",
    "fig8_efficiency.png",
)


def _style(i: int) -> dict:
    return dict(
        color=COLORS[i % len(COLORS)],
        linestyle=LINESTYLES[i % len(LINESTYLES)],
        marker=MARKERS[i % len(MARKERS)],
        markersize=4.5,
        markerfacecolor="white",
        linewidth=1.6,
    )


def state_text(study: PaperStudy, case: WheelCase) -> str:
    """Short state of a wheel for legends: why it has no curve or why it is flagged."""
    s = case.static
    if not case.solved:
        return f"no static equilibrium: carries at most {s['max_load']:.1f} N < W = {study.W:.1f} N, no curve"
    parts = []
    if s["bottomed_out"]:
        parts.append(
            f"bottomed out: δ_t = {1e3 * s['delta_t']:.1f} mm > h = {1e3 * study.wheel_params['h']:.0f} mm, "
            "not valid"
        )
    elif s["rigid"]:
        parts.append("rigid (θ_t < 0.5°)")
    else:
        parts.append(f"flexible, θ_t = {s['theta_t_deg']:.2f}°")
    lost = ~case.flags["dynamic_equilibrium"]
    if lost.any():
        parts.append(f"no dynamic sinkage at s = {slip_ranges(study.slip, lost)}")
    return "; ".join(parts)


def _label(study: PaperStudy, case: WheelCase, eta_note: bool) -> str:
    text = f"P_w = {case.P_w:g} Pa — {state_text(study, case)}"
    eta1 = case.flags["eta_exceeds_one"] if case.solved else np.zeros(0, bool)
    if eta_note and eta1.any():
        text += f"; η > 1 at s = {slip_ranges(study.slip, eta1)}"
    return text


def _slip_axis(study: PaperStudy, case: WheelCase, q: str, scale: float, with_braking: bool):
    s, y = study.slip, case.sweep[q] * scale
    if with_braking and case.sweep_braking is not None:
        s = np.concatenate([study.slip_braking, s])
        y = np.concatenate([case.sweep_braking[q] * scale, y])
    return s, y


def _slip_panel(
    ax, study: PaperStudy, q: str, scale: float, ylabel: str, with_braking: bool = True, legend: bool = True
) -> list:
    """One curve per wheel over slip; legend entries carry each wheel's state."""
    handles = []
    flagged = False
    for i, case in enumerate(study.cases):
        st = _style(i)
        label = _label(study, case, eta_note=True)
        if not case.solved:
            (h,) = ax.plot([], [], label=label, **st)  # legend entry only: the case has no numbers
            handles.append(h)
            continue
        s, y = _slip_axis(study, case, q, scale, with_braking)
        (h,) = ax.plot(s, y, label=label, **st)
        handles.append(h)
        eta1 = case.flags["eta_exceeds_one"]
        if eta1.any():
            flagged = True
            ax.plot(
                study.slip[eta1],
                case.sweep[q][eta1] * scale,
                linestyle="none",
                marker="o",
                markersize=10,
                markerfacecolor="none",
                markeredgecolor=FLAG_COLOR,
                markeredgewidth=1.2,
            )
    if flagged:
        handles.append(
            Line2D(
                [],
                [],
                linestyle="none",
                marker="o",
                markersize=10,
                markerfacecolor="none",
                markeredgecolor=FLAG_COLOR,
                label="circled: η > 1, power balance violated (flagged not valid)",
            )
        )
    if study.slip_braking.size and with_braking:
        ax.axvline(0.0, color="0.6", linewidth=0.8)
    ax.set_xlabel("slip ratio s [-]")
    ax.set_ylabel(ylabel)
    ax.grid(True, color="0.9")
    if legend:
        ax.legend(handles=handles, fontsize=7, loc="best", framealpha=0.9)
    return handles


def _title(study: PaperStudy, what: str) -> str:
    return (
        f"{what} — Table 2, W = {study.W:.2f} N (g = {study.gravity:g} m/s²), torque '{study.options.torque}'"
        + (f", braking '{study.options.braking}'" if study.slip_braking.size else "")
    )


def _panel_title(ax, text: str) -> None:
    """A panel's title at 9 pt, placed at the top of the axes: left to matplotlib, each draw
    measures the y tick labels first to lift it above an offset text these panels lack.
    The same PNG bytes; 0–12 % less CPU."""
    ax.set_title(text, fontsize=9, y=1.0)


def _figure(rows: int, cols: int, figsize, *, left, right, bottom, top, wgap=0.0, hgap=0.0):
    """A figure with a rows × cols grid of axes at fixed margins and gaps, all in inches.

    Fixed, not matplotlib's constrained layout: that measures every panel's labels,
    legends and titles twice before the figure is drawn, and took 35 % of the figures'
    time (the six figures' sum: 2.34 s with it, 1.67 s without, in a warm process). What the figures
    hold is fixed by the study (four wheels, these fonts and sizes), so fixed room holds
    it: tests/test_paper_cli.py checks, for two studies, that no text leaves the canvas
    and that no panel's labels, title or legend run into another's.
    """
    w, h = figsize
    axes_w = (w - left - right - (cols - 1) * wgap) / cols
    axes_h = (h - top - bottom - (rows - 1) * hgap) / rows
    grid = dict(
        left=left / w,
        right=1.0 - right / w,
        bottom=bottom / h,
        top=1.0 - top / h,
        wspace=wgap / axes_w,  # matplotlib's gaps are fractions of the mean axes size
        hspace=hgap / axes_h,
    )
    # matplotlib's object API, not pyplot: no global figure manager to register with and
    # close, and the module imports in median 0.58 s instead of 0.80 s; savefig draws a
    # PNG on an Agg canvas.
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(rows, cols, squeeze=False, gridspec_kw=grid)


def _single_axes():
    """Figs 6–8: one axes, title above, legend inside."""
    fig, axes = _figure(1, 1, (8, 5.5), left=0.85, right=0.2, bottom=0.6, top=0.4)
    return fig, axes[0, 0]


def _save(fig, path: Path) -> None:
    # zlib level 3, not Pillow's default 6: the same pixels, the six files 815 kB instead
    # of 774 kB, encoded in 0.21 s instead of 0.33 s (a sixth of their drawing time).
    fig.savefig(path, dpi=DPI, pil_kwargs={"compress_level": 3})


def fig_sinkage(study: PaperStudy, path: Path) -> None:
    # Room below the panels for the legend: up to five entries in two columns.
    fig, axes = _figure(1, 2, (13, 5.6), left=0.75, right=0.2, bottom=1.2, top=0.45, wgap=0.85)
    axes = axes.ravel()
    handles = _slip_panel(axes[0], study, "z", 1e3, "sinkage z of the undeformed circle [mm]", legend=False)
    _slip_panel(axes[1], study, "z_flat", 1e3, "rut depth z − δ_t [mm]", legend=False)
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.01), ncols=2, fontsize=7.5)
    fig.suptitle(_title(study, "Fig 5: wheel sinkage"), fontsize=10)
    _save(fig, path)


def fig_drawbar_pull(study: PaperStudy, path: Path) -> None:
    fig, ax = _single_axes()
    ax.axhline(0.0, color="0.5", linewidth=0.8)
    _slip_panel(ax, study, "DP", 1.0, "drawbar pull DP [N]")
    _panel_title(ax, _title(study, "Fig 6: drawbar pull"))
    _save(fig, path)


def fig_torque(study: PaperStudy, path: Path) -> None:
    fig, ax = _single_axes()
    _slip_panel(ax, study, "T", 1.0, "driving (resistance) torque T [N·m]")
    _panel_title(ax, _title(study, "Fig 7: resistance torque"))
    _save(fig, path)


def fig_efficiency(study: PaperStudy, path: Path) -> None:
    fig, ax = _single_axes()
    ax.axhline(100.0, color=FLAG_COLOR, linewidth=0.8, linestyle="--")
    ax.axhline(0.0, color="0.5", linewidth=0.8)
    # η is a driving efficiency (eq 18): driving slips only.
    _slip_panel(ax, study, "eta", 100.0, "tractive efficiency η [%]", with_braking=False)
    finite = [c.sweep["eta"][np.isfinite(c.sweep["eta"])] * 100 for c in study.cases if c.solved]
    lo = min((float(np.min(f)) for f in finite if f.size), default=0.0)
    if lo < -50.0:
        # A few very negative values at s = 0 would squash the curves; say what is cut off.
        ax.set_ylim(-50.0, None)
        ax.text(
            0.99,
            0.02,
            f"axis cut at −50 %; lowest η = {lo:.0f} % (see sweep.csv)",
            transform=ax.transAxes,
            ha="right",
            fontsize=7,
        )
    ax.text(0.005, 101.0, "η = 100 %", color=FLAG_COLOR, fontsize=7, va="bottom")
    _panel_title(ax, _title(study, "Fig 8: tractive efficiency"))
    _save(fig, path)


def _wrap(text: str, width: int = 38) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(text, width))


def _state_handle(text: str) -> Line2D:
    return Line2D([], [], linestyle="none", marker="none", label=text)


def _panels(n: int, figsize):
    cols = min(n, 4) if n != 4 else 2
    rows = int(np.ceil(n / cols))
    # Between rows: the upper panel's x label and the lower one's title.
    fig, axes = _figure(rows, cols, figsize, left=0.75, right=0.2, bottom=0.6, top=0.7, wgap=0.8, hgap=0.95)
    return fig, axes.ravel()


def _unsolved_reason(study: PaperStudy, case: WheelCase) -> str:
    """Why a wheel has no profile to draw."""
    if not case.solved:
        return state_text(study, case)
    return "; ".join(case.profile.result.validity.reasons())


def _plot_stresses(ax, prof) -> None:
    """σ and τ over θ, each section separately: σ jumps at the section limits."""
    th = np.degrees(prof.theta)
    for n, code in enumerate(np.unique(prof.section)):
        # No line should bridge a jump between sections.
        sel = prof.section == code
        ax.plot(
            th[sel],
            prof.sigma[sel] / 1e3,
            color="#0072B2",
            linestyle="-",
            linewidth=1.6,
            label="σ(θ) normal" if n == 0 else None,
        )
        ax.plot(
            th[sel],
            prof.tau[sel] / 1e3,
            color="#D55E00",
            linestyle="--",
            linewidth=1.6,
            label="τ(θ) shear" if n == 0 else None,
        )


def _mark_section_limits(ax, prof) -> None:
    """θ_r, ±θ_t, θ_m, θ_f as dotted verticals with staggered names; sets the y range."""
    marks = [
        ("θ_r", prof.theta_r),
        ("−θ_t", -prof.theta_t),
        ("θ_t", prof.theta_t),
        ("θ_m", prof.theta_m),
        ("θ_f", prof.theta_f),
    ]
    ymax = max(float(np.max(prof.sigma)), float(np.max(np.abs(prof.tau)))) / 1e3
    ymin = min(0.0, float(np.min(prof.tau)) / 1e3)
    order = np.argsort([v for _, v in marks])
    for rank, k in enumerate(order):
        name, val = marks[k]
        ax.axvline(np.degrees(val), color="0.55", linewidth=0.8, linestyle=":")
        # Three staggered rows keep close limits (θ_t next to θ_f) readable.
        ax.text(
            np.degrees(val),
            ymax * (1.04 + 0.09 * (rank % 3)),
            name,
            ha="center",
            fontsize=7.5,
            color="0.25",
        )
    ax.set_ylim(ymin - 0.05 * ymax, ymax * 1.75)


def _stress_panel(ax, study: PaperStudy, case: WheelCase) -> None:
    """One wheel's σ(θ), τ(θ) at the profile slip, or the reason it has none."""
    _panel_title(ax, f"P_w = {case.P_w:g} Pa, s = {study.stress_slip:g}")
    ax.set_xlabel("contact angle θ [°] (from the downward vertical, + forward)")
    ax.set_ylabel("stress [kPa]")
    prof = case.profile
    if prof is None or not prof.solved:
        ax.legend(handles=[_state_handle(_unsolved_reason(study, case))], fontsize=7, loc="center")
        ax.set_xticks([])
        ax.set_yticks([])
        return
    _plot_stresses(ax, prof)
    _mark_section_limits(ax, prof)
    note = "rear arc in contact" if prof.has_rear_arc else "no rear arc (λz ≤ δ_t): θ_r lies on the flat"
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(
        handles=handles + [_state_handle(state_text(study, case)), _state_handle(note)],
        fontsize=7,
        loc="upper left",
        ncols=2,
    )
    ax.axhline(0.0, color="0.5", linewidth=0.6)
    ax.grid(True, color="0.92")


def fig_stress(study: PaperStudy, path: Path) -> None:
    """σ(θ), τ(θ) at the profile slip, one panel per wheel, section limits marked."""
    fig, axes = _panels(len(study.cases), (13, 9))
    for ax, case in zip(axes, study.cases, strict=False):
        _stress_panel(ax, study, case)
    for ax in axes[len(study.cases) :]:
        ax.set_visible(False)
    fig.suptitle(_title(study, f"Fig 3: stress distribution at s = {study.stress_slip:g}"), fontsize=10)
    _save(fig, path)


def _draw_outline(ax, pt, r: float, h: float, dt: float, tt: float, mm: float) -> float:
    """Undeformed circle, rim and deformed wheel; returns the flat section's height."""
    full = np.linspace(-np.pi, np.pi, 400)
    ax.plot(
        *(v * mm for v in pt(full)), color="0.6", linestyle="--", linewidth=0.8, label="undeformed circle"
    )
    ax.plot(
        *(v * mm for v in pt(full, r - h)), color="0.4", linestyle=":", linewidth=0.9, label="rim (r − h)"
    )
    # Deformed outline: the arc outside the flat, the chord at depth z − δ_t inside it.
    arc = np.linspace(tt, 2 * np.pi - tt, 400)
    xs, ys = pt(arc)
    y_flat = pt(0.0, r - dt)[1]
    ax.plot(
        np.r_[xs, xs[0]] * mm,
        np.r_[ys, y_flat] * mm,
        color="k",
        linewidth=1.6,
        label="deformed wheel",
    )
    return y_flat


def _draw_contact_and_soil(ax, pt, prof, r: float, y_flat: float, mm: float) -> float:
    """Contact patch (rear arc, flat, front arc) and the soil around it; returns the rut's height."""
    tt, tf, tr = prof.theta_t, prof.theta_f, prof.theta_r
    exit_theta = tr if prof.has_rear_arc else -tt
    front = np.linspace(tt, tf, 60)
    rear = np.linspace(exit_theta, -tt, 30) if prof.has_rear_arc else np.zeros(0)
    cx = np.r_[pt(rear)[0], -r * np.sin(tt), r * np.sin(tt), pt(front)[0]]
    cy = np.r_[pt(rear)[1], y_flat, y_flat, pt(front)[1]]
    ax.plot(cx * mm, cy * mm, color=FLAG_COLOR, linewidth=3.2, alpha=0.85, label="contact patch")
    # Soil: rut behind, the contact, the undisturbed surface ahead.
    x_exit, y_exit = cx[0], cy[0]
    sx = np.r_[-1.35 * r, x_exit, cx, 1.35 * r]
    sy = np.r_[y_exit, y_exit, cy, 0.0]
    ax.fill_between(sx * mm, sy * mm, -1.1 * r * mm, color="#C8A27A", alpha=0.5, linewidth=0, label="soil")
    ax.plot(sx * mm, sy * mm, color="#8B5A2B", linewidth=1.0)
    return y_exit


def _wheel_panel(ax, study: PaperStudy, case: WheelCase) -> None:
    """One wheel to scale at the profile slip, or the reason it has no drawing."""
    r = study.wheel_params["D"] / 2.0
    h = study.wheel_params["h"]
    mm = 1e3
    _panel_title(ax, f"P_w = {case.P_w:g} Pa")
    ax.set_aspect("equal")
    ax.set_xlim(-1.35 * r * mm, 1.35 * r * mm)
    ax.set_ylim(-1.1 * r * mm, 2.1 * r * mm)
    ax.set_xlabel("x [mm] (travel →)")
    ax.set_ylabel("y [mm] (soil surface at 0)")
    prof = case.profile
    if prof is None or not prof.solved:
        ax.axhline(0.0, color="#8B5A2B")
        ax.legend(
            handles=[_state_handle(_wrap(_unsolved_reason(study, case)))], fontsize=6.5, loc="upper center"
        )
        return
    z = float(prof.result.z)
    dt = float(prof.result.static.delta_t)
    yc = r - z  # axle height

    def pt(theta, rad=r, yc=yc):
        return rad * np.sin(theta), yc - rad * np.cos(theta)

    y_flat = _draw_outline(ax, pt, r, h, dt, prof.theta_t, mm)
    y_exit = _draw_contact_and_soil(ax, pt, prof, r, y_flat, mm)
    ax.plot(0, yc * mm, "k+", markersize=8)
    info = (
        f"s = {study.stress_slip:g}: z = {z * mm:.1f} mm, z − δ_t = {(z - dt) * mm:.1f} mm\n"
        f"δ_t = {dt * mm:.2f} mm, l_t = {float(prof.result.static.l_t) * mm:.1f} mm, "
        f"rut {(-y_exit) * mm:.1f} mm" + ("" if prof.has_rear_arc else "\n(no rear arc: λz ≤ δ_t)")
    )
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(
        handles=[_state_handle(_wrap(state_text(study, case)))] + handles,
        fontsize=6.5,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.16),
        ncols=2,
    )
    ax.text(0.02, 0.02, info, transform=ax.transAxes, fontsize=6.5, va="bottom")


def fig_deflection(study: PaperStudy, path: Path) -> None:
    """Each wheel to scale at the profile slip: deformed shape, contact patch, surface, rut."""
    n = len(study.cases)
    # Room below each panel for its legend (the state, wrapped, and six entries); each
    # panel keeps its aspect inside its share, centred.
    fig, axes = _figure(1, n, (3.7 * n, 5.6), left=0.75, right=0.15, bottom=1.55, top=0.7, wgap=1.1)
    for ax, case in zip(axes.ravel(), study.cases, strict=True):
        _wheel_panel(ax, study, case)
    fig.suptitle(
        _title(study, f"Fig 4: wheel deflection and contact patch at s = {study.stress_slip:g}, to scale"),
        fontsize=10,
    )
    _save(fig, path)


_DRAWERS = (fig_stress, fig_deflection, fig_sinkage, fig_drawbar_pull, fig_torque, fig_efficiency)
#: Each figure's file name (:data:`FIGURES`) → the function that draws it, ``(study, path)``.
MAKERS = dict(zip(FIGURES, _DRAWERS, strict=True))


def make_figures(study: PaperStudy, out: Path) -> list[Path]:
    """Write all figures into ``out``; returns their paths, in :data:`FIGURES` order."""
    out = Path(out)
    for name, make in MAKERS.items():
        make(study, out / name)
    return [out / name for name in FIGURES]
