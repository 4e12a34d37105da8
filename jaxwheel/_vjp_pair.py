"""A value and its gradient as two programs compiled side by side (issue 11: cold CLI start-up).

XLA compiles one program on one core; two programs compile side by side on two (the
optimiser's gradient program beside a forward program: 4.4 s for both against
5.7–7.1 s one after the other). :func:`compiled_vjp_pair` splits a value and its
gradient into a forward program, which returns the VJP's residuals as arrays, and a
backward program, which applies the VJP to them: the forward compiles on a second
thread while the backward is traced and compiled here. With the CLI's program store on
(:mod:`jaxwheel._program_store`) both are kept there, and a warm run loads them.
"""

from __future__ import annotations

import threading

from ._beside_xla import _start_waiting_tasks
from ._program_store import _enabled, _load, _named, _no_jax_cache_copy, _program_key, _store_soon


class VjpStructure:
    """The tree structure of the forward program's VJP (``treedef``, a ``jax.tree_util``
    treedef) and the layout of its packed residuals (:func:`_pack`), recorded while the
    forward program is traced and read while the backward one is."""

    treedef = None
    dtypes: tuple[str, ...] = ()
    layout: tuple = ()


_PAIRS: dict[str, tuple] = {}  # forward key -> (forward executable, backward executable)


def _pack(residuals, structure: VjpStructure) -> tuple:
    """The residual arrays as one flat array per dtype (their layout in ``structure``).

    A call of a compiled program costs Python time per argument and result (tens of
    microseconds each); the optimiser's VJP has over 600 residuals."""
    import jax.numpy as jnp

    groups: dict[str, list] = {}
    layout = []
    for r in residuals:
        group = groups.setdefault(str(r.dtype), [])
        layout.append((str(r.dtype), len(group), r.shape))
        group.append(jnp.ravel(r))
    structure.dtypes = tuple(sorted(groups))
    structure.layout = tuple(layout)
    return tuple(jnp.concatenate(groups[d]) for d in structure.dtypes)


def _unpack(packed: tuple, structure: VjpStructure) -> list:
    """The residual arrays of :func:`_pack`, in their order and shapes."""
    import math

    starts: dict[str, list[int]] = {d: [0] for d in structure.dtypes}
    for dtype, _, shape in structure.layout:
        starts[dtype].append(starts[dtype][-1] + math.prod(shape))
    flat = dict(zip(structure.dtypes, packed, strict=True))
    return [
        flat[dtype][starts[dtype][i] : starts[dtype][i + 1]].reshape(shape)
        for dtype, i, shape in structure.layout
    ]


def _compile_pair(keys, forward, backward, args, static):
    """(forward, backward) executables, compiled now: the forward on a second thread.

    With the store on, each is handed to it (:func:`_store_soon`) as soon as it is
    compiled: the forward's serialisation then runs while the backward still compiles."""
    import jax

    from ._compile import jit

    structure = VjpStructure()

    def forward_program(*xs):
        *outs, residuals = forward(*xs, structure=structure, **static)
        return (*outs, _pack(residuals, structure))

    def backward_program(packed, cotangent):
        return backward(_unpack(packed, structure), cotangent, structure=structure, **static)

    _named(forward_program, forward, keys[0])
    _named(backward_program, backward, keys[1])
    # With the store on, it keeps both: no second copy in JAX's cache (_fresh_compile).
    with _no_jax_cache_copy(active=_enabled()):
        lowered = jit(forward_program, profile=getattr(forward, "profile", "throughput")).lower(*args)
        _start_waiting_tasks()
        done: dict = {}

        def compile_forward():
            try:
                done["forward"] = lowered.compile()
                if _enabled():
                    _store_soon(keys[0], done["forward"])
            except BaseException as error:  # noqa: BLE001 - raised again below
                done["error"] = error

        thread = threading.Thread(target=compile_forward, name="jaxwheel-compile-forward", daemon=True)
        thread.start()
        try:
            out = lowered.out_info  # (value, ..., packed residuals) as shapes and dtypes
            avals = jax.tree_util.tree_map(
                lambda o: jax.ShapeDtypeStruct(o.shape, o.dtype), (out[-1], out[0])
            )
            jitted = jit(backward_program, profile=getattr(backward, "profile", "throughput"))
            compiled_backward = jitted.lower(*avals).compile()
            if _enabled():
                _store_soon(keys[1], compiled_backward)
        finally:
            thread.join()
    if "error" in done:
        raise done["error"]
    return done["forward"], compiled_backward


def compiled_vjp_pair(forward, backward, args: tuple, static: dict, static_key: str):
    """The executables of a value and its gradient, as two programs compiled side by side.

    ``forward(*args, structure, **static)`` returns a tuple whose first entry is the value
    (an array: the outputs the VJP is taken of) and whose last is the flat list of the
    VJP's residual arrays, with their tree structure recorded in ``structure.treedef``
    (a :class:`VjpStructure`); ``backward(residuals, cotangent, structure, **static)``
    rebuilds the VJP from them and applies it to ``cotangent`` (shaped like the value).
    Returns (forward executable, called with ``args``; backward executable, called with
    (residuals, cotangent)), kept for the process and, with the CLI's cache on, in its
    store (one key each, the backward's derived from the forward's). Both are compiled
    at once, the forward on a second thread (module comment above); stored, both are
    loaded, the backward on a second thread. ``static_key`` identifies ``static`` across
    processes, as for :func:`jaxwheel.cached_call`.
    """
    import hashlib

    import jax

    leaves, in_tree = jax.tree_util.tree_flatten(args)
    key = _program_key(forward, static_key, leaves, in_tree)
    if key in _PAIRS:
        return _PAIRS[key]
    keys = (
        key,
        hashlib.sha256(f"{key}\nbackward {backward.__module__}.{backward.__qualname__}".encode()).hexdigest(),
    )
    pair = None
    if _enabled():
        loaded: dict = {}
        thread = threading.Thread(target=lambda: loaded.update(backward=_load(keys[1])), daemon=True)
        thread.start()
        loaded["forward"] = _load(keys[0])
        thread.join()
        if loaded["forward"] is not None and loaded.get("backward") is not None:
            pair = (loaded["forward"], loaded["backward"])
    if pair is None:
        pair = _compile_pair(keys, forward, backward, args, static)  # and stored (_store_soon)
    _PAIRS[key] = pair
    return pair
