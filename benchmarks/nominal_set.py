"""The nominal randomized set: many seeded kicks inside the reachable region, nominal robot.

    python benchmarks/nominal_set.py [--kicks 200] [--jobs 2] [--seed 0] [--kick-model default|none|FILE]
                                     [--out benchmarks/results/nominal]

Ball positions (stand frame, in front of both feet) and directions (−45°…45°) are drawn
uniformly; a draw is kept when the reference planner reaches it with some foot (the reachable
region, as in ``sweep_kicks.py``) until ``--kicks`` are kept. Ground-truth ball, no sensor noise,
no model mismatch, the default formulation, the committed kick model (``--kick-model none``: the
swing along the request). The summary tests the paper's claim that ĝ(p_r) predicts the precision:
Spearman's ρ of ĝ(p_r) and of the kick model's σ̂ against |direction error| (``g_hat_spearman``,
``precision_spearman``; a good predictor has ρ(ĝ) < 0, ρ(σ̂) > 0), plotted in
``<out>_precision.png``. Writes ``<out>.csv`` (resumable with ``--resume``: rerun to finish an
interrupted set) and ``<out>.md`` and prints the summary. The bar: 0 falls.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.cli.args import add_kick_options, kick_config, kick_model_choice
from wbc_kick.experiments.sweep import (
    json_block,
    markdown_table,
    provenance,
    random_reachable_setups,
    run_sweep,
    summarise,
)
from wbc_kick.session.setup import KickSetup


def precision_predictors(kicked: list[dict[str, Any]], figure: Path) -> dict[str, Any]:
    """Spearman's ρ (and p) of ĝ(p_r), of σ̂ and of the kick model's predicted |direction error| against
    the real |direction error|, and their scatter plots."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.stats import spearmanr

    errors = np.abs([float(r["direction_error_deg"]) for r in kicked])
    summary: dict[str, Any] = {}
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for ax, key, name, label in ((axes[0], "g_hat", "g_hat", "ĝ(p_r)"),
                                 (axes[1], "precision_predicted_deg", "precision", "predicted σ̂ [deg]"),
                                 (axes[2], "error_predicted_deg", "error_predicted", "predicted |error| [deg]")):
        values = np.array([np.nan if r.get(key) in (None, "") else float(r[key]) for r in kicked])
        ok = np.isfinite(values)
        rho = spearmanr(values[ok], errors[ok]) if ok.sum() > 2 else None
        summary[f"{name}_spearman"] = None if rho is None else round(float(rho.statistic), 3)
        summary[f"{name}_spearman_p"] = None if rho is None else float(f"{float(rho.pvalue):.3g}")
        ax.scatter(values[ok], errors[ok], s=10)
        ax.set_xlabel(label)
        ax.set_ylabel("|direction error| [deg]")
        ax.set_title(f"Spearman ρ = {summary[f'{name}_spearman']}")
    fig.tight_layout()
    fig.savefig(figure, dpi=110)
    plt.close(fig)
    return summary


def _median(values: np.ndarray) -> float | None:
    return round(float(np.median(values)), 3) if values.size else None


def _p90(values: np.ndarray) -> float | None:
    return round(float(np.percentile(values, 90)), 3) if values.size else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kicks", type=int, default=200)
    parser.add_argument("--jobs", type=int, default=-1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/nominal"))
    parser.add_argument("--kick-model", type=kick_model_choice, default="default", metavar="default|none|FILE")
    add_kick_options(parser)
    parser.add_argument("--resume", action="store_true",
                        help="keep the rows of <out>.csv made by this code for these set-ups, run the rest")
    args = parser.parse_args()
    config = kick_config(args)
    base = KickSetup(foot="auto", kick_model=args.kick_model, config=config)
    setups, draws = random_reachable_setups(args.kicks, args.seed, base)
    rows = run_sweep(setups, jobs=args.jobs, csv_path=args.out.with_suffix(".csv"), resume=args.resume)
    kicked = [r for r in rows if r["outcome"] == "kicked"]
    errors = np.abs([r["direction_error_deg"] for r in kicked])
    predictors = precision_predictors(kicked, args.out.with_name(args.out.name + "_precision.png"))
    lateral = np.array([r["lateral_deviation_max_m"] for r in kicked])
    # The kicks that needed the turned-in cells (KickConfig.turned_in_fallback) and the rest apart.
    needed = [r for r in rows if bool(r.get("turned_in_needed"))]
    rest = np.abs([r["direction_error_deg"] for r in kicked if not r.get("turned_in_needed")])
    turned_in = np.abs([r["direction_error_deg"] for r in needed if r["outcome"] == "kicked"])
    summary = {**summarise(rows), "draws": draws,
               "direction_error_deg_median": _median(errors), "direction_error_deg_p90": _p90(errors),
               "lateral_deviation_m_median": round(float(np.median(lateral)), 4) if lateral.size else None,
               "turned_in_needed": len(needed), "turned_in_needed_kicked": int(turned_in.size),
               "turned_in_needed_fell": sum(bool(r["fell"]) for r in needed),
               "direction_error_deg_median_turned_in_needed": _median(turned_in),
               "direction_error_deg_p90_turned_in_needed": _p90(turned_in),
               "direction_error_deg_median_without_turned_in": _median(rest),
               "direction_error_deg_p90_without_turned_in": _p90(rest),
               **predictors,
               "kick_model": str(args.kick_model) if args.kick_model is not None else None,
               **config.variant(),
               "bar_zero_falls": "met" if not any(r["fell"] for r in rows) else "MISSED"}
    text = [f"# Nominal randomized set ({len(rows)} kicks)", "",
            f"{len(rows)} kicks drawn uniformly (balls x 0.14–0.22 m, y −0.10–0.10 m in the stand frame, "
            f"directions −45°…45°) inside the reachable region ({draws} draws); true ball, nominal robot.", "",
            *provenance("benchmarks/nominal_set.py"), "## Summary", "", *json_block(summary), "## Kicks", "",
            markdown_table(rows), ""]
    args.out.with_suffix(".md").write_text("\n".join(text))
    print(json.dumps(summary, indent=2))


if __name__ == "__main__":
    main()
