"""Rerun the README's quick Results rows and write the Results table from the result files.

    python benchmarks/regenerate.py            # default kicks (true ball, camera) and the power sweep, then the table
    python benchmarks/regenerate.py --quick    # the true-ball default kick and a two-point power sweep, then the table
    python benchmarks/regenerate.py --table-only

The long rows (the nominal set, VI.C, the map) come from their own commands, which write their
result files under ``benchmarks/results/``; this script only reads those. Every figure in the
tables is read from a file; none is typed. The tables replace the text between the
``<!-- results:begin -->`` and ``<!-- results:end -->`` markers of README.md (the Results table)
and of benchmarks/results/README.md (the experiments table, :mod:`experiments_table`).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"


def _run_default_kicks(vision: tuple[str, ...]) -> None:
    from wbc_kick.session.kick_session import run_kick
    from wbc_kick.session.setup import KickSetup

    for name in vision:
        result = run_kick(KickSetup(vision=name))
        path = RESULTS / f"default_kick_{name}.json"
        command = "wbc-kick kick" + (" --vision truth" if name == "truth" else "")
        path.write_text(json.dumps({"command": command, "result": result}, indent=2, allow_nan=False) + "\n")
        print(f"wrote {path}")


def _run_power_sweep(powers: list[float]) -> None:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from power_sweep import power_sweep  # type: ignore[import-not-found]

    path = RESULTS / "power_sweep.json"
    listed = ",".join(f"{p:g}" for p in powers)
    command = f"python benchmarks/power_sweep.py --powers {listed} --json benchmarks/results/power_sweep.json"
    path.write_text(json.dumps({"command": command, "vision": "truth", "rows": power_sweep(powers)}, indent=2,
                               allow_nan=False) + "\n")
    print(f"wrote {path}")


#: The rows run with the committed kick model, without one, and the variants (turned-in cells, with the
#: committed model and with one trained with them; the hands hanging as they stand, the default before
#: session 9, with the kick model trained so; session 19's default, with its kick model):
#: (file suffix, label, CLI flag). A variant whose file is missing has no row.
RESULT_VARIANTS = (("", "kick model aims", ""), ("_no_model", "no kick model", " --kick-model none"),
                   ("_turned_in", "kick model aims, turned-in cells too", " --turned-in"),
                   ("_turned_in_model", "turned-in cells too, kick model trained with them (round 11)",
                    " --turned-in --kick-model benchmarks/results/kick_model_turned_in.json"),
                   ("_hands_hanging", "hands hanging as they stand, yaw-momentum weight 2, the sole's yaw "
                    "limited to 0.1 rad across the body too, the toe not turned out far out, the swing kept out of "
                    "the turned-in cells, kick model trained so",
                    " --arm-abduction 0 --yaw-momentum 2 --max-foot-yaw-in 0.1 --far-reach-yaw 0 --no-turned-in-swing"
                    " --kick-model benchmarks/results/kick_model_hands_hanging.json"),
                   ("_session19", "session 19's default: the toe's retraction weight 200, no lean across the body, "
                    "kick model M26", " --foot-retraction 200 --across-lean 0 --kick-model "
                    "benchmarks/results/kick_model_m26.json"))


#: The map row also counts the requests kicked within this many degrees of their direction.
MAP_WITHIN_DEG = 10.0


def _result_files(stem: str, suffix: str) -> str:
    """The output options of an experiment row (the figure only for the default variant)."""
    plot = f"--plot benchmarks/results/{stem}.png " if not suffix else ""
    return (f"--csv benchmarks/results/{stem}{suffix}.csv {plot}"
            f"--json benchmarks/results/{stem}{suffix}.json")


def _load(name: str) -> Any:
    path = RESULTS / name
    return json.loads(path.read_text()) if path.is_file() else None


def _nominal_row(nominal: dict[str, Any], what: str, arguments: str) -> tuple[str, str, str]:
    """The Results row of a nominal set's summary: outcomes, error, and the precision predictors' ρ."""
    predictors = ""
    if nominal.get("g_hat_spearman") is not None:
        predictors = f"; Spearman ρ(ĝ(p_r), \\|error\\|) {nominal['g_hat_spearman']}"
    if nominal.get("precision_spearman") is not None:
        predictors += f", ρ(σ̂, \\|error\\|) {nominal['precision_spearman']}"
    if nominal.get("error_predicted_spearman") is not None:
        predictors += f", ρ(predicted \\|error\\|, \\|error\\|) {nominal['error_predicted_spearman']}"
    return (f"Nominal set: {what}",
            f"{nominal['kicked']} kicked, {nominal['missed']} missed, {nominal['aborted']} aborted, "
            f"**{nominal['fell']} fell**; direction error median "
            f"{nominal['direction_error_deg_median']:.2f}°, p90 {nominal['direction_error_deg_p90']:.2f}°{predictors}",
            f"`python benchmarks/nominal_set.py {arguments}`")


def _nominal_summary(name: str = "nominal.md") -> dict[str, Any] | None:
    """The summary block of ``name`` (written by benchmarks/nominal_set.py)."""
    path = RESULTS / name
    if not path.is_file():
        return None
    match = re.search(r"## Summary\s+```json\n(.*?)```", path.read_text(), re.S)
    return json.loads(match.group(1)) if match else None


def _kick_cell(result: dict[str, Any]) -> str:
    r = result
    cells = [f"{r['outcome']}", f"ball {r['ball_speed_mps']:.2f} m/s", f"rolls {r['ball_distance_m']:.2f} m",
             f"direction error {r['direction_error_deg']:+.2f}°"]
    if r.get("foot_speed_at_contact_mps") is not None:
        cells.append(f"real toe {r['foot_speed_at_contact_mps']:.2f} m/s at contact")
    if r.get("retraction_point_error_m") is not None:
        cells.append(f"toe {100 * r['retraction_point_error_m']:.1f} cm from p_r when the swing starts")
    if r.get("capture_point_margin_min_m") is not None:
        cells.append(f"capture-point margin min {100 * r['capture_point_margin_min_m']:.1f} cm")
    if r.get("ball_estimate_error_m"):
        cells.append(f"ball estimate error median {1000 * r['ball_estimate_error_m']['median']:.1f} mm")
    cells.append(f"real-time factor {r['realtime_factor']}×")
    return ", ".join(cells)


def _breakoff_cell(t: dict[str, Any]) -> str:
    """One threshold of benchmarks/precision_breakoff.py's table (None: the set as run)."""
    label = "as run" if t["threshold_deg"] is None else f"above {t['threshold_deg']:g}°"
    return (f"{label}: {t['kicked']}/{t['requests']} kicked, {t['direction_error_deg_median']}° / "
            f"{t['direction_error_deg_p90']}°")


