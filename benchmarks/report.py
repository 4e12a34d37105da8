"""Markdown tables from a ``benchmarks.run --json`` file (pasted into RESULTS.md).

python -m benchmarks.report results.json
"""

from __future__ import annotations

import json
import sys


def _f(x, fmt="{:.3g}"):
    return "—" if x is None else fmt.format(x)


def _header(res: dict) -> list[str]:
    m = res["machine"]
    return [
        f"Mode `{res['mode']}`, device `{res['device']}`, {res['dtype']}; {m['cpu']}, {m['cores']} cores;"
        f" Python {m['python']}, JAX {m['jax']}, NumPy {m['numpy']}."
        f" Load average (1 min) {res['load_avg_start'][0]:.1f} at the start,"
        f" {res['load_avg_end'][0]:.1f} at the end;"
        f" wall time {res['wall_s']:.0f} s."
    ]


def _throughput_row(r: dict) -> str:
    np_note = "" if r.get("numpy_timed", True) else " †"
    sp_note = "" if r.get("scipy_timed", True) else " †"
    jw_note = " ‡" if r.get("jw_time_includes_compile") else ""
    return (
        f"| {r['points']:,} | {r['chunk_size'] or '—'} | {r['jw_points_per_s']:,.0f}{jw_note}"
        f" | {r['numpy_points_per_s']:,.0f}{np_note} | {r['scipy_points_per_s']:,.0f}{sp_note}"
        f" | {r['speedup_vs_scipy']:.2f} | {r['speedup_vs_numpy']:.2f}"
        f" | {_f(r.get('scipy_max_rel_err'), '{:.1e}')}"
        f" / {_f(r.get('scipy_max_rel_err_braking'), '{:.1e}')}"
        f" | {_f(r.get('numpy_max_rel_err'), '{:.1e}')}{_braking(r.get('numpy_max_rel_err_braking'))} |"
    )


def _braking(err) -> str:
    """The NumPy peer's braking-lane error, where the run recorded it apart (newer runs)."""
    return "" if err is None else f" / {err:.1e}"


def _throughput(res: dict) -> list[str]:
    out = [
        "### 1. Throughput (slip points per second; a point = dynamic sinkage solve + all forces)",
        "",
        "| points | chunk | jaxwheel pts/s | NumPy pts/s | SciPy pts/s | × SciPy | × NumPy |"
        " max rel. err SciPy (driving / braking) | max rel. err NumPy |",
        "|---:|---:|---:|---:|---:|---:|---:|---|---|",
    ]
    out += [_throughput_row(r) for r in res["throughput"]]
    out += [
        "",
        "† rate measured at the next smaller batch (the baselines' per-point cost is flat in N);"
        " ‡ one call, compile included.",
    ]
    return out


def _gradients(res: dict) -> list[str]:
    g = res["gradients"]
    return [
        f"### 2. Gradient of Σ η over {g['points']} slips w.r.t. all {g['parameters']} soil and wheel fields",
        "",
        "| forward | value_and_grad | ratio (best) | ratio (median)"
        f" | central FD ({2 * g['parameters']} passes)"
        " | FD / grad | max rel. diff FD vs AD |",
        "|---:|---:|---:|---:|---:|---:|---|",
        f"| {g['forward_best_s'] * 1e3:.1f} ms | {g['value_and_grad_best_s'] * 1e3:.1f} ms"
        f" | {g['grad_over_forward']:.2f}"
        f" | {g['grad_over_forward_median']:.2f} | {g['fd_best_s'] * 1e3:.0f} ms | {g['fd_over_grad']:.1f}"
        f" | {g['fd_vs_ad_max_rel']:.1e} ({g['fd_vs_ad_worst']}) |",
    ]


