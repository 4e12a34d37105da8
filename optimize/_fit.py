"""Soil parameters from single-wheel test data: weighted nonlinear least squares.

The problem. Rows i (one steady-state run each: load W_i, slip s_i) measure some of the
quantities q ∈ {drawbar pull DP, torque T, sinkage z}. For the fitted parameters θ (any
of k_c, k_phi, n, c, phi, k, lam, a_0, a_1; the rest fixed) minimise

    S(θ) = ½ Σ_iq [(m_q(θ; W_i, s_i) − y_iq) / σ_iq]²

where m_q is the jaxwheel model (:func:`jaxwheel.performance`, one row per lane of a
batched ``Load``) and σ_iq the measurement's standard deviation: given in the data, or,
for a quantity without σ, one σ_q per quantity estimated from its residuals (below).

Parametrisation. The optimiser works on unconstrained coordinates u: the positive
parameters k_c, k_phi, c, k are log-parametrised (so k_c ≥ 0 is kept positive too);
n ∈ (0, 3) (eq 2's factor 3 − n), phi ∈ (0, π/2) and lam ∈ (0, 1) by a logistic map;
the stress-peak pair keeps a_0 ± |a_1| ∈ (0, 1) (θ_m within the contact patch for every slip, eq 8): with both
fitted, a_0 − a_1 and a_0 + a_1 are each a logistic of one coordinate; with a_1 alone,
a_1 = m·tanh(u) with m = min(a_0, 1 − a_0); with a_0 alone, a_0 = |a_1| + (1 − 2|a_1|)·σ(u).

Optimiser. Exact derivatives of every model output with respect to every soil field come
from one compiled function: per row, a reverse-mode VJP with the three output basis
vectors (implicit differentiation through the static and dynamic solves, so no forward
mode; the cost is three backward passes per row, independent of how many parameters
are fitted). From them, on the host:

1. multi-start: the guess plus ``n_starts − 1`` seeded perturbations of it in u
   (``spread`` standard deviations per coordinate: a factor e^spread for the log
   parameters), each run for ``adam_steps`` steps of :func:`optax.adam` on the exact
   gradient ∇S = J_uᵀ r, backtracking where the model has no solution (NaN);
2. Levenberg–Marquardt (Marquardt's diagonal scaling, Nielsen's damping update) on the
   Gauss–Newton model JᵀJ from the ``lm_starts`` best of them; the lowest S wins. LM is
   the workhorse near a minimum; Adam only screens the basin (a first-order method is
   slow on the ill-conditioned valleys these fits have).
3. quantities without σ: σ_q² = SSR_q / (m_q − p·m_q/m) (the residual variance with
   the degrees of freedom shared out by count), then LM again with the new weights,
   until the σ_q change by less than 1 % (at most ``reweight_rounds`` times). With one
   quantity this is the classical scaling of (JᵀWJ)⁻¹ by s² = χ²/(m − p).

Uncertainty. At the optimum, Cov(θ) = (J_θᵀ W J_θ)⁻¹ with J_θ the Jacobian with respect
to the physical parameters (Gauss–Newton; linearised, so the standard errors are
first-order). Directions the data do not determine (JᵀWJ singular or ill-conditioned
after scaling to unit diagonal; a parameter with no effect; |correlation| above
``corr_warn``) are named in ``FitResult.warnings`` and an :class:`IdentifiabilityWarning`;
parameters on a null direction get an infinite standard error, never a made-up number.

References: Levenberg (1944), Marquardt (1963); Nielsen (1999) "Damping parameter in
Marquardt's method", IMM-REP-1999-05; Bates & Watts (1988) "Nonlinear regression
analysis", ch. 2 (linearised inference).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import warnings
from collections.abc import Callable, Sequence

import jax
import jax.numpy as jnp
import numpy as np
import optax

import jaxwheel as jw

from ._data import QUANTITIES, WheelData

#: Soil parameter names, the vector order used throughout (CLI, JSON, Python).
PARAM_NAMES: tuple[str, ...] = ("k_c", "k_phi", "n", "c", "phi", "k", "lam", "a_0", "a_1")
#: Fitted by default.
DEFAULT_PARAMS: tuple[str, ...] = ("k_c", "k_phi", "a_1")
#: SI unit of each parameter (phi in rad).
PARAM_UNITS: dict[str, str] = {
    "k_c": "N/m^(n+1)",
    "k_phi": "N/m^(n+2)",
    "n": "-",
    "c": "Pa",
    "phi": "rad",
    "k": "m",
    "lam": "-",
    "a_0": "-",
    "a_1": "-",
}
#: Model output per measured quantity (a field of :class:`jaxwheel.Performance`).
_OUTPUT = {"drawbar_N": "DP", "torque_Nm": "T", "sinkage_m": "z"}
_LOG = ("k_c", "k_phi", "c", "k")
#: n < 3: eq 2's factor (3 − n) (and the rigid closed form) change sign at n = 3.
_INTERVAL = {"n": (0.0, 3.0), "phi": (0.0, math.pi / 2), "lam": (0.0, 1.0)}
#: Fraction of a bound kept clear when a guess on the bound is mapped to u.
_EDGE = 1e-6


class IdentifiabilityWarning(UserWarning):
    """The data cannot tell some fitted parameters apart (see ``FitResult.warnings``)."""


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
    seed: int = 0

    def __post_init__(self) -> None:
        for name, lo in (("n_starts", 1), ("adam_steps", 0), ("lm_starts", 1), ("lm_max_iter", 1)):
            v = getattr(self, name)
            if not isinstance(v, int) or v < lo:
                raise ValueError(f"FitOptions.{name} = {v!r} must be an integer >= {lo}")
        for name in ("spread", "adam_lr", "gtol", "ftol", "xtol"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"FitOptions.{name} = {v!r} must be a finite number >= 0")
        if not 0 < self.corr_warn <= 1:
            raise ValueError(f"FitOptions.corr_warn = {self.corr_warn!r} is outside the valid range (0, 1]")


@dataclasses.dataclass(frozen=True)
class FitResult:
    """The outcome of :func:`fit_soil`. SI units (phi in rad).

    Attributes:
        params: fitted value per fitted parameter name, in the order asked for.
        stderr: standard error per fitted parameter (Gauss–Newton, linearised); ``inf``
            for a parameter on a direction the data do not determine.
        correlation: correlation matrix of the fitted parameters, in ``params`` order
            (NaN where a standard error is infinite).
        covariance: covariance matrix, same order.
        soil: the full soil at the optimum (fixed fields as given).
        rms: RMS residual (model − measured) per measured quantity [SI].
        sigma: the σ used per quantity: ``None`` where the data gave σ per row, else the
            σ_q estimated from the residuals [SI].
        converged: the optimiser stopped on a tolerance (not on its iteration limit) at a
            finite cost.
        message: why the optimiser stopped, and how the starts agreed.
        cost: S = ½ Σ r² at the optimum (weighted residuals).
        dof: degrees of freedom m − p.
        chi2_reduced: 2S/(m − p) when every quantity has given σ (≈ 1 for a model that
            explains the data within the stated errors), else ``None``.
        non_identifiable: fitted parameters the data cannot tell apart.
        warnings: plain-language warnings (identifiability, flagged rows).
        n_rows: number of data rows.
        model: model prediction per quantity at every row [SI].
        residuals: model − measured per quantity at every row (NaN where not measured).
        row_valid: model validity flag per row at the optimum.
        data: the data fitted (rows concatenated in input order).
        model_options: the :class:`jaxwheel.ModelOptions` used.
    """

    params: dict[str, float]
    stderr: dict[str, float]
    correlation: np.ndarray
    covariance: np.ndarray
    soil: jw.Soil
    rms: dict[str, float]
    sigma: dict[str, float | None]
    converged: bool
    message: str
    cost: float
    dof: int
    chi2_reduced: float | None
    non_identifiable: tuple[str, ...]
    warnings: tuple[str, ...]
    n_rows: int
    model: dict[str, np.ndarray]
    residuals: dict[str, np.ndarray]
    row_valid: np.ndarray
    data: WheelData
    model_options: jw.ModelOptions

    def table(self) -> str:
        """A plain-text table of values ± standard errors (phi also in degrees)."""
        lines = [f"{'param':<7}{'value':>14} {'stderr':>12} {'rel':>10}  unit"]
        for name, v in self.params.items():
            se = self.stderr[name]
            rel = se / abs(v) if v != 0 else math.inf
            rel_s = f"{100 * rel:9.3g}%" if math.isfinite(rel) else f"{'inf':>10}"
            lines.append(f"{name:<7}{v:14.6g} {se:12.4g} {rel_s}  {PARAM_UNITS[name]}")
            if name == "phi":
                lines.append(f"{'':<7}{math.degrees(v):14.6g} {math.degrees(se):12.4g} {'':>10}  deg")
        return "\n".join(lines)

    def to_json(self) -> dict:
        """The ``jaxwheel-fit/1`` record (JSON-ready; ``null`` for inf/NaN)."""

        def num(x):
            x = float(x)
            return x if math.isfinite(x) else None

        soil = {name: float(np.asarray(getattr(self.soil, name))) for name in PARAM_NAMES}
        return {
            "schema": "jaxwheel-fit/1",
            "params": {k: num(v) for k, v in self.params.items()},
            "stderr": {k: num(v) for k, v in self.stderr.items()},
            "correlation": [[num(x) for x in row] for row in np.asarray(self.correlation)],
            "rms": {k: num(v) for k, v in self.rms.items()},
            "converged": bool(self.converged),
            "n_rows": int(self.n_rows),
            "soil": soil,
            "sigma": {k: (None if v is None else num(v)) for k, v in self.sigma.items()},
            "cost": num(self.cost),
            "dof": int(self.dof),
            "chi2_reduced": None if self.chi2_reduced is None else num(self.chi2_reduced),
            "non_identifiable": list(self.non_identifiable),
            "warnings": list(self.warnings),
            "message": self.message,
            "model_options": self.model_options.as_dict(),
            "units": {k: PARAM_UNITS[k] for k in self.params},
        }


# ----------------------------------------------------------------------------------
# The compiled model: outputs and their exact derivatives w.r.t. all nine soil fields.


def _soil_from_vector(vec: jax.Array) -> jw.Soil:
    return jw.Soil(**{name: vec[i] for i, name in enumerate(PARAM_NAMES)})


@functools.partial(jax.jit, static_argnames=("options",))
def _outputs_and_jacobian(soil_vec, wheel, W, slip, options):
    """Per row: (DP, T, z), their gradients w.r.t. the soil vector, and validity flags.

    Returns ``y`` (N, 3), ``J`` (N, 3, 9) and ``flags`` (N, 4): static_feasible,
    dynamic_found, bottomed_out, eta_exceeds_one. Compiled once per row count, wheel
    kind (rigid flag) and model options, whatever the data or the fitted subset.
    """

    def row(w, W_i, s_i):
        def f(vec):
            p = jw.performance(_soil_from_vector(vec), w, jw.Load(W=W_i), s_i, options)
            v = p.validity
            flags = jnp.stack([v.static_feasible, v.dynamic_found, v.bottomed_out, v.eta_exceeds_one])
            return jnp.stack([p.DP, p.T, p.z]), flags

        y, vjp, flags = jax.vjp(f, soil_vec, has_aux=True)
        (J,) = jax.vmap(vjp)(jnp.eye(3, dtype=y.dtype))
        return y, J, flags

    return jax.vmap(row)(wheel, W, slip)


def _pad(n: int) -> int:
    """Rows are padded to a multiple of 16 so data sets of similar size share a compile."""
    return max(16, -(-n // 16) * 16)


@dataclasses.dataclass
class _Problem:
    """Host-side data of one fit: rows, weights, transform."""

    names: tuple[str, ...]
    base: np.ndarray  # (9,) physical soil vector (guess; fixed values stay)
    wheel: jw.Wheel  # leaves of shape (N_pad,)
    W: np.ndarray
    slip: np.ndarray
    n: int
    obs_row: np.ndarray  # index of the row of each measurement
    obs_q: np.ndarray  # index (0..2) of its quantity
    y: np.ndarray  # measured value
    sigma_given: np.ndarray  # σ of each measurement, NaN where the quantity has none
    scale: np.ndarray  # σ used per measurement (given, or σ_q)
    options: jw.ModelOptions
    n_evals: int = 0

    # --- parameter transform u <-> physical ----------------------------------------
    def to_u(self, vec: np.ndarray) -> np.ndarray:
        u = []
        idx = {n: i for i, n in enumerate(PARAM_NAMES)}
        for name in self.names:
            v = float(vec[idx[name]])
            if name in _LOG:
                if not v > 0:
                    raise ValueError(
                        f"soil_guess.{name} = {v!r}: a fitted {name} is log-parametrised and "
                        f"needs a starting value > 0 (use --set {name}=VALUE)"
                    )
                u.append(math.log(v))
            elif name in _INTERVAL:
                lo, hi = _INTERVAL[name]
                t = min(max((v - lo) / (hi - lo), _EDGE), 1 - _EDGE)
                u.append(math.log(t / (1 - t)))
            elif name == "a_0":
                a_1 = float(vec[idx["a_1"]])
                if "a_1" in self.names:
                    t = min(max(v - a_1, _EDGE), 1 - _EDGE)
                else:
                    width = 1 - 2 * abs(a_1)
                    if width <= 0:
                        raise ValueError(f"a_0 cannot be fitted with |a_1| = {abs(a_1)!r} >= 0.5 fixed")
                    t = min(max((v - abs(a_1)) / width, _EDGE), 1 - _EDGE)
                u.append(math.log(t / (1 - t)))
            elif name == "a_1":
                a_0 = float(vec[idx["a_0"]])
                if "a_0" in self.names:
                    t = min(max(a_0 + v, _EDGE), 1 - _EDGE)
                    u.append(math.log(t / (1 - t)))
                else:
                    m = min(a_0, 1 - a_0)
                    if m <= 0:
                        raise ValueError(f"a_1 cannot be fitted with a_0 = {a_0!r} fixed (needs 0 < a_0 < 1)")
                    t = min(max(v / m, -1 + _EDGE), 1 - _EDGE)
                    u.append(math.atanh(t))
        return np.asarray(u, np.float64)

    def from_u(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Physical soil vector (9,) and G = d(fitted physical)/du (p×p)."""
        vec = self.base.copy()
        p = len(self.names)
        G = np.zeros((p, p))
        idx = {n: i for i, n in enumerate(PARAM_NAMES)}
        pos = {n: k for k, n in enumerate(self.names)}
        sig = lambda x: 1.0 / (1.0 + math.exp(-x)) if x >= 0 else math.exp(x) / (1.0 + math.exp(x))  # noqa: E731
        for k, name in enumerate(self.names):
            x = float(u[k])
            if name in _LOG:
                v = math.exp(min(max(x, -700.0), 700.0))  # a wild trial step: the model rejects it
                vec[idx[name]], G[k, k] = v, v
            elif name in _INTERVAL:
                lo, hi = _INTERVAL[name]
                t = sig(x)
                vec[idx[name]], G[k, k] = lo + (hi - lo) * t, (hi - lo) * t * (1 - t)
        if "a_0" in pos and "a_1" in pos:
            k0, k1 = pos["a_0"], pos["a_1"]
            lo_, hi_ = sig(float(u[k0])), sig(float(u[k1]))  # a_0 − a_1, a_0 + a_1
            vec[idx["a_0"]], vec[idx["a_1"]] = (lo_ + hi_) / 2, (hi_ - lo_) / 2
            dlo, dhi = lo_ * (1 - lo_), hi_ * (1 - hi_)
            G[k0, k0], G[k0, k1] = dlo / 2, dhi / 2
            G[k1, k0], G[k1, k1] = -dlo / 2, dhi / 2
        elif "a_1" in pos:
            k1 = pos["a_1"]
            a_0 = self.base[idx["a_0"]]
            m = min(a_0, 1 - a_0)
            th = math.tanh(float(u[k1]))
            vec[idx["a_1"]], G[k1, k1] = m * th, m * (1 - th * th)
        elif "a_0" in pos:
            k0 = pos["a_0"]
            a1 = abs(self.base[idx["a_1"]])
            t = sig(float(u[k0]))
            vec[idx["a_0"]], G[k0, k0] = a1 + (1 - 2 * a1) * t, (1 - 2 * a1) * t * (1 - t)
        return vec, G

    def edge_fractions(self, u: np.ndarray) -> dict[str, float]:
        """How close each fitted coordinate sits to a bound, as a fraction of its range (0 =
        on the bound). Log parameters: value / starting value (0 = driven to zero)."""
        out = {}
        idx = {n: i for i, n in enumerate(PARAM_NAMES)}
        sig = lambda x: 0.5 * (1.0 + math.tanh(0.5 * x))  # noqa: E731
        for k, name in enumerate(self.names):
            x = float(u[k])
            if name in _LOG:
                out[name] = math.exp(min(x, 700.0)) / self.base[idx[name]] * 1e2  # 1e-4 <=> 1e-6 of the start
            elif name == "a_1" and "a_0" not in self.names:
                out[name] = 1.0 - abs(math.tanh(x))
            else:
                t = sig(x)
                out[name] = min(t, 1.0 - t)
        if "a_0" in self.names and "a_1" in self.names:
            # The pair's coordinates are a_0 − a_1 and a_0 + a_1: name both at either edge.
            f = min(out["a_0"], out["a_1"])
            out["a_0"] = out["a_1"] = f
        return out

    @property
    def cols(self) -> np.ndarray:
        idx = {n: i for i, n in enumerate(PARAM_NAMES)}
        return np.asarray([idx[n] for n in self.names])

    # --- model evaluation -------------------------------------------------------------
    def evaluate(self, vec: np.ndarray):
        """Model outputs (n, 3), d outputs / d fitted physical params (n, 3, p), flags (n, 4)."""
        self.n_evals += 1
        dtype = jnp.result_type(float)
        y, J, flags = _outputs_and_jacobian(
            jnp.asarray(vec, dtype),
            self.wheel,
            jnp.asarray(self.W, dtype),
            jnp.asarray(self.slip, dtype),
            self.options,
        )
        n = self.n
        y = np.asarray(y, np.float64)[:n]
        J = np.asarray(J, np.float64)[:n][:, :, self.cols]
        return y, J, np.asarray(flags)[:n]

    def residuals(self, vec: np.ndarray):
        """Weighted residuals r (m,), their Jacobian w.r.t. fitted physical params (m, p)."""
        y, J, flags = self.evaluate(vec)
        model = y[self.obs_row, self.obs_q]
        r = (model - self.y) / self.scale
        Jr = J[self.obs_row, self.obs_q, :] / self.scale[:, None]
        return r, Jr, y, flags

    def at_u(self, u: np.ndarray):
        vec, G = self.from_u(u)
        r, Jp, y, flags = self.residuals(vec)
        return r, Jp @ G, vec, Jp, y, flags


