"""Fit the 3-D model (slip angle, lateral force) to single-wheel rows: :func:`fit_3d`.

One parameter set per wheel for every slip and slip angle: the loss is the
mean over the measured quantities of the mean squared residual on the rows the model
solves, each quantity divided by its variance over the rows (so newtons and metres weigh
alike), plus a penalty on the fraction of rows the model cannot solve (a step that makes
rows unsolvable is pushed back, never rewarded by dropping them). An optax optimiser
(injected; default :func:`default_optimizer_3d`, Adam) steps on unconstrained
coordinates u, with exact implicit gradients through the per-lane core; the best
iterate seen is kept.

Parameter maps (:data:`BOUNDS_3D`, one table): positive fields are log-parametrised,
bounded ones a logistic on their interval. The 2-D maps of ``_param_maps.py`` are not
reused: they act on the 9-vector of the seed soil (no ``n_1``, ``gamma``), and the 3-D
model needs n + n_1 < 3 for every slip (n(s) = n + n_1|s|), which the table keeps with
n ∈ (0.2, 2.2) and n_1 ∈ (0, 0.7). Their logit and units are shared.

At the result, ``_fit3d_inference.py`` gives the 2-D fit's identifiability analysis
(standard errors, correlations, the parameters the data cannot tell apart) for this
loss's weights.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

import jax
import jax.numpy as jnp
import numpy as np

import jaxwheel as jw

from ._data import MODEL_FIELD, WheelData
from ._fit import FitOptions
from ._fit3d_inference import infer_3d
from ._identifiability import IdentifiabilityWarning
from ._param_maps import PARAM_UNITS, _logit
from ._predict import Prediction, predict
from ._wheel_json import wheel_to_json

if TYPE_CHECKING:  # imported where a step is built or run (a sweep never loads optax)
    import optax

#: The 3-D model's recommended options: Ishigami et al. 2007's lateral shear, the
#: side-wall (bulldozing) force, Ding et al. 2011's slip-sinkage, and the kinematic
#: braked-wheel reading, so that a test rig's s = −1 is a locked wheel.
RECOMMENDED_OPTIONS_3D = jw.ModelOptions(
    lateral="ishigami", bulldozing=True, slip_sinkage=True, braking="kinematic"
)
#: Fitted by default: sinkage (k_phi, n, n_1), shear (c, phi, k) and the stress peak
#: a_0. Held: k_c (a rigid wheel of one width sees only k_c/b + k_phi), a_1, lam, gamma.
DEFAULT_PARAMS_3D: tuple[str, ...] = ("k_phi", "n", "c", "phi", "k", "a_0", "n_1")
#: The documented start of a 3-D fit (SI; phi 29°; gamma 1.33 t/m³ × 9.81 m/s², the
#: density measured with the CMU 3-D data): a dry-sand guess, not a fitted result.
START_3D: dict[str, float] = dict(
    k_c=0.0,
    k_phi=5e5,
    n=1.0,
    c=1000.0,
    phi=math.radians(29.0),
    k=0.02,
    lam=0.1,
    a_0=0.4,
    a_1=0.0,
    n_1=0.3,
    gamma=1.33e3 * 9.81,
)
#: The RFT model's options (docs/model.md, "Resistive-force theory"): its own 3-D
#: structure, no Wong–Reece reading applies.
RECOMMENDED_OPTIONS_RFT = jw.ModelOptions(stress="rft")
#: Fitted by default with the RFT model: φ (through ξ_n, μ = tan φ) and the interface
#: friction μ_s; γ = ρ g is the measured density's.
DEFAULT_PARAMS_RFT: tuple[str, ...] = ("phi", "mu_surf")


def rft_soil(density: float, friction_angle_deg: float, mu_surf: float | None = None, g: float = 9.81):
    """A soil for the RFT model from the bulk density ρ [kg/m³] and the friction angle φ
    [deg] alone (the published coefficients need nothing else): γ = ρ g, φ, and the
    interface friction μ_s = tan(2φ/3) unless given (the wall-friction angle δ = 2φ/3
    that retaining-wall design takes for a rough interface). The Wong–Reece fields are
    :data:`START_3D`'s (unused by RFT)."""
    phi = math.radians(friction_angle_deg)
    mu = math.tan(2.0 * phi / 3.0) if mu_surf is None else mu_surf
    return start_soil_3d(gamma=density * g, phi=phi, mu_surf=mu)


