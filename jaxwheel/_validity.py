"""Validity record carried by every result: why a number can or cannot be trusted.

Inside jit/vmap nothing raises: each lane carries these flags as data, so one bad lane
does not kill a sweep (optimistix ``throw=False`` and result codes). See docs/model.md,
"Validity flags"; their text is in :mod:`jaxwheel._results`.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from ._pytree import pytree_dataclass
from ._results import messages, reason_codes


@pytree_dataclass
class Validity:
    """Boolean flags (arrays broadcasting like the result).

    Attributes:
        static_feasible: a static equilibrium F_z0 = W exists (Sec 3.1) with the static
            sinkage z0 + δ_t below the axle. If not, every quantity that needs it is NaN.
        dynamic_found: a dynamic sinkage z ≤ z_max with F_z = W exists (Sec 4.1 step 3; z_max =
            r for the seed model, D for the 3-D model: ``jaxwheel._dynamic.sinkage_limit``). If
            not, the forces are NaN.
        rigid: the wheel is rigid (asked for, or θ_t < 0.5°). Information, not a fault.
        bottomed_out: δ_t > h: the deflection exceeds the deformable height, the wheel
            would rest on its rim. Numbers are computed but not valid.
        eta_exceeds_one: η > 1, the power balance is violated (possible with
            ``torque="paper"``). Numbers are computed but not valid.
        slip_in_range: −1 ≤ s ≤ 1 (eq 9).
        braking: s < 0: η (eq 18) is a driving efficiency and is reported as NaN.
        params_in_range: every soil, wheel and load field lies in its valid range. Concrete
            input out of range raises eagerly; this flag catches traced input (inside
            jit/vmap/grad), whose numbers are then computed but not valid.
        in_tested_domain: every input lies in the domain the tests cover
            (:data:`jaxwheel.TESTED_DOMAIN`, docs/model.md). Information, like ``rigid``:
            ``valid`` does not depend on it.
        slip_angle_in_range: −π/2 ≤ β ≤ π/2 (the 3-D model; concrete β out of range raises
            eagerly, this flag catches traced β).
        eta_undefined: driving slip with T ≤ 0: no axle power goes in, so η = DP v / (T ω)
            (eq 18) is undefined and reported as NaN. Information, like ``braking``: the
            other quantities are valid (e.g. a free-rolling wheel on stiff clay at s = 0).
    """

    static_feasible: jax.Array
    dynamic_found: jax.Array
    rigid: jax.Array
    bottomed_out: jax.Array
    eta_exceeds_one: jax.Array
    slip_in_range: jax.Array
    braking: jax.Array
    params_in_range: jax.Array = True
    slip_angle_in_range: jax.Array = True
    in_tested_domain: jax.Array = True
    eta_undefined: jax.Array = False

    @property
    def valid(self) -> jax.Array:
        """All physics checks pass (``rigid`` and ``braking`` are information only)."""
        return (
            self.static_feasible
            & self.dynamic_found
            & ~self.bottomed_out
            & ~self.eta_exceeds_one
            & self.slip_in_range
            & self.params_in_range
            & self.slip_angle_in_range
        )

    def reasons(self) -> list[str]:
        """Human-readable reasons for a single (scalar) concrete result.

        The messages of :meth:`codes` (:data:`jaxwheel.REASONS`). For a batch, select one
        lane first, e.g. ``jax.tree_util.tree_map(lambda x: x[i], result.validity).reasons()``.
        """
        return messages(self.codes())

    def codes(self) -> list[str]:
        """Reason codes (keys of :data:`jaxwheel.REASONS`) for a single concrete result."""
        values = {f.name: np.asarray(getattr(self, f.name)) for f in dataclasses.fields(self)}
        if any(v.size != 1 for v in values.values()):
            shape = np.broadcast_shapes(*(v.shape for v in values.values()))
            raise ValueError(
                f"Validity.reasons() explains one result; these flags have shape {shape}: "
                "select a lane first, e.g. jax.tree_util.tree_map(lambda x: x[i], validity)"
            )
        flags = {name: bool(v.item()) for name, v in values.items()}
        return reason_codes(flags)

    def all(self) -> Validity:
        """Reduce every flag over all axes (any for faults, all for the good ones)."""
        return Validity(
            static_feasible=jnp.all(self.static_feasible),
            dynamic_found=jnp.all(self.dynamic_found),
            rigid=jnp.all(self.rigid),
            bottomed_out=jnp.any(self.bottomed_out),
            eta_exceeds_one=jnp.any(self.eta_exceeds_one),
            slip_in_range=jnp.all(self.slip_in_range),
            braking=jnp.any(self.braking),
            params_in_range=jnp.all(self.params_in_range),
            slip_angle_in_range=jnp.all(self.slip_angle_in_range),
            in_tested_domain=jnp.all(self.in_tested_domain),
            eta_undefined=jnp.any(self.eta_undefined),
        )
