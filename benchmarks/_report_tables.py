"""The tables of benchmarks/RESULTS.md, one function per section of a ``benchmarks.run``
result (:mod:`benchmarks.report` puts them together)."""

from __future__ import annotations


def _e(x) -> str:
    return "—" if x is None else f"{x:.1e}"


def _row(*cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _ms(s: float) -> str:
    return f"{s * 1e3:.1f} ms"


def _cmd(c: dict) -> str:
    """A command's short name: ``jaxwheel paper --no-figures`` (its key in
    ``cli_startup.COMMANDS``), or the command line up to its first option."""
    return f"jaxwheel {c['name']}" if "name" in c else c["command"].split(" --")[0]


def _headline_row(res: dict) -> dict | None:
    """The largest throughput batch that jaxwheel, NumPy and SciPy all ran in this process."""
    rows = [
        r
        for r in res.get("throughput", [])
        if r.get("numpy_timed", True) and not r.get("jw_time_includes_compile")
    ]
    return max(rows, key=lambda r: r["points"]) if rows else None


def summary(res: dict) -> list[str]:
    """Three to five rows, the figures a reader looks for first (the README quotes them)."""
    out = ["## Summary", "", "| measurement | jaxwheel | ratio |", "|---|---:|---|"]
    row = _headline_row(res)
    if row:
        out.append(_row(
            f"throughput, {row['points']:,} points, float64 on {res['device'].split(':')[0]}",
            f"{row['jw_points_per_s']:,.0f} points/s",
            f"×{row['speedup_vs_scipy']:.1f} SciPy reference, ×{row['speedup_vs_numpy']:.2f} NumPy peer",
        ))  # fmt: skip
    if "gradients" in res:
        g = res["gradients"]
        out.append(_row(
            f"gradient of Σ η w.r.t. {g['parameters']} parameters, {g['points']} slips",
            _ms(g["value_and_grad_best_s"]),
            f"×{g['grad_over_forward']:.2f} the forward pass (median ×{g['grad_over_forward_median']:.2f});"
            f" central differences cost ×{g['fd_over_grad']:.1f}",
        ))  # fmt: skip
    if "cost_3d" in res:
        c = res["cost_3d"]["cases"][1]
        out.append(_row(f"3-D point ({c['case'][4:]})", f"{c['us_per_point']:.1f} µs/point",
                        f"×{c['over_2d']:.2f} a 2-D point"))  # fmt: skip
    if "compile" in res:
        r21 = next((r for r in res.get("throughput", []) if r["points"] == 21), None)
        o = res["compile"]["optimiser_step"]
        first = f"first `jw.sweep` {r21['compile_s']:.1f} s, " if r21 else ""
        out.append(
            _row("compile", f"{first}optax step {o['compile_s']:.1f} s", "no recompilation on later calls")
        )
    if "cli" in res:
        c = res["cli"]
        cells = "; ".join(
            f"`{_cmd(x)}` ×{x['warm_over_import']:.1f} warm, ×{x['cold_over_import']:.1f} cold"
            for x in c["commands"]
        )
        out.append(_row(f"CLI start-up against `import jaxwheel` ({c['bare_import_s']:.2f} s)", "—", cells))
    return out


def throughput(res: dict) -> list[str]:
    out = [
        "## 1. Throughput",
        "",
        "Slip points per second; a point is the dynamic sinkage solve plus all forces. Ratios:"
        " jaxwheel's rate over the baseline's. Agreement gates every batch before its timings count.",
        "",
        "| points | chunk | jaxwheel pts/s | NumPy pts/s | SciPy pts/s | × SciPy | × NumPy"
        " | max rel. err SciPy (driving / braking) | max rel. err NumPy (driving / braking) |",
        "|---:|---:|---:|---:|---:|---:|---:|---|---|",
    ]
    for r in res["throughput"]:
        out.append(_row(
            f"{r['points']:,}",
            r["chunk_size"] or "—",
            f"{r['jw_points_per_s']:,.0f}" + (" ‡" if r.get("jw_time_includes_compile") else ""),
            f"{r['numpy_points_per_s']:,.0f}" + ("" if r.get("numpy_timed", True) else " †"),
            f"{r['scipy_points_per_s']:,.0f}" + ("" if r.get("scipy_timed", True) else " †"),
            f"{r['speedup_vs_scipy']:.1f}",
            f"{r['speedup_vs_numpy']:.2f}",
            f"{_e(r.get('scipy_max_rel_err'))} / {_e(r.get('scipy_max_rel_err_braking'))}",
            f"{_e(r.get('numpy_max_rel_err'))} / {_e(r.get('numpy_max_rel_err_braking'))}",
        ))  # fmt: skip
    out += [
        "",
        "SciPy runs a subsample of whole slip rows (`scipy_points` in the JSON). † the rate of the"
        " next smaller batch (the baselines' cost per point is flat in N); ‡ one call, compile included.",
    ]
    return out


def gradients(res: dict) -> list[str]:
    g = res["gradients"]
    return [
        f"## 2. Gradient cost: Σ η over {g['points']} slips w.r.t. {g['parameters']} soil and wheel fields",
        "",
        _row("forward", "value_and_grad", "× forward (best / median)",
             f"central differences ({2 * g['parameters']} passes)", "differences / grad",
             "max rel. diff. differences vs AD"),
        "|---:|---:|---:|---:|---:|---|",
        _row(_ms(g["forward_best_s"]), _ms(g["value_and_grad_best_s"]),
             f"{g['grad_over_forward']:.2f} / {g['grad_over_forward_median']:.2f}", _ms(g["fd_best_s"]),
             f"{g['fd_over_grad']:.1f}", f"{g['fd_vs_ad_max_rel']:.1e} ({g['fd_vs_ad_worst']})"),
    ]  # fmt: skip


def compile_cost(res: dict) -> list[str]:
    o, sweep = res["compile"]["optimiser_step"], res["compile"]["sweep_second_call"]
    out = ["## 3. Compile cost", "", "| program | first call | steady call | compile (difference) |"]
    out.append("|---|---:|---:|---:|")
    r21 = next((r for r in res.get("throughput", []) if r["points"] == 21), None)
    if r21:
        out.append(_row("`jw.sweep`, 21 slips", f"{r21['jw_first_call_s']:.1f} s", _ms(r21["jw_best_s"]),
                        f"{r21['compile_s']:.1f} s"))  # fmt: skip
    if "gradients" in res:
        g = res["gradients"]
        out.append(
            _row("`jit` forward Σ η", f"{g['compile_forward_s']:.1f} s", _ms(g["forward_best_s"]), "—")
        )
        out.append(_row("`jit` value_and_grad Σ η", f"{g['compile_value_and_grad_s']:.1f} s",
                        _ms(g["value_and_grad_best_s"]), "—"))  # fmt: skip
    out.append(
        _row(
            "optax.adam step on P_w",
            f"{o['first_call_s']:.1f} s",
            _ms(o["step_s"]),
            f"{o['compile_s']:.1f} s",
        )
    )
    out += [
        "",
        f"Later calls: the optax step traced {o['traces']} time in 4 calls and compiled"
        f" {o['compilations_later']} more times; `jw.sweep` with new values of the same shape compiled"
        f" {sweep['compilations_on_second_call']} times (both asserted by the run).",
    ]
    return out


def _quad_order(q: dict) -> list[str]:
    keys = list(dict.fromkeys((r["soil"], r["wheel"]) for r in q["table"]))
    out = [
        f"Largest relative error of {', '.join(q['fields'])} over slips {q['slips']} against SciPy quad at"
        " epsrel 1e-12 (floor 1e-3 of each field's scale), by `quad_order` (default 24):",
        "",
        _row("quad_order", *(f"{s}, {w}" for s, w in keys)),
        "|---:|" + "---:|" * len(keys),
    ]
    for order in sorted({r["quad_order"] for r in q["table"]}):
        at = {(x["soil"], x["wheel"]): x for x in q["table"] if x["quad_order"] == order}
        out.append(_row(order, *(f"{at[k]['max_rel_err']:.1e} ({at[k]['worst_field']})" for k in keys)))
    return out


def accuracy(res: dict) -> list[str]:
    a = res["accuracy"]
    b, f32 = a["braking"], a["float32"]
    out = ["## 4. Accuracy", "", *_quad_order(a["quad_order"]), ""]
    out += [
        f"Braking lanes ({b['points']} points; τ has a kink where j(θ) changes sign, so no fixed rule"
        " converges spectrally), the same rule (NumPy peer) against SciPy:",
        "",
        _row("quad_order", *(r["quad_order"] for r in b["table"])),
        "|---|" + "---:|" * len(b["table"]),
        _row("max rel. err", *(f"{r['max_rel_err']:.1e} ({r['worst_field']})" for r in b["table"])),
        "",
    ]
    fields = list(f32["max_difference"]["valid"])
    out += [
        f"float32 against float64 ({f32['soils']} library soils × {f32['wheels']} wheels × {f32['slips']}"
        f" slips), largest difference |x₃₂ − x₆₄| / max(|x₆₄|, floor); floors: "
        + ", ".join(f"{k} {v:g}" for k, v in f32["floors"].items())
        + " (fractions of W for DP, of W·r for T, DP's carried through eq 18 for η):",
        "",
        _row("lanes", *fields),
        "|---|" + "---:|" * len(fields),
    ]
    out += [_row(label, *(f"{row[f]:.1e}" for f in fields)) for label, row in f32["max_difference"].items()]
    return out


def memory(res: dict) -> list[str]:
    out = [
        "## 5. Memory",
        "",
        "| points | chunk_size | peak RSS MB | RSS after imports MB | pts/s (one call, compile included) |",
        "|---:|---:|---:|---:|---:|",
    ]
    for r in res["memory"]:
        out.append(_row(f"{r['points']:,}", r["chunk"] or "—", f"{r['peak_rss_mb']:.0f}",
                        f"{r['base_rss_mb']:.0f}", f"{r['points_per_s']:,.0f}"))  # fmt: skip
    return out + ["", "Each row is a fresh process; peak RSS is its high-water mark (VmHWM)."]


def devices(res: dict) -> list[str]:
    d = res["devices"]
    out = [
        "## 6. Devices",
        "",
        "One sweep sharded with `jax.shard_map` over 1 and 2 host CPU devices"
        " (`--xla_force_host_platform_device_count=2`, fresh process).",
        "",
    ]
    if "error" in d:
        return out + [f"**The sharded sweep failed** ({d['points']:,} points): `{d['error']}`"]
    if d.get("error_with_check_vma"):
        out += [
            "**With `shard_map`'s default `check_vma=True` the sharded sweep fails**:"
            f" `{d['error_with_check_vma']}`. The figures below are with `check_vma=False`.",
            "",
        ]
    return out + [
        "| points | 1 device pts/s | 2 devices pts/s | × 1 device | CPU cores busy (1 / 2 devices)"
        " | identical results |",
        "|---:|---:|---:|---:|---|---|",
        _row(f"{d['points']:,}", f"{d['points_per_s_1']:,.0f}", f"{d['points_per_s_2']:,.0f}",
             f"{d['scaling']:.2f}", f"{d['cpu_util_1']:.2f} / {d['cpu_util_2']:.2f}", d["results_identical"]),
    ]  # fmt: skip


def cost_3d(res: dict) -> list[str]:
    c = res["cost_3d"]
    out = [
        "## 7. The 3-D cost",
        "",
        f"{c['designs']} flexible designs × {c['slips']} slips, median of {c['repeats']} interleaved runs.",
        "",
        "| case | µs/point | × 2-D | first call s |",
        "|---|---:|---:|---:|",
    ]
    for r in c["cases"]:
        out.append(
            _row(r["case"], f"{r['us_per_point']:.1f}", f"{r['over_2d']:.2f}", f"{r['first_call_s']:.1f}")
        )
    return out


def cli(res: dict) -> list[str]:
    c, b = res["cli"], res["cli"]["import_breakdown"]
    out = [
        "## 8. CLI start-up",
        "",
        'Fresh processes. Bare import: `python -c "import jaxwheel"`, the better of two before the commands:'
        f" {c['bare_import_s']:.2f} s"
        + (f" (after them: {c['bare_import_after_s']:.2f} s)" if "bare_import_after_s" in c else "")
        + f" (of one such import, {b['jax_s']:.2f} s JAX and"
        f" {b['jaxwheel_own_s']:.2f} s jaxwheel's own modules, by `-X importtime`)."
        " Cold: an empty `XDG_CACHE_HOME`; warm: the median of three runs, each after an identical run."
        f" Targets: warm ≤ {c['targets']['warm']}×, cold ≤ {c['targets']['cold']}× the bare import.",
        "",
        "| command | cold s (CPU s) | × import (CPU) | warm s (CPU s) | × import (CPU) |",
        "|---|---:|---:|---:|---:|",
    ]
    cpu = c["bare_import_cpu_s"]
    for x in c["commands"]:
        out.append(_row(f"`{x['command']}`", f"{x['cold_s']:.2f} ({x['cold_cpu_s']:.2f})",
                        f"{x['cold_over_import']:.1f} ({x['cold_cpu_s'] / cpu:.1f})",
                        f"{x['warm_s']:.2f} ({x['warm_cpu_s']:.2f})",
                        f"{x['warm_over_import']:.1f} ({x['warm_cpu_s'] / cpu:.1f})"))  # fmt: skip
    note = f"CPU: user + system seconds of the process; the bare import's is {cpu:.2f} s."
    runs = "; ".join(
        f"{_cmd(x)} " + ", ".join(f"{w:.2f}" for w in x["warm_runs_s"])
        for x in c["commands"]
        if "warm_runs_s" in x
    )
    if runs:
        note += f" The warm runs, in s: {runs}."
    return out + ["", note + " On a loaded machine the wall times stretch more than the CPU times."]


#: JSON key → renderer, in report order.
SECTIONS = (
    ("throughput", throughput),
    ("gradients", gradients),
    ("compile", compile_cost),
    ("accuracy", accuracy),
    ("memory", memory),
    ("devices", devices),
    ("cost_3d", cost_3d),
    ("cli", cli),
)
