"""``wbc-kick bench``: the formulation benchmark (:mod:`wbc_kick.bench.benchmark`) from the command line."""

from __future__ import annotations

import argparse
from typing import Any

from wbc_kick.cli.args import int_at_least, name_list, output_file
from wbc_kick.paths import FIGURE_SUFFIXES

_positive_int = int_at_least(1)
_non_negative_int = int_at_least(0)


def add_bench_arguments(parser: argparse.ArgumentParser) -> None:
    """The benchmark's options (shared by ``wbc-kick bench`` and benchmarks/bench_formulations.py)."""
    import formulations
    from wbc_kick.bench.setup import SCENARIO_SETS, BenchConfig

    defaults = BenchConfig()
    parser.add_argument("--formulations", type=name_list, default=(),
                        help=f"comma-separated names (default: all of {', '.join(formulations.names())})")
    parser.add_argument("--scenarios", choices=sorted(SCENARIO_SETS), default=defaults.scenarios,
                        help=f"fixed set of kicks (default {defaults.scenarios})")
    parser.add_argument("--ticks", type=_positive_int, default=defaults.ticks,
                        help=f"replayed ticks per recorded kick (default {defaults.ticks})")
    parser.add_argument("--kicks", type=_non_negative_int, default=defaults.kicks,
                        help=f"kicks of the set, recorded and run closed-loop per formulation "
                             f"(default {defaults.kicks}; 0: replay one recorded kick only)")
    parser.add_argument("--argmax-queries", type=_positive_int, default=defaults.argmax_queries,
                        help=f"timed argmax calls per grid resolution (default {defaults.argmax_queries})")
    parser.add_argument("--no-scaling", action="store_true", help="skip the argmax and casadi scalings")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--json", type=output_file(".json"), help="write the JSON report here")
    parser.add_argument("--markdown", type=output_file(".md"), help="write the Markdown report here")
    parser.add_argument("--plot", type=output_file(*FIGURE_SUFFIXES),
                        help="write the latency-distribution figure here (.png/.svg/.pdf)")


def config_from_args(args: argparse.Namespace) -> Any:
    """The :class:`~wbc_kick.bench.setup.BenchConfig` of parsed options (validated there)."""
    from wbc_kick.bench.setup import BenchConfig

    return BenchConfig(formulations=tuple(args.formulations), scenarios=args.scenarios, ticks=args.ticks,
                       kicks=args.kicks, scaling=not args.no_scaling, argmax_queries=args.argmax_queries,
                       progress=not args.no_progress)


def _cmd_bench(args: argparse.Namespace) -> int:
    from wbc_kick.bench.benchmark import run_benchmark
    from wbc_kick.bench.report import save_report, to_markdown

    report = run_benchmark(config_from_args(args))
    save_report(report, args.json, args.markdown, args.plot)
    print(to_markdown(report))
    return 0


def register(sub: Any) -> None:
    """Add ``bench`` to the ``wbc-kick`` parser."""
    bench = sub.add_parser(
        "bench", help="benchmark the per-tick formulations (replayed ticks and closed-loop kicks)",
        description="Run every (or the chosen) formulation interleaved on the same recorded tick problems and on "
                    "the same closed-loop kicks; print a Markdown table (tick time, iterations, tracking, f_δ gap, "
                    "violations, failures, kick success) and optionally write JSON, Markdown and a latency plot.")
    add_bench_arguments(bench)
    bench.set_defaults(handler=_cmd_bench)
