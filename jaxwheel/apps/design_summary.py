"""``jaxwheel design --plot``: the objective over two varied fields, the optimum marked.

The objective's quantity (η or the energy per metre) over the first two fields of the
box, one cell per grid design on log axes; the designs that violate a constraint are
shaded grey (no value there) and the optimum is a star. matplotlib is imported only here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

UNITS = {"P_w": "Pa", "D": "m", "b": "m", "h": "m"}


def plot_design(
    path: str | Path, grid: dict, fields: list[str], shape: tuple[int, int], res, title: str
) -> None:
    """The grid (:func:`optimize.objective_grid` over the mesh of ``fields``, ``shape``)
    as a figure at ``path``, with the search result ``res`` marked."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    x = grid[fields[0]].reshape(shape)
    y = grid[fields[1]].reshape(shape)
    q = grid[res.quantity].reshape(shape)
    ok = grid["admissible"].reshape(shape)
    fig = Figure(figsize=(7.0, 5.2))
    ax = fig.subplots()
    shown = np.where(ok, q, np.nan)
    cmap = "viridis" if res.quantity == "eta" else "viridis_r"
    if np.isfinite(shown).any():
        cs = ax.pcolormesh(x, y, np.ma.masked_invalid(shown), shading="nearest", cmap=cmap)
        unit = "J/m" if res.quantity == "energy_J_per_m" else "-"
        fig.colorbar(cs, ax=ax, label=f"{res.quantity} [{unit}]")
    grey = np.ma.masked_where(ok, np.ones_like(q))
    ax.pcolormesh(x, y, grey, shading="nearest", cmap="Greys", vmin=0.0, vmax=2.5, alpha=0.6)
    handles = [Patch(color="0.6", alpha=0.55, label="infeasible (a constraint fails)")]
    if res.valid:
        (h,) = ax.plot(
            [res.design[fields[0]]],
            [res.design[fields[1]]],
            marker="*",
            ms=16,
            color="red",
            mec="k",
            ls="none",
            label=f"optimum {res.quantity} = {getattr(res, res.quantity):.4g}",
        )
        handles.append(h)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"{fields[0]} [{UNITS[fields[0]]}]")
    ax.set_ylabel(f"{fields[1]} [{UNITS[fields[1]]}]")
    import textwrap

    ax.set_title("\n".join(textwrap.wrap(title, 90)), fontsize=8)
    ax.legend(handles=handles, fontsize=8, loc="best")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
