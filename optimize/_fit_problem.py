"""The fit's problem: measurements, weights and the compiled model with its Jacobian.

For the fitted parameters θ the fit minimises

    S(θ) = ½ Σ_iq [(m_q(θ; W_i, s_i) − y_iq) / σ_iq]²

where m_q is the jaxwheel model (:func:`jaxwheel.performance`, one row per lane of a
batched ``Load``) and σ_iq the measurement's standard deviation: given in the data, or,
for a quantity without σ, one σ_q per quantity estimated from its residuals.

Exact derivatives of every model output with respect to every soil field come from one
compiled function: per row, a reverse-mode VJP with the three output basis vectors
(implicit differentiation through the static and dynamic solves, so no forward mode;
the cost is three backward passes per row, independent of how many parameters are
fitted).
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

import jaxwheel as jw

from ._data import FIT_QUANTITIES, MODEL_FIELD, WheelData
from ._param_maps import PARAM_NAMES, ParamMap


def _soil_from_vector(vec: jax.Array) -> jw.Soil:
    return jw.Soil(**{name: vec[i] for i, name in enumerate(PARAM_NAMES)})


@jw.jit(static_argnames=("options",))
def _outputs_and_jacobian(soil_vec, wheel, W, slip, options):
    """Per row: (DP, T, z), their gradients w.r.t. the soil vector, and validity flags.

    Returns ``y`` (N, 3), ``J`` (N, 3, 9), ``flags`` (N, 4): static_equilibrium,
    dynamic_equilibrium, bottomed_out, eta_exceeds_one, and ``margins`` (N, 3), the
    dimensionless distances to the three edges with a smooth margin (≥ 0 where the
    condition holds, as in :mod:`optimize._constraints`): (max_load − W)/W (1 under
    RFT), (h − δ_t)/h (1 for a rigid wheel) and 1 − η (1 where η is undefined). Compiled once
    per row count, wheel kind (rigid flag) and model options, whatever the data or the
    fitted subset.
    """

    def row(w, W_i, s_i):
        def f(vec):
            p = jw.performance(_soil_from_vector(vec), w, jw.Load(W=W_i), s_i, options)
            v = p.validity
            flags = jnp.stack(
                [v.static_equilibrium, v.dynamic_equilibrium, v.bottomed_out, v.eta_exceeds_one]
            )
            one = jnp.ones_like(W_i)
            # RFT has no Bekker static limit (its lanes are statically feasible by definition).
            static_margin = one if options.stress == "rft" else (p.static.max_load - W_i) / W_i
            margins = jnp.stack(
                [
                    static_margin,
                    one if w.rigid else (w.h - p.static.delta_t) / w.h,
                    jnp.where(jnp.isfinite(p.eta), 1.0 - p.eta, one),
                ]
            )
            return jnp.stack([getattr(p, MODEL_FIELD[q]) for q in FIT_QUANTITIES]), (flags, margins)

        y, vjp, (flags, margins) = jax.vjp(f, soil_vec, has_aux=True)
        (J,) = jax.vmap(vjp)(jnp.eye(3, dtype=y.dtype))
        return y, J, flags, margins

    return jax.vmap(row)(wheel, W, slip)


def _pad(n: int) -> int:
    """Rows are padded to a multiple of 16 so data sets of similar size share a compile."""
    return max(16, -(-n // 16) * 16)


def _row_wheels(wheels: list[jw.Wheel], counts: list[int], n_pad: int) -> jw.Wheel:
    rigid = {w.rigid for w in wheels}
    if len(rigid) > 1:
        raise ValueError("fit_soil: all wheels must be rigid or all flexible (the rigid flag is structure)")
    if len({w.grouser_count for w in wheels}) > 1:
        raise ValueError("fit_soil: all wheels must have the same grouser_count (it is structure)")
    # Every float field, one value per row (a field left at its scalar default too).
    fields = tuple(f.name for f in dataclasses.fields(jw.Wheel) if not f.metadata.get("static"))
    cols = {
        f: np.concatenate(
            [np.full(k, float(np.asarray(getattr(w, f)))) for w, k in zip(wheels, counts, strict=True)]
        )
        for f in fields
    }
    dtype = jnp.result_type(float)
    pad = n_pad - sum(counts)
    cols = {f: jnp.asarray(np.concatenate([v, np.full(pad, v[0])]), dtype) for f, v in cols.items()}
    return jw.Wheel(**cols, rigid=rigid.pop(), grouser_count=wheels[0].grouser_count)


def _observations(d: WheelData):
    """Measurements flattened: row, quantity index, value, given σ (NaN where none),
    the quantity indices whose σ is estimated, and their starting scale (RMS value)."""
    obs_row, obs_q, y, sig = [], [], [], []
    estimated: list[int] = []
    scale_q: dict[int, float] = {}
    for qi, q in enumerate(FIT_QUANTITIES):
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
    return (
        np.concatenate(obs_row),
        np.concatenate(obs_q),
        np.concatenate(y),
        np.concatenate(sig),
        estimated,
        scale_q,
    )


@dataclasses.dataclass
class Problem:
    """Host-side data of one fit: rows, weights, parameter map."""

    params: ParamMap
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

    @property
    def cols(self) -> np.ndarray:
        return self.params.cols

    def evaluate(self, vec: np.ndarray):
        """Model outputs (n, 3), d outputs / d fitted physical params (n, 3, p), flags (n, 4)
        and edge margins (n, 3) (see :func:`_outputs_and_jacobian`)."""
        self.n_evals += 1
        dtype = jnp.result_type(float)
        y, J, flags, margins = _outputs_and_jacobian(
            jnp.asarray(vec, dtype),
            self.wheel,
            jnp.asarray(self.W, dtype),
            jnp.asarray(self.slip, dtype),
            self.options,
        )
        n = self.n
        y = np.asarray(y, np.float64)[:n]
        J = np.asarray(J, np.float64)[:n][:, :, self.cols]
        return y, J, np.asarray(flags)[:n], np.asarray(margins, np.float64)[:n]

    def residuals(self, vec: np.ndarray):
        """Weighted residuals r (m,), their Jacobian w.r.t. fitted physical params (m, p)."""
        y, J, flags, _ = self.evaluate(vec)
        model = y[self.obs_row, self.obs_q]
        r = (model - self.y) / self.scale
        Jr = J[self.obs_row, self.obs_q, :] / self.scale[:, None]
        return r, Jr, y, flags

    def at_u(self, u: np.ndarray):
        vec, G = self.params.from_u(u)
        r, Jp, y, flags = self.residuals(vec)
        return r, Jp @ G, vec, Jp, y, flags

    def residuals_at_u(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """r and J_u = dr/du (the function the solvers minimise ½‖r‖² of)."""
        r, Ju, *_ = self.at_u(u)
        return r, Ju


def build_problem(d: WheelData, wheels, counts, names, base, options: jw.ModelOptions):
    """The :class:`Problem` of data ``d`` (rows of ``wheels[i]`` ``counts[i]`` times),
    with the σ bookkeeping: (problem, estimated quantity indices, their RMS scales)."""
    n = d.n_rows
    n_pad = _pad(n)
    row_wheel = _row_wheels(wheels, counts, n_pad)
    obs_row, obs_q, y, sigma_given, estimated, scale_q = _observations(d)
    m, p = y.size, len(names)
    if m < p or (estimated and m <= p):
        raise ValueError(
            f"fit_soil: {m} measurements for {p} parameters: need more measurements than parameters"
            + (" (σ is estimated from the residuals)" if estimated else "")
        )
    scale = np.where(np.isfinite(sigma_given), sigma_given, np.array([scale_q.get(q, 1.0) for q in obs_q]))
    W = np.concatenate([d.load_N, np.full(n_pad - n, d.load_N[0])])
    slip = np.concatenate([d.slip, np.full(n_pad - n, d.slip[0])])
    prob = Problem(
        ParamMap(names, base), row_wheel, W, slip, n, obs_row, obs_q, y, sigma_given, scale, options
    )
    return prob, estimated, scale_q
