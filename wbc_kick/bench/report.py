"""The benchmark's report: Markdown tables, the latency figure, JSON, and tick-time ratios."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.bench.benchmark import BenchReport
from wbc_kick.control.phase import TICK_STAGES

# ------------------------------------------------------------------ output


def _fmt(value: Any, digits: int = 1, scale: float = 1.0) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    if isinstance(value, (int, float)):
        return f"{value * scale:.{digits}f}"
    return str(value)


def _exp(value: Any) -> str:
    return "–" if value is None or not math.isfinite(float(value)) else f"{float(value):.1e}"


MAIN_COLUMNS = ("formulation", "tick p50 [µs]", "p90", "p99", "max", "build p50", "solve p50", "iter p50",
                "foot err [mm]", "f_δ gap", "f_δ gap end", "ĝ end", "CoM viol [mm]", "joint viol [rad]",
                "vel viol [rad]", "failures", "kicks ok", "dir err [°]", "lateral [m]")


def _main_cells(row: dict[str, Any]) -> list[str]:
    if not row["available"]:
        return [row["formulation"], f"unavailable: {row['reason']}", *(["–"] * (len(MAIN_COLUMNS) - 2))]
    kicks = f"{round(row['kick_success_rate'] * row['kicks'])}/{row['kicks']}" if row["kicks"] else "–"
    return [row["formulation"], _fmt(row["tick_us_p50"]), _fmt(row["tick_us_p90"]), _fmt(row["tick_us_p99"]),
            _fmt(row["tick_us_max"], 0), _fmt(row["build_us_p50"]), _fmt(row["solve_us_p50"]),
            _fmt(row["iterations_p50"], 0), _fmt(row["foot_error_m_median"], 2, 1e3), _fmt(row["fdelta_gap"], 4),
            _fmt(row["fdelta_gap_closed_loop"], 4), _fmt(row["g_hat_reached"], 4),
            _fmt(row["com_violation_max_m"], 2, 1e3),
            _exp(row["joint_limit_violation_max_rad"]), _exp(row["velocity_limit_violation_max_rad"]),
            str(row["failures"]), kicks, _fmt(row["direction_error_deg_median"]),
            _fmt(row["lateral_deviation_m_median"], 3)]


def _table(header: Sequence[str], rows: Iterable[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines.extend("| " + " | ".join(cells) + " |" for cells in rows)
    return lines


def main_table(report: BenchReport) -> str:
    """The per-formulation Markdown table."""
    return "\n".join(_table(MAIN_COLUMNS, (_main_cells(r) for r in report.rows)))


def to_markdown(report: BenchReport) -> str:
    """The whole report as Markdown: header (machine, set-up), main table, scaling tables."""
    m, c = report.machine, report.config
    packages = ", ".join(f"{k} {v}" for k, v in m["packages"].items() if v is not None)
    lines = [
        "# Formulation benchmark", "",
        f"- command: `{m.get('command', '')}`",
        f"- date: {m.get('date', '')}",
        f"- machine: {m['cpu']}, {m['cores']} cores ({m['usable_cores']} usable), Python {m['python']}, "
        f"{m['platform']}",
        f"- packages: {packages}",
        f"- replay: {sum(c['recorded_ticks'])} ticks recorded with {c['recording_formulation']} "
        f"(phases {c['recorded_phases']}), interleaved; closed loop: {c['kicks']} kicks of set "
        f"'{c['scenarios']}' ({'; '.join(c['kick_scenarios']) or 'none'})",
        f"- wall time {report.wall_time_s:.0f} s", "",
        "Replay (same recorded ticks for all): tick = wall time of `solve()` (build + solve + the formulation's "
        "own checks); foot err = ‖toe + J Δu − target‖ outside retraction; f_δ gap = median over retraction "
        "ticks of f_δ(p_r) − f_δ(toe + J Δu) against the grid argmax p_r; violations: largest. Closed loop: "
        "f_δ gap end and ĝ end at the toe of the last retraction tick (median over kicks; ĝ from the replay "
        "if no kicks), kicks ok, and |direction error| and lateral deviation medians over the kicked kicks.", "",
        main_table(report), "",
    ]
    if report.whole_tick:
        lines += ["## Whole controller tick (KickController.tick, sensor reading → command; replayed closed-loop "
                  "kicks, one pass per formulation) vs placo-native (timed in the same pass, on the tick that "
                  "formulation's controller built; its own row: every pass together)", ""]
        lines += _table(("formulation", "ticks", "p50 [µs]", "p90", "p99", "max", "p99 / p50", "placo-native p50",
                         "p50 / placo-native"),
                        ([r["formulation"], str(r["ticks"]), _fmt(r["tick_us_p50"]), _fmt(r["tick_us_p90"]),
                          _fmt(r["tick_us_p99"]), _fmt(r["tick_us_max"], 0), _fmt(r["p99_over_p50"], 2),
                          _fmt(r.get("placo_native_us_p50")), _fmt(r["ratio_to_placo_native"], 2)]
                         for r in report.whole_tick))
        lines.append("")
        staged = [r for r in report.whole_tick if r.get("stages_us_p50")]
        if staged:
            lines += ["Whole tick by stage, p50 [µs] (`TickRecord.stage_times_s`; the stages' medians need not "
                      "add up to the tick's)", ""]
            lines += _table(("formulation", *TICK_STAGES),
                            ([r["formulation"], *(_fmt(r["stages_us_p50"][s]) for s in TICK_STAGES)] for r in staged))
            lines.append("")
    phases = list(dict.fromkeys(p for r in report.rows if r["available"] for p in r["iterations_p50_by_phase"]))
    if phases:
        lines += ["## Iterations p50 per phase (replay; – where the solver reports none)", ""]
        lines += _table(("formulation", *phases, "inaccurate"),
                        ([r["formulation"], *(_fmt(r["iterations_p50_by_phase"].get(p), 0) for p in phases),
                          str(r["inaccurate"])] for r in report.rows if r["available"]))
        lines.append("")
    argmax = report.scaling.get("argmax_vs_resolution")
    if argmax:
        lines += ["## Argmax time vs grid resolution", ""]
        lines += _table(("resolution [mm]", "search", "cells", "p50 [µs]", "p99 [µs]", "f_δ loss vs finest"),
                        ([_fmt(r["resolution_mm"], 0), "planar" if r["planar"] else "3-D", str(r["cells"]),
                          _fmt(r["argmax_us_p50"]), _fmt(r["argmax_us_p99"]),
                          _exp(r.get("fdelta_loss_median")) if r["planar"] else "–"] for r in argmax))
        lines.append("")
    active = report.scaling.get("tick_vs_active_constraints")
    if active:
        counts = sorted({r["active_rows"] for r in active})
        names = [r["formulation"] for r in report.rows if r["available"]]
        lookup = {(r["formulation"], r["active_rows"]): r for r in active}
        lines += ["## Tick p50 [µs] vs active constraints (at the recorded solution)", ""]
        header = ["formulation", *(f"{k} ({lookup.get((names[0], k), {}).get('ticks', 0)} ticks)" for k in counts)] \
            if names else ["formulation"]
        lines += _table(header, ([n, *(_fmt(lookup[(n, k)]["tick_us_p50"]) if (n, k) in lookup else "–"
                                       for k in counts)] for n in names))
        lines.append("")
    casadi = report.scaling.get("casadi_vs_iteration_cap")
    if isinstance(casadi, list):
        lines += ["## casadi (IPOPT) tick time vs iteration cap", ""]
        lines += _table(("max_iter", "p50 [µs]", "p99 [µs]", "iterations p50", "solved", "cap reached", "f_δ gap"),
                        ([str(r["max_iter"]), _fmt(r["tick_us_p50"]), _fmt(r["tick_us_p99"]),
                          _fmt(r["iterations_p50"], 0), str(r["solved"]), str(r["max_iter_reached"]),
                          _fmt(r["fdelta_gap_median"], 4)] for r in casadi))
        lines.append("")
    elif casadi:
        lines += [f"casadi scaling: {casadi}", ""]
    return "\n".join(lines)


def latency_figure(report: BenchReport) -> Any:
    """Histogram of the replay tick times, one panel per formulation (log-x, p50/p99 marked)."""
    from matplotlib.figure import Figure

    names = [n for n, s in report.tick_samples_us.items() if s]
    columns = min(3, max(1, len(names)))
    rows = max(1, math.ceil(len(names) / columns))
    figure = Figure(figsize=(4.2 * columns, 2.6 * rows), layout="constrained")
    axes = figure.subplots(rows, columns, squeeze=False)
    everything = np.concatenate([report.tick_samples_us[n] for n in names]) if names else np.ones(1)
    bins = np.geomspace(max(everything.min() * 0.8, 0.1), everything.max() * 1.25, 60)
    for k, ax in enumerate(axes.flat):
        if k >= len(names):
            ax.set_axis_off()
            continue
        samples = np.asarray(report.tick_samples_us[names[k]])
        ax.hist(samples, bins=bins, color="tab:blue", alpha=0.8)
        for q, style in ((50, "-"), (99, "--")):
            ax.axvline(float(np.percentile(samples, q)), color="k", linestyle=style, linewidth=1,
                       label=f"p{q} {np.percentile(samples, q):.0f} µs")
        ax.set_xscale("log")
        ax.set_title(names[k], fontsize=10)
        ax.set_xlabel("tick [µs]")
        ax.set_ylabel("ticks")
        ax.legend(fontsize=7, loc="upper right")
    if not names:
        axes[0, 0].text(0.5, 0.5, "no formulation available", ha="center", va="center")
    figure.suptitle("Replay tick time per formulation (same recorded ticks)", fontsize=11)
    return figure


def save_report(report: BenchReport, json_path: Path | None = None, markdown_path: Path | None = None,
                plot_path: Path | None = None) -> list[Path]:
    """Write the requested outputs; returns the paths written."""
    import json

    written = []
    for path, text in ((json_path, None), (markdown_path, to_markdown(report))):
        if path is None:
            continue
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        content = json.dumps(report.to_dict(), indent=2) + "\n" if text is None else text + "\n"
        path.write_text(content, encoding="utf-8")
        written.append(path)
    if plot_path is not None:
        plot_path = Path(plot_path)
        plot_path.parent.mkdir(parents=True, exist_ok=True)
        latency_figure(report).savefig(plot_path, dpi=120)
        written.append(plot_path)
    return written


def tick_ratios(report: BenchReport, peers: Sequence[str] = ("osqp", "placo", "placo-native")
                ) -> dict[str, dict[str, float]]:
    """formulation → peer → tick p50 / the peer's tick p50 (for the available peers)."""
    ratios: dict[str, dict[str, float]] = {}
    for row in report.rows:
        if row["tick_us_p50"] is None:
            continue
        ratios[row["formulation"]] = {}
        for peer in peers:
            other = report.row(peer)
            if other is not None and other["tick_us_p50"]:
                ratios[row["formulation"]][peer] = row["tick_us_p50"] / other["tick_us_p50"]
    return ratios