def _finite(r: np.ndarray, J: np.ndarray) -> bool:
    return bool(np.all(np.isfinite(r)) and np.all(np.isfinite(J)))


def _cost(r: np.ndarray, J: np.ndarray) -> float:
    """S = ½ rᵀr, or inf where the model has no solution or a wild trial step overflows."""
    if not _finite(r, J):
        return math.inf
    with np.errstate(over="ignore", invalid="ignore"):
        c = 0.5 * float(r @ r)
        finite_grad = bool(np.all(np.isfinite(J.T @ r)))
    return c if (math.isfinite(c) and finite_grad) else math.inf


@functools.lru_cache(maxsize=8)
def _adam(lr: float):
    opt = optax.adam(lr)

    @jax.jit
    def step(grad, state, u):
        updates, state = opt.update(grad, state, u)
        return optax.apply_updates(u, updates), state

    return opt, step


def _adam_phase(prob: _Problem, u0: np.ndarray, opts: FitOptions) -> tuple[np.ndarray, float]:
    """optax Adam on the exact gradient ∇S = J_uᵀ r; returns the best point seen and S."""
    r, Ju, *_ = prob.at_u(u0)
    best_u, best_cost = u0, _cost(r, Ju)
    if not math.isfinite(best_cost):
        return u0, math.inf
    if opts.adam_steps == 0:
        return best_u, best_cost
    opt, step = _adam(float(opts.adam_lr))
    dtype = jnp.result_type(float)
    u = jnp.asarray(u0, dtype)
    state = opt.init(u)
    prev = np.asarray(u0)
    for _ in range(opts.adam_steps):
        grad = Ju.T @ r
        u, state = step(jnp.asarray(grad, dtype), state, u)
        cand = np.asarray(u, np.float64)
        for _back in range(6):  # backtrack toward the last good point where the model fails
            r, Ju, *_ = prob.at_u(cand)
            if math.isfinite(_cost(r, Ju)):
                break
            cand = 0.5 * (prev + cand)
        else:
            break
        u = jnp.asarray(cand, dtype)
        prev = cand
        cost = _cost(r, Ju)
        if cost < best_cost:
            best_u, best_cost = cand, cost
    return best_u, best_cost