#: The quantities a 3-D fit can use, in residual order.
QUANTITIES_3D: tuple[str, ...] = ("drawbar_N", "lateral_N", "sinkage_m", "torque_Nm")
#: Parameter map per soil field: ("log",) for a positive field, ("interval", lo, hi).
BOUNDS_3D: dict[str, tuple] = {
    "k_c": ("log",),
    "k_phi": ("log",),
    "n": ("interval", 0.2, 2.2),
    "c": ("log",),
    "phi": ("interval", 0.0, math.pi / 2),
    "k": ("log",),
    "lam": ("interval", 0.0, 1.0),
    "a_0": ("interval", 0.0, 1.0),
    "a_1": ("interval", -0.5, 0.5),
    "n_1": ("interval", 0.0, 0.7),
    "gamma": ("log",),
    "mu_surf": ("interval", 0.0, 2.0),
}
#: Weight of the fraction of unsolvable rows in the loss.
INVALID_PENALTY = 1.0
SOIL_FIELDS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(jw.Soil))
UNITS_3D = {**PARAM_UNITS, "n_1": "-", "gamma": "N/m^3", "mu_surf": "-"}


@functools.cache
def default_optimizer_3d() -> optax.GradientTransformation:
    """The default step rule of :func:`fit_3d`: ``optax.adam(0.05)`` on the coordinates u
    (0.05 in u is a 5 % step of a log-parametrised field). One object for every call:
    the optimiser is a static argument of the compiled step, so fits share its program."""
    import optax

    return optax.adam(0.05)


def start_soil_3d(**changes: float) -> jw.Soil:
    """The soil :data:`START_3D`, with ``changes`` (SI)."""
    return jw.Soil(**{**START_3D, **changes})


def _to_u(names: Sequence[str], soil: jw.Soil) -> np.ndarray:
    u = []
    for name in names:
        v = float(np.asarray(getattr(soil, name)))
        kind = BOUNDS_3D[name]
        if kind[0] == "log":
            if not v > 0:
                raise ValueError(
                    f"soil_guess.{name} = {v!r}: a fitted {name} is log-parametrised and "
                    f"needs a starting value > 0 (use --set {name}=VALUE)"
                )
            u.append(math.log(v))
        else:
            lo, hi = kind[1], kind[2]
            if not lo < v < hi:
                raise ValueError(
                    f"soil_guess.{name} = {v!r}: a fitted {name} must start inside ({lo:g}, {hi:g}) "
                    f"(use --set {name}=VALUE)"
                )
            u.append(_logit((v - lo) / (hi - lo)))
    return np.asarray(u)


def _to_soil(u: jax.Array, base: jw.Soil, names: tuple[str, ...]) -> jw.Soil:
    """The soil at coordinates u of the fitted ``names``; other fields from ``base``."""
    fields = {f: getattr(base, f) for f in SOIL_FIELDS}
    for k, name in enumerate(names):
        kind = BOUNDS_3D[name]
        if kind[0] == "log":  # a wild trial step is clipped: the model rejects it
            fields[name] = jnp.exp(jnp.clip(u[k], -700.0, 700.0))
        else:
            fields[name] = kind[1] + (kind[2] - kind[1]) * jax.nn.sigmoid(u[k])
    return jw.Soil(**fields)


def _model_rows(soil, wheel, options, W, slip, beta):
    """Model (DP, Fy, z, T) and validity per row: the per-lane core under vmap."""

    def one(w, s, b):
        load = jw.Load(w)
        st = jw.solve_static(soil, wheel, load, options)
        p = jw.solve_dynamic(soil, wheel, load, st, s, options, slip_angle=b)
        return jnp.stack([getattr(p, MODEL_FIELD[q]) for q in QUANTITIES_3D]), p.valid

    return jax.vmap(one)(W, slip, beta)


def _loss_fn(names, base, wheel, options, arrays):
    """The pure loss u -> scalar of the docstring (arrays: W, s, β, y, mask, scale)."""
    W, s, b, y, mask, scale = arrays

    def loss(u):
        out, ok = _model_rows(_to_soil(u, base, names), wheel, options, W, s, b)
        m = mask & ok[:, None]
        r2 = jnp.where(m, (out - y) ** 2, 0.0) / scale
        per_q = jnp.sum(r2, axis=0) / jnp.maximum(jnp.sum(m, axis=0), 1)
        used = jnp.any(mask, axis=0)
        fit = jnp.sum(jnp.where(used, per_q, 0.0)) / jnp.maximum(jnp.sum(used), 1)
        solved = jnp.sum(ok.astype(fit.dtype)) / ok.shape[0]  # not jnp.mean: float32 for bool
        return fit + INVALID_PENALTY * (1.0 - solved)

    return loss


