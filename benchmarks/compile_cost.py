"""Measurement 3: compile time of a sweep and of one optax step on P_w, and that second
calls do not recompile (both asserted)."""

from __future__ import annotations

import time

import jax
import jax.numpy as jnp
import numpy as np
import optax

import jaxwheel as jw

from . import cases
from ._harness import block, compile_counter, release


def _optax_step():
    soil, load = jw.paper_soil(), jw.Load(W=49.05)
    slips = jnp.linspace(0.05, 0.9, 21)
    traces = {"n": 0}
    opt = optax.adam(0.05)

    def loss(log_pw):
        wheel = jw.Wheel(D=0.2, b=0.1, P_w=jnp.exp(log_pw), h=0.05, k_e=7.0)
        return -jnp.mean(jw.sweep(soil, wheel, load, slips).eta)

    @jax.jit
    def step(log_pw, state):
        traces["n"] += 1  # runs only when JAX traces (i.e. before a compilation)
        val, g = jax.value_and_grad(loss)(log_pw)
        upd, state = opt.update(g, state, log_pw)
        return optax.apply_updates(log_pw, upd), state, val

    return step, opt, traces


def optimiser_step() -> dict:
    """First call and steady calls of one jitted optax.adam step on log P_w."""
    step, opt, traces = _optax_step()
    counter = compile_counter()
    x = jnp.asarray(np.log(5000.0))
    state = opt.init(x)
    with jax.log_compiles(True):
        t0 = time.perf_counter()
        x, state, v0 = block(step(x, state))
        first = time.perf_counter() - t0
        n_after_first = counter.count
        later = []
        for _ in range(3):
            t0 = time.perf_counter()
            x, state, v = block(step(x, state))
            later.append(time.perf_counter() - t0)
        n_after = counter.count
    release(counter)
    assert traces["n"] == 1, f"optimiser step retraced: {traces['n']} traces"
    assert n_after == n_after_first, f"optimiser step recompiled: {n_after - n_after_first} more compilations"
    res = dict(
        first_call_s=first,
        step_s=min(later),
        compile_s=first - min(later),
        traces=traces["n"],
        compilations_first=n_after_first,
        compilations_later=n_after - n_after_first,
        loss_first=float(v0),
        loss_after_4=float(v),
        P_w_after_4=float(np.exp(x)),
    )
    print(
        f"  optax step: first call {first:.1f} s, then {res['step_s'] * 1e3:.1f} ms; traces {traces['n']},"
        f" recompilations on later calls {res['compilations_later']}",
        flush=True,
    )
    return res


def sweep_recompile_check() -> dict:
    """A second jw.sweep with new values of the same shape and dtype compiles nothing."""
    b = cases.batch(21)
    block(jw.sweep(b.soil, b.wheel, b.load, b.slips))
    counter = compile_counter()
    with jax.log_compiles(True):
        block(jw.sweep(b.soil.replace(c=900.0), b.wheel.replace(P_w=6000.0), jw.Load(W=40.0), b.slips * 0.9))
    release(counter)
    assert counter.count == 0, f"jw.sweep recompiled for new values: {counter.count} compilations"
    return dict(compilations_on_second_call=counter.count)
