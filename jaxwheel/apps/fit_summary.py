"""A soil fit presented: its text report and its figure of measured against fitted values.

Both take the :class:`optimize.FitResult` of :func:`optimize.fit_soil`; ``jaxwheel fit``
and ``docs/scripts/cmu_fit.py`` print and draw with them. matplotlib is imported only
when a figure is drawn.
"""

from __future__ import annotations

import math

import numpy as np

import jaxwheel as jw
from jaxwheel import optimize as opt

#: Each measured quantity: its name, the unit it is shown in, and the factor from SI.
LABELS = {
    "drawbar_N": ("drawbar pull DP", "N", 1.0),
    "torque_Nm": ("torque T", "N·m", 1.0),
    "sinkage_m": ("sinkage z", "mm", 1e3),
}
#: The sweep field of each measured quantity.
MODEL_FIELDS = {"drawbar_N": "DP", "torque_Nm": "T", "sinkage_m": "z"}


def report(fit: opt.FitResult) -> str:
    """The table of values ± stderr, the fixed values, residuals, convergence and warnings."""
    lines = [fit.table()]
    fixed = [n for n in opt.PARAM_NAMES if n not in fit.params]
    if fixed:
        vals = []
        for n in fixed:
            v = float(np.asarray(getattr(fit.soil, n)))
            vals.append(f"phi={math.degrees(v):.4g}deg" if n == "phi" else f"{n}={v:.4g}")
        lines.append("fixed: " + " ".join(vals))
    for q, v in fit.rms.items():
        name, unit, f = LABELS[q]
        s = fit.sigma.get(q)
        how = "σ given per row" if s is None else f"σ estimated {s * f:.4g} {unit}"
        lines.append(f"rms residual {name}: {v * f:.4g} {unit} ({how})")
    if fit.chi2_reduced is not None:
        lines.append(f"reduced chi^2: {fit.chi2_reduced:.3g} (dof {fit.dof})")
    lines.append(f"converged: {fit.converged} ({fit.message})")
    for w in fit.warnings:
        lines.append(f"warning: {w}")
    return "\n".join(lines)


def plot_fits(
    fits: list[opt.FitResult], wheel, path: str, *, title: str = "", labels: list[str] | None = None
) -> None:
    """Measured vs fitted quantities over slip (error bars where σ given), residuals below.

    Each fit's predictions at the data rows are markers; its line is the model over slip
    at the median load of the data (the rows' loads differ a little, so the markers,
    not the line, are what the residuals measure).
    """
    from matplotlib.figure import Figure  # the object API, not pyplot (apps/paper/plots.py)

    data = fits[0].data
    qs = [q for q in opt.QUANTITIES if q in fits[0].rms]
    fig = Figure(figsize=(5.2 * len(qs), 6.2))
    axes = fig.subplots(
        2,
        len(qs),
        squeeze=False,
        gridspec_kw={"height_ratios": [3, 1.4]},
        sharex="col",
    )
    W_med = float(np.median(data.load_N))
    s_line = np.linspace(float(np.min(data.slip)), float(np.max(data.slip)), 91)
    colors = ["C0", "C3", "C2", "C1"]
    for j, q in enumerate(qs):
        name, unit, f = LABELS[q]
        ax, axr = axes[0, j], axes[1, j]
        y = data.values[q]
        sig = data.sigma.get(q)
        m = np.isfinite(y)
        if sig is not None:
            ax.errorbar(
                data.slip[m],
                f * y[m],
                yerr=f * sig[m],
                fmt="o",
                color="k",
                ms=4,
                capsize=2,
                label="measured ± σ",
            )
        else:
            ax.plot(data.slip[m], f * y[m], "o", color="k", ms=4, label="measured")
        for k, fit in enumerate(fits):
            c = colors[k % len(colors)]
            lab = labels[k] if labels else f"fit ({fit.model_options.braking})"
            line = jw.sweep(fit.soil, wheel, jw.Load(W=W_med), s_line, fit.model_options)
            yl = np.asarray(getattr(line, MODEL_FIELDS[q]))
            ax.plot(s_line, f * yl, "-", color=c, lw=1.4, label=f"{lab}, W = {W_med:.3g} N")
            ax.plot(data.slip[m], f * fit.model[q][m], "x", color=c, ms=5)
            axr.plot(
                data.slip[m],
                f * fit.residuals[q][m],
                "x",
                color=c,
                ms=5,
                label=f"rms {f * fit.rms[q]:.3g} {unit}",
            )
        axr.axhline(0.0, color="0.5", lw=0.8)
        ax.set_ylabel(f"{name} [{unit}]")
        axr.set_ylabel(f"model − measured [{unit}]")
        axr.set_xlabel("slip s")
        ax.grid(alpha=0.3)
        axr.grid(alpha=0.3)
        ax.legend(fontsize=7)
        axr.legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
