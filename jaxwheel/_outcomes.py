"""One vocabulary of outcomes: the flags every result carries, their codes and messages.

Inside jit/vmap nothing raises: each lane carries :class:`Validity`'s boolean flags as
data, so one bad lane does not kill a sweep (optimistix ``throw=False`` and result
codes). optimistix keeps its result codes and their messages in one table
(``RESULTS``) used by every solver; here :data:`REASONS` plays that part for the
model's validity flags, the optimiser's constraints and the fit's row notes: each
condition has one code, the name of its flag, and text is made from the codes at the
edge (reports, CLI, CSV), so the same condition reads the same everywhere. See
docs/model.md, "Validity flags".
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import jax
import jax.numpy as jnp
import numpy as np

from ._pytree import pytree_dataclass


@dataclasses.dataclass(frozen=True)
class Reason:
    """An outcome the model, the optimiser or the fit reports.

    Attributes:
        code: stable identifier (also the constraint name where one exists).
        label: a few words, for tables and CSV cells.
        message: one sentence, for reports and error lines.
        fault: True when the number it flags is not valid (False: information only).
    """

    code: str
    label: str
    message: str
    fault: bool = True


_ALL = (
    Reason(
        "static_infeasible_rigid",
        "no static equilibrium",
        "no static equilibrium: as a rigid wheel it would sink to its axle (z0 >= r)",
    ),
    Reason(
        "static_infeasible",
        "no static equilibrium",
        "no static equilibrium: the wheel cannot carry the load with its static sinkage "
        "above the axle (see StaticState.max_load)",
    ),
    Reason(
        "dynamic_not_found",
        "no dynamic sinkage in range",
        "no dynamic equilibrium in the sinkage range searched: z <= r (below the axle) for the "
        "seed model, z <= D (the wheel buried to its top) for the 3-D model (ModelOptions.lateral set)",
    ),
    Reason(
        "bottomed_out", "bottomed out", "bottomed out: deflection delta_t exceeds the deformable height h"
    ),
    Reason(
        "eta_exceeds_one",
        "eta > 1",
        "eta > 1: power balance violated (torque option 'paper', see docs/model.md)",
    ),
    Reason("slip_out_of_range", "slip outside [-1, 1]", "slip outside [-1, 1]"),
    Reason(
        "params_out_of_range",
        "parameter out of range",
        "a soil, wheel or load parameter is outside its valid range (traced input)",
    ),
    Reason(
        "slip_angle_out_of_range",
        "slip angle outside [-90, 90] deg",
        "slip angle outside [-pi/2, pi/2] rad (traced input)",
    ),
    Reason(
        "outside_tested_domain",
        "outside the tested domain",
        "an input lies outside the domain the tests cover (jaxwheel.TESTED_DOMAIN, docs/model.md)",
        fault=False,
    ),
    Reason(
        "eta_undefined",
        "eta undefined (T <= 0)",
        "no axle power (T <= 0): tractive efficiency undefined",
        fault=False,
    ),
    Reason(
        "braking",
        "braking: eta not applicable",
        "braking slip: tractive efficiency not applicable",
        fault=False,
    ),
    Reason(
        "drawbar_unreachable",
        "drawbar pull not reached",
        "required drawbar pull not reached for any slip <= 1",
    ),
    Reason("objective_undefined", "objective undefined", "the model gives no objective value"),
    Reason(
        "rigid_cut",
        "rigid cut",
        "rigid cut (theta_t = 0.5 deg): the model switches to the rigid wheel here",
        fault=False,
    ),
)

#: Every reason by code.
REASONS: Mapping[str, Reason] = {r.code: r for r in _ALL}


def reason_codes(flags: Mapping[str, bool]) -> list[str]:
    """The codes explaining one result, from its :class:`Validity` flags (by field name).

    A failed static equilibrium is the root cause: the dynamic solve is then not
    reported separately. ``eta_undefined`` and ``braking`` (information) come last. Flags that a record does
    not keep count as good (``rigid`` as False: both static codes share one label).
    """
    out = []
    if not flags["static_feasible"]:
        out.append("static_infeasible_rigid" if flags.get("rigid", False) else "static_infeasible")
    elif not flags["dynamic_found"]:
        out.append("dynamic_not_found")
    if flags["bottomed_out"]:
        out.append("bottomed_out")
    if flags["eta_exceeds_one"]:
        out.append("eta_exceeds_one")
    if not flags.get("slip_in_range", True):
        out.append("slip_out_of_range")
    if not flags.get("params_in_range", True):
        out.append("params_out_of_range")
    if not flags.get("slip_angle_in_range", True):
        out.append("slip_angle_out_of_range")
    if not flags.get("in_tested_domain", True):
        out.append("outside_tested_domain")
    if flags.get("eta_undefined", False):
        out.append("eta_undefined")
    if flags["braking"]:
        out.append("braking")
    return out


def messages(codes: list[str]) -> list[str]:
    """The sentences for ``codes``."""
    return [REASONS[c].message for c in codes]


def labels(codes: list[str]) -> list[str]:
    """The short labels for ``codes``."""
    return [REASONS[c].label for c in codes]


@pytree_dataclass
class Validity:
    """Boolean flags (arrays broadcasting like the result).

    Attributes:
        static_feasible: a static equilibrium F_z0 = W exists (Sec 3.1) with the static
            sinkage z0 + δ_t below the axle. If not, every quantity that needs it is NaN.
        dynamic_found: a dynamic sinkage z ≤ z_max with F_z = W exists (Sec 4.1 step 3; z_max =
            r for the seed model, D for the 3-D model: ``jaxwheel._model.dynamic.sinkage_limit``). If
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
