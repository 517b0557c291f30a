"""Many seeded kicks in parallel: joblib processes (or a Dask cluster through joblib's Dask
backend), one result row each, appended to a CSV as trials finish so an interrupted sweep
resumes where it stopped.
"""

from __future__ import annotations

import csv
import datetime
import functools
import hashlib
import io
import itertools
import json
import platform
import sys
import warnings
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.errors import ConfigError
from wbc_kick.session.kick_session import run_kick
from wbc_kick.session.setup import KickSetup

#: Columns of a sweep row (the rest of the result dictionary is dropped).
COLUMNS = ("trial", "ball_x", "ball_y", "direction_deg", "foot", "formulation", "seed", "outcome", "abort_reason",
           "fell", "g_hat", "direction_error_deg", "lateral_deviation_max_m", "rolled_2m", "ball_distance_m",
           "ball_speed_mps", "foot_speed_at_contact_mps", "com_margin_min_m", "qp_failures", "tick_us_p50",
           "tick_us_p99", "direction_commanded_deg", "direction_predicted_deg", "precision_predicted_deg",
           "error_predicted_deg", "kick_model", "turned_in_needed")
BACKENDS = ("loky", "threading", "dask")

Row = dict[str, Any]


@functools.cache
def code_version() -> str:
    """What the results of a kick depend on besides its set-up: the package version, the model
    files and reachable grids (their bytes), and the source of ``wbc_kick`` and ``formulations``."""
    import formulations
    import wbc_kick
    from wbc_kick.model.files import models_dir

    digest = hashlib.sha1(wbc_kick.__version__.encode())
    roots = [Path(wbc_kick.__file__).parent, Path(formulations.__file__).parent]
    files = sorted(f for root in roots for f in root.rglob("*.py"))
    files += sorted((models_dir() / "nao").rglob("*.*"))
    for path in files:
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def trial_id(setup: KickSetup) -> str:
    """A stable id of a set-up (hash of all its fields, the config's included) and of the
    :func:`code_version`: the key a resumed sweep skips by. A row made by other code never matches."""
    text = json.dumps(asdict(setup), sort_keys=True, default=str) + code_version()
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def grid_setups(balls: Sequence[tuple[float, float]], directions: Sequence[float], base: KickSetup | None = None,
                seeds: Iterable[int] = (0,)) -> list[KickSetup]:
    """The cross product balls × directions × seeds on top of ``base``."""
    base = base or KickSetup()
    return [replace(base, ball_xy=ball, direction_deg=direction, seed=seed)
            for ball, direction, seed in itertools.product(balls, directions, seeds)]


def reachable_setups(balls: Sequence[tuple[float, float]], directions: Sequence[float], base: KickSetup | None = None,
                     seeds: Iterable[int] = (0,)) -> tuple[list[KickSetup], list[KickSetup]]:
    """Split balls × directions × seeds into the requests the reference planner can reach (some
    foot's grid holds the foot target and a retraction point with ĝ ≥ ``g_hat_min``) and the rest.

    "Across the reachable region" means the first list; the second is geometry (no foot can
    reach that ball in that direction without walking), reported apart from the controller's
    results. Balls are in the stand frame (``foot="auto"``) or the support frame of ``base.foot``.
    """
    return split_reachable(grid_setups(balls, directions, base or KickSetup(), seeds))


def split_reachable(setups: Sequence[KickSetup]) -> tuple[list[KickSetup], list[KickSetup]]:
    """``setups`` split into those the reference planner reaches and the rest (see
    :func:`reachable_setups`)."""
    from wbc_kick.model.balls import get_ball
    from wbc_kick.reach.planner import load_grids, plan_kick
    from wbc_kick.reach.request import KickRequest

    grids = {(stage, cells): load_grids(stage, turned_in=cells)
             for stage, cells in {(s.grid_stage, s.config.plans_in_turned_in_cells) for s in setups}}
    inside: list[KickSetup] = []
    outside: list[KickSetup] = []
    for setup in setups:
        radius = get_ball(setup.ball).radius
        request = KickRequest.planar(*setup.ball_xy, setup.direction_deg, radius, foot=setup.foot)
        c = setup.config
        plan = plan_kick(request, grids[setup.grid_stage, c.plans_in_turned_in_cells], radius, c.delta,
                         toe_lift=c.toe_lift)
        ok = plan.reachable and plan.retraction.g_hat >= setup.config.g_hat_min
        (inside if ok else outside).append(setup)
    return inside, outside


