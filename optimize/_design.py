"""The joint design search: several wheel fields (P_w, D, b, h) in a log box.

Seeded random samples give the starts, the quadratic exterior penalty of
:mod:`optimize._constraints` stands for the constraints (no box-shaped admissible set
exists here to project onto), and the same compiled ascent as the 1-D search
(:mod:`optimize._ascent`) does the rest.
"""

from __future__ import annotations

import collections
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from jaxwheel import Load, ModelOptions, Runner, Soil, Wheel, direct_call

from ._ascent import ascent
from ._constraints import CONSTRAINTS, margins, violated
from ._evaluation import (
    DEFAULT_OPTIONS,
    FIELDS,
    Batcher,
    Progress,
    check_bounds,
    index,
    prepare,
)
from ._objectives import Objective
from ._result import OptimumResult, best_iterate, common_fields, no_optimum, optimum, scan_record
from ._step import default_optimizer

if TYPE_CHECKING:  # imported where a step is built or run (a sweep never loads optax)
    import optax


def _box(bounds: Mapping[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
    """The checked box, in FIELDS order."""
    if not bounds:
        raise ValueError("optimal_design: bounds must name at least one field of " + str(FIELDS))
    unknown = sorted(set(bounds) - set(FIELDS))
    if unknown:
        raise ValueError(f"optimal_design: bounds name unknown fields {unknown}; valid: {FIELDS}")
    return {f: check_bounds(f, *bounds[f]) for f in FIELDS if f in bounds}


def _check_sizes(**sizes: int) -> None:
    for name, v in sizes.items():
        if not isinstance(v, int) or not 1 <= v <= 100000:
            raise ValueError(f"optimal_design: {name} = {v!r} is outside the valid range [1, 100000]")


def _active(fields, u_best, lo, hi, ev_best, tol: float, active_tol: float) -> list[str]:
    """Bounds the optimum sits on, and constraints whose margin is below ``active_tol``."""
    active = []
    for i, f in enumerate(fields):
        if abs(u_best[i] - lo[i]) <= max(10 * tol, 1e-9):
            active.append(f"{f}_min")
        if abs(u_best[i] - hi[i]) <= max(10 * tol, 1e-9):
            active.append(f"{f}_max")
    m = margins(ev_best)
    active += [name for name in CONSTRAINTS if name != "dynamic_equilibrium" and float(m[name]) < active_tol]
    return active


def _samples(batch, objective, u_s: np.ndarray, callback) -> dict:
    """The start stage: objective, admissibility and failing constraints at each random
    sample (rows of ``u_s``), as the result's ``scan`` record."""
    ev_s, ok_s = batch(u_s)
    if callback is not None:
        callback("scan", len(u_s), len(u_s), None)
    names = [violated(ev_s, j) for j in range(len(u_s))]
    return scan_record(objective, ev_s, np.exp(u_s), ok_s, violated=names)


def optimal_design(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    objective: Objective,
    bounds: Mapping[str, tuple[float, float]],
    *,
    options: ModelOptions = DEFAULT_OPTIONS,
    torque: str | None = None,
    max_sinkage: float = float("inf"),
    max_slip: float = float("inf"),
    n_samples: int = 64,
    n_starts: int = 2,
    seed: int = 0,
    penalty_weight: float = 100.0,
    max_iter: int = 100,
    tol: float = 1e-5,
    active_tol: float = 1e-3,
    optimizer: optax.GradientTransformation | None = None,
    callback: Progress | None = None,
    runner: Runner = direct_call,
) -> OptimumResult:
    """Optimise ``objective`` (η up, energy down) jointly over wheel fields within a box.

    Fields (any of ``P_w``, ``D``, ``b``, ``h``; SI) are optimised as logarithms,
    projected onto the box ``bounds``. Starts: the best admissible of ``n_samples``
    log-uniform designs (``numpy.random.default_rng(seed)``). Constraints: the quadratic
    exterior penalty ``penalty_weight`` × Σ min(0, m_i)² on the margins of
    :mod:`optimize._constraints`; only admissible iterates are candidates (on a curved
    constraint the answer lies about one step, ≈ ``tol`` in log, inside it). Active:
    a constraint whose margin is below ``active_tol``, a bound the optimum sits on.

    Args:
        soil, wheel, load: the case; fields of ``wheel`` not in ``bounds`` stay fixed.
        objective: one of :mod:`optimize._objectives`.
        bounds: field -> (lower, upper), 0 < lower < upper.
        options, torque: model options (``torque`` overrides).
        max_sinkage, max_slip: limits on the sinkage [m] and slip [-] at the slips used
            (constraints ``sinkage_within_limit``, ``slip_within_limit``; inf: none).
        n_samples, n_starts, seed: the random start stage.
        penalty_weight: ρ of the exterior penalty (η is O(1), margins dimensionless).
        max_iter, tol, active_tol: most steps, the stop (moves < tol in log), the margin of activity.
        optimizer: the optax transformation on v = (u − start)/(box/8) per field
            (default :func:`optimize._step.default_optimizer`).
        callback, runner: as in :func:`optimize.optimal_pressure`.
    """
    box = _box(bounds)
    fields = tuple(box)
    _check_sizes(n_samples=n_samples, n_starts=n_starts)
    soil, wheel, load, objective, options, dtype = prepare(
        soil, wheel, load, objective, options, torque, fields
    )
    limits = (max_sinkage, max_slip)
    batch = Batcher(n_starts, objective, soil, wheel, load, fields, options, dtype, runner, limits)
    lo = np.log([box[f][0] for f in fields])
    hi = np.log([box[f][1] for f in fields])
    u_s = lo + (hi - lo) * np.random.default_rng(seed).random((n_samples, len(fields)))
    scan = _samples(batch, objective, u_s, callback)
    value_s, ok_s = scan["score"], scan["admissible"]
    common = common_fields(objective, options, fields, box, scan)
    good = np.nonzero(ok_s)[0]
    if good.size == 0:
        counts = collections.Counter(n for ns in scan["violated"] for n in ns)
        message = f"no admissible design among {n_samples} samples of the box: " + ", ".join(
            f"{k} fails at {v}" for k, v in counts.items()
        )
        return no_optimum(common, batch.evaluations, np.zeros((0, len(fields))), message)
    chosen = list(good[np.argsort(-value_s[good])][:n_starts])
    chosen += [chosen[0]] * (n_starts - len(chosen))
    u_start = u_s[chosen]
    optimizer = default_optimizer() if optimizer is None else optimizer
    hist = ascent(
        batch, u_start, np.tile(lo, (n_starts, 1)), np.tile(hi, (n_starts, 1)),
        np.tile((hi - lo) / 8.0, (n_starts, 1)), penalty_weight, max_iter, tol, callback, optimizer,
    )  # fmt: skip
    at = best_iterate(hist)
    if at is None:
        raise AssertionError("unreachable: the starts are admissible")  # pragma: no cover
    active = _active(fields, hist["u"][at], lo, hi, index(hist["ev"], at), tol, active_tol)
    return optimum(common, hist, at, active, batch.evaluations, np.exp(u_start), objective)
