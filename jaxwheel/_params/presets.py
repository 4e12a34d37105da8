"""The seed paper's simulation case (Table 2)."""

from __future__ import annotations

import math

from .load import Load, gravity_value
from .soil import Soil
from .wheel import Wheel

#: Wheel pressures of Table 2 / Sec 4.1 [Pa].
PAPER_PRESSURES: tuple[float, ...] = (1250.0, 2500.0, 5000.0, 10000.0)


def paper_soil() -> Soil:
    """Table 2's soil: c = 800 Pa, φ = 37.2°, k_c = 1.37e3, k_φ = 8.14e5, n = 1,
    k = 0.02 m, λ = 0.1, a_0 = 0.4, a_1 = 0.15."""
    return Soil(
        c=800.0, phi=math.radians(37.2), k_c=1.37e3, k_phi=8.14e5, n=1.0, k=0.02, lam=0.1, a_0=0.4, a_1=0.15
    )


def paper_wheel(P_w: float) -> Wheel:
    """Table 2's wheel: D = 0.20 m, b = 0.10 m, h = 0.05 m, k_e = 7, at pressure P_w [Pa]."""
    return Wheel(D=0.20, b=0.10, P_w=P_w, h=0.05, k_e=7.0)


def paper_case(gravity: str | float = "earth") -> tuple[Soil, list[Wheel], Load]:
    """Table 2: the soil, the four wheels (P_w = 1250, 2500, 5000, 10000 Pa) and the load
    W = 5.0 kg × g (``gravity``: ``earth`` 9.81, ``mars`` 3.71, ``moon`` 1.62 or m/s²)."""
    return paper_soil(), [paper_wheel(p) for p in PAPER_PRESSURES], Load(W=5.0 * gravity_value(gravity))
