"""Evaluate a (fitted) model on data rows: per-row predictions and RMS per quantity.

Stands on the public batched layer (:func:`jaxwheel.performance`), as a user's code would.
"""

from __future__ import annotations

import dataclasses

import jax
import numpy as np

import jaxwheel as jw

from ._data import MODEL_FIELD, WheelData

PREDICT_SCHEMA = "jaxwheel-predict/1"


@dataclasses.dataclass(frozen=True)
class Prediction:
    """The model on each data row.

    Attributes:
        slip, slip_angle, load_N: the rows' inputs (slip angle in radians).
        drawbar_N, lateral_N, sinkage_m, torque_Nm: the model's outputs (NaN where invalid).
        valid: the model's validity per row.
        reasons: reason codes (:data:`jaxwheel.REASONS`) per row, empty when valid.
        rms: RMS of model − measurement per measured quantity, over valid measured rows.
        n_used: rows entering each RMS.
    """

    slip: np.ndarray
    slip_angle: np.ndarray
    load_N: np.ndarray
    drawbar_N: np.ndarray
    lateral_N: np.ndarray
    sinkage_m: np.ndarray
    torque_Nm: np.ndarray
    valid: np.ndarray
    reasons: list[list[str]]
    rms: dict[str, float]
    n_used: dict[str, int]

    def rows(self) -> list[dict]:
        """One JSON-ready dict per row (``jaxwheel-predict/1`` row objects)."""
        out = []
        for i in range(self.slip.shape[0]):
            row = {
                "slip": float(self.slip[i]),
                "slip_angle_deg": float(np.rad2deg(self.slip_angle[i])),
                "load_N": float(self.load_N[i]),
                **{
                    k: _num(getattr(self, k)[i]) for k in ("drawbar_N", "lateral_N", "sinkage_m", "torque_Nm")
                },
                "valid": bool(self.valid[i]),
            }
            if not self.valid[i]:
                row["reasons"] = self.reasons[i]
            out.append(row)
        return out

    def to_json(self) -> dict:
        """The ``jaxwheel-predict/1`` record: ``rows`` (input order) and ``rms`` per
        measured quantity (``null`` where no row was usable), with ``n_used`` per
        quantity, ``n_rows`` and ``n_invalid``."""
        return {
            "schema": PREDICT_SCHEMA,
            "n_rows": int(self.slip.shape[0]),
            "n_invalid": int((~self.valid).sum()),
            "rms": {q: _num(v) for q, v in self.rms.items()},
            "n_used": dict(self.n_used),
            "rows": self.rows(),
        }


def _num(x) -> float | None:
    return float(x) if np.isfinite(x) else None


def predict(
    soil: jw.Soil, wheel: jw.Wheel, data: WheelData, options: jw.ModelOptions = jw.DEFAULT_OPTIONS
) -> Prediction:
    """The model (``soil``, ``wheel``, ``options``) at each row's slip, slip angle and load.

    Rows with a slip angle need a 3-D option (``options.lateral``). A row the model cannot
    solve is kept, flagged invalid with its reasons, and left out of the RMS.

    >>> import jaxwheel as jw
    >>> from jaxwheel import optimize
    >>> soil, wheels, load = jw.paper_case()
    >>> d = optimize.WheelData.from_arrays([0.1, 0.3], 49.05, drawbar_N=[2.0, 5.0])
    >>> p = predict(soil, wheels[2], d)
    >>> sorted(p.rms)
    ['drawbar_N']
    """
    beta = np.zeros_like(data.slip) if data.slip_angle is None else data.slip_angle
    p = jw.performance(soil, wheel, jw.Load(data.load_N), data.slip, options, slip_angle=beta)
    valid = np.asarray(p.valid)
    reasons = []
    for i in range(data.n_rows):
        lane = jax.tree_util.tree_map(lambda x, i=i: np.asarray(x)[i], p.validity)
        reasons.append([] if valid[i] else lane.codes())
    model = {q: np.asarray(getattr(p, attr), np.float64) for q, attr in MODEL_FIELD.items()}
    rms, n_used = {}, {}
    for q in data.quantities:
        use = np.isfinite(data.values[q]) & valid & np.isfinite(model[q])
        n_used[q] = int(use.sum())
        rms[q] = (
            float(np.sqrt(np.mean((model[q][use] - data.values[q][use]) ** 2))) if use.any() else float("nan")
        )
    return Prediction(
        slip=data.slip,
        slip_angle=beta,
        load_N=data.load_N,
        drawbar_N=model["drawbar_N"],
        lateral_N=model["lateral_N"],
        sinkage_m=model["sinkage_m"],
        torque_Nm=model["torque_Nm"],
        valid=valid,
        reasons=reasons,
        rms=rms,
        n_used=n_used,
    )