def random_reachable_setups(kicks: int, seed: int, base: KickSetup,
                            x_range: tuple[float, float] = (0.14, 0.22), y_range: tuple[float, float] = (-0.10, 0.10),
                            directions: tuple[float, float] = (-45.0, 45.0)) -> tuple[list[KickSetup], int]:
    """``kicks`` seeded set-ups with ball (uniform in the ranges [m], frame of ``base.foot``) and
    direction (uniform [deg]) drawn until that many lie in the reachable region; also the number
    of draws. Each kept set-up gets its own simulation seed."""
    rng = np.random.default_rng(seed)
    kept: list[KickSetup] = []
    draws = 0
    while len(kept) < kicks:
        batch = [replace(base, ball_xy=(float(rng.uniform(*x_range)), float(rng.uniform(*y_range))),
                         direction_deg=float(rng.uniform(*directions))) for _ in range(kicks)]
        draws += len(batch)
        kept.extend(split_reachable(batch)[0])
    return [replace(s, seed=seed * 10_000 + k) for k, s in enumerate(kept[:kicks])], draws


def result_row(setup: KickSetup, result: dict[str, Any]) -> Row:
    """The CSV row of one kick's result dictionary."""
    row = {"trial": trial_id(setup), "ball_x": setup.ball_xy[0], "ball_y": setup.ball_xy[1],
           "direction_deg": setup.direction_deg, "tick_us_p50": result["tick_us"]["p50"],
           "tick_us_p99": result["tick_us"]["p99"],
           "kick_model": (result.get("kick_model") or {}).get("id", "")}
    row.update({k: result.get(k) for k in COLUMNS if k not in row})
    return row


def kick_row(setup: KickSetup) -> Row:
    """Run one kick; its CSV row."""
    return result_row(setup, run_kick(setup))


#: Columns of a sweep row that hold text, and those that hold True/False; every other column a number.
BOOL_COLUMNS = ("fell", "rolled_2m", "turned_in_needed")
TEXT_COLUMNS = ("trial", "outcome", "abort_reason", "foot", "formulation", "kick_model")