def _levenberg_marquardt(prob: _Problem, u0: np.ndarray, opts: FitOptions):
    """LM with Marquardt scaling and Nielsen's damping update. Returns (u, S, converged, why, iters)."""
    r, J, *_ = prob.at_u(u0)
    cost = _cost(r, J)
    if not math.isfinite(cost):
        return u0, math.inf, False, "model has no solution at the start", 0
    u = np.asarray(u0, np.float64)
    A, g = J.T @ J, J.T @ r
    D = np.maximum(np.diag(A), 1e-300)
    mu = 1e-3 * float(np.max(D))
    nu = 2.0
    for it in range(1, opts.lm_max_iter + 1):
        D = np.maximum(D, np.diag(A))
        colnorm = np.sqrt(np.diag(A))
        rnorm = math.sqrt(2 * cost)
        if rnorm == 0.0:
            return u, cost, True, "zero residual", it - 1
        with np.errstate(divide="ignore", invalid="ignore"):
            cosines = np.where(colnorm > 0, np.abs(g) / (colnorm * rnorm), 0.0)
        if float(np.max(cosines)) <= opts.gtol:
            return u, cost, True, "gradient tolerance (gtol)", it - 1
        try:
            h = np.linalg.solve(A + mu * np.diag(D), -g)
        except np.linalg.LinAlgError:
            mu *= nu
            nu *= 2
            continue
        if np.linalg.norm(h) <= opts.xtol * (np.linalg.norm(u) + opts.xtol):
            return u, cost, True, "step tolerance (xtol)", it - 1
        u_new = u + h
        r_new, J_new, *_ = prob.at_u(u_new)
        cost_new = _cost(r_new, J_new)
        predicted = 0.5 * float(h @ (mu * D * h - g))
        rho = (cost - cost_new) / predicted if predicted > 0 else -1.0
        if rho > 0:
            small = (cost - cost_new) <= opts.ftol * cost
            u, r, J, cost = u_new, r_new, J_new, cost_new
            A, g = J.T @ J, J.T @ r
            mu *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            if small:
                return u, cost, True, "cost tolerance (ftol)", it
        else:
            mu *= nu
            nu *= 2.0
            if not math.isfinite(mu) or mu > 1e300:
                return u, cost, False, "damping overflow", it
    return u, cost, False, f"iteration limit ({opts.lm_max_iter})", opts.lm_max_iter


