"""Compile and run cost of the polynomial sin/cos/tan (jaxwheel._trig) against jnp's.

    python -m benchmarks.trig_compile_cost jnp    # integrand modules rebound to jnp.sin/cos/tan
    python -m benchmarks.trig_compile_cost poly   # as shipped

Prints :func:`benchmarks.gradient_cost.gradients`'s figures (21-slip curve: forward and
value_and_grad run time and compile time). One process per variant: the rebinding has
to happen before anything is traced.
"""

from __future__ import annotations

import sys

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402

import jaxwheel as jw  # noqa: E402
from jaxwheel import _bulldozing, _forces, _lateral, _rows, _static, _stress  # noqa: E402

from .gradient_cost import gradients  # noqa: E402

#: The modules that import sin/cos/tan from jaxwheel._trig.
INTEGRAND_MODULES = (_stress, _forces, _rows, _lateral, _bulldozing, _static)


def main(argv=None) -> int:
    variant = (sys.argv[1:] if argv is None else argv) or ["poly"]
    if variant == ["jnp"]:
        for module in INTEGRAND_MODULES:
            for name, f in (("sin", jnp.sin), ("cos", jnp.cos), ("tan", jnp.tan)):
                if hasattr(module, name):
                    setattr(module, name, f)
    r = gradients(3, jw.ModelOptions())
    print(variant[0], {k: round(v, 4) for k, v in r.items() if isinstance(v, float)})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