def read_rows(path: Path, repair: bool = False) -> list[Row]:
    """Rows of a sweep CSV (the booleans and numbers parsed back).

    A last line without its newline (what a sweep killed mid-write leaves) is dropped with a
    warning, so its trial runs again; with ``repair`` it is also cut from the file, so rows
    appended next start on a line of their own. A file with other columns (not a sweep CSV), a
    row with the wrong number of cells or a cell that is not what its column holds (a number, or
    True/False) is a :class:`ConfigError` naming the file, the line and the column.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read the sweep CSV {str(path)!r}: {exc}") from None
    if text and not text.endswith("\n"):
        complete = text[:text.rfind("\n") + 1]
        warnings.warn(f"{path}: dropped the truncated last line {text[len(complete):][:60]!r} "
                      f"(a sweep killed mid-write); its trial runs again", stacklevel=2)
        if repair:
            with path.open("r+", encoding="utf-8") as fh:
                fh.truncate(len(complete.encode("utf-8")))
        text = complete
    lines = list(csv.reader(io.StringIO(text, newline="")))
    if not lines:
        return []
    if tuple(lines[0]) != COLUMNS:
        raise ConfigError(f"{str(path)!r} is not a sweep CSV of this version: its header is "
                          f"{','.join(lines[0])[:120]!r}, expected {','.join(COLUMNS)!r}; "
                          f"move it away or give another --csv")
    rows = []
    for number, cells in enumerate(lines[1:], start=2):
        if len(cells) != len(COLUMNS):
            raise ConfigError(f"{path}:{number}: {len(cells)} cells, expected {len(COLUMNS)} ({','.join(COLUMNS)})")
        rows.append({k: _parse_cell(path, number, k, v) for k, v in zip(COLUMNS, cells, strict=True)})
    return rows


def _parse_cell(path: Path, line: int, column: str, value: str) -> Any:
    if column in TEXT_COLUMNS:
        return None if value in ("", "None") else value
    if value in ("", "None"):
        return None
    if column in BOOL_COLUMNS:
        if value not in ("True", "False"):
            raise ConfigError(f"{path}:{line}: column {column} holds {value!r}, expected True or False")
        return value == "True"
    try:
        return float(value)
    except ValueError:
        raise ConfigError(f"{path}:{line}: column {column} holds {value!r}, expected a number") from None


def run_sweep(setups: Sequence[KickSetup], jobs: int = -1, progress: bool = True, csv_path: Path | None = None,
              backend: str = "loky", scheduler: str | None = None,
              row: Callable[[KickSetup], Row] = kick_row, resume: bool = False) -> list[Row]:
    """Run every set-up; rows in the order of ``setups``.

    With ``csv_path`` the rows are written there one by one as they finish (a new file). With
    ``resume`` too, the rows already in that file are kept when they match (:func:`trial_id`: the
    same set-up run by the same code) and only the others are run and appended. ``backend`` "dask"
    sends the trials to the Dask cluster at ``scheduler`` (e.g. "tcp://127.0.0.1:8786") through joblib's Dask backend.
    """
    from joblib import Parallel, delayed, parallel_config
    from tqdm.auto import tqdm

    if backend not in BACKENDS:
        raise ConfigError(f"unknown backend {backend!r}; valid backends: {', '.join(BACKENDS)}")
    if backend == "dask":  # before any kick: a bad or dead scheduler fails in seconds
        from wbc_kick.experiments.services import check_scheduler_address

        scheduler = check_scheduler_address(scheduler)
    done: dict[str, Row] = {}
    if resume and csv_path is None:
        raise ConfigError("resume needs the CSV file to resume from")
    if csv_path is not None and csv_path.is_file():
        if resume:
            done = {str(r["trial"]): r for r in read_rows(csv_path, repair=True)}
        else:
            csv_path.unlink()  # a fresh run: the figures must come from this code
    ids = [trial_id(s) for s in setups]
    todo = [(i, s) for i, s in zip(ids, setups, strict=True) if i not in done]
    client = None
    if backend == "dask":
        from dask.distributed import Client

        client = Client(scheduler, timeout=5)
    writer = _CsvAppender(csv_path) if csv_path is not None else None
    try:
        with parallel_config(backend=backend, n_jobs=jobs):
            results = Parallel(return_as="generator_unordered")(delayed(row)(s) for _, s in todo)
            for result in tqdm(results, total=len(todo), desc="trials", disable=not progress):
                done[str(result["trial"])] = result
                if writer is not None:
                    writer.append(result)
    finally:
        if writer is not None:
            writer.close()
        if client is not None:
            client.close()
    return [done[i] for i in ids]


class _CsvAppender:
    """Appends rows to a CSV (header once), flushed after every row."""

    def __init__(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        new = not path.is_file() or path.stat().st_size == 0
        self._fh = path.open("a", newline="")
        self._writer = csv.DictWriter(self._fh, fieldnames=COLUMNS, extrasaction="ignore")
        if new:
            self._writer.writeheader()

    def append(self, row: Row) -> None:
        self._writer.writerow(row)
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def summarise(rows: Sequence[Row]) -> dict[str, Any]:
    """Counts of outcomes (``missed``, a swing that did not move the ball, apart from ``aborted``),
    falls and abort reasons."""
    n = len(rows)
    kicked = sum(r["outcome"] == "kicked" for r in rows)
    reasons: dict[str, int] = {}
    for r in rows:
        if r["outcome"] == "aborted":
            reasons[str(r["abort_reason"])] = reasons.get(str(r["abort_reason"]), 0) + 1
    return {"kicks": n, "kicked": kicked, "kicked_fraction": kicked / n if n else 0.0,
            "aborted": sum(r["outcome"] == "aborted" for r in rows),
            "missed": sum(r["outcome"] == "missed" for r in rows), "fell": sum(bool(r["fell"]) for r in rows),
            "abort_reasons": reasons}


def write_csv(rows: Sequence[Row], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)


def markdown_table(rows: Sequence[Row], columns: Sequence[str] = COLUMNS) -> str:
    def fmt(v: Any) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(fmt(r.get(c)) for c in columns) + " |" for r in rows]
    return "\n".join(lines)


def provenance(script: str) -> list[str]:
    """Markdown lines of a result file: the command that made it (this process's arguments), the
    date and the machine."""
    command = f"python {script} " + " ".join(sys.argv[1:])
    return [f"Command: `{command.strip()}`  ", f"Date: {datetime.date.today()}  ",
            f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}", ""]


def json_block(data: Any) -> list[str]:
    """Markdown lines of a fenced JSON block."""
    return ["```json", json.dumps(data, indent=2), "```", ""]


def write_experiment_report(out: Path, title: str, report: dict[str, Any], script: str) -> str:
    """Write ``report`` (``{"summary", "rows"}``) to ``<out>.json`` and ``<out>.md`` (title,
    provenance, summary, one table row per trial); returns the markdown body after the provenance."""
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(report, indent=2))
    rows = report["rows"]
    body = [*json_block(report["summary"]), markdown_table(rows, tuple(rows[0]) if rows else ()), ""]
    out.with_suffix(".md").write_text("\n".join([f"# {title}", "", *provenance(script), *body]))
    return "\n".join(body)
