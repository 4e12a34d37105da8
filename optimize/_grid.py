"""The objective and its constraints at given designs: :func:`objective_grid`.

The same compiled objective program as the searches (:mod:`optimize._evaluation`), at
designs the caller names: the curve of a plot, the centre of a search box, a brute-force
grid.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from jaxwheel import Load, ModelOptions, Runner, Soil, Wheel, direct_call

from ._constraints import satisfied
from ._evaluation import DEFAULT_OPTIONS, FIELDS, Batcher, prepare
from ._objectives import Objective


def objective_grid(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    objective: Objective,
    points: Mapping[str, Sequence[float]],
    *,
    options: ModelOptions = DEFAULT_OPTIONS,
    torque: str | None = None,
    max_sinkage: float = float("inf"),
    max_slip: float = float("inf"),
    lanes: int = 2,
    runner: Runner = direct_call,
) -> dict[str, np.ndarray]:
    """The objective and the constraint flags at each design of ``points``.

    Args:
        soil, wheel, load, objective, options, torque, max_sinkage, max_slip: as in
            :func:`optimize.optimal_design` (fields of ``wheel`` not in ``points`` stay).
        points: field (of ``P_w``, ``D``, ``b``, ``h``) -> 1-D values (SI, positive), all
            of one length: design j has the j-th value of each field.
        lanes: designs evaluated at a time (one compilation per lane count: the
            searches' ``n_starts``).
        runner: how the compiled program is run (:data:`jaxwheel.Runner`).

    Returns:
        The arrays of ``points``; the objective's quantity (``eta`` or
        ``energy_J_per_m``), ``eta``, ``energy_J_per_m``, ``operating_slip``,
        ``sinkage_m`` (the largest dynamic sinkage at the slips used), ``admissible``,
        ``rigid`` and one boolean array per constraint name (True: holds).
    """
    unknown = sorted(set(points) - set(FIELDS))
    if not points or unknown:
        raise ValueError(f"objective_grid: points must name fields of {FIELDS}, got {sorted(points)}")
    fields = tuple(f for f in FIELDS if f in points)
    cols = [np.asarray(points[f], float) for f in fields]
    if any(c.ndim != 1 or c.shape != cols[0].shape or c.size == 0 for c in cols):
        raise ValueError("objective_grid: points must be non-empty 1-D vectors of one length")
    if not all(np.all(np.isfinite(c) & (c > 0)) for c in cols):
        raise ValueError("objective_grid: every point must be a positive finite value (SI)")
    limits = (max_sinkage, max_slip)
    soil, wheel, load, objective, options, dtype = prepare(
        soil, wheel, load, objective, options, torque, fields
    )
    batch = Batcher(lanes, objective, soil, wheel, load, fields, options, dtype, runner, limits)
    ev, ok = batch(np.log(np.stack(cols, axis=1)))
    out: dict[str, np.ndarray] = {f: c for f, c in zip(fields, cols, strict=True)}
    out.update(
        eta=np.asarray(ev.eta),
        energy_J_per_m=np.asarray(ev.energy_J_per_m),
        operating_slip=np.asarray(ev.slip),
        sinkage_m=np.asarray(ev.sinkage),
        admissible=ok,
        rigid=np.asarray(ev.validity.rigid),
    )
    out.update({k: np.asarray(v) for k, v in satisfied(ev).items()})
    return out
