"""Benchmark cases: seeded batches of designs × slips, as jaxwheel objects and plain dicts."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

import jaxwheel as jw

from .common import SOIL_FIELDS, WHEEL_FIELDS, Options

#: Slips of a batch row: braking and driving, s = 1 excluded (η = 0 there by eq 18).
ROW_SLIPS = np.linspace(-0.4, 0.95, 20)


@dataclasses.dataclass(frozen=True)
class Batch:
    """``n_designs`` designs (wheel pressure and load vary) × ``slips``: one jw.sweep."""

    soil: jw.Soil
    wheel: jw.Wheel
    load: jw.Load
    slips: np.ndarray

    @property
    def n_points(self) -> int:
        return int(np.size(self.load.W)) * self.slips.size


def batch(n_points: int, seed: int = 0) -> Batch:
    """A batch of about ``n_points`` points: 1 → one point, 21 → one slip curve of 21 slips,
    more → n_points/20 designs × 20 slips with P_w log-uniform in [3 kPa, 30 kPa] (flexible,
    bottomed-out and, above ≈ 11 kPa, rigid-by-the-0.5°-cut lanes) and W uniform in [30, 60] N."""
    soil = jw.paper_soil()
    if n_points == 1:
        return Batch(soil, jw.paper_wheel(5000.0), jw.Load(W=49.05), np.array([0.3]))
    if n_points == 21:
        return Batch(soil, jw.paper_wheel(5000.0), jw.Load(W=49.05), np.linspace(0.0, 1.0, 21))
    n_d = max(n_points // ROW_SLIPS.size, 1)
    rng = np.random.default_rng(seed)
    P_w = np.exp(rng.uniform(math.log(3e3), math.log(3e4), n_d))
    W = rng.uniform(30.0, 60.0, n_d)
    return Batch(soil, jw.Wheel(D=0.2, b=0.1, P_w=P_w, h=0.05, k_e=7.0), jw.Load(W=W), ROW_SLIPS.copy())


def plain_soil(soil: jw.Soil) -> dict:
    return {f: np.asarray(getattr(soil, f), float) for f in SOIL_FIELDS}


def plain_wheel(wheel: jw.Wheel) -> dict:
    d = {f: np.asarray(getattr(wheel, f), float) for f in WHEEL_FIELDS}
    d["rigid"] = bool(wheel.rigid)
    return d


def ref_options(options: jw.ModelOptions) -> Options:
    return Options(
        torque=options.torque,
        braking=options.braking,
        quad_order=options.quad_order,
        solver=options.solver,
        scan_points=options.scan_points,
        refine_steps=options.refine_steps,
        coarse_order=options.coarse_order,
        coarse_steps=options.coarse_steps,
        newton_steps=options.newton_steps,
        secant_coarse_steps=options.secant_coarse_steps,
        secant_steps=options.secant_steps,
    )


def design(b: Batch, i: int) -> tuple[dict, dict, float]:
    """Design ``i`` of a batch as plain floats (for the one-point-at-a-time SciPy code)."""
    s = {k: float(np.ravel(v)[i] if np.ndim(v) else v) for k, v in plain_soil(b.soil).items()}
    w = {
        k: (float(np.ravel(v)[i] if np.ndim(v) else v) if k != "rigid" else v)
        for k, v in plain_wheel(b.wheel).items()
    }
    W = np.asarray(b.load.W, float)
    return s, w, float(np.ravel(W)[i] if W.ndim else W)


def optimiser_gradient_program():
    """(f, x): the optimiser's kind of program, ``vmap(value_and_grad(η))`` at s = 0.2 with
    respect to P_w (paper soil, wheel 1, tread torque), and its 2 lanes of P_w [Pa]."""
    import jax
    import jax.numpy as jnp

    soil, wheels, load = jw.paper_case()
    wheel, options = wheels[0], jw.ModelOptions(torque="tread")

    def eta(P_w):
        w = dataclasses.replace(wheel, P_w=P_w)
        return jw.solve_dynamic(soil, w, load, jw.solve_static(soil, w, load, options), 0.2, options).eta

    return jax.vmap(jax.value_and_grad(eta)), jnp.array([4000.0, 5000.0])
