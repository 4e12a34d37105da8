"""The outcome of a soil fit (:class:`FitResult`)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

import jaxwheel as jw

from ._data import WheelData
from ._param_maps import PARAM_NAMES, PARAM_UNITS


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
        num = jw.finite_or_none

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