def _outcomes(summary: dict[str, Any]) -> str:
    return ", ".join(f"{n} {name}" for name, n in summary["outcomes"].items())


def table() -> str:
    """The Results table from the files under benchmarks/results/ (rows whose file is missing are left out)."""
    rows: list[tuple[str, str, str]] = []
    for name, label in (("truth", "Default kick, true ball (power 1)"), ("camera", "Default kick, camera")):
        data = _load(f"default_kick_{name}.json")
        if data is not None:
            rows.append((label, _kick_cell(data["result"]), f"`{data['command']}`"))
    sweep = _load("power_sweep.json")
    if sweep is not None:
        cells = "; ".join(f"{r['power']:g}: {r['ball_speed_mps']:.2f} m/s, {r['ball_distance_m']:.2f} m, "
                          f"{r['direction_error_deg']:+.1f}°" for r in sweep["rows"])
        rows.append(("Power sweep, default kick (power: ball speed, roll, direction error)", cells,
                     f"`{sweep['command']}`"))
    for suffix, note, flag in RESULT_VARIANTS:
        nominal = _nominal_summary(f"nominal{suffix}.md")
        if nominal is not None:
            out = "" if not suffix else f" --out benchmarks/results/nominal{suffix}"
            rows.append(_nominal_row(nominal, f"200 kicks drawn inside the reachable region, true ball ({note})",
                                     f"--kicks 200 --jobs 2{flag}{out}"))
    for seed, draw in ((1, "a second"), (2, "a third")):
        other = _nominal_summary(f"nominal_seed{seed}.md")
        if other is not None:
            kicks = other["kicks"]
            arguments = f"--kicks {kicks} --jobs 2 --seed {seed} --out benchmarks/results/nominal_seed{seed}"
            rows.append(_nominal_row(other, f"{draw} draw, {kicks} kicks (seed {seed}), true ball (kick model aims)",
                                     arguments))
    map_rows: list[tuple[str, str, str]] = []  # after the VI.C rows
    for suffix, note, flag in RESULT_VARIANTS:
        accuracy = _load(f"accuracy{suffix}.json")
        if accuracy is not None:
            s = accuracy["summary"]
            rows.append((f"VI.C accuracy: 50 kicks, camera + sensor noise + default mismatch ({note})",
                         f"{s['kicked']} of {s['kicks']} kicked, {s['fell']} fell; lateral deviation over the first "
                         f"2 m median {100 * s['lateral_deviation_m_median']:.1f} cm, p90 "
                         f"{100 * s['lateral_deviation_m_p90']:.1f} cm (paper 5 cm); direction error median "
                         f"{s['direction_error_deg_median']:.2f}°, p90 {s['direction_error_deg_p90']:.2f}°; ball roll "
                         f"median {s['ball_distance_m_median']:.2f} m, rolled 2 m: {s['rolled_2m_fraction']:.0%}",
                         f"`wbc-kick experiment accuracy --kicks 50 --jobs 2{flag} "
                         f"{_result_files('accuracy', suffix)}`"))
        amap = _load(f"map{suffix}.json")
        if amap is not None:
            s = amap["summary"]
            errors = [abs(r["direction_error_deg"]) for r in amap["requests"] if r["outcome"] == "kicked"]
            within = sum(e <= MAP_WITHIN_DEG for e in errors)
            spread = f", p90 {float(np.percentile(errors, 90)):.1f}°" if errors else ""
            map_rows.append((f"Accuracy map: 18 balls × 7 directions (±45°), every request run, true ball ({note})",
                             f"{s['kicked']}/{s['requests']} kicked, {s['fell']} fell, {s['missed']} missed, "
                             f"{s['aborted']} aborted; direction error median {s['direction_error_deg_median']:.2f}°"
                             f"{spread}; kicked within {MAP_WITHIN_DEG:g}° of the request: {within}/{s['requests']}",
                             f"`wbc-kick experiment map --jobs 2{flag} {_result_files('map', suffix)}`"))
    rows.extend(map_rows)
    breakoff = _load("precision_breakoff.json")
    if breakoff is not None:
        cells = [f"{name}: " + "; ".join(_breakoff_cell(t) for t in table_rows)
                 for name, table_rows in breakoff["sets"].items()]
        rows.append(("Break-off on the kick model's predicted \\|error\\| (`precision_max_deg`; off by default), "
                     "counted from the rows: kicked, \\|direction error\\| median / p90", " — ".join(cells),
                     f"`{breakoff['command']}`"))
    moving = _load("moving_ball.json")
    if moving is not None:
        s = moving["summary"]
        rows.append(("Moving ball: 12 seeded balls rolling ≤ 0.2 m/s during the kick, power 1",
                     f"{_outcomes(s)}, {s['fell']} fell; direction error median "
                     f"{s['direction_error_deg_median']:.2f}°",
                     "`python benchmarks/moving_ball.py --trials 12 --jobs 2`"))
    obstacle = _load("obstacle.json")
    if obstacle is not None:
        s = obstacle["summary"]
        rows.append(("Obstacle: 20 seeded places of an opponent's leg around the kicking foot",
                     f"{_outcomes(s)}, **{s['touched']} touched**; clearance min "
                     f"{100 * s['clearance_m_min']:.1f} cm, median {100 * s['clearance_m_median']:.1f} cm",
                     "`python benchmarks/obstacle.py --trials 20 --jobs 2`"))
    stabilizer = _load("stabilizer.json")
    if stabilizer is not None:
        settled = [(level["payload_kg"], level["median_com_margin_settled_m"]) for level in stabilizer["levels"]]
        cells = "; ".join(f"{kg:g} kg: {1000 * m['on']:.1f} / {1000 * m['off']:.1f} mm" for kg, m in settled)
        rows.append(("Stabiliser on / off, two feet → one leg, unmodelled torso payload (settled CoM margin, "
                     "median of 5 seeds)", cells, "`wbc-kick experiment stabilizer --seeds 5 --plot "
                     "benchmarks/results/stabilizer.png --json benchmarks/results/stabilizer.json`"))
    bench = _load("results.json")
    if bench is not None and bench.get("whole_tick"):
        whole = {r["formulation"]: r for r in bench["whole_tick"]}
        # placo-native timed in the whole-tick loop itself (older reports: in the replay)
        native = whole.get("placo-native") or next((r for r in bench["rows"] if r["formulation"] == "placo-native"),
                                                   None)
        cells = [f"{name} p50 {w['tick_us_p50']:.0f} µs = {w['ratio_to_placo_native']:.1f}× placo-native, "
                 f"p99 / p50 {w['p99_over_p50']:.2f}"
                 for name in ("osqp", "osqp · uncompiled", "osqp-admm", "daqp") if (w := whole.get(name))]
        if native is not None:
            cells.append(f"placo-native {native['tick_us_p50']:.0f} µs")
        machine = bench["machine"]
        rows.append(("Whole controller tick (sensor reading → command), replayed closed-loop kicks, against placo "
                     f"used natively on the same model in the same pass, one run ({machine['date']}, {machine['cpu']}, "
                     f"{machine['cores']} cores)", "; ".join(cells), f"`python benchmarks/{machine['command']}`"))
    lines = ["| What | Figure | Command |", "|---|---|---|"] + [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(lines)


def write_readme(readme: Path = ROOT / "README.md", text_of: Any = None) -> None:
    """Replace what stands between the markers of ``readme`` with ``text_of()`` (default :func:`table`)."""
    text = readme.read_text()
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{readme}: no {BEGIN} … {END} markers")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(f"{head}{BEGIN}\n{(text_of or table)()}\n{END}{tail}")
    print(f"wrote the generated table of {readme}")


def write_experiments_readme(readme: Path | None = None) -> None:
    """The experiments table of benchmarks/results/README.md, from the same result files."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from experiments_table import experiments_table  # type: ignore[import-not-found]

    write_readme(readme or RESULTS / "README.md", lambda: experiments_table(RESULTS))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="the true-ball default kick and a 2-point power sweep")
    mode.add_argument("--table-only", action="store_true", help="only write the table from the result files")
    args = parser.parse_args()
    if not args.table_only:
        _run_default_kicks(("truth",) if args.quick else ("truth", "camera"))
        _run_power_sweep([0.5, 1.0] if args.quick else [0.25, 0.5, 0.75, 1.0])
    write_readme()
    write_experiments_readme()


if __name__ == "__main__":
    main()
