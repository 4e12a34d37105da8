"""Cost of cutting the quadrature rows at the zeros of j (issue 11: shear reversal under
braking split on every section): this tree's jaxwheel against a base revision's, in one
process, on the same points.

The base package is ``git archive <base> jaxwheel`` unpacked under a temporary name
(``jaxwheel_base``; its imports are relative), so both run on the same JAX, process and
load. Two timings, each a median over interleaved repeats after a warm-up (compile) call:

* ``sweep``: ``jw.sweep`` (static solve, dynamic root find, forces) over flexible designs
  (P_w 2.5–20 kPa, paper soil and load) × slips in [−0.9, 0.9] (half braking);
* ``section_forces``: one evaluation of all stress integrals (``jax.jit(jax.vmap(
  section_forces))``) at each point's solved contact geometry — the cost per evaluation.

    python -m benchmarks.split_cost [--base 0aab44b] [--designs 50] [--slips 20] [--repeats 7]

No assertion beyond finite numbers: a measurement (benchmarks/RESULTS.md).
"""

from __future__ import annotations

import argparse
import importlib
import io
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time

import jax
import numpy as np

jax.config.update("jax_enable_x64", True)

import jaxwheel as jw  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def base_package(rev: str, where: str):
    """The ``jaxwheel`` package of git revision ``rev``, imported as ``jaxwheel_base``."""
    blob = subprocess.run(
        ["git", "-C", ROOT, "archive", rev, "jaxwheel"], check=True, capture_output=True
    ).stdout
    with tarfile.open(fileobj=io.BytesIO(blob)) as tar:
        tar.extractall(where, filter="data")
    os.rename(os.path.join(where, "jaxwheel"), os.path.join(where, "jaxwheel_base"))
    sys.path.insert(0, where)
    return importlib.import_module("jaxwheel_base")


def _inputs(m, n_designs: int):
    """Soil, wheel (P_w batch) and load built from package ``m``'s own classes."""
    soil = m.paper_soil()
    wheel = m.Wheel(D=0.2, b=0.1, P_w=np.geomspace(2500.0, 20000.0, n_designs), h=0.05, k_e=7.0)
    return soil, wheel, m.Load(W=m.paper_case()[2].W)


def _timed(f, *args) -> float:
    t0 = time.perf_counter()
    jax.block_until_ready(f(*args))
    return time.perf_counter() - t0


def _forces_fn(m, out, soil, wheel):
    """jit(vmap(section_forces)) of package ``m`` at the solved geometries of ``out``."""
    stress = importlib.import_module(m.__name__ + "._stress")
    shape = np.shape(out.z_flat)  # (designs, slips)

    def lanes(x):  # a per-design or per-point field, one value per point
        x = np.asarray(x)
        return np.broadcast_to(x[:, None] if x.ndim == 1 else x, shape).ravel()

    z_flat, slip, st, P_w = (
        lanes(out.z_flat),
        lanes(out.slip),
        jax.tree.map(lanes, out.static),
        lanes(wheel.P_w),
    )

    def one(zf, s, st, P_w):
        w = wheel.replace(P_w=P_w)
        g = stress.contact_geometry(zf, soil, w, st, s)
        return m.section_forces(g, soil, w, m.ModelOptions(braking="kinematic"))

    f = jax.jit(jax.vmap(one))
    return f, (z_flat, slip, st, P_w)


def measure(base: str, n_designs: int, n_slips: int, repeats: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        mb = base_package(base, tmp)
        slips = np.linspace(-0.9, 0.9, n_slips)
        opts = {m: m.ModelOptions(braking="kinematic") for m in (jw, mb)}
        inp = {m: _inputs(m, n_designs) for m in (jw, mb)}
        out = {m: m.sweep(*inp[m], slips, opts[m]) for m in (jw, mb)}  # warm-up
        forces = {m: _forces_fn(m, out[m], *inp[m][:2]) for m in (jw, mb)}
        for f, args in forces.values():
            _timed(f, *args)  # warm-up
        t = {(k, m): [] for k in ("sweep", "section_forces") for m in (jw, mb)}
        for _ in range(repeats):
            for m in (mb, jw):
                t["sweep", m].append(_timed(m.sweep, *inp[m], slips, opts[m]))
                t["section_forces", m].append(_timed(*forces[m][:1], *forces[m][1]))
        points = n_designs * n_slips
        rows = {}
        for k in ("sweep", "section_forces"):
            b, n = statistics.median(t[k, mb]), statistics.median(t[k, jw])
            rows[k] = dict(base_us_per_point=1e6 * b / points, us_per_point=1e6 * n / points, ratio=n / b)
        dz = np.nanmax(np.abs(np.asarray(out[jw].z) - np.asarray(out[mb].z)))
    return dict(points=points, base=base, load_average=list(os.getloadavg()), rows=rows, max_dz=float(dz))


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--base", default="0aab44b", help="git revision before the cut (default: 0aab44b)")
    p.add_argument("--designs", type=int, default=50)
    p.add_argument("--slips", type=int, default=20)
    p.add_argument("--repeats", type=int, default=7)
    a = p.parse_args(argv)
    res = measure(a.base, a.designs, a.slips, a.repeats)
    print(f"{res['points']} points, median of {a.repeats}, base {a.base}, load average {res['load_average']}")
    print(f"{'timing':16s} {'base us/pt':>10s} {'now us/pt':>10s} {'ratio':>6s}")
    for k, r in res["rows"].items():
        print(f"{k:16s} {r['base_us_per_point']:10.2f} {r['us_per_point']:10.2f} {r['ratio']:6.2f}")
    print(f"largest |z - z_base| = {res['max_dz']:.1e} m")
    assert all(np.isfinite(r["ratio"]) for r in res["rows"].values())


if __name__ == "__main__":
    main()
