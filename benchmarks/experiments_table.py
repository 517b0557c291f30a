"""The experiments table of ``benchmarks/results/README.md``, written from the result files.

``benchmarks/regenerate.py`` writes it between the README's ``<!-- results:begin -->`` and
``<!-- results:end -->`` markers, as it writes the main README's Results table; a test checks
that the committed table is the one the files give. No figure is typed: every number below comes
from a result file, and a row whose file is missing is left out.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

#: Result files made before the current kick (the strong kick of session 4), named so the table
#: says so next to their figures. Rerun a row's command and drop its file from here.
STALE: set[str] = set()  # none: every file was rerun in session 13
#: The paper's VI.C bar: median lateral deviation over the first 2 m [m].
PAPER_LATERAL_M = 0.05


def _load(results: Path, name: str) -> Any:
    path = results / name
    return json.loads(path.read_text()) if path.is_file() else None


def _summary_block(results: Path, name: str) -> Any:
    """The ``## Summary`` JSON block of a markdown result file (nominal set, sweeps)."""
    path = results / name
    if not path.is_file():
        return None
    match = re.search(r"## Summary\s+```json\n(.*?)```", path.read_text(), re.S)
    return json.loads(match.group(1)) if match else None


def _mark(name: str) -> str:
    return " **(stale: made before the current kick; rerun the command)**" if name in STALE else ""


def _outcomes(counts: dict[str, int]) -> str:
    return ", ".join(f"{n} {name}" for name, n in counts.items()) or "none"


def _mm(x: float) -> str:
    return f"{1000 * x:.1f}"


