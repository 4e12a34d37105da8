"""The outcome of a design search (:class:`OptimumResult`) and its constructors."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

import jaxwheel as jw

from ._constraints import margins, satisfied
from ._evaluation import index


@dataclasses.dataclass(frozen=True)
class OptimumResult:
    """Outcome of a design search. SI units (Pa, m, J/m); η [-].

    Attributes:
        objective_name: ``eta_at_slip``, ``mean_eta_over_band``, ``eta_at_drawbar`` or
            ``energy_at_drawbar``.
        objective_description: the objective in words, with its parameters.
        quantity: what the objective optimises: ``"eta"`` (maximised) or
            ``"energy_J_per_m"`` (minimised); its value at the optimum is the attribute
            of that name.
        torque: the torque reading used (``"paper"`` or ``"tread"``).
        braking: the braking reading used (``"paper"`` or ``"kinematic"``).
        fields: the wheel fields optimised.
        bounds: field -> (lower, upper) bounds searched.
        valid: an admissible optimum was found. If False, ``design``, ``eta`` and
            ``energy_J_per_m`` are None and ``message`` says why.
        design: field -> optimal value (None if not valid).
        eta: η at the optimum's operating point (a band: its mean η) [-].
        energy_J_per_m: energy per metre travelled at the operating slip [J/m] (of the
            objective's wheels; one wheel for the η objectives; None for a band).
        gradient: field -> d quantity / d field at the optimum [quantity/unit] (non-zero
            at an optimum on a constraint or bound: it would improve beyond it).
        operating_slip: the slip of the objective at the optimum (s*, for a drawbar pull).
        iterations: gradient steps taken (the same for every start).
        evaluations: model evaluations spent, all stages (see :mod:`optimize._search1d`).
        active_constraints: constraints (and ``P_w_min``-style bounds, ``rigid_cut``)
            the optimum sits on.
        margins: constraint margins at the optimum (≥ 0 admissible).
        validity: the model's flags at the optimum (constraint -> holds, and ``rigid``).
        starts: the start values of the fields, one row per start.
        history: ``x`` (iterations, starts, fields), the quantity (key ``quantity``;
            iterations, starts), ``admissible`` (iterations, starts), one entry per
            evaluated iterate.
        scan: ``x`` (points, fields), the quantity (key ``quantity``), ``score`` (what
            the search maximises), ``admissible``, ``violated`` (names per point) of the
            coarse stage.
        message: a one-line summary.
        static: the static state of the optimal design, from the search's own
            evaluation there: ``delta_t`` [m], ``theta_t`` [rad], ``rigid`` (None if
            not valid).
    """

    objective_name: str
    objective_description: str
    quantity: str
    torque: str
    braking: str
    fields: tuple[str, ...]
    bounds: dict[str, tuple[float, float]]
    valid: bool
    design: dict[str, float] | None
    eta: float | None
    energy_J_per_m: float | None
    gradient: dict[str, float] | None
    operating_slip: float | None
    iterations: int
    evaluations: int
    active_constraints: tuple[str, ...]
    margins: dict[str, float] | None
    validity: dict[str, bool] | None
    starts: np.ndarray
    history: dict[str, np.ndarray]
    scan: dict[str, Any]
    message: str
    static: dict[str, Any] | None = None

    @property
    def P_w_opt(self) -> float | None:
        """The optimal wheel pressure [Pa], or None when no admissible design exists."""
        return None if self.design is None else self.design.get("P_w")

    def to_json(self) -> dict[str, Any]:
        """The ``jaxwheel-optimum/2`` record (JSON-ready: None and non-finite numbers
        become null)."""
        return jw.json_ready(
            {
                "schema": "jaxwheel-optimum/2",
                "P_w_opt": self.P_w_opt,
                "quantity": self.quantity,
                "eta": self.eta,
                "energy_J_per_m": self.energy_J_per_m,
                "objective_name": self.objective_name,
                "objective_description": self.objective_description,
                "iterations": self.iterations,
                "evaluations": self.evaluations,
                "active_constraints": list(self.active_constraints),
                "valid": self.valid,
                "readings": {"torque": self.torque, "braking": self.braking},
                "design": self.design,
                "gradient": self.gradient,
                "operating_slip": self.operating_slip,
                "bounds": {k: list(v) for k, v in self.bounds.items()},
                "margins": self.margins,
                "message": self.message,
            }
        )


def scalar_dict(d: Mapping[str, Any]) -> dict:
    """Concrete scalars as Python bools and floats."""
    return {k: (bool(v) if np.asarray(v).dtype == bool else float(v)) for k, v in d.items()}


def public_history(hist, quantity: str) -> dict[str, np.ndarray]:
    """The ascent history as the result reports it (field values, not logarithms)."""
    if not hist:
        return {}
    q = np.asarray(getattr(hist["ev"], quantity))
    return {"x": np.exp(hist["u"]), quantity: q, "admissible": hist["ok"]}


def scan_record(objective, ev, x: np.ndarray, ok: np.ndarray, **more) -> dict:
    """The scan stage's record: points, the quantity, the score, admissibility."""
    score = np.asarray(ev.score)
    return {"x": x, objective.quantity: np.asarray(getattr(ev, objective.quantity)), "score": score,
            "admissible": ok, **more}  # fmt: skip


def common_fields(objective, options, fields: tuple[str, ...], bounds: dict, scan: dict) -> dict:
    """The fields every result of a search carries, optimum or not: what was optimised,
    how, within which bounds, and the scan stage's record."""
    return dict(
        objective_name=objective.name,
        objective_description=objective.describe(),
        quantity=objective.quantity,
        torque=options.torque,
        braking=options.braking,
        fields=fields,
        bounds=bounds,
        scan=scan,
    )


def no_optimum(
    common: dict,
    evaluations: int,
    starts: np.ndarray,
    message: str,
    hist: dict | None = None,
) -> OptimumResult:
    """The result when no admissible design was found: flags and a message, no number."""
    return OptimumResult(
        **common,
        valid=False,
        design=None,
        eta=None,
        energy_J_per_m=None,
        gradient=None,
        operating_slip=None,
        iterations=0 if hist is None else hist["u"].shape[0],
        evaluations=evaluations,
        active_constraints=(),
        margins=None,
        validity=None,
        starts=starts,
        history=public_history(hist, common["quantity"]),
        message=message,
    )


def best_iterate(hist: dict) -> tuple[int, int] | None:
    """(iteration, start) of the best admissible iterate, or None when there is none."""
    value = np.where(hist["ok"], hist["score"], -np.inf)
    if not np.isfinite(value).any():
        return None
    it, k = np.unravel_index(np.argmax(value), value.shape)
    return int(it), int(k)


def optimum(
    common: dict,
    hist: dict,
    at: tuple[int, int],
    active: list[str],
    evaluations: int,
    starts: np.ndarray,
    objective,
    unit: str = "",
) -> OptimumResult:
    """The result at the iterate ``at`` of the history, on the ``active`` constraints."""
    it, k = at
    ev = index(hist["ev"], at)
    x = np.exp(hist["u"][it, k])
    design = {f: float(x[i]) for i, f in enumerate(common["fields"])}
    # d quantity / d score: 1 for η; E = −N·W·score for the energy (W fixed by the case).
    per_score = 1.0 if objective.quantity == "eta" else -float(ev.W) * objective.wheels
    gradient = {f: float(per_score * hist["grad_u"][it, k, i] / x[i]) for i, f in enumerate(common["fields"])}
    flags = scalar_dict(satisfied(ev))
    flags["rigid"] = bool(ev.validity.rigid)
    eta = float(ev.eta)
    energy = float(ev.energy_J_per_m)
    obj = float(getattr(ev, objective.quantity))
    objective_name = objective.name
    on = f"; on {', '.join(active)}" if active else ""
    where = ", ".join(f"{f} = {v:.6g}{unit}" for f, v in design.items())
    return OptimumResult(
        **common,
        valid=True,
        design=design,
        eta=eta,
        energy_J_per_m=energy if np.isfinite(energy) else None,
        gradient=gradient,
        operating_slip=float(ev.slip),
        iterations=hist["u"].shape[0],
        evaluations=evaluations,
        active_constraints=tuple(dict.fromkeys(active)),
        margins=scalar_dict(margins(ev)),
        validity=flags,
        starts=starts,
        history=public_history(hist, objective.quantity),
        message=f"{objective_name}: {objective.quantity} = {obj:.6g} at {where}{on}",
        static={"delta_t": float(ev.delta_t), "theta_t": float(ev.theta_t), "rigid": bool(ev.validity.rigid)},
    )
