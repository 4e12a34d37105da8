"""Soil parameters: Bekker pressure–sinkage, Mohr–Coulomb shear, Janosi–Hanamoto shear
deformation, Wong–Reece stress-peak parameters."""

from __future__ import annotations

import dataclasses

import jax
from jax.typing import ArrayLike

from .._pytree import pytree_dataclass
from .ranges import check_eager

#: Soil fields of the 3-D model (docs/model.md, "The 3-D wheel"), default 0.
SOIL_3D_FIELDS: tuple[str, ...] = ("n_1", "gamma", "mu_surf")


@pytree_dataclass
class Soil:
    """Terrain parameters, SI units, angles in radians.

    Every field is an array-like float (a pytree leaf), so ``jax.grad``, ``jax.vmap``
    and optax see a whole ``Soil``. Leading axes broadcast in sweeps.

    Attributes:
        c: cohesion c [Pa] (eq 10).
        phi: internal friction angle φ [rad], 0 < φ < π/2 (eq 10).
        k_c: cohesive pressure–sinkage modulus k_c [N/m^(n+1)] (Bekker 1969; eqs 2, 4, 5).
        k_phi: frictional pressure–sinkage modulus k_φ [N/m^(n+2)].
        n: sinkage exponent n [-], 0 < n < 3 (eq 2 and Bekker's sinkage carry 3 − n).
        k: shear deformation modulus k [m] (Janosi & Hanamoto 1961; eq 10).
        lam: rebound ratio λ [-] of the rear exit angle, 0 ≤ λ ≤ 1 (eq 7).
        a_0: stress-peak parameter a_0 [-] (eq 8; Wong & Reece 1967).
        a_1: stress-peak slip coefficient a_1 [-] (eq 8).
        n_1: slip-sinkage coefficient n_1 [-] of Ding et al. 2011, n(s) = n + n_1|s|
            (used only with ``ModelOptions(slip_sinkage=True)``; default 0).
        gamma: soil unit weight γ = ρ g [N/m³] of the bulldozing resistance (Hegedus;
            used only with ``ModelOptions(bulldozing=True)`` and, as ρ g of the
            resistive-force theory's ξ_n, with ``ModelOptions(stress="rft")``; default 0).
        mu_surf: wheel–soil interface friction coefficient μ_s [-] of the resistive-force
            theory (used only with ``ModelOptions(stress="rft")``; default 0).

    The last three are the 3-D models' (:data:`SOIL_3D_FIELDS`); at their default 0 the
    soil is the seed model's.

    >>> import math
    >>> soil = Soil(c=800.0, phi=math.radians(37.2), k_c=1.37e3, k_phi=8.14e5, n=1.0,
    ...             k=0.02, lam=0.1, a_0=0.4, a_1=0.15)
    >>> round(float(soil.phi_deg), 1)
    37.2
    """

    c: ArrayLike
    phi: ArrayLike
    k_c: ArrayLike
    k_phi: ArrayLike
    n: ArrayLike
    k: ArrayLike
    lam: ArrayLike
    a_0: ArrayLike
    a_1: ArrayLike
    n_1: ArrayLike = 0.0
    gamma: ArrayLike = 0.0
    mu_surf: ArrayLike = 0.0

    def __post_init__(self) -> None:
        # Field by field: concrete fields are checked even when others are traced.
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` for a concrete non-physical value (named, with its range).

        Traced fields are skipped (inside jit/vmap the result's flags report instead).
        The ranges are the ``Soil`` rows of :data:`jaxwheel.PARAMETER_RANGES`; those that
        need the wheel width (k_c/b + k_φ > 0) are checked by
        :func:`jaxwheel.validate_inputs`, which sees soil and wheel together.
        """
        check_eager(soil=self)

    @property
    def phi_deg(self) -> jax.Array:
        """Friction angle in degrees."""
        import jax.numpy as jnp

        return jnp.rad2deg(self.phi)

    def replace(self, **changes: ArrayLike) -> Soil:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)
