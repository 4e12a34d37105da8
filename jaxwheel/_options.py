"""Static model options (readings of the paper that are choices, docs/model.md)."""

from __future__ import annotations

import dataclasses

TORQUE_OPTIONS = ("paper", "tread")
BRAKING_OPTIONS = ("paper", "kinematic")
SOLVER_OPTIONS = ("newton", "illinois")


@dataclasses.dataclass(frozen=True)
class ModelOptions:
    """Structural choices; hashable, passed as a static argument.

    Attributes:
        torque: ``"paper"``: eq 19 as printed (flat-section shear with lever r − δ_t);
            ``"tread"``: lever r, consistent with the tread kinematics of eq 12 (η ≤ 1).
        braking: ``"paper"``: eq 11 with factor (1 − s) for every s; ``"kinematic"``: for
            s < 0 the braked-wheel displacement j = r[(1+s)(θ_f−θ) − (sin θ_f − sin θ)],
            so s = −1 is a locked wheel.
        quad_order: Gauss–Legendre points per contact section (see docs/model.md for the
            convergence study behind the default).
        solver: refinement of the dynamic solve's scan cell: ``"illinois"`` (bracketed
            regula falsi, :func:`jaxwheel.first_root`; the default) or ``"newton"``
            (safeguarded Newton, :func:`jaxwheel.first_root_newton`, opt-in with
            ``scan_points=12``: 2-3x faster, but see docs/model.md, Solvers, for the one
            property-test lane it still misses under a fused jit).
        scan_points: points of the dynamic solve's coarse bracket scan before the
            refinement.
        refine_steps: Illinois (bracketed regula falsi) steps after a scan (fixed cost
            under vmap): the static solve, and the dynamic one with ``solver="illinois"``.
        newton_steps: safeguarded Newton steps after the dynamic scan with
            ``solver="newton"`` (fixed cost under vmap).
    """

    torque: str = "paper"
    braking: str = "paper"
    quad_order: int = 24
    solver: str = "illinois"
    scan_points: int = 32
    refine_steps: int = 12
    newton_steps: int = 5

    def __post_init__(self) -> None:
        if self.torque not in TORQUE_OPTIONS:
            raise ValueError(f"ModelOptions.torque = {self.torque!r}; valid: {TORQUE_OPTIONS}")
        if self.braking not in BRAKING_OPTIONS:
            raise ValueError(f"ModelOptions.braking = {self.braking!r}; valid: {BRAKING_OPTIONS}")
        if self.solver not in SOLVER_OPTIONS:
            raise ValueError(f"ModelOptions.solver = {self.solver!r}; valid: {SOLVER_OPTIONS}")
        for name, lo in (
            ("quad_order", 2),
            ("scan_points", 4),
            ("refine_steps", 2),
            ("newton_steps", 1),
        ):
            v = getattr(self, name)
            if not isinstance(v, int) or v < lo or v > 4096:
                raise ValueError(f"ModelOptions.{name} = {v!r} is outside the valid range [{lo}, 4096]")


#: The default options (the paper's readings, the default solver sizes).
DEFAULT_OPTIONS = ModelOptions()
