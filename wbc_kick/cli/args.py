"""Argument parsers and output helpers shared by every ``wbc-kick`` command group.

Each parser raises :class:`argparse.ArgumentTypeError` with a message naming what was given and
what is allowed; argparse turns it into exit status 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import re
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from wbc_kick.errors import ConfigError
from wbc_kick.paths import check_output_path

if TYPE_CHECKING:
    from wbc_kick.control.config import KickConfig

Handler = Callable[[argparse.Namespace], int]


def float_list(text: str) -> tuple[float, ...]:
    """Comma-separated finite numbers, e.g. ``0.16,0.10``."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"numbers must be finite (no nan/inf), got {text!r}")
    return values


def finite_float(text: str) -> float:
    """One finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def non_negative_float(text: str) -> float:
    """A finite number ≥ 0."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number ≥ 0, got {text!r}")
    return value


def float_within(low: float, high: float, low_open: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite number in [low, high] (or (low, high] with ``low_open``)."""

    bracket = "(" if low_open else "["
    allowed = f"a number within {bracket}{low:g}, {high:g}]"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {allowed}, got {text!r}") from None
        if not math.isfinite(value) or value > high or value < low or (low_open and value == low):
            raise argparse.ArgumentTypeError(f"expected {allowed}, got {text!r}")
        return value

    parse.__name__ = f"number in {bracket}{low:g}, {high:g}]"
    return parse


def add_kick_options(parser: argparse.ArgumentParser) -> None:
    """The kick variant flags: ``--turned-in`` (:attr:`~wbc_kick.control.config.KickConfig.turned_in_cells`),
    ``--no-turned-in-swing`` (:attr:`~wbc_kick.control.config.KickConfig.turned_in_swing`),
    ``--arm-abduction RAD`` (:attr:`~wbc_kick.control.config.KickConfig.arm_abduction`), ``--yaw-momentum W``
    (:attr:`~wbc_kick.control.config.TaskWeights.yaw_momentum`), ``--foot-tilt-retraction W``
    (:attr:`~wbc_kick.control.config.TaskWeights.foot_tilt_retraction`), ``--foot-retraction W``
    (:attr:`~wbc_kick.control.config.TaskWeights.foot_retraction`), ``--across-lean M``
    (:attr:`~wbc_kick.control.config.KickConfig.across_lean`), ``--max-foot-yaw-in RAD``
    (:attr:`~wbc_kick.control.config.KickConfig.max_foot_yaw_in`), ``--max-foot-yaw-in-lateral M``
    (:attr:`~wbc_kick.control.config.KickConfig.max_foot_yaw_in_lateral`), ``--far-reach-yaw RAD``
    (:attr:`~wbc_kick.control.config.KickConfig.far_reach_yaw`) and ``--no-aim-in-planning``
    (:attr:`~wbc_kick.control.config.KickConfig.aim_in_planning`)."""
    from wbc_kick.control.config import KickConfig

    parser.add_argument("--turned-in", action="store_true",
                        help="also plan in the grids' turned-in cells (in front of the support toe; off by default)")
    parser.add_argument("--no-turned-in-swing", action="store_true",
                        help="keep the swing out of the turned-in cells too (by default it may pass them when the "
                             "request is reachable without them)")
    default = KickConfig()
    parser.add_argument("--arm-abduction", type=float_within(0.0, 0.8), default=default.arm_abduction, metavar="RAD",
                        help="roll both shoulders this much further out than they stand during the kick [rad, "
                             f"0–0.8; default {default.arm_abduction:g}; 0: hanging as they stand, the variant "
                             "--arm-abduction 0 --yaw-momentum 2 --max-foot-yaw-in 0.1 --far-reach-yaw 0 "
                             "--no-turned-in-swing --kick-model benchmarks/results/kick_model_hands_hanging.json]")
    parser.add_argument("--yaw-momentum", type=float_within(0.0, 1000.0), default=default.weights.yaw_momentum,
                        metavar="W", help="weight of the tick's vertical angular momentum in the QP "
                                          f"[per (kg·m²/s)², default {default.weights.yaw_momentum:g}]")
    parser.add_argument("--foot-tilt-retraction", type=float_within(0.0, 1000.0, low_open=True),
                        default=default.weights.foot_tilt_retraction, metavar="W",
                        help="weight of the kicking sole's tilt while it retracts [per rad², default "
                             f"{default.weights.foot_tilt_retraction:g}: flat; 0.5 lets the sole roll out where the "
                             "ankle's roll is at its limit, the variant --foot-tilt-retraction 0.5 --kick-model "
                             "benchmarks/results/kick_model_tilted_retraction.json]")
    parser.add_argument("--foot-retraction", type=float_within(0.0, 10000.0, low_open=True),
                        default=default.weights.foot_retraction, metavar="W",
                        help="weight of the toe's tracking while it retracts [per m², default "
                             f"{default.weights.foot_retraction:g}; 200: session 19's default, with "
                             "--across-lean 0 and the kick model benchmarks/results/kick_model_m26.json]")
    parser.add_argument("--across-lean", type=float_within(0.0, 0.04), default=default.across_lean, metavar="M",
                        help="in a kick across the body the CoM target leans this far towards the kicking foot "
                             f"during the swing [m at 45° across, 0–0.04; default {default.across_lean:g}; 0: none]")
    parser.add_argument("--max-foot-yaw-in", type=float_within(0.0, 0.8), default=default.max_foot_yaw_in,
                        metavar="RAD", help="largest yaw of the kicking sole turned towards the support foot, in "
                                            f"kicks across the body [rad, 0–0.8; default {default.max_foot_yaw_in:g}]")
    parser.add_argument("--max-foot-yaw-in-lateral", type=float_within(0.0, 1.0),
                        default=default.max_foot_yaw_in_lateral, metavar="M",
                        help="--max-foot-yaw-in holds while the foot target lies at most this far from the "
                             "support sole towards the kicking side; farther out the outward limit does "
                             f"[m, 0–1; default {default.max_foot_yaw_in_lateral:g}]")
    parser.add_argument("--far-reach-yaw", type=float_within(0.0, 0.8), default=default.far_reach_yaw,
                        metavar="RAD", help="a kick across the body of a ball outside the kicking foot turns the "
                                            "toe out this much, to reach farther out [rad, 0–0.8; 0: straight; "
                                            f"default {default.far_reach_yaw:g}]")
    parser.add_argument("--turned-in-power", type=float_within(0.0, 1.0, low_open=True),
                        default=default.turned_in_power, metavar="P",
                        help="with --turned-in, a swing across the body to a turned-in cell runs at this share "
                             f"of the execution speed [(0, 1], default {default.turned_in_power:g}]")
    parser.add_argument("--no-turned-in-follow-through", action="store_true",
                        help="with --turned-in, keep the full follow-through of a swing across the body to a "
                             "turned-in cell (by default it ends near the turned-in cells)")
    parser.add_argument("--no-aim-in-planning", action="store_true",
                        help="with a kick model, plan the retraction for the request's own hit line, not for the "
                             "aimed one (the default before session 15)")


def kick_config(args: argparse.Namespace, **fields: Any) -> KickConfig:
    """The :class:`~wbc_kick.control.config.KickConfig` of :func:`add_kick_options`' flags and ``fields``."""
    from wbc_kick.control.config import KickConfig, TaskWeights

    return KickConfig(turned_in_cells=args.turned_in, turned_in_swing=not args.no_turned_in_swing,
                      arm_abduction=args.arm_abduction,
                      weights=dataclasses.replace(TaskWeights(), yaw_momentum=args.yaw_momentum,
                                                  foot_tilt_retraction=args.foot_tilt_retraction,
                                                  foot_retraction=args.foot_retraction),
                      across_lean=args.across_lean,
                      max_foot_yaw_in=args.max_foot_yaw_in,
                      max_foot_yaw_in_lateral=args.max_foot_yaw_in_lateral, far_reach_yaw=args.far_reach_yaw,
                      aim_in_planning=not args.no_aim_in_planning, turned_in_power=args.turned_in_power,
                      turned_in_follow_through=not args.no_turned_in_follow_through, **fields)


def kick_flags(args: argparse.Namespace) -> str:
    """:func:`add_kick_options`' flags that differ from their defaults, as a command line would give them."""
    from wbc_kick.control.config import KickConfig

    default = KickConfig()
    flags = " --turned-in" if args.turned_in else ""
    flags += " --no-turned-in-swing" if args.no_turned_in_swing else ""
    flags += " --no-aim-in-planning" if args.no_aim_in_planning else ""
    flags += " --no-turned-in-follow-through" if args.no_turned_in_follow_through else ""
    flags += f" --turned-in-power {args.turned_in_power:g}" if args.turned_in_power != default.turned_in_power else ""
    flags += f" --arm-abduction {args.arm_abduction:g}" if args.arm_abduction != default.arm_abduction else ""
    flags += f" --yaw-momentum {args.yaw_momentum:g}" if args.yaw_momentum != default.weights.yaw_momentum else ""
    tilt = args.foot_tilt_retraction
    flags += f" --foot-tilt-retraction {tilt:g}" if tilt != default.weights.foot_tilt_retraction else ""
    pull = args.foot_retraction
    flags += f" --foot-retraction {pull:g}" if pull != default.weights.foot_retraction else ""
    flags += f" --across-lean {args.across_lean:g}" if args.across_lean != default.across_lean else ""
    flags += f" --max-foot-yaw-in {args.max_foot_yaw_in:g}" if args.max_foot_yaw_in != default.max_foot_yaw_in else ""
    flags += f" --far-reach-yaw {args.far_reach_yaw:g}" if args.far_reach_yaw != default.far_reach_yaw else ""
    lateral = args.max_foot_yaw_in_lateral
    return flags + (f" --max-foot-yaw-in-lateral {lateral:g}" if lateral != default.max_foot_yaw_in_lateral else "")


def int_at_least(minimum: int) -> Callable[[str], int]:
    """An argparse type: an integer ≥ ``minimum``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer ≥ {minimum}, got {text!r}")
        return value

    parse.__name__ = f"integer ≥ {minimum}"
    return parse


#: An argparse type: a seed, an integer ≥ 0.
seed_int = int_at_least(0)


def kick_model_choice(text: str) -> str | Path | None:
    """An argparse type for ``--kick-model``: "default" (the committed model, if any), "none" (no
    model: the swing along the request) or an existing model file."""
    if text in ("default", "none"):
        return None if text == "none" else text
    path = Path(text)
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"expected 'default', 'none' or an existing kick model file, got {text!r}")
    return path


def jobs_count(text: str) -> int:
    """Worker processes: -1 (all cores) or an integer ≥ 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected -1 (all cores) or an integer ≥ 1, got {text!r}") from None
    if value != -1 and value < 1:
        raise argparse.ArgumentTypeError(f"expected -1 (all cores) or an integer ≥ 1, got {text!r}")
    return value


def output_file(*suffixes: str) -> Callable[[str], Path]:
    """An argparse type: a path to a new or writable file ending in one of ``suffixes``, checked
    when the arguments are parsed (before any simulation)."""

    def parse(text: str) -> Path:
        try:
            return check_output_path(Path(text), suffixes)
        except ConfigError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = f"output file ({', '.join(suffixes)})"
    return parse


_NEGATIVE_VALUE = re.compile(r"^-(\d|\.\d)")


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--ball -0.1,0.1`` → ``--ball=-0.1,0.1``: argparse reads a value that starts with ``-``
    as an option unless it is one plain negative number; this makes every number list and
    exponent form (``-1e-3``) parse. Only a value right after a ``--long`` option is joined."""
    out: list[str] = []
    for token in argv:
        previous = out[-1] if out else ""
        if (_NEGATIVE_VALUE.match(token) and previous.startswith("--") and "=" not in previous
                and previous != "--"):
            out[-1] = f"{previous}={token}"
        else:
            out.append(token)
    return out


def name_list(text: str) -> tuple[str, ...]:
    """Comma-separated names, at least one."""
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise argparse.ArgumentTypeError(f"expected comma-separated names, got {text!r}")
    return names


def emit_json(payload: dict[str, Any], path: Path | None, echo: bool = True) -> None:
    """Write ``payload`` as JSON to ``path`` (if given) and print it when ``echo``."""
    text = json.dumps(payload, indent=2, sort_keys=False)
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text + "\n", encoding="utf-8")
    if echo:
        print(text)
