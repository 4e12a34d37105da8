"""The dynamic solve's residual with only F_z's integrals against all of them, one process.

    python -m benchmarks.residual_integrals [--points 10000] [--reps 5]

The residual of the dynamic solve (F_z − W) is :func:`jaxwheel._model.forces.vertical_force`
(:func:`jaxwheel._model.lateral.lateral_vertical_force` for the 3-D model), which computes
only the arcs' ∫(τ sinθ + σ cosθ) and σ_t (``normal_only``). Before session 7 it was
``section_forces(...).Fz`` (``lateral_forces(...).sections.Fz``), every integral of
every section, the flat's shear and the lateral integrals included, of which F_z uses
none. Both residuals are compiled here into two
``jw.sweep`` programs (the "before" one by substituting the old residual while it is
traced), their outputs compared and their run times interleaved (best of ``reps``).
"""

from __future__ import annotations

import argparse
import time

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

import jaxwheel as jw  # noqa: E402
from jaxwheel import _compile  # noqa: E402
from jaxwheel._model import dynamic as _dynamic  # noqa: E402
from jaxwheel._model import forces as _forces  # noqa: E402
from jaxwheel._model import lateral as _lateral  # noqa: E402

from . import cases  # noqa: E402
from ._harness import block, interleaved  # noqa: E402


def _all_integrals_fz(g, soil, wheel, options):
    return _forces.section_forces(g, soil, wheel, options).Fz


def _all_integrals_fz_3d(g, soil, wheel, beta, options):
    return _lateral.lateral_forces(g, soil, wheel, beta, options).sections.Fz


RESIDUALS = {
    "all integrals": (_all_integrals_fz, _all_integrals_fz_3d),
    "F_z only": (_forces.vertical_force, _lateral.lateral_vertical_force),
}


def programs(points: int, trig: str, lateral: str):
    """{"all integrals": f, "F_z only": f}, each a compiled sweep returning (z, DP, T);
    with a ``lateral`` law, at slip angles 0 … 60° across the slips."""
    b = cases.batch(points)
    beta = jnp.linspace(0.0, 1.05, len(b.slips)) if lateral != "none" else 0.0
    args = (b.soil, b.wheel, b.load, jnp.asarray(b.slips))
    options = jw.ModelOptions(trig=trig, lateral=lateral)
    out, compile_s = {}, {}
    for name, (seed_fz, fz_3d) in RESIDUALS.items():
        saved = _dynamic.vertical_force, _dynamic.lateral_vertical_force
        # read when the residual is traced, below
        _dynamic.vertical_force, _dynamic.lateral_vertical_force = seed_fz, fz_3d
        try:
            prog = jax.jit(
                lambda s, w, l, x: (lambda p: (p.z, p.DP, p.T))(  # noqa: E741
                    jw.sweep(s, w, l, x, options, slip_angle=beta)
                ),
                compiler_options=_compile.compiler_options(),
            )
            t0 = time.perf_counter()
            compiled = prog.lower(*args).compile()
            compile_s[name] = time.perf_counter() - t0
        finally:
            _dynamic.vertical_force, _dynamic.lateral_vertical_force = saved
        out[name] = lambda compiled=compiled: block(compiled(*args))
    return out, compile_s, b.n_points


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=10_000)
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args(argv)
    print("| trig, lateral | residual | trace + compile s | run µs/point | max rel. difference of z, DP, T |")
    print("|---|---|---:|---:|---:|")
    for trig, lateral in (("xla", "none"), ("polynomial", "none"), ("xla", "isotropic")):
        fns, compile_s, n = programs(args.points, trig, lateral)
        ref = [np.asarray(x) for x in fns["all integrals"]()]
        new = [np.asarray(x) for x in fns["F_z only"]()]
        diff = max(
            float(np.nanmax(np.abs(a - c) / np.maximum(np.abs(c), 1e-300)))
            for a, c in zip(new, ref, strict=True)
        )
        t = interleaved(fns, args.reps)
        for name in fns:
            us = t[name]["best"] / n * 1e6
            d = "" if name == "all integrals" else f"{diff:.1e}"
            print(f"| {trig}, {lateral} | {name} | {compile_s[name]:.2f} | {us:.1f} | {d} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
