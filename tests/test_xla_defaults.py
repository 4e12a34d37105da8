"""A few independent references at XLA's default optimisation level, as users compile.

The suite compiles at XLA level 0 (tests/conftest.py ``FAST_COMPILE_FLAGS``). One
subprocess with ``JAXWHEEL_TEST_FULL_OPT=1`` and no ``XLA_FLAGS`` runs, in float64:

* ``jw.performance`` of the paper's P_w = 5000 Pa wheel at four driving slips against the
  SciPy reference (benchmarks/scipy_reference.py), every output and static field within
  ``benchmarks.agree.TOLERANCE`` (1e-6);
* ∂η/∂P_w and ∂η/∂s (``jax.grad`` through the implicit solves) against central
  differences of the same compiled program, to 1e-6 relative.

The subprocess keeps its programs in the suite's compilation cache (tests/conftest.py):
keyed with XLA's default options, they are read back by a later run of the same code.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SCRIPT = textwrap.dedent(
    """
    import os, warnings
    assert "optimization_level" not in os.environ.get("XLA_FLAGS", "")
    import jax
    jax.config.update("jax_enable_x64", True)
    if os.environ.get("JAXWHEEL_TEST_JIT_CACHE"):  # the suite's cache (tests/conftest.py):
        # a later run reads these programs back (their keys name the options they have)
        jax.config.update("jax_compilation_cache_dir", os.environ["JAXWHEEL_TEST_JIT_CACHE"])
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    import numpy as np
    import jaxwheel as jw
    from benchmarks import agree, cases
    from benchmarks import scipy_reference as spref

    soil, load, wheel = jw.paper_soil(), jw.Load(W=5.0 * 9.81), jw.paper_wheel(5000.0)
    slips = np.array([0.05, 0.3, 0.6, 0.9])

    @jax.jit
    def run(P_w, slip):  # one program for the values, one for the gradient
        return jw.performance(soil, wheel.replace(P_w=P_w), load, slip)

    P = 5000.0
    out = run(P, slips)
    s = {k: float(v) for k, v in cases.plain_soil(soil).items()}
    w = {k: float(getattr(wheel, k)) for k in ("D", "b", "P_w", "h", "k_e")}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # quad's roundoff notes at its 1e-12 tolerance
        res = spref.sweep(s, w, float(load.W), slips)
    ref = {f: np.array([p[f] for p in res]) for f in res[0]}
    worst = agree.check("scipy, XLA defaults", agree.errors(out, ref, float(load.W), 0.1))
    assert worst < agree.TOLERANCE, worst

    # d(Σ η)/dP_w and dη_i/ds_i (lanes are independent) against central differences.
    g_P, g_s = jax.grad(lambda x, y: run(x, y).eta.sum(), argnums=(0, 1))(P, slips)
    fd_P = (run(P + 0.1, slips).eta.sum() - run(P - 0.1, slips).eta.sum()) / 0.2
    fd_s = (run(P, slips + 1e-5).eta - run(P, slips - 1e-5).eta) / 2e-5
    rel = max(abs(float(g_P / fd_P) - 1), float(np.max(np.abs(np.asarray(g_s) / np.asarray(fd_s) - 1))))
    assert rel < 1e-6, (g_P, fd_P, g_s, fd_s)
    print(f"worst {worst:.2e} gradient {rel:.1e}")
    """
)


def test_references_hold_at_xla_default_optimisation():
    env = {k: v for k, v in os.environ.items() if k != "XLA_FLAGS"}
    env["JAXWHEEL_TEST_FULL_OPT"] = "1"
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.pop("JAX_COMPILATION_CACHE_DIR", None)
    # No time limit: the run takes 30-80 s quiet and longer under load; the outcome must not.
    proc = subprocess.run([sys.executable, "-c", SCRIPT], cwd=ROOT, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.startswith("worst "), proc.stdout
