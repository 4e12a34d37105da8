"""Convergence of the fixed Gauss–Legendre rule with its order (docs/model.md, "Quadrature").

For each soil × wheel × slip, the dynamic sinkage is solved once at order 400; at that
fixed contact geometry the stress integrals (F_z, H, R_c, T) are re-evaluated with order
q, and the largest relative difference to order 400 is printed as a markdown table.

    python docs/scripts/quadrature_study.py
"""

from __future__ import annotations

import jax

jax.config.update("jax_enable_x64", True)

import jaxwheel as jw  # noqa: E402

ORDERS = (8, 12, 16, 24, 32, 48)


def main() -> None:
    base = jw.paper_soil()
    soils = {
        "paper (n = 1)": base,
        "clayey soil (n = 0.5)": jw.soil_preset("clayey_soil"),
        "LETE sand (n = 0.79)": jw.soil_preset("lete_sand"),
        "dry sand (n = 1.1)": jw.soil_preset("wong_dry_sand"),
        "paper, n = 1.6": base.replace(n=1.6, k_c=4.37e3, k_phi=196.72e3),
    }
    wheels = {
        "P_w 5000": jw.paper_wheel(5000.0),
        "P_w 10000": jw.paper_wheel(10000.0),
        "rigid": jw.Wheel.rigid_wheel(0.2, 0.1),
    }
    load = jw.Load(49.05)
    ref = jw.ModelOptions(quad_order=400)
    print("| soil | wheel | s | " + " | ".join(f"q = {q}" for q in ORDERS) + " |")
    print("|---|---|---|" + "---|" * len(ORDERS))
    for sn, soil in soils.items():
        for wn, wheel in wheels.items():
            for s in (0.3, -0.5):
                p = jw.performance(soil, wheel, load, s, ref)
                if not bool(p.valid):
                    print(f"| {sn} | {wn} | {s} | " + " | ".join("—" for _ in ORDERS) + " |")
                    continue
                st = jw.solve_static(soil, wheel, load, ref)
                g = jw.contact_geometry(p.z_flat, soil, wheel, st, s)
                r = jw.section_forces(g, soil, wheel, ref)
                row = []
                for q in ORDERS:
                    f = jw.section_forces(g, soil, wheel, jw.ModelOptions(quad_order=q))
                    err = max(
                        abs(float(getattr(f, k) - getattr(r, k))) / abs(float(getattr(r, k)))
                        for k in ("Fz", "H", "T", "R_c")
                    )
                    row.append(f"{err:.0e}" if err > 1e-14 else "<1e-14")
                print(f"| {sn} | {wn} | {s} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
