"""Measurement 2: value_and_grad of Σ η over a slip curve with respect to every soil and
wheel field (16 parameters), against the forward pass and against central differences."""

from __future__ import annotations

import dataclasses
import time

import jax
import jax.numpy as jnp

import jaxwheel as jw

from ._harness import block, interleaved

SOIL_NAMES = tuple(f.name for f in dataclasses.fields(jw.Soil))
WHEEL_NAMES = ("D", "b", "P_w", "h", "k_e")


def _central_differences(fwd, soil, wheel) -> dict[str, float]:
    """Central differences, one parameter at a time (two forward passes each), relative
    step; one-sided (forward) at a field that is 0 on its lower bound (Soil.n_1, gamma)."""
    grads = {}
    for obj, names, key in ((soil, SOIL_NAMES, "soil"), (wheel, WHEEL_NAMES, "wheel")):
        for name in names:
            x = float(getattr(obj, name))
            h = 1e-6 * max(abs(x), 1e-3)
            lo = x if x == 0.0 else x - h
            vals = []
            for xs in (x + h, lo):
                moved = obj.replace(**{name: xs})
                vals.append(float(fwd(moved, wheel) if key == "soil" else fwd(soil, moved)))
            grads[f"{key}.{name}"] = (vals[0] - vals[1]) / (x + h - lo)
    return grads


def _fd_error(g_fd: dict, g_soil, g_wheel) -> dict[str, float]:
    g_ad = {f"soil.{n}": float(getattr(g_soil, n)) for n in SOIL_NAMES}
    g_ad |= {f"wheel.{n}": float(getattr(g_wheel, n)) for n in WHEEL_NAMES}
    big = max(abs(v) for v in g_fd.values())
    return {k: abs(g_ad[k] - g_fd[k]) / max(abs(g_fd[k]), 1e-6 * big) for k in g_fd}


def _first_call(fn, *args):
    t0 = time.perf_counter()
    out = block(fn(*args))
    return out, time.perf_counter() - t0


def gradients(reps: int, options: jw.ModelOptions | None = None) -> dict:
    """Schema jaxwheel-bench/1, ``gradients`` (float64; ``options`` default ModelOptions())."""
    soil, wheel, load = jw.paper_soil(), jw.paper_wheel(5000.0), jw.Load(W=49.05)
    slips = jnp.linspace(0.05, 0.9, 21)
    options = jw.ModelOptions() if options is None else options

    def eta_sum(soil, wheel):
        return jnp.sum(jw.sweep(soil, wheel, load, slips, options).eta)

    fwd = jax.jit(eta_sum)
    vg = jax.jit(jax.value_and_grad(eta_sum, argnums=(0, 1)))
    _, c_fwd = _first_call(fwd, soil, wheel)
    (val, (g_soil, g_wheel)), c_vg = _first_call(vg, soil, wheel)
    t = interleaved({"fwd": lambda: block(fwd(soil, wheel)), "vg": lambda: block(vg(soil, wheel))}, reps)
    t_fd = []
    for _ in range(max(1, reps // 2)):
        t0 = time.perf_counter()
        g_fd = _central_differences(fwd, soil, wheel)
        t_fd.append(time.perf_counter() - t0)
    fd_err = _fd_error(g_fd, g_soil, g_wheel)
    res = dict(
        points=int(slips.size),
        parameters=len(fd_err),
        forward_best_s=t["fwd"]["best"],
        value_and_grad_best_s=t["vg"]["best"],
        grad_over_forward=t["vg"]["best"] / t["fwd"]["best"],
        grad_over_forward_median=t["vg"]["median"] / t["fwd"]["median"],
        fd_best_s=min(t_fd),
        fd_over_grad=min(t_fd) / t["vg"]["best"],
        fd_vs_ad_max_rel=max(fd_err.values()),
        fd_vs_ad_worst=max(fd_err, key=fd_err.get),
        compile_forward_s=c_fwd,
        compile_value_and_grad_s=c_vg,
        value=float(val),
    )
    print(
        f"  value_and_grad / forward = {res['grad_over_forward']:.2f}"
        f" (median {res['grad_over_forward_median']:.2f});"
        f" central FD ({2 * res['parameters']} passes) / value_and_grad = {res['fd_over_grad']:.1f};"
        f" FD vs AD max rel {res['fd_vs_ad_max_rel']:.1e}",
        flush=True,
    )
    return res
