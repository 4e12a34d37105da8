"""Wheel design parameters (flexible or rigid)."""

from __future__ import annotations

import dataclasses
import math

from jax.typing import ArrayLike

from .._pytree import pytree_dataclass
from .ranges import check_eager


@pytree_dataclass
class Wheel:
    """A wheel, SI units.

    Attributes:
        D: diameter D [m] (r = D/2).
        b: width b [m].
        P_w: wheel pressure P_w [Pa] from the wheel's structural stiffness (eq 1).
            ``inf`` for a rigid wheel (see :meth:`Wheel.rigid_wheel`).
        h: deformable section height h [m] (eq 16; bottoming-out limit δ_t ≤ h).
        k_e: wheel-construction parameter k_e [-] of the flexing resistance (eq 16).
        rigid: static flag. ``True`` skips the deflection solve: δ_t = l_t = θ_t = 0.
        grouser_height: grouser height h_g [m] above the rim (r to the grouser base);
            0 without grousers, in (0, r) with them (docs/model.md, "Grousers").
        grouser_count: static int, number of grousers N ≥ 0; 0 (the default) is a smooth
            wheel. Structural: the grouser model reads only whether N > 0.

    A flexible wheel whose static deflection angle θ_t comes out below 0.5° is also
    treated as rigid (Sec 3.1); that decision is data (``StaticState.rigid``), this
    flag is structure.

    >>> wheel = Wheel(D=0.2, b=0.1, P_w=5000.0, h=0.05, k_e=7.0)
    >>> float(wheel.r)
    0.1
    """

    D: ArrayLike
    b: ArrayLike
    P_w: ArrayLike
    h: ArrayLike = 0.05
    k_e: ArrayLike = 7.0
    rigid: bool = dataclasses.field(default=False, metadata=dict(static=True))
    grouser_height: ArrayLike = 0.0
    grouser_count: int = dataclasses.field(default=0, metadata=dict(static=True))

    def __post_init__(self) -> None:
        # A static field must be a plain int (it keys compiled functions).
        count = self.grouser_count
        if isinstance(count, bool) or not isinstance(count, int) or count < 0:
            raise ValueError(f"Wheel.grouser_count = {count!r} must be an int >= 0 (0: no grousers)")
        # Field by field: concrete fields are checked, traced ones are left to the flags.
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` for a concrete non-physical value (named, with its range)."""
        check_eager(wheel=self)

    @classmethod
    def rigid_wheel(
        cls, D: ArrayLike, b: ArrayLike, grouser_height: ArrayLike = 0.0, grouser_count: int = 0
    ) -> Wheel:
        """A rigid wheel of diameter ``D`` [m] and width ``b`` [m] (P_w = ∞, no flat section),
        with ``grouser_count`` grousers of height ``grouser_height`` [m] (default none)."""
        return cls(
            D=D,
            b=b,
            P_w=math.inf,
            h=0.05,
            k_e=7.0,
            rigid=True,
            grouser_height=grouser_height,
            grouser_count=grouser_count,
        )

    @property
    def r(self) -> ArrayLike:
        """Radius r = D/2 [m]."""
        return self.D / 2

    def replace(self, **changes: ArrayLike) -> Wheel:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)
