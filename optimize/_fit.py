"""Soil parameters from single-wheel test data: weighted nonlinear least squares.

The problem (:mod:`optimize._fit_problem`): rows i (one steady-state run each: load W_i,
slip s_i) measure some of drawbar pull DP, torque T and sinkage z; minimise the weighted
sum of squares S(θ) over the fitted soil parameters θ (any of k_c, k_phi, n, c, phi, k,
lam, a_0, a_1; the rest fixed), on the unconstrained coordinates of
:mod:`optimize._param_maps`. :func:`fit_soil` runs the stages:

1. multi-start (:mod:`optimize._screen`): the guess plus ``n_starts − 1`` seeded
   perturbations of it in u (``spread`` standard deviations per coordinate: a factor
   e^spread for the log parameters), each run for ``adam_steps`` steps of
   :func:`optax.adam`;
2. Levenberg–Marquardt (:mod:`optimize._lm`) on the Gauss–Newton model JᵀJ from the
   ``lm_starts`` best of them; the lowest S wins;
3. quantities without σ: σ_q² = SSR_q / (m_q − p·m_q/m) (the residual variance with
   the degrees of freedom shared out by count), then LM again with the new weights,
   until the σ_q change by less than 1 % (at most ``reweight_rounds`` times). With one
   quantity this is the classical scaling of (JᵀWJ)⁻¹ by s² = χ²/(m − p);
4. inference at the optimum (:mod:`optimize._identifiability`): covariance, standard
   errors and the parameters the data cannot tell apart, in a :class:`FitResult`.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable, Sequence

import numpy as np

import jaxwheel as jw

from ._data import FIT_QUANTITIES, WheelData
from ._fit_problem import Problem, build_problem
from ._fit_result import FitResult
from ._identifiability import IdentifiabilityWarning, identifiability
from ._lm import levenberg_marquardt
from ._param_maps import DEFAULT_PARAMS, PARAM_NAMES
from ._screen import adam_phase
from ._wheel_groups import as_list, concat_data

__all__ = ["DEFAULT_PARAMS", "PARAM_NAMES", "FitOptions", "FitResult", "IdentifiabilityWarning", "fit_soil"]


@dataclasses.dataclass(frozen=True)
class FitOptions:
    """Settings of :func:`fit_soil` (structure and tolerances; no physics).

    Attributes:
        n_starts: multi-start points, the guess included (1 = start at the guess only).
        spread: standard deviation of the start perturbations in the unconstrained
            coordinates (log for positive parameters: a factor e^spread).
        adam_steps: optax Adam steps per start (0 skips the first-order phase).
        adam_lr: Adam learning rate in the unconstrained coordinates.
        lm_starts: how many of the best starts Levenberg–Marquardt refines.
        lm_max_iter: LM iterations per run.
        gtol: stop when max_j |cos(r, J_j)| ≤ gtol (MINPACK's scale-free gradient test).
        ftol: stop when a step lowers S by less than ftol·S.
        xtol: stop when the step ‖h‖ ≤ xtol (‖u‖ + xtol).
        reweight_rounds: σ re-estimation rounds for quantities without σ.
        corr_warn: warn when |correlation| of two fitted parameters exceeds this.
        cond_warn: flag as not identifiable the parameters of an eigenvector of JᵀWJ
            (scaled to unit diagonal) whose eigenvalue is below ``cond_warn`` times the
            largest: the data determine that combination more than ~300× worse than
            an orthogonal design would. Below ``null_tol`` the combination is not
            determined at all and its parameters get infinite standard errors.
        null_tol: see ``cond_warn``.
        edge_tol: warn about a row whose dimensionless margin to a validity edge
            ((max_load − W)/W, (h − δ_t)/h or 1 − η) is below this at the optimum: the
            row sits on the edge of its condition, a small change of the parameters
            leaves it without a model value, and the fit's minimum may be held there by
            that edge rather than by the data (the design searches' 10⁻³ rule for an
            active constraint).
        seed: seed of the start perturbations.
    """

    n_starts: int = 6
    spread: float = 1.0
    adam_steps: int = 60
    adam_lr: float = 0.05
    lm_starts: int = 3
    lm_max_iter: int = 200
    gtol: float = 1e-10
    ftol: float = 1e-14
    xtol: float = 1e-12
    reweight_rounds: int = 4
    corr_warn: float = 0.99
    cond_warn: float = 1e-5
    null_tol: float = 1e-13
    edge_tol: float = 1e-3
    seed: int = 0

    def __post_init__(self) -> None:
        for name, lo in (("n_starts", 1), ("adam_steps", 0), ("lm_starts", 1), ("lm_max_iter", 1)):
            v = getattr(self, name)
            if not isinstance(v, int) or v < lo:
                raise ValueError(f"FitOptions.{name} = {v!r} must be an integer >= {lo}")
        for name in ("spread", "adam_lr", "gtol", "ftol", "xtol", "edge_tol"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"FitOptions.{name} = {v!r} must be a finite number >= 0")
        if not 0 < self.corr_warn <= 1:
            raise ValueError(f"FitOptions.corr_warn = {self.corr_warn!r} is outside the valid range (0, 1]")


def _lm(prob: Problem, u0: np.ndarray, opts: FitOptions):
    return levenberg_marquardt(prob.residuals_at_u, u0, opts.lm_max_iter, opts.gtol, opts.ftol, opts.xtol)


def _check_names(params: Sequence[str]) -> tuple[str, ...]:
    names = tuple(params)
    unknown = [n for n in names if n not in PARAM_NAMES]
    if unknown or not names:
        raise ValueError(f"params = {list(names)!r}: unknown name(s) {unknown}; valid: {list(PARAM_NAMES)}")
    if len(set(names)) != len(names):
        raise ValueError(f"params = {list(names)!r} repeats a name")
    return names


def _check_start(prob: Problem, u_guess: np.ndarray, d: WheelData) -> None:
    """A ValueError naming the first row where the starting soil has no equilibrium."""
    r0, J0, *_, flags = prob.at_u(u_guess)
    if np.all(np.isfinite(r0)) and np.all(np.isfinite(J0)):
        return
    bad = np.flatnonzero(~(flags[:, 0] & flags[:, 1]))
    first = int(bad[0]) if bad.size else 0
    raise ValueError(
        f"fit_soil: the model has no equilibrium for the starting soil at {bad.size} row(s) "
        f"(first: row {first}, load {d.load_N[first]:.4g} N, slip {d.slip[first]:.4g}): "
        f"choose another starting soil"
    )


def _screen(prob, u_guess, options: FitOptions, say):
    """Stage 1: Adam from the guess and its seeded perturbations; finite ones, best first."""
    rng = np.random.default_rng(options.seed)
    p = u_guess.size
    starts = [u_guess] + [
        u_guess + options.spread * rng.standard_normal(p) for _ in range(options.n_starts - 1)
    ]
    screened = []
    for k, u0 in enumerate(starts):
        u1, c1 = adam_phase(prob, u0, options)
        screened.append((c1, k, u1))
        if options.adam_steps and math.isfinite(c1):
            say(f"start {k + 1}/{len(starts)}: cost {c1:.6g} after {options.adam_steps} Adam steps")
        elif not math.isfinite(c1):
            say(f"start {k + 1}/{len(starts)}: the model has no solution there; dropped")
    screened = sorted((s for s in screened if math.isfinite(s[0])), key=lambda s: s[0])
    if not screened:
        raise ValueError("fit_soil: no start point has a model solution")
    return screened


def _refine(prob, screened, options: FitOptions, say):
    """Stage 2: LM from the best starts. Returns (best run, how many reached its cost, runs)."""
    runs = []
    for _c1, k, u1 in screened[: options.lm_starts]:
        u2, c2, ok, why, its = _lm(prob, u1, options)
        runs.append((c2, ok, why, its, u2, k))
        say(f"LM from start {k + 1}: cost {c2:.6g} after {its} iterations ({why})")
    runs.sort(key=lambda x: x[0])
    best = runs[0]
    agree = sum(1 for x in runs if math.isfinite(x[0]) and x[0] <= best[0] * (1 + 1e-6) + 1e-300)
    return best, agree, len(runs)


def _estimate_sigma(prob: Problem, u_best, estimated, scale_q, sigma_q: dict[int, float]) -> float:
    """Set σ_q from the residuals at u_best; return the largest relative change."""
    vec, _ = prob.params.from_u(u_best)
    r, _, _, _ = prob.residuals(vec)
    raw = r * prob.scale
    m, p = prob.y.size, len(prob.params.names)
    change = 0.0
    for qi in estimated:
        sel = prob.obs_q == qi
        m_q = int(sel.sum())
        dof_q = m_q - p * m_q / m
        new = max(math.sqrt(float(np.sum(raw[sel] ** 2)) / dof_q), 1e-10 * scale_q[qi])
        change = max(change, abs(new / sigma_q[qi] - 1) if qi in sigma_q else math.inf)
        sigma_q[qi] = new
        prob.scale[sel] = new
    return change


def _reweight(prob, best, estimated, scale_q, options: FitOptions, say):
    """Stage 3: σ of quantities without one, then LM again with those weights."""
    u_best, best_cost, converged, why, its = best
    sigma_q: dict[int, float] = {}
    if estimated:
        for _round in range(max(options.reweight_rounds, 1)):
            if _estimate_sigma(prob, u_best, estimated, scale_q, sigma_q) < 1e-2 or len(estimated) == 1:
                break
            u_best, best_cost, converged, why, its = _lm(prob, u_best, options)
            say(f"reweighted (σ from residuals): cost {best_cost:.6g} after {its} LM iterations ({why})")
        else:
            _estimate_sigma(prob, u_best, estimated, scale_q, sigma_q)
    return (u_best, best_cost, converged, why, its), sigma_q


def _row_notes(flags: np.ndarray) -> list[str]:
    """Rows the model flags at the optimum, in the words of :data:`jaxwheel.REASONS`."""
    row_valid = flags[:, 0] & flags[:, 1] & ~flags[:, 2] & ~flags[:, 3]
    if np.all(row_valid):
        return []
    reasons = [
        f"{int(flags[:, col].sum())} row(s) {jw.REASONS[code].label}"
        for col, code in ((2, "bottomed_out"), (3, "eta_exceeds_one"))
        if np.any(flags[:, col])
    ]
    return ["at the optimum the model flags " + ", ".join(reasons or ["some rows as invalid"])]


#: The validity edges with a smooth margin, in the column order of ``Problem.evaluate``'s
#: margins, with the margin's formula for the note.
EDGE_MARGINS: tuple[tuple[str, str], ...] = (
    ("static_equilibrium", "(max_load - W)/W"),
    ("bottomed_out", "(h - delta_t)/h"),
    ("eta_exceeds_one", "1 - eta"),
)


def _row_edge_notes(d: WheelData, flags: np.ndarray, margins: np.ndarray, tol: float) -> list[str]:
    """Rows within ``tol`` of a validity edge at the optimum, each named with its load,
    slip and the condition (a row the model already flags is :func:`_row_notes`'s)."""
    holds = (flags[:, 0], ~flags[:, 2], ~flags[:, 3])
    notes = []
    for col, (code, formula) in enumerate(EDGE_MARGINS):
        for i in np.flatnonzero(holds[col] & (margins[:, col] < tol)):
            m = margins[i, col]
            # Below 1e-10 the margin is the rounding of a difference of O(1) numbers.
            shown = f"= {m:.2g}" if m >= 1e-10 else "< 1e-10, zero to rounding"
            notes.append(
                f"row {i} (load {d.load_N[i]:.4g} N, slip {d.slip[i]:.4g}) sits on the edge of "
                f"{code} at the optimum (margin {formula} {shown}; tolerance {tol:g}): a "
                f"small change of the parameters flags it ({jw.REASONS[code].label}); the minimum "
                f"may be held there by that edge, where the linearised stderr is not reliable"
            )
    return notes


def _edge_notes(prob: Problem, u_best, vec) -> list[str]:
    return [
        f"{nm} ran to the edge of its range ({vec[PARAM_NAMES.index(nm)]:.4g}): the data push it "
        f"against a bound of the parametrisation; its linearised stderr is not reliable there"
        for nm, frac in prob.params.edge_fractions(u_best).items()
        if frac < 1e-4
    ]


def _residual_summary(d: WheelData, y_model, sigma_q):
    """Model, residuals and RMS per quantity, and the σ used per quantity."""
    model = {q: y_model[:, FIT_QUANTITIES.index(q)].copy() for q in d.quantities}
    residuals = {q: model[q] - d.values[q] for q in d.quantities}
    rms = {}
    for q in d.quantities:
        res = residuals[q][np.isfinite(residuals[q])]
        if res.size:
            rms[q] = float(np.sqrt(np.mean(res**2)))
    sigma_out = {
        q: (sigma_q[FIT_QUANTITIES.index(q)] if FIT_QUANTITIES.index(q) in sigma_q else None)
        for q in d.quantities
        if q in rms
    }
    return model, residuals, rms, sigma_out


def _result(prob, d, final, agree, n_runs, sigma_q, estimated, options, model_options, warn):
    """Stage 4: inference at the optimum, as a :class:`FitResult`."""
    u_best, _cost, converged, why, _its = final
    names = prob.params.names
    vec, _ = prob.params.from_u(u_best)
    r, Jp, y_model, flags = prob.residuals(vec)
    margins = prob.evaluate(vec)[3]
    cost = 0.5 * float(r @ r)
    stderr, corr, cov, flagged, notes = identifiability(names, Jp, vec, prob.params.base, options)
    on_edge = _row_edge_notes(d, flags, margins, options.edge_tol)
    notes += _edge_notes(prob, u_best, vec) + on_edge + _row_notes(flags)
    model, residuals, rms, sigma_out = _residual_summary(d, y_model, sigma_q)
    if warn and (flagged or on_edge or any("correlated" in x for x in notes)):
        warnings.warn("fit_soil: " + "; ".join(notes), IdentifiabilityWarning, stacklevel=3)
    m, p = prob.y.size, len(names)
    return FitResult(
        params={nm: float(vec[PARAM_NAMES.index(nm)]) for nm in names},
        stderr={nm: float(stderr[k]) for k, nm in enumerate(names)},
        correlation=corr,
        covariance=cov,
        soil=jw.Soil(**{nm: float(vec[i]) for i, nm in enumerate(PARAM_NAMES)}),
        rms=rms,
        sigma=sigma_out,
        converged=bool(converged and math.isfinite(cost)),
        message=f"{why}; {agree} of {n_runs} LM runs reached the best cost",
        cost=cost,
        dof=m - p,
        chi2_reduced=(2 * cost / (m - p)) if not estimated and m > p else None,
        non_identifiable=flagged,
        warnings=tuple(notes),
        n_rows=prob.n,
        model=model,
        residuals=residuals,
        row_valid=flags[:, 0] & flags[:, 1] & ~flags[:, 2] & ~flags[:, 3],
        data=d,
        model_options=model_options,
    )


def _check_planar(d: WheelData) -> None:
    """fit_soil fits the slip-angle-0 model: say so for 3-D rows instead of failing later."""
    extra = [q for q in d.quantities if q not in FIT_QUANTITIES]
    angled = d.slip_angle is not None and bool(np.any(np.asarray(d.slip_angle) != 0))
    if extra or angled:
        what = f"measures {extra}" if extra else "has rows at slip angle != 0"
        raise ValueError(
            f"fit_soil: {d.source} {what}; fit_soil fits {list(FIT_QUANTITIES)} at slip angle 0 "
            "(select those rows and columns, or see docs/scripts/cmu_3d_validation.py for the 3-D fit)"
        )


def fit_soil(
    data: WheelData | Sequence[WheelData],
    wheel: jw.Wheel | Sequence[jw.Wheel],
    soil_guess: jw.Soil,
    params: Sequence[str] = DEFAULT_PARAMS,
    options: FitOptions = FitOptions(),  # noqa: B008 (frozen, hashable)
    model_options: jw.ModelOptions = jw.ModelOptions(),  # noqa: B008
    *,
    progress: Callable[[str], None] | None = None,
    warn: bool = True,
) -> FitResult:
    """Fit soil parameters to single-wheel test data by weighted nonlinear least squares.

    Args:
        data: the test rows (:class:`WheelData`), or several data sets, one per wheel
            (e.g. two rigid wheel widths, which is what separates k_c from k_phi for a
            rigid wheel: there the model depends on them only through k_c/b + k_phi).
        wheel: the wheel of each data set (all rigid or all flexible).
        soil_guess: the starting soil; the fields not fitted stay at these values.
        params: names of the fitted parameters (``PARAM_NAMES``).
        options: optimiser settings (:class:`FitOptions`).
        model_options: the model readings (torque, braking; ``jaxwheel.ModelOptions``).
        progress: called with one line of text per stage (the CLI prints them).
        warn: issue an :class:`IdentifiabilityWarning` when parameters are not identifiable.

    Returns:
        A :class:`FitResult` (values, standard errors, correlations, RMS residuals,
        convergence, identifiability warnings).

    The fit runs in JAX's default float dtype: switch ``jax_enable_x64`` on (the CLI
    does). In float32 the model is good to ~1e-7 relative and the tight default
    tolerances may end on the iteration limit (``converged = False``).

    Raises:
        ValueError: unknown or repeated parameter names, fewer measurements than
            parameters (or not more, when some σ must be estimated), a starting soil for
            which the model has no solution at some rows.

    >>> import jaxwheel as jw
    >>> from jaxwheel.optimize import synthetic_data, fit_soil, FitOptions
    >>> wheel = jw.Wheel.rigid_wheel(D=0.2, b=0.1)
    >>> soil = jw.paper_soil()
    >>> d = synthetic_data(soil, wheel, [40.0, 60.0], [-0.3, 0.1, 0.4, 0.7],
    ...                    quantities=("drawbar_N", "sinkage_m"))
    >>> fit = fit_soil(d, wheel, soil.replace(k_phi=6e5), params=("k_phi", "a_1"),
    ...                options=FitOptions(n_starts=1, adam_steps=0))
    >>> abs(fit.params["k_phi"] / 8.14e5 - 1) < 1e-4
    True
    """
    names = _check_names(params)
    say = progress or (lambda _msg: None)
    datas = as_list(data, WheelData)
    wheels = as_list(wheel, jw.Wheel)
    if len(datas) != len(wheels):
        raise ValueError(f"fit_soil: {len(datas)} data sets but {len(wheels)} wheels")
    for w in wheels:
        w.validate()
    soil_guess.validate()
    d = concat_data(datas)
    _check_planar(d)
    base = np.asarray([float(np.asarray(getattr(soil_guess, nm))) for nm in PARAM_NAMES])
    counts = [x.n_rows for x in datas]
    prob, estimated, scale_q = build_problem(d, wheels, counts, names, base, model_options)
    u_guess = prob.params.to_u(base)
    _check_start(prob, u_guess, d)
    say(
        f"fitting {', '.join(names)} to {prob.y.size} measurements in {d.n_rows} rows "
        f"({', '.join(d.quantities)}); braking={model_options.braking}, torque={model_options.torque}"
    )
    screened = _screen(prob, u_guess, options, say)
    (best_cost, converged, why, its, u_best, _k), agree, n_runs = _refine(prob, screened, options, say)
    final, sigma_q = _reweight(
        prob, (u_best, best_cost, converged, why, its), estimated, scale_q, options, say
    )
    return _result(prob, d, final, agree, n_runs, sigma_q, estimated, options, model_options, warn)
