"""Design constraints: which designs the model can vouch for, as flags and smooth margins.

A design (soil, wheel, load) is admissible when

==================== ============================================ =========================
name                 holds when                                   margin m (≥ 0 admissible)
==================== ============================================ =========================
static_equilibrium   the wheel carries W at rest (Sec 3.1)        (max_load − W) / W
dynamic_equilibrium  a dynamic sinkage z ≤ r exists (Sec 4.1)     +1 / −1 (a flag only)
bottomed_out         not bottomed out: δ_t ≤ h                    (h − δ_t) / h
eta_exceeds_one      not so: η ≤ 1 at every slip the objective    1 − η_max
                     uses (the power balance)
drawbar_reachable    DP(s) = DP_req for some s ∈ [0, 1]           (DP(1) − DP_req) / W
sinkage_within_limit z ≤ max_sinkage at every slip used           1 − z / max_sinkage
slip_within_limit    s ≤ max_slip at every slip used              1 − s / max_slip
==================== ============================================ =========================

The two limits are the design's own (``optimal_design(max_sinkage=, max_slip=)``;
infinite by default, when they always hold with margin 1).

Each name is the condition's one name (:data:`jaxwheel.REASONS`): the
:class:`jaxwheel.Validity` flag, the reason code and the key in records.

Two uses, two representations:

* **Flags** (:func:`satisfied`) are the model's own validity flags
  (:class:`jaxwheel.Validity`); they decide admissibility everywhere. The P_w search
  (:mod:`optimize._search1d`) uses them to bracket each constraint boundary on its coarse
  scan and then bisects to it, and projects the gradient iterates onto the admissible
  interval: an exact projection, so no penalty weight biases a P_w optimum that sits on
  a constraint.
* **Margins** (:func:`margins`) are dimensionless and continuous in the design; each is
  ≥ 0 exactly where its flag holds (up to the max-load scan resolution of the static
  solve). The joint optimiser over several wheel fields, where the admissible set is no
  box, adds the quadratic exterior penalty ρ Σ_i min(0, m_i)² (:func:`penalty`) and keeps
  only admissible iterates as candidates. A quadratic penalty is zero and flat inside
  the admissible set (no barrier bias at an interior optimum) and needs no admissible
  start; its price is that iterates may step outside, which the candidate filter makes
  harmless. The dynamic-equilibrium flag has no smooth margin; it enters the penalty
  as a step (no gradient) and is always enforced through the flags.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from jaxwheel import REASONS

from ._objectives import ObjectiveEval

#: Constraint names, in the order results list them.
CONSTRAINTS: tuple[str, ...] = (
    "static_equilibrium",
    "dynamic_equilibrium",
    "bottomed_out",
    "eta_exceeds_one",
    "drawbar_reachable",
    "sinkage_within_limit",
    "slip_within_limit",
)

#: What a violated constraint means, for messages: the text of ``jaxwheel.REASONS``,
#: whose codes are the constraint names (one name per condition), and of the two other
#: things a search reports at a boundary.
DESCRIPTIONS: dict[str, str] = {
    name: REASONS[name].message for name in (*CONSTRAINTS, "objective_undefined", "rigid_cut")
}


def _nan_to(xp, x: jax.Array, fill: float) -> jax.Array:
    # Margins where the model gives no number (an infeasible lane) count as violated.
    return xp.where(xp.isfinite(x), x, fill)


def margins(ev: ObjectiveEval) -> dict[str, jax.Array]:
    """Dimensionless margins, ≥ 0 where the constraint holds (see the module table).

    Traced (the penalty) in jnp; on a concrete evaluation held in numpy (a result's
    margins) in numpy: the same IEEE operations, without a compiled program each.
    """
    xp = np if isinstance(ev.W, np.ndarray | np.generic) else jnp
    feasible = ev.validity.static_equilibrium
    return {
        "static_equilibrium": (ev.max_load - ev.W) / ev.W,
        "dynamic_equilibrium": xp.where(~feasible | ev.validity.dynamic_equilibrium, 1.0, -1.0).astype(
            ev.W.dtype
        ),
        "bottomed_out": xp.where(feasible, (ev.h - ev.delta_t) / ev.h, 1.0),
        "eta_exceeds_one": xp.where(feasible, _nan_to(xp, 1.0 - ev.eta_max, 0.0), 1.0),
        "drawbar_reachable": xp.where(feasible, _nan_to(xp, ev.dp_reach / ev.W, -1.0), 1.0),
        "sinkage_within_limit": _limit_margin(xp, ev.sinkage, ev.max_sinkage, feasible),
        "slip_within_limit": _limit_margin(xp, ev.slip_max, ev.max_slip, feasible),
    }


def _limit_margin(xp, x, limit, feasible):
    """1 − x/limit (1 without a limit, or where the design has no equilibrium)."""
    finite = xp.isfinite(limit)
    safe = xp.where(finite, limit, 1.0)
    return xp.where(feasible & finite, _nan_to(xp, 1.0 - x / safe, -1.0), 1.0)


def satisfied(ev: ObjectiveEval) -> dict[str, jax.Array]:
    """The model's flags per constraint (True: holds). A failed static equilibrium
    makes the others moot; they are then reported as holding, so that only the root
    cause is named."""
    v = ev.validity
    moot = ~v.static_equilibrium
    return {
        "static_equilibrium": v.static_equilibrium,
        "dynamic_equilibrium": moot | v.dynamic_equilibrium,
        "bottomed_out": moot | ~v.bottomed_out,
        "eta_exceeds_one": moot | ~v.eta_exceeds_one,
        "drawbar_reachable": moot | ~v.dynamic_equilibrium | ev.drawbar_reachable,
        "sinkage_within_limit": moot | ~v.dynamic_equilibrium | ~(ev.sinkage > ev.max_sinkage),
        "slip_within_limit": moot | ~(ev.slip_max > ev.max_slip),
    }


def admissible(ev: ObjectiveEval) -> jax.Array:
    """Every constraint holds and the objective has a finite value."""
    ok = jnp.isfinite(ev.score)
    for flag in satisfied(ev).values():
        ok = ok & flag
    return ok


def penalty(ev: ObjectiveEval) -> jax.Array:
    """Σ_i min(0, m_i)²: zero on the admissible set, quadratic outside it."""
    total = jnp.zeros((), ev.W.dtype)
    for m in margins(ev).values():
        total = total + jnp.minimum(m, 0.0) ** 2
    return total


def violated(ev: ObjectiveEval, index: int | tuple = ()) -> list[str]:
    """Names of the constraints violated by one (concrete) evaluation ``ev[index]``."""
    flags = satisfied(ev)
    out = [name for name in CONSTRAINTS if not bool(np.asarray(flags[name])[index])]
    if not out and not bool(np.isfinite(np.asarray(ev.score)[index])):
        out.append("objective_undefined")
    return out
