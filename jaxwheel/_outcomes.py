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
    """A condition the model, the optimiser or the fit reports, by its one name.

    Attributes:
        code: the condition's name: the :class:`Validity` field that carries it where
            there is one, the constraint name of ``jaxwheel.optimize`` where there is one,
            and the key in JSON records and reports.
        label: a few words, for tables and CSV cells.
        message: one sentence, for reports and error lines.
        fault: True when the number it flags is not valid (False: information only).
        reported_when: the value of the condition's flag that is reported (False for a
            condition that should hold, such as ``static_equilibrium``; True for one that
            should not, such as ``bottomed_out``).
        rigid_message: the sentence for a rigid wheel, where it differs.
    """

    code: str
    label: str
    message: str
    fault: bool = True
    reported_when: bool = True
    rigid_message: str | None = None


_ALL = (
    Reason(
        "static_equilibrium",
        "no static equilibrium",
        "no static equilibrium: the wheel cannot carry the load with its static sinkage "
        "above the axle (see StaticState.max_load)",
        reported_when=False,
        rigid_message="no static equilibrium: as a rigid wheel it would sink to its axle (z0 >= r)",
    ),
    Reason(
        "dynamic_equilibrium",
        "no dynamic sinkage in range",
        "no dynamic equilibrium in the sinkage range searched: z <= r (below the axle) for the "
        "seed model, z <= D (the wheel buried to its top) for the 3-D model (ModelOptions.lateral set); "
        "a root pair closer than one cell of the sinkage scan (ModelOptions.scan_points) is not resolved",
        reported_when=False,
    ),
    Reason(
        "bottomed_out", "bottomed out", "bottomed out: deflection delta_t exceeds the deformable height h"
    ),
    Reason(
        "eta_exceeds_one",
        "eta > 1",
        "eta > 1: power balance violated (torque option 'paper', see docs/model.md)",
    ),
    Reason("slip_in_range", "slip outside [-1, 1]", "slip outside [-1, 1]", reported_when=False),
    Reason(
        "params_in_range",
        "parameter out of range",
        "a soil, wheel or load parameter is outside its valid range (traced input)",
        reported_when=False,
    ),
    Reason(
        "slip_angle_in_range",
        "slip angle outside [-90, 90] deg",
        "slip angle outside [-pi/2, pi/2] rad (traced input)",
        reported_when=False,
    ),
    Reason(
        "in_tested_domain",
        "outside the tested domain",
        "an input lies outside the domain the tests cover (jaxwheel.TESTED_DOMAIN, docs/model.md)",
        fault=False,
        reported_when=False,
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
        "drawbar_reachable",
        "drawbar pull not reached",
        "required drawbar pull not reached for any slip <= 1",
        reported_when=False,
    ),
    Reason(
        "sinkage_within_limit",
        "sinkage above limit",
        "dynamic sinkage z above the design's sinkage limit (max_sinkage)",
        reported_when=False,
    ),
    Reason(
        "slip_within_limit",
        "slip above limit",
        "operating slip above the design's slip limit (max_slip)",
        reported_when=False,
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

#: The :class:`Validity` flags explained by :func:`reason_codes`, in the order reasons
#: are listed (faults first, information last).
_EXPLAINED = (
    "static_equilibrium",
    "dynamic_equilibrium",
    "bottomed_out",
    "eta_exceeds_one",
    "slip_in_range",
    "params_in_range",
    "slip_angle_in_range",
    "in_tested_domain",
    "eta_undefined",
    "braking",
)


def reason_codes(flags: Mapping[str, bool]) -> list[str]:
    """The codes explaining one result, from its :class:`Validity` flags (by field name).

    A failed static equilibrium is the root cause: the dynamic solve is then not
    reported separately. Flags that a record does not keep count as good.
    """
    out = []
    for code in _EXPLAINED:
        reason = REASONS[code]
        if code not in flags:
            continue
        if bool(flags[code]) == reason.reported_when:
            out.append(code)
    if "static_equilibrium" in out and "dynamic_equilibrium" in out:
        out.remove("dynamic_equilibrium")
    return out


def messages(codes: list[str], rigid: bool = False) -> list[str]:
    """The sentences for ``codes`` (of a rigid wheel's result: ``rigid``)."""
    return [(rigid and REASONS[c].rigid_message) or REASONS[c].message for c in codes]


def labels(codes: list[str]) -> list[str]:
    """The short labels for ``codes``."""
    return [REASONS[c].label for c in codes]


@pytree_dataclass
class Validity:
    """Boolean flags (arrays broadcasting like the result).

    Attributes:
        static_equilibrium: a static equilibrium F_z0 = W exists (Sec 3.1) with the static
            sinkage z0 + δ_t below the axle. If not, every quantity that needs it is NaN.
        dynamic_equilibrium: a dynamic sinkage z ≤ z_max with F_z = W exists (Sec 4.1 step 3; z_max =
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

    static_equilibrium: jax.Array
    dynamic_equilibrium: jax.Array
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
            self.static_equilibrium
            & self.dynamic_equilibrium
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
        return messages(self.codes(), rigid=bool(np.asarray(self.rigid)))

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

    def reduce(self, all_=jnp.all, any_=jnp.any) -> Validity:
        """Every flag reduced over all axes: ``all_`` for the conditions that should hold
        (``static_equilibrium``, ``slip_in_range``, …), ``any_`` for the others
        (``bottomed_out``, ``braking``, …). ``rigid`` holds only where every lane is rigid."""
        out = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            should_hold = f.name == "rigid" or not REASONS[f.name].reported_when
            out[f.name] = all_(value) if should_hold else any_(value)
        return Validity(**out)

    def all(self) -> Validity:
        """:meth:`reduce` with ``jnp.all`` and ``jnp.any``."""
        return self.reduce()