def _rows(results: Path) -> list[tuple[str, str, str]]:  # one block per result file
    rows: list[tuple[str, str, str]] = []
    accuracy = _load(results, "accuracy.json")
    if accuracy is not None:
        s = accuracy["summary"]
        verdict = "met" if s["lateral_deviation_m_median"] <= PAPER_LATERAL_M else "missed"
        rows.append((
            f"VI.C direction accuracy: {s['kicks']} kicks drawn inside the reachable region, camera, realistic "
            "sensor noise, default model mismatch",
            "`wbc-kick experiment accuracy --kicks 50 --jobs 2 --csv benchmarks/results/accuracy.csv --plot "
            "benchmarks/results/accuracy.png --json benchmarks/results/accuracy.json`",
            f"{s['kicked']} kicked, {s['missed']} missed, {s['aborted']} aborted, **{s['fell']} fell**; lateral "
            f"deviation over the first {s['horizon_m']:g} m median **{100 * s['lateral_deviation_m_median']:.1f} cm**"
            f", p90 {100 * s['lateral_deviation_m_p90']:.1f} cm (paper {100 * PAPER_LATERAL_M:g} cm: **{verdict}**);"
            f" direction error median {s['direction_error_deg_median']:.1f}°, p90 "
            f"{s['direction_error_deg_p90']:.1f}°; ball roll median {s['ball_distance_m_median']:.2f} m"
            + _mark("accuracy.json")))
    nominal = _summary_block(results, "nominal.md")
    if nominal is not None:
        rows.append((
            f"Nominal randomized set: {nominal['kicks']} kicks drawn inside the reachable region, true ball, "
            "nominal robot",
            "`python benchmarks/nominal_set.py --kicks 200 --jobs 2` (→ `nominal.md`, `nominal.csv`)",
            f"{nominal['kicked']} kicked, {nominal['missed']} missed, {nominal['aborted']} aborted"
            + (f" ({_outcomes(nominal['abort_reasons'])})" if nominal["abort_reasons"] else "")
            + f", **{nominal['fell']} fell**; direction error median "
            f"{nominal['direction_error_deg_median']:.1f}°, p90 {nominal['direction_error_deg_p90']:.1f}°"
            + _mark("nominal.md")))
    stabilizer = _load(results, "stabilizer.json")
    if stabilizer is not None:
        levels = stabilizer["levels"]
        settled = ", ".join(f"{lv['payload_kg']:g} kg {_mm(lv['median_com_margin_settled_m']['on'])} / "
                            f"{_mm(lv['median_com_margin_settled_m']['off'])}" for lv in levels)
        least = ", ".join(f"{_mm(lv['median_com_margin_min_m']['on'])} / {_mm(lv['median_com_margin_min_m']['off'])}"
                          for lv in levels)
        falls = sum(lv["falls"]["on"] + lv["falls"]["off"] for lv in levels)
        rows.append((
            f"Stabiliser on/off (Figs. 6, 7): two feet → one leg, {stabilizer['mismatch']} mismatch plus an "
            f"unmodelled torso payload, seeds 0–{len(stabilizer['seeds']) - 1}",
            "`wbc-kick experiment stabilizer --seeds 5 --plot benchmarks/results/stabilizer.png --json "
            "benchmarks/results/stabilizer.json`",
            f"CoM margin in the last second of the hold, median over seeds, on / off [mm]: {settled}; smallest "
            f"margin: {least}; {falls} falls" + _mark("stabilizer.json")))
    amap = _load(results, "map.json")
    if amap is not None:
        s = amap["summary"]
        rows.append((
            f"Accuracy map: {len(amap['balls'])} balls × {len(amap['directions'])} directions, true ball, every "
            "request run",
            "`wbc-kick experiment map --jobs 2 --csv benchmarks/results/map.csv --plot benchmarks/results/map.png "
            "--json benchmarks/results/map.json`",
            f"{s['kicked']} of {s['requests']} kicked, {s['fell']} fell, {s['missed']} missed, {s['aborted']} "
            f"aborted; direction error median {s['direction_error_deg_median']:.1f}° over the kicked"
            + _mark("map.json")))
    robustness = _load(results, "robustness.json")
    if robustness is not None:
        pushes = robustness["pushes"]
        by_direction: dict[float, dict[str, float]] = {}
        for r in pushes["rows"]:
            by_direction.setdefault(r["direction_deg"], {})["on" if r["stabilizer"] else "off"] = r["largest_push_ns"]
        per = ", ".join(f"{d:g}° {v.get('on', float('nan')):.2f} / {v.get('off', float('nan')):.2f}"
                        for d, v in sorted(by_direction.items()))
        median = pushes["summary"]["median_largest_push_ns"]
        rows.append((
            f"Pushes: the default kick, torso pushed {pushes['summary']['push_delay_s']:g} s into the retraction "
            f"for {1000 * pushes['summary']['push_duration_s']:g} ms; largest impulse without a fall (bisection)",
            "`python benchmarks/robustness.py --jobs 2 --kicks 10` (→ `robustness.md`, `robustness.json`)",
            f"median {median['on']:.2f} N·s with the stabiliser, {median['off']:.2f} N·s without; per push "
            f"direction on / off [N·s]: {per}" + _mark("robustness.json")))
        levels_by: dict[str, list[str]] = {}
        for sweep in robustness["sweeps"]:
            levels_by.setdefault(sweep["parameter"], []).append(
                f"{sweep['value']:g}: {sweep['kicked']}/{sweep['kicks']} kicked, {sweep['fell']} fell, "
                f"{sweep['direction_error_deg_median']:.1f}°")
        rows.append((
            "Sensitivity: kicks drawn inside the reachable region at each level (pixel noise and latency with the "
            "camera, mismatch scale with the true ball); direction error median",
            "same command",
            "; ".join(f"{name}: {', '.join(items)}" for name, items in levels_by.items()) + _mark("robustness.json")))
    tuning = _load(results, "tuning.json")
    if tuning is not None:
        params = ", ".join(f"{k} {v:.3g}" for k, v in tuning["best_params"].items())
        rows.append((
            f"Tuning (Optuna): {tuning['trials']} trials; compared on {tuning['heldout_kicks']} held-out kicks",
            "`wbc-kick tune --trials 16 --kicks 6 --heldout 12 --storage sqlite:///out/tune.db --json "
            "benchmarks/results/tuning.json`",
            f"best training score {tuning['best_training_score']:.2f}; held-out: tuned "
            f"{tuning['heldout_score_best']:.2f} vs defaults {tuning['heldout_score_default']:.2f} ({params})"
            + _mark("tuning.json")))
    for name, label, command in (
            ("obstacle.json", "Obstacle: an opponent's leg at seeded places around the kicking foot",
             "`python benchmarks/obstacle.py --trials 20 --jobs 2` (→ `obstacle.md`, `obstacle.json`)"),
            ("moving_ball.json", "Moving ball: the ball set rolling during the retraction at seeded velocities",
             "`python benchmarks/moving_ball.py --trials 12 --jobs 2` (→ `moving_ball.md`, `moving_ball.json`)")):
        data = _load(results, name)
        if data is None:
            continue
        s = data["summary"]
        cell = f"{s['trials']} trials: {_outcomes(s['outcomes'])}"
        if "touched" in s:
            cell += f", **{s['touched']} touched**; clearance min {_mm(s['clearance_m_min'])} mm, median " \
                    f"{_mm(s['clearance_m_median'])} mm"
        if "fell" in s:
            cell += f", {s['fell']} fell"
        if s.get("direction_error_deg_median") is not None:
            cell += f"; direction error median {s['direction_error_deg_median']:.1f}°"
        rows.append((label, command, cell + _mark(name)))
    for name, label in (("adapt_position.json", "VI.A adapt position (Fig. 8), camera"),
                        ("adapt_direction.json", "VI.B adapt direction (Fig. 9), camera")):
        data = _load(results, name)
        if data is None:
            continue
        experiment = data["experiment"]
        times = ", ".join(f"{t:.2f}" for t in data["adaptation_time_s"])
        rows.append((label, f"`wbc-kick experiment {experiment} --plot benchmarks/results/{name[:-5]}.png --json "
                            f"benchmarks/results/{name}`",
                     f"adaptation times {times} s after the start and each change; "
                     f"{'fell' if data['fell'] else 'no fall'}" + _mark(name)))
    return rows


def _power_table(results: Path) -> str:
    sweep = _load(results, "power_sweep.json")
    if sweep is None:
        return ""
    lines = [f"Kick power (`{sweep['command']}`, vision {sweep['vision']}):", "",
             "| power | execution speed [m/s] | outcome | ball speed [m/s] | distance [m] | direction error [°] |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['power']:g} | {r['execution_speed_mps']:.2f} | {r['outcome']} | {r['ball_speed_mps']:.2f} | "
              f"{r['ball_distance_m']:.2f} | {r['direction_error_deg']:+.1f} |" for r in sweep["rows"]]
    return "\n".join(lines) + _mark("power_sweep.json")


def _sweeps(results: Path) -> str:
    cells = []
    for name, vision in (("sweep_truth.md", "the true ball"), ("sweep_camera.md", "the camera")):
        s = _summary_block(results, name)
        if s is not None:
            cells.append(f"`{name}`: {s['kicked']} of {s['kicks']} kicked with {vision}, {s['fell']} fell"
                         + _mark(name))
    return ("The sweeps of the kick itself: " + "; ".join(cells) + ".") if cells else ""


def experiments_table(results: Path) -> str:
    """The generated part of benchmarks/results/README.md: the experiments, the power sweep, the sweeps."""
    lines = ["| Experiment | Command | Result |", "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in _rows(results)]
    parts = ["\n".join(lines), _power_table(results), _sweeps(results)]
    return "\n\n".join(p for p in parts if p)