def _compile(res: dict) -> list[str]:
    g, o = res["gradients"], res["optimiser_step"]
    r21 = next(r for r in res["throughput"] if r["points"] == 21)
    return [
        "### 3. Compile time",
        "",
        "| what | first call | steady call | compile (difference) |",
        "|---|---:|---:|---:|",
        f"| jw.sweep, 21 slips | {r21['jw_first_call_s']:.1f} s | {r21['jw_best_s'] * 1e3:.1f} ms"
        f" | {r21['compile_s']:.1f} s |",
        f"| jit(forward Σ η) | {g['compile_forward_s']:.1f} s | {g['forward_best_s'] * 1e3:.1f} ms | — |",
        f"| jit(value_and_grad Σ η) | {g['compile_value_and_grad_s']:.1f} s"
        f" | {g['value_and_grad_best_s'] * 1e3:.1f} ms | — |",
        f"| optax.adam step on P_w | {o['first_call_s']:.1f} s | {o['step_s'] * 1e3:.1f} ms"
        f" | {o['compile_s']:.1f} s |",
        "",
        f"Second calls: the optimiser step traced {o['traces']} time(s) in 4 calls and compiled"
        f" {o['compilations_later']} more times after the first;"
        " jw.sweep with new values of the same shape compiled"
        f" {res['sweep_second_call']['compilations_on_second_call']} times (both asserted by the run).",
    ]


def _accuracy(a: dict) -> list[str]:
    keys = list(dict.fromkeys((r["soil"], r["wheel"]) for r in a["table"]))
    out = [
        f"### 4. Accuracy vs quad_order (max rel. error of {', '.join(a['fields'])}"
        f" over slips {a['slips']}, against SciPy quad at epsrel 1e-12)",
        "",
        "| quad_order | " + " | ".join(f"{s}, {w}" for s, w in keys) + " |",
        "|---:|" + "---:|" * len(keys),
    ]
    for q in sorted({r["quad_order"] for r in a["table"]}):
        cells = []
        for k in keys:
            r = next(x for x in a["table"] if x["quad_order"] == q and (x["soil"], x["wheel"]) == k)
            cells.append(f"{r['max_rel_err']:.1e} ({r['worst_field']})")
        out.append(f"| {q} | " + " | ".join(cells) + " |")
    return out


def _accuracy_braking(ab: dict) -> list[str]:
    return [
        f"Braking lanes ({ab['points']} points, slips {min(ab['slips']):.2f}…{max(ab['slips']):.2f};"
        " τ has a kink where j(θ) changes sign): max rel. error of the same fixed rule (NumPy peer)"
        " against SciPy",
        "",
        "| quad_order | " + " | ".join(str(r["quad_order"]) for r in ab["table"]) + " |",
        "|---|" + "---:|" * len(ab["table"]),
        "| max rel. err | "
        + " | ".join(f"{r['max_rel_err']:.1e} ({r['worst_field']})" for r in ab["table"])
        + " |",
    ]


def _memory(rows: list[dict]) -> list[str]:
    out = [
        "### 5. Peak memory (VmHWM of a fresh process per row)",
        "",
        "| points | chunk_size | peak RSS MB | RSS after imports MB | pts/s (one call, compile included) |",
        "|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        out.append(
            f"| {r['points']:,} | {r['chunk'] or '—'} | {r['peak_rss_mb']:.0f} | {r['base_rss_mb']:.0f}"
            f" | {r['points_per_s']:,.0f} |"
        )
    return out


def _devices(d: dict) -> list[str]:
    return [
        "### 6. Multi-device (2 host CPU devices, jax.shard_map over designs)",
        "",
        "| points | 1 device pts/s | 2 devices pts/s | scaling"
        " | CPU cores used (1 / 2 dev) | identical results |",
        "|---:|---:|---:|---:|---|---|",
        f"| {d['points']:,} | {d['points_per_s_1']:,.0f} | {d['points_per_s_2']:,.0f}"
        f" | {d['scaling']:.2f}"
        f" | {d['cpu_util_1']:.2f} / {d['cpu_util_2']:.2f} | {d['results_identical']} |",
    ]


#: Optional sections (full run only): JSON key → renderer.
_OPTIONAL = (
    ("accuracy", _accuracy),
    ("accuracy_braking", _accuracy_braking),
    ("memory", _memory),
    ("multi_device", _devices),
)


def render(res: dict) -> str:
    """The Markdown of one ``jaxwheel-bench/1`` result, sections separated by blank lines."""
    sections = [_header(res), _throughput(res), _gradients(res), _compile(res)]
    sections += [fn(res[key]) for key, fn in _OPTIONAL if key in res]
    return "\n\n".join("\n".join(s) for s in sections)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    with open(argv[0]) as fh:
        print(render(json.load(fh)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
