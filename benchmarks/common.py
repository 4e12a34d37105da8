"""Plain-float case description shared by the two baselines (no jaxwheel import).

A case is three mappings of plain floats, SI units, angles in radians:

* soil: ``c, phi, k_c, k_phi, n, k, lam, a_0, a_1`` (jaxwheel.Soil's fields);
* wheel: ``D, b, P_w, h, k_e`` and the bool ``rigid`` (jaxwheel.Wheel's fields);
* the load ``W`` [N].

The baselines take these, so that they share no code with the library they check.
"""

from __future__ import annotations

import dataclasses
import math

SOIL_FIELDS = ("c", "phi", "k_c", "k_phi", "n", "k", "lam", "a_0", "a_1")
WHEEL_FIELDS = ("D", "b", "P_w", "h", "k_e")
#: Deflection angle under which a wheel counts as rigid (seed paper Sec 3.1) [rad].
RIGID_CUT = math.radians(0.5)

#: Output fields both baselines return (jaxwheel.Performance / StaticState names).
OUTPUT_FIELDS = ("z", "theta_f", "theta_r", "theta_m", "Fz", "H", "R_c", "R_w", "R", "DP", "T", "eta")
STATIC_FIELDS = ("theta_t", "delta_t", "l_t", "z0")
#: The dynamic solvers (jaxwheel ``SOLVER_OPTIONS``), the default first.
SOLVERS = ("secant", "newton", "illinois")


@dataclasses.dataclass(frozen=True)
class Options:
    """The model readings (docs/model.md options) and solver sizes, mirroring ModelOptions
    (same names, same defaults). ``solver``: the dynamic solve, ``"secant"`` (the default:
    scan and ``secant_coarse_steps`` secant steps at ``coarse_order``, ``secant_steps`` at
    ``quad_order``), ``"newton"`` (scan and ``coarse_steps`` Newton steps at
    ``coarse_order``, ``newton_steps`` at ``quad_order``) or ``"illinois"`` (scan and
    ``refine_steps`` Illinois steps). The SciPy reference uses only the readings: it scans
    a fixed bracket (``scipy_reference.SCAN_POINTS``), refines every root by brentq and
    integrates adaptively."""

    torque: str = "paper"
    braking: str = "paper"
    quad_order: int = 24
    solver: str = "secant"
    scan_points: int = 12
    refine_steps: int = 12
    coarse_order: int = 8
    coarse_steps: int = 6
    newton_steps: int = 2
    secant_coarse_steps: int = 7
    secant_steps: int = 3

    def __post_init__(self) -> None:
        if self.solver not in SOLVERS:
            raise ValueError(f"Options.solver = {self.solver!r}; valid: {SOLVERS}")


def to_plain(obj, fields) -> dict:
    """Fields of a dataclass-like object as a dict (floats, or arrays when batched)."""
    return {f: getattr(obj, f) for f in fields}


DEFAULT_OPTIONS = Options()
