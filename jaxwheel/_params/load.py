"""Vertical wheel load W, given as a force or as a mass under a gravity."""

from __future__ import annotations

from jax.typing import ArrayLike

from .._pytree import pytree_dataclass
from .ranges import check_eager, check_range

#: Surface gravities [m/s²] accepted by name.
GRAVITY: dict[str, float] = {"earth": 9.81, "mars": 3.71, "moon": 1.62}


def gravity_value(gravity: str | float) -> float:
    """A gravity name (``earth``, ``mars``, ``moon``) or a value in m/s², as m/s²."""
    if isinstance(gravity, str):
        key = gravity.strip().lower()
        if key in GRAVITY:
            return GRAVITY[key]
        try:
            gravity = float(key)
        except ValueError:
            raise ValueError(
                f"gravity = {gravity!r} is neither one of {sorted(GRAVITY)} nor a number in m/s²"
            ) from None
    check_range("Load", "gravity", gravity, lo=0.0, lo_open=True, unit="m/s^2")
    return float(gravity)


@pytree_dataclass
class Load:
    """The vertical load on the wheel.

    Attributes:
        W: load W [N], a force (the paper's Table 2 "5.0 kg" is W = 5.0 kg × g).

    >>> round(float(Load.from_mass(5.0, "earth").W), 3)
    49.05
    """

    W: ArrayLike

    def __post_init__(self) -> None:
        # Field by field: concrete fields are checked, traced ones are left to the flags.
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` for a concrete W out of range (:data:`jaxwheel.PARAMETER_RANGES`)."""
        check_eager(load=self)

    @classmethod
    def from_mass(cls, mass: ArrayLike, gravity: str | float = "earth") -> Load:
        """W = mass [kg] × g; ``gravity`` is ``earth`` (9.81), ``mars`` (3.71), ``moon`` (1.62)
        or a value in m/s²."""
        check_range("Load", "mass", mass, lo=0.0, lo_open=True, unit="kg")
        return cls(W=mass * gravity_value(gravity))