def _arrays(data: WheelData, dtype):
    """Loss inputs: loads, slips, slip angles, measurements (0 where missing), mask, scale."""
    beta = np.zeros_like(data.slip) if data.slip_angle is None else data.slip_angle
    y = np.stack([data.values.get(q, np.full(data.n_rows, np.nan)) for q in QUANTITIES_3D], axis=1)
    mask = np.isfinite(y)
    with np.errstate(invalid="ignore"):
        scale = np.array(
            [np.var(y[mask[:, j], j]) if mask[:, j].sum() > 1 else 1.0 for j in range(y.shape[1])]
        )
    scale = np.where(np.isfinite(scale) & (scale > 0), scale, 1.0)
    cast = lambda x: jnp.asarray(x, dtype)  # noqa: E731
    return (cast(data.load_N), cast(data.slip), cast(beta), cast(np.where(mask, y, 0.0)), jnp.asarray(mask),
            cast(scale))  # fmt: skip


@dataclasses.dataclass(frozen=True)
class Fit3DResult:
    """The outcome of :func:`fit_3d`. SI units (phi in rad).

    Attributes:
        params: fitted value per fitted field, in the order asked for.
        soil: the full soil at the best iterate (held fields as given).
        wheel: the wheel fitted.
        model_options: the :class:`jaxwheel.ModelOptions` used.
        rms: RMS of model − measurement per measured quantity over the rows the model
            solves (:func:`optimize.predict`).
        loss: the loss at the best iterate; history: the loss at every step.
        steps: optimiser steps taken.
        n_rows: data rows; n_invalid: rows the model cannot solve at the optimum.
        prediction: the model on the fitted rows.
        warnings: plain-language warnings (identifiability, parameters at a bound, a fit
            short of the optimum, rows the model cannot solve).
        stderr: standard error per fitted field (linearised sandwich covariance of the
            weighted least squares the fit minimises, σ as the 2-D fit reads it;
            ``inf`` on a direction the data do not determine, NaN when m ≤ p).
        correlation, covariance: of the fitted fields, in ``params`` order.
        condition_number: λ_max/λ_min of JᵀWJ scaled to unit diagonal.
        sigma: the noise σ per used quantity: ``None`` where the data gave σ per row,
            else σ_q estimated from the residuals [SI].
        dof: degrees of freedom m − p (m: measurements on solved rows).
        gauss_newton_step: per fitted field, |Gauss–Newton step| from the result in
            standard errors (≪ 1 at a least-squares optimum).
        non_identifiable: fitted fields the data cannot tell apart.
    """

    params: dict[str, float]
    soil: jw.Soil
    wheel: jw.Wheel
    model_options: jw.ModelOptions
    rms: dict[str, float]
    loss: float
    history: np.ndarray
    steps: int
    n_rows: int
    n_invalid: int
    prediction: Prediction
    warnings: tuple[str, ...]
    stderr: dict[str, float]
    correlation: np.ndarray
    covariance: np.ndarray
    condition_number: float
    sigma: dict[str, float | None]
    dof: int
    gauss_newton_step: dict[str, float]
    non_identifiable: tuple[str, ...]

    def to_json(self) -> dict:
        """The ``jaxwheel-fit/1`` record with ``"model": "3d"`` (``null`` for inf/NaN):
        the fitted soil, wheel and model options are enough to rebuild the model
        (:func:`optimize.read_fit`)."""

        def num(x):
            x = float(x)
            return x if math.isfinite(x) else None

        return {
            "schema": "jaxwheel-fit/1",
            "model": "3d",
            "params": {k: num(v) for k, v in self.params.items()},
            "rms": {k: num(v) for k, v in self.rms.items()},
            "loss": num(self.loss),
            "steps": int(self.steps),
            "n_rows": int(self.n_rows),
            "n_invalid": int(self.n_invalid),
            "soil": {f: float(np.asarray(getattr(self.soil, f))) for f in SOIL_FIELDS},
            "wheel": wheel_to_json(self.wheel),
            "model_options": dataclasses.asdict(self.model_options),
            "warnings": list(self.warnings),
            "units": {k: UNITS_3D[k] for k in self.params},
            "stderr": {k: num(v) for k, v in self.stderr.items()},
            "correlation": [[num(x) for x in row] for row in np.asarray(self.correlation)],
            "condition_number": num(self.condition_number),
            "sigma": {k: (None if v is None else num(v)) for k, v in self.sigma.items()},
            "dof": int(self.dof),
            "gauss_newton_step": {k: num(v) for k, v in self.gauss_newton_step.items()},
            "non_identifiable": list(self.non_identifiable),
        }