def _as_list(x, kind):
    if isinstance(x, kind):
        return [x]
    x = list(x)
    if not x or not all(isinstance(e, kind) for e in x):
        raise TypeError(f"expected a {kind.__name__} or a non-empty sequence of them")
    return x


def _concat_data(datas: list[WheelData]) -> WheelData:
    if len(datas) == 1:
        return datas[0]
    quantities = [q for q in QUANTITIES if any(q in d.values for d in datas)]
    n = [d.n_rows for d in datas]

    def cat(get):
        return np.concatenate([get(d, k) for d, k in zip(datas, n, strict=True)])

    values = {q: cat(lambda d, k, q=q: d.values.get(q, np.full(k, np.nan))) for q in quantities}
    sigma = {}
    for q in quantities:
        has = [q in d.sigma for d in datas if q in d.values]
        if any(has) and not all(has):
            raise ValueError(
                f"sigma_{q} is given in some data sets but not in others: give it in all or none"
            )
        if all(has) and has:
            sigma[q] = cat(lambda d, k, q=q: d.sigma.get(q, np.full(k, np.nan)))
    return WheelData(
        slip=cat(lambda d, k: d.slip),
        load_N=cat(lambda d, k: d.load_N),
        values=values,
        sigma=sigma,
        source="+".join(d.source for d in datas),
    )


