"""The 1-D search for the wheel pressure P_w that maximises tractive efficiency.

:func:`optimal_pressure` finds P_w ∈ [P_min, P_max] maximising an objective of
:mod:`optimize._objectives` subject to the constraints of :mod:`optimize._constraints`,
in four stages (one function each below):

1. **Coarse scan** (:func:`_scan`). ``n_scan`` log-spaced pressures across the bounds,
   evaluated in vmapped batches: objective, flags and rigidity of each.
2. **Pieces and starts** (:func:`_runs`, :func:`_starts`). Admissible scan points form
   runs; a run also ends where the model switches between the flexible and the rigid
   wheel (the rigid cut θ_t = 0.5°, where η jumps, Sec 3.1), so the objective is smooth
   on each run. The local maxima of the scan within the runs, best first, are the
   starts (multi-start: ``n_starts`` of them; if there are fewer maxima, the next-best
   admissible scan points fill in).
3. **Constraint boundaries** (:func:`_boundaries`). Where a start's run ends inside the
   bounds, a bisection in log P_w between its last admissible scan point and the first
   inadmissible one locates the boundary (``boundary_steps`` halvings of a scan cell)
   and names the constraint that fails beyond it. The admissible interval of each start
   is thus known.
4. **Gradient ascent** (:func:`optimize._ascent.ascent`). On u = log P_w (positivity by
   reparametrisation), a host loop of optax steps (by default
   :func:`optimize._step.sign_step`, an Rprop variant, vmapped over the starts) uses the
   exact gradient dη/du from the implicitly differentiated solvers (the stages' one
   objective program) and projects u back
   onto its start's admissible interval. Rprop steps by the sign of the gradient,
   growing the step while the sign holds and halving it when it flips, so it needs no
   learning-rate tuning across objectives whose gradients differ by orders of
   magnitude. The loop stops when no start moves by ``tol`` in u, or after
   ``max_iter`` steps.

The answer is the best admissible point the ascent evaluated. Constraints named at its
interval edge are *active*. When no scan point is admissible, the result says which
constraints fail where and carries no optimum (``valid = False``, ``design = None``).

Every stage runs one compiled program (or, with the CLI's program store on, one pair of
programs), the value and gradient of the objective at ``n_starts`` lanes
(:meth:`optimize._evaluation.Batcher.merit_and_gradient`); the scan and the bisection use
its values only. Model evaluations are counted honestly: one evaluation is
one static plus one dynamic solve at one slip (an objective costs ``objective.cost`` of
them); every lane computed counts, padding included, and a lane, being a value and a
gradient, counts as two evaluations (the reverse pass through the implicit solves costs
less than another forward solve, so this over-counts).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

import jaxwheel as jw
from jaxwheel import Load, ModelOptions, Runner, Soil, Wheel, direct_call

from ._ascent import ascent
from ._constraints import CONSTRAINTS, violated
from ._evaluation import DEFAULT_OPTIONS, Batcher, Progress, check_bounds, index, prepare
from ._grid import objective_grid
from ._objectives import Objective
from ._result import OptimumResult, best_iterate, common_fields, no_optimum, optimum, scan_record
from ._step import default_optimizer

if TYPE_CHECKING:  # imported where a step is built or run (a sweep never loads optax)
    import optax


def _runs(ok: np.ndarray, rigid: np.ndarray) -> list[tuple[int, int]]:
    """Maximal index ranges [a, b] of admissible points with one rigidity."""
    return jw.true_runs(ok, split_at=rigid)


def _spans(x: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """The [x_a, x_b] ranges where ``mask`` holds."""
    return [(float(x[a]), float(x[b])) for a, b in jw.true_runs(mask)]


def _check_counts(**counts: tuple[int, int]) -> None:
    for name, (v, lo) in counts.items():
        if not isinstance(v, int) or not lo <= v <= 4096:
            raise ValueError(f"optimal_pressure: {name} = {v!r} is outside the valid range [{lo}, 4096]")


def _scan(batch: Batcher, objective, u_scan: np.ndarray, callback: Progress | None):
    """Stage 1: the objective, flags and rigidity at every scan point."""
    ev, ok = batch(u_scan[:, None])
    if callback is not None:
        callback("scan", len(u_scan), len(u_scan), None)
    scan = scan_record(
        objective,
        ev,
        np.exp(u_scan)[:, None],
        ok,
        rigid=np.asarray(ev.validity.rigid),
        violated=[violated(ev, j) for j in range(len(u_scan))],
    )
    return ev, scan


def _no_admissible_message(u_scan: np.ndarray, names: list[list[str]], p_lo: float, p_hi: float) -> str:
    """Which constraints fail for which pressures, when no scan point is admissible."""
    parts = []
    for name in [*CONSTRAINTS, "objective_undefined"]:
        mask = np.array([name in n for n in names])
        if mask.any():
            spans = _spans(np.exp(u_scan), mask)
            parts.append(f"{name} fails for P_w in " + ", ".join(f"[{a:.4g}, {b:.4g}]" for a, b in spans))
    return (
        f"no admissible design for P_w in [{p_lo:.4g}, {p_hi:.4g}] Pa "
        f"(scan of {len(u_scan)} points): " + "; ".join(parts)
    )


def _starts(runs: list[tuple[int, int]], value: np.ndarray, n_starts: int) -> list[int]:
    """Stage 2: scan indices of the starts, local maxima within runs first, best first."""
    run_of = {j: r for r in runs for j in range(r[0], r[1] + 1)}
    maxima = [
        j
        for (a, b) in runs
        for j in range(a, b + 1)
        if (j == a or value[j] >= value[j - 1]) and (j == b or value[j] >= value[j + 1])
    ]
    order = sorted(maxima, key=lambda j: -value[j])
    rest = sorted((j for j in run_of if j not in maxima), key=lambda j: -value[j])
    chosen = (order + rest)[:n_starts]
    return chosen + [chosen[0]] * (n_starts - len(chosen))  # too few admissible points: repeat


def _bisect(batch, needed, u_scan, ev_scan, rigid_scan, steps, callback):
    """Bisect each (inside, outside) scan pair to the boundary of its piece.

    Returns the last admissible u of each pair and the names failing beyond it.
    """
    inside = np.array([u_scan[i] for i, _ in needed])
    outside = np.array([u_scan[o] for _, o in needed])
    piece = np.array([rigid_scan[i] for i, _ in needed])
    out_ev = [index(ev_scan, o) for _, o in needed]
    for step in range(steps):
        mid = 0.5 * (inside + outside)
        ev_mid, ok_mid = batch(mid[:, None])
        good = ok_mid & (np.asarray(ev_mid.validity.rigid) == piece)
        for k in np.nonzero(~good)[0]:
            out_ev[k] = index(ev_mid, k)
        inside = np.where(good, mid, inside)
        outside = np.where(good, outside, mid)
        if callback is not None:
            callback("boundaries", step + 1, steps, None)
    names = []
    for k in range(len(needed)):
        fail = violated(out_ev[k])
        if not fail and bool(np.asarray(out_ev[k].validity.rigid)) != bool(piece[k]):
            fail = ["rigid_cut"]
        names.append(tuple(fail))
    return inside, names


def _boundaries(batch, runs, chosen, u_scan, ev_scan, rigid_scan, steps, callback):
    """Stage 3: the edges of each start's run: (u, names failing beyond), by side.

    Returns ``edges[(scan index, -1 or +1)]``; a run on a bound ends on ``P_w_min`` or
    ``P_w_max``.
    """
    run_of = {j: r for r in runs for j in range(r[0], r[1] + 1)}
    edges: dict[tuple[int, int], tuple[float, tuple[str, ...]]] = {}
    needed = []
    for j in chosen:
        a, b = run_of[j]
        if a == 0:
            edges[(a, -1)] = (u_scan[0], ("P_w_min",))
        else:
            needed.append((a, a - 1))
        if b == len(u_scan) - 1:
            edges[(b, +1)] = (u_scan[-1], ("P_w_max",))
        else:
            needed.append((b, b + 1))
    needed = list(dict.fromkeys(needed))
    if needed:
        inside, names = _bisect(batch, needed, u_scan, ev_scan, rigid_scan, steps, callback)
        for k, (i, o) in enumerate(needed):
            edges[(i, 1 if o > i else -1)] = (float(inside[k]), names[k])
    return [edges[(run_of[j][0], -1)] for j in chosen], [edges[(run_of[j][1], +1)] for j in chosen]


def optimal_pressure(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    objective: Objective,
    bounds: tuple[float, float] = (1.0e3, 2.0e4),
    *,
    options: ModelOptions = DEFAULT_OPTIONS,
    torque: str | None = None,
    max_sinkage: float = float("inf"),
    max_slip: float = float("inf"),
    n_scan: int = 32,
    n_starts: int = 2,
    boundary_steps: int = 16,
    max_iter: int = 100,
    tol: float = 1e-5,
    optimizer: optax.GradientTransformation | None = None,
    callback: Progress | None = None,
    runner: Runner = direct_call,
) -> OptimumResult:
    """The wheel pressure P_w ∈ ``bounds`` [Pa] that optimises ``objective`` (method: the
    module docstring; η is maximised, an energy minimised).

    Args:
        soil, wheel, load: the case (scalar fields, SI units); ``wheel.P_w`` is ignored.
        objective: :class:`EtaAtSlip`, :class:`MeanEtaOverBand` or :class:`EtaAtDrawbar`.
        bounds: (P_min, P_max) [Pa], 0 < P_min < P_max.
        options: model options; ``torque`` overrides ``options.torque`` if given.
        max_sinkage, max_slip: design limits, as in :func:`optimize.optimal_design`.
        n_scan: coarse scan points (≥ 4), log-spaced across the bounds.
        n_starts: starts of the gradient loop (≥ 1).
        boundary_steps: bisection steps per constraint boundary (a scan cell / 2^steps).
        max_iter: most gradient steps.
        tol: the loop stops when every start moves less than this in log P_w.
        optimizer: the optax transformation of the ascent, minimising −η on
            v = (log P_w − start)/(half a scan cell); default
            :func:`optimize._step.default_optimizer` (a sign step). Pass the same object
            each call to reuse the compiled optax step.
        callback: ``callback(stage, done, total, best)`` for progress lines
            (stages ``"scan"``, ``"boundaries"``, ``"ascent"``).
        runner: how the search's compiled programs are run (:data:`jaxwheel.Runner`;
            default :func:`jaxwheel.direct_call`).

    Returns:
        An :class:`OptimumResult`; ``result.P_w_opt`` is None when no admissible design
        exists in the bounds.

    >>> import jaxwheel as jw
    >>> from jaxwheel.optimize import EtaAtSlip, optimal_pressure
    >>> soil, wheels, load = jw.paper_case()
    >>> res = optimal_pressure(soil, wheels[2], load, EtaAtSlip(0.2), (3e3, 1e4), torque="tread")
    >>> res.valid and 3e3 < res.P_w_opt < 1e4
    True
    """
    p_lo, p_hi = check_bounds("P_w", *bounds)
    _check_counts(n_scan=(n_scan, 4), n_starts=(n_starts, 1), boundary_steps=(boundary_steps, 1))
    soil, wheel, load, objective, options, dtype = prepare(soil, wheel, load, objective, options, torque)
    batch = Batcher(n_starts, objective, soil, wheel, load, ("P_w",), options, dtype, runner,
                    (max_sinkage, max_slip))  # fmt: skip
    u_scan = np.linspace(math.log(p_lo), math.log(p_hi), n_scan)
    ev_scan, scan = _scan(batch, objective, u_scan, callback)
    common = common_fields(objective, options, ("P_w",), {"P_w": (p_lo, p_hi)}, scan)
    runs = _runs(scan["admissible"], scan["rigid"])
    if not runs:
        message = _no_admissible_message(u_scan, scan["violated"], p_lo, p_hi)
        return no_optimum(common, batch.evaluations, np.zeros((0, 1)), message)

    chosen = _starts(runs, scan["score"], n_starts)
    lo_edge, hi_edge = _boundaries(
        batch, runs, chosen, u_scan, ev_scan, scan["rigid"], boundary_steps, callback
    )
    u_lo = np.array([[e[0]] for e in lo_edge])
    u_hi = np.array([[e[0]] for e in hi_edge])
    u_start = np.clip(np.array([[u_scan[j]] for j in chosen]), u_lo, u_hi)

    # Step scale: half a scan cell in log P_w.
    scale = np.full((n_starts, 1), 0.5 * (u_scan[-1] - u_scan[0]) / (n_scan - 1))
    optimizer = default_optimizer() if optimizer is None else optimizer
    hist = ascent(batch, u_start, u_lo, u_hi, scale, 0.0, max_iter, tol, callback, optimizer)
    return _answer(common, hist, batch.evaluations, u_start, (lo_edge, hi_edge), tol, objective)


def _answer(common, hist, evaluations, u_start, edges, tol, objective) -> OptimumResult:
    """Stage 4's answer: the best admissible iterate, with the constraints (or bounds)
    named at its interval's edges when it sits on one (within ``max(10·tol, 1e-9)``)."""
    at = best_iterate(hist)
    if at is None:  # the ascent met no admissible point (cannot happen with admissible
        # starts, kept as a guard): report the failure.
        message = "the gradient loop met no admissible design"
        return no_optimum(common, evaluations, np.exp(u_start), message, hist)
    it, k = at
    atol = max(10 * tol, 1e-9)
    active: list[str] = []
    for edge in edges:  # (u at the edge, names failing beyond it) of each start, by side
        if abs(hist["u"][it, k, 0] - edge[k][0]) <= atol:
            active += edge[k][1]
    return optimum(common, hist, at, active, evaluations, np.exp(u_start), objective, " Pa")


def objective_curve(
    soil: Soil,
    wheel: Wheel,
    load: Load,
    objective: Objective,
    pressures: Sequence[float],
    *,
    options: ModelOptions = DEFAULT_OPTIONS,
    torque: str | None = None,
    max_sinkage: float = float("inf"),
    max_slip: float = float("inf"),
    lanes: int = 2,
    runner: Runner = direct_call,
) -> dict[str, np.ndarray]:
    """The objective and the constraint flags at each pressure [Pa] (for plots, checks):
    :func:`optimize.objective_grid` over ``{"P_w": pressures}``.

    ``lanes`` pressures are evaluated at a time by the searches' objective program; the
    default, 2, is :func:`optimal_pressure`'s default ``n_starts``, so that the two
    share one compilation; ``runner`` as there.
    """
    return objective_grid(
        soil, wheel, load, objective, {"P_w": pressures}, options=options, torque=torque,
        max_sinkage=max_sinkage, max_slip=max_slip, lanes=lanes, runner=runner,
    )  # fmt: skip