@jw.jit(static_argnames=("names", "options", "optimizer"))
def _step(u, state, base, wheel, arrays, names, options, optimizer):
    """One optax step of the loss of ``_loss_fn``: (u', state', L(u)). The rows, the base
    soil and the wheel are arguments, not constants: every fit with the same fitted
    fields, options, optimiser and row count runs one compiled program."""
    import optax

    val, g = jax.value_and_grad(_loss_fn(names, base, wheel, options, arrays))(u)
    g = jnp.where(jnp.isfinite(g), g, 0.0)  # a lane's NaN gradient must not poison u
    upd, state = optimizer.update(g, state, u)
    return optax.apply_updates(u, upd), state, val


def _run(problem, u0, optimizer, steps):
    """``steps`` jitted optax steps from u0 on ``problem`` = (base, wheel, arrays, names,
    options); the best iterate seen and the loss history."""
    base, wheel, arrays, names, options = problem
    state = optimizer.init(u0)
    u, best, history = u0, (math.inf, u0), []
    for _ in range(steps):
        u_next, state, val = _step(u, state, base, wheel, arrays, names, options, optimizer)
        history.append(float(val))
        if history[-1] < best[0]:
            best = (history[-1], u)
        u = u_next
    return best[1], best[0], np.asarray(history)


def fit_3d(
    data: WheelData,
    wheel: jw.Wheel,
    soil_guess: jw.Soil,
    params: Sequence[str] = DEFAULT_PARAMS_3D,
    options: jw.ModelOptions = RECOMMENDED_OPTIONS_3D,
    steps: int = 150,
    optimizer: optax.GradientTransformation | None = None,
    *,
    warn: bool = True,
) -> Fit3DResult:
    """Fit the soil fields ``params`` of the 3-D model to rows with slip angles.

    Minimises the loss of the module docstring,
    L(u) = mean_q [Σ_i∈ok (m_iq − y_iq)² / (n_q var_q)] + P (1 − n_ok/n), by ``steps``
    steps of ``optimizer`` (default :func:`default_optimizer_3d`) on the coordinates u of
    :data:`BOUNDS_3D`, starting at ``soil_guess``; the best iterate is returned. The
    measured quantities used are those of :data:`QUANTITIES_3D` the data hold. Per-row
    σ columns do not weigh the loss (each quantity is scaled by its variance instead);
    they are the noise of the standard errors (``_fit3d_inference.py``: the sandwich
    covariance of this loss, σ_q from the residuals where no σ is given).

    Args:
        data: rows (slip, slip angle, load and measurements; :func:`optimize.read_csv`).
        wheel: the test wheel.
        soil_guess: the start, and the value of every field not fitted
            (:func:`start_soil_3d` gives :data:`START_3D`).
        params: soil fields to fit (default :data:`DEFAULT_PARAMS_3D`).
        options: model options (default :data:`RECOMMENDED_OPTIONS_3D`); ``lateral``
            must be set when a row has a slip angle or a lateral force.
        steps: optimiser steps (≥ 1).
        optimizer: an ``optax.GradientTransformation`` (minimisation).
        warn: issue an :class:`IdentifiabilityWarning` when fields are not identifiable
            or strongly correlated (the notes are in ``warnings`` either way).

    Returns:
        A :class:`Fit3DResult`: values, standard errors, correlations, RMS residuals and
        the identifiability notes of ``_fit3d_inference.py`` at the best iterate.

    Raises:
        ValueError: an unknown or repeated parameter, a start outside its map's range,
            ``steps`` < 1, or 3-D rows with ``options.lateral == "none"``.

    >>> import jaxwheel as jw
    >>> from jaxwheel import optimize
    >>> d = optimize.WheelData.from_arrays([0.2], 20.0, lateral_N=[5.0], slip_angle=[0.5])
    >>> r = optimize.fit_3d(d, jw.Wheel.rigid_wheel(0.116, 0.05), optimize.start_soil_3d(),
    ...                     params=("phi",), steps=2, warn=False)
    >>> r.to_json()["model"]
    '3d'
    """
    names = _check_args(data, params, options, steps)
    optimizer = default_optimizer_3d() if optimizer is None else optimizer
    dtype = jnp.result_type(float)
    problem = (soil_guess, wheel, _arrays(data, dtype), names, options)
    u, best, history = _run(problem, jnp.asarray(_to_u(names, soil_guess), dtype), optimizer, steps)
    return _fit_result(data, wheel, soil_guess, names, options, u, (float(best), history, int(steps)), warn)