def _row_wheels(wheels: list[jw.Wheel], counts: list[int], n_pad: int) -> jw.Wheel:
    rigid = {w.rigid for w in wheels}
    if len(rigid) > 1:
        raise ValueError("fit_soil: all wheels must be rigid or all flexible (the rigid flag is structure)")
    fields = ("D", "b", "P_w", "h", "k_e")
    cols = {
        f: np.concatenate(
            [np.full(k, float(np.asarray(getattr(w, f)))) for w, k in zip(wheels, counts, strict=True)]
        )
        for f in fields
    }
    dtype = jnp.result_type(float)
    pad = n_pad - sum(counts)
    cols = {f: jnp.asarray(np.concatenate([v, np.full(pad, v[0])]), dtype) for f, v in cols.items()}
    return jw.Wheel(**cols, rigid=rigid.pop())


def _identifiability(names, Jp, vec, base, opts: FitOptions):
    """Covariance from JᵀWJ (physical params), with a null-space and correlation analysis."""
    p = len(names)
    A = Jp.T @ Jp
    d = np.sqrt(np.diag(A))
    notes: list[str] = []
    flagged: set[str] = set()
    infinite = np.zeros(p, bool)
    cols = [PARAM_NAMES.index(n) for n in names]
    # A parameter that moves no prediction: its column is (numerically) zero. Relative
    # test: d_j times the parameter's scale (its starting value; 1 where that is 0)
    # against the largest such term.
    scale = np.where(base[cols] != 0, np.abs(base[cols]), 1.0)
    mag = d * scale
    dead = mag <= 1e-12 * max(float(np.max(mag)), 1e-300)
    for j in np.flatnonzero(dead):
        notes.append(f"{names[j]} has no effect on the data (its derivative is zero at every measured point)")
        flagged.add(names[j])
        infinite[j] = True
    live = np.flatnonzero(~dead)
    cov = np.full((p, p), np.nan)
    if live.size:
        dl = d[live]
        C = A[np.ix_(live, live)] / np.outer(dl, dl)
        lam, V = np.linalg.eigh(C)
        null = lam <= opts.null_tol * max(float(lam[-1]), 1e-300)
        weak = (lam <= opts.cond_warn * max(float(lam[-1]), 1e-300)) & ~null
        inv = np.where(null, 0.0, 1.0 / np.where(null, 1.0, lam))
        cov_l = (V * inv) @ V.T / np.outer(dl, dl)
        for k in np.flatnonzero(null):
            involved = [names[live[j]] for j in np.flatnonzero(np.abs(V[:, k]) > 0.1)]
            notes.append(
                f"the data cannot tell {', '.join(involved)} apart: JᵀWJ is singular "
                f"(scaled eigenvalue {lam[k]:.1e}); their standard errors are infinite"
            )
            flagged.update(involved)
            for j in np.flatnonzero(np.abs(V[:, k]) > 0.1):
                infinite[live[j]] = True
        for k in np.flatnonzero(weak):
            involved = [names[live[j]] for j in np.flatnonzero(np.abs(V[:, k]) > 0.3)]
            notes.append(
                f"the data barely determine the combination of {', '.join(involved)} "
                f"(JᵀWJ ill-conditioned: scaled eigenvalue {lam[k]:.1e} of {lam[-1]:.2g})"
            )
            flagged.update(involved)
        cov[np.ix_(live, live)] = cov_l
    cov[infinite, :] = np.nan
    cov[:, infinite] = np.nan
    var = np.diag(cov).copy()
    stderr = np.where(infinite, np.inf, np.sqrt(np.maximum(var, 0.0)))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(stderr, stderr)
    corr[infinite, :] = np.nan
    corr[:, infinite] = np.nan
    np.fill_diagonal(corr, np.where(infinite, np.nan, 1.0))
    for j in range(p):
        v = abs(float(vec[cols[j]]))
        if np.isfinite(stderr[j]) and v > 0 and stderr[j] > v and names[j] not in flagged:
            notes.append(
                f"{names[j]} is undetermined at this noise level "
                f"(stderr {stderr[j]:.3g} exceeds |value| {v:.3g})"
            )
            flagged.add(names[j])
    for i in range(p):
        for j in range(i + 1, p):
            if np.isfinite(corr[i, j]) and abs(corr[i, j]) > opts.corr_warn:
                notes.append(
                    f"{names[i]} and {names[j]} are strongly correlated in these data "
                    f"(correlation {corr[i, j]:+.4f}): their values trade off along a valley"
                )
    cov[infinite, infinite] = np.inf
    return stderr, corr, cov, tuple(n for n in names if n in flagged), notes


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
    >>> from optimize import synthetic_data, fit_soil, FitOptions
    >>> wheel = jw.Wheel.rigid_wheel(D=0.2, b=0.1)
    >>> soil = jw.paper_soil()
    >>> d = synthetic_data(soil, wheel, [40.0, 60.0], [-0.3, 0.1, 0.4, 0.7],
    ...                    quantities=("drawbar_N", "sinkage_m"))
    >>> fit = fit_soil(d, wheel, soil.replace(k_phi=6e5), params=("k_phi", "a_1"),
    ...                options=FitOptions(n_starts=1, adam_steps=0))
    >>> abs(fit.params["k_phi"] / 8.14e5 - 1) < 1e-4
    True
    """
    names = tuple(params)
    unknown = [n for n in names if n not in PARAM_NAMES]
    if unknown or not names:
        raise ValueError(f"params = {list(names)!r}: unknown name(s) {unknown}; valid: {list(PARAM_NAMES)}")
    if len(set(names)) != len(names):
        raise ValueError(f"params = {list(names)!r} repeats a name")
    say = progress or (lambda _msg: None)
    datas = _as_list(data, WheelData)
    wheels = _as_list(wheel, jw.Wheel)
    if len(datas) != len(wheels):
        raise ValueError(f"fit_soil: {len(datas)} data sets but {len(wheels)} wheels")
    for w in wheels:
        w.validate()
    soil_guess.validate()
    d = _concat_data(datas)
    n = d.n_rows
    n_pad = _pad(n)
    counts = [x.n_rows for x in datas]
    row_wheel = _row_wheels(wheels, counts, n_pad)

    # Measurements, flattened; σ given or (per quantity) to be estimated.
    obs_row, obs_q, y, sig = [], [], [], []
    estimated: list[int] = []
    scale_q = {}
    for qi, q in enumerate(QUANTITIES):
        if q not in d.values:
            continue
        v = d.values[q]
        rows = np.flatnonzero(np.isfinite(v))
        if rows.size == 0:
            continue
        obs_row.append(rows)
        obs_q.append(np.full(rows.size, qi))
        y.append(v[rows])
        if q in d.sigma:
            sig.append(d.sigma[q][rows])
        else:
            sig.append(np.full(rows.size, np.nan))
            estimated.append(qi)
            rms_y = float(np.sqrt(np.mean(v[rows] ** 2)))
            scale_q[qi] = rms_y if rms_y > 0 else 1.0
    obs_row, obs_q = np.concatenate(obs_row), np.concatenate(obs_q)
    y, sigma_given = np.concatenate(y), np.concatenate(sig)
    m, p = y.size, len(names)
    if m < p or (estimated and m <= p):
        raise ValueError(
            f"fit_soil: {m} measurements for {p} parameters: need more measurements than parameters"
            + (" (σ is estimated from the residuals)" if estimated else "")
        )
    scale = np.where(np.isfinite(sigma_given), sigma_given, np.array([scale_q.get(q, 1.0) for q in obs_q]))

    base = np.asarray([float(np.asarray(getattr(soil_guess, nm))) for nm in PARAM_NAMES])
    W = np.concatenate([d.load_N, np.full(n_pad - n, d.load_N[0])])
    slip = np.concatenate([d.slip, np.full(n_pad - n, d.slip[0])])
    prob = _Problem(names, base, row_wheel, W, slip, n, obs_row, obs_q, y, sigma_given, scale, model_options)

    u_guess = prob.to_u(base)
    r0, J0, *_ = prob.at_u(u_guess)
    if not _finite(r0, J0):
        *_, flags = prob.at_u(u_guess)
        bad = np.flatnonzero(~(flags[:, 0] & flags[:, 1]))
        first = int(bad[0]) if bad.size else 0
        raise ValueError(
            f"fit_soil: the model has no equilibrium for the starting soil at {bad.size} row(s) "
            f"(first: row {first}, load {d.load_N[first]:.4g} N, slip {d.slip[first]:.4g}): "
            f"choose another starting soil"
        )
    say(
        f"fitting {', '.join(names)} to {m} measurements in {n} rows ({', '.join(d.quantities)}); "
        f"braking={model_options.braking}, torque={model_options.torque}"
    )

    # 1. Multi-start screening with optax Adam.
    rng = np.random.default_rng(options.seed)
    starts = [u_guess] + [
        u_guess + options.spread * rng.standard_normal(p) for _ in range(options.n_starts - 1)
    ]
    screened = []
    for k, u0 in enumerate(starts):
        u1, c1 = _adam_phase(prob, u0, options)
        screened.append((c1, k, u1))
        if options.adam_steps and math.isfinite(c1):
            say(f"start {k + 1}/{len(starts)}: cost {c1:.6g} after {options.adam_steps} Adam steps")
        elif not math.isfinite(c1):
            say(f"start {k + 1}/{len(starts)}: the model has no solution there; dropped")
    screened = sorted((s for s in screened if math.isfinite(s[0])), key=lambda s: s[0])
    if not screened:
        raise ValueError("fit_soil: no start point has a model solution")

    # 2. Levenberg–Marquardt from the best starts.
    runs = []
    for _c1, k, u1 in screened[: options.lm_starts]:
        u2, c2, ok, why, its = _levenberg_marquardt(prob, u1, options)
        runs.append((c2, ok, why, its, u2, k))
        say(f"LM from start {k + 1}: cost {c2:.6g} after {its} iterations ({why})")
    runs.sort(key=lambda x: x[0])
    best_cost, converged, why, its, u_best, _k = runs[0]
    agree = sum(1 for x in runs if math.isfinite(x[0]) and x[0] <= best_cost * (1 + 1e-6) + 1e-300)

    # 3. σ of quantities without one: residual variance, then LM again with those weights.
    sigma_q: dict[int, float] = {}

    def estimate_sigma() -> float:
        """Set σ_q from the residuals at u_best; return the largest relative change."""
        vec, _ = prob.from_u(u_best)
        r, _, _, _ = prob.residuals(vec)
        raw = r * prob.scale
        change = 0.0
        for qi in estimated:
            sel = obs_q == qi
            m_q = int(sel.sum())
            dof_q = m_q - p * m_q / m
            new = max(math.sqrt(float(np.sum(raw[sel] ** 2)) / dof_q), 1e-10 * scale_q[qi])
            change = max(change, abs(new / sigma_q[qi] - 1) if qi in sigma_q else math.inf)
            sigma_q[qi] = new
            prob.scale[sel] = new
        return change

    if estimated:
        for _round in range(max(options.reweight_rounds, 1)):
            if estimate_sigma() < 1e-2 or len(estimated) == 1:
                break
            u_best, best_cost, converged, why, its = _levenberg_marquardt(prob, u_best, options)
            say(f"reweighted (σ from residuals): cost {best_cost:.6g} after {its} LM iterations ({why})")
        else:
            estimate_sigma()

    # 4. Inference at the optimum.
    vec, _ = prob.from_u(u_best)
    r, Jp, y_model, flags = prob.residuals(vec)
    cost = 0.5 * float(r @ r)
    stderr, corr, cov, flagged, notes = _identifiability(names, Jp, vec, base, options)
    for nm, frac in prob.edge_fractions(u_best).items():
        if frac < 1e-4:
            notes.append(
                f"{nm} ran to the edge of its range ({vec[PARAM_NAMES.index(nm)]:.4g}): the data push it "
                f"against a bound of the parametrisation; its linearised stderr is not reliable there"
            )
    row_valid = flags[:, 0] & flags[:, 1] & ~flags[:, 2] & ~flags[:, 3]
    if not np.all(row_valid):
        reasons = []
        for col, what in ((2, "bottomed out (δ_t > h)"), (3, "η > 1")):
            if np.any(flags[:, col]):
                reasons.append(f"{int(flags[:, col].sum())} row(s) {what}")
        notes.append("at the optimum the model flags " + ", ".join(reasons or ["some rows as invalid"]))
    model = {q: y_model[:, QUANTITIES.index(q)].copy() for q in d.quantities}
    residuals = {q: model[q] - d.values[q] for q in d.quantities}
    rms = {}
    for q in d.quantities:
        res = residuals[q][np.isfinite(residuals[q])]
        if res.size:
            rms[q] = float(np.sqrt(np.mean(res**2)))
    sigma_out = {
        q: (sigma_q[QUANTITIES.index(q)] if QUANTITIES.index(q) in sigma_q else None)
        for q in d.quantities
        if q in rms
    }
    message = f"{why}; {agree} of {len(runs)} LM runs reached the best cost"
    if warn and (flagged or any("correlated" in x for x in notes)):
        warnings.warn(
            "fit_soil: " + "; ".join(notes),
            IdentifiabilityWarning,
            stacklevel=2,
        )
    fitted = {nm: float(vec[PARAM_NAMES.index(nm)]) for nm in names}
    return FitResult(
        params=fitted,
        stderr={nm: float(stderr[k]) for k, nm in enumerate(names)},
        correlation=corr,
        covariance=cov,
        soil=jw.Soil(**{nm: float(vec[i]) for i, nm in enumerate(PARAM_NAMES)}),
        rms=rms,
        sigma=sigma_out,
        converged=bool(converged and math.isfinite(cost)),
        message=message,
        cost=cost,
        dof=m - p,
        chi2_reduced=(2 * cost / (m - p)) if not estimated and m > p else None,
        non_identifiable=flagged,
        warnings=tuple(notes),
        n_rows=n,
        model=model,
        residuals=residuals,
        row_valid=row_valid,
        data=d,
        model_options=model_options,
    )