def _fit_result(data, wheel, soil_guess, names, options, u, run, warn) -> Fit3DResult:
    """The result at the best iterate u (``run`` = (its loss, the loss history, steps)):
    the soil, its predictions on ``data`` and the inference of ``_fit3d_inference.py``."""
    best, history, steps = run
    soil = _to_soil(np.asarray(u, np.float64), soil_guess, names)
    soil = jw.Soil(**{f: float(np.asarray(getattr(soil, f))) for f in SOIL_FIELDS})
    pred = predict(soil, wheel, data, options)
    n_invalid = int((~pred.valid).sum())
    used = tuple(q for q in QUANTITIES_3D if q in data.quantities)
    inf = infer_3d(data, wheel, soil, soil_guess, names, options, used, BOUNDS_3D, FitOptions())
    notes = _notes(inf, pred, n_invalid, data.n_rows, warn) + _kink_note(data, options)
    return Fit3DResult(
        params={n: float(np.asarray(getattr(soil, n))) for n in names},
        soil=soil,
        wheel=wheel,
        model_options=options,
        rms={q: pred.rms[q] for q in QUANTITIES_3D if q in pred.rms},
        loss=best,
        history=history,
        steps=steps,
        n_rows=data.n_rows,
        n_invalid=n_invalid,
        prediction=pred,
        warnings=tuple(notes),
        stderr=inf.stderr,
        correlation=inf.correlation,
        covariance=inf.covariance,
        condition_number=inf.condition_number,
        sigma=inf.sigma,
        dof=inf.dof,
        gauss_newton_step=inf.gauss_newton_step,
        non_identifiable=inf.non_identifiable,
    )


def _kink_note(data, options) -> list[str]:
    """The note on rows at s = 0 under ``braking="kinematic"``, where dF/ds jumps
    (docs/model.md, "Smoothness at s = 0"): their Jacobian rows, and so the standard
    errors, are one-sided derivatives."""
    if options.stress == "rft" or options.braking != "kinematic":
        return []
    n0 = int(np.sum(data.slip == 0))
    if not n0:
        return []
    return [
        f"{n0} row(s) at s = 0, where braking='kinematic' switches clocks and dF/ds jumps "
        "(docs/model.md, 'Smoothness at s = 0'): their Jacobian rows, and the standard errors, "
        "use the driving side's derivative"
    ]


def _notes(inf, pred, n_invalid: int, n_rows: int, warn: bool) -> list[str]:
    """The fit's plain-language notes: identifiability, then rows the model cannot solve;
    an :class:`IdentifiabilityWarning` too when ``warn`` and a field is not identified."""
    notes = list(inf.notes)
    if n_invalid:
        codes = sorted({c for r in pred.reasons for c in r})
        reasons = ", ".join(codes)
        notes.append(f"{n_invalid} of {n_rows} rows the model cannot solve at the optimum ({reasons})")
    if warn and (inf.non_identifiable or any("correlated" in x for x in notes)):
        # stacklevel 3: the caller of fit_3d.
        warnings.warn("fit_3d: " + "; ".join(notes), IdentifiabilityWarning, stacklevel=3)
    return notes


def _check_args(data, params, options, steps) -> tuple[str, ...]:
    names = tuple(params)
    for name in names:
        if name not in BOUNDS_3D:
            raise ValueError(f"fit_3d: unknown parameter {name!r}; valid: {' '.join(BOUNDS_3D)}")
    if len(set(names)) != len(names) or not names:
        raise ValueError(f"fit_3d: params = {list(names)} must name each field once (at least one)")
    if not isinstance(steps, int) or steps < 1:
        raise ValueError(f"fit_3d: steps = {steps!r} must be an integer >= 1")
    angled = data.slip_angle is not None and bool(np.any(data.slip_angle != 0))
    if options.lateral == "none" and options.stress != "rft" and (angled or "lateral_N" in data.quantities):
        raise ValueError(
            "fit_3d: rows with a slip angle or lateral_N need options.lateral = 'ishigami' or 'isotropic'"
        )
    if not any(q in data.quantities for q in QUANTITIES_3D):
        raise ValueError(f"fit_3d: {data.source} has none of {', '.join(QUANTITIES_3D)}")
    return names
