"""The ``wbc-kick`` command line.

Every subcommand validates its input at this edge; a :class:`WbcKickError` ends the program
with exit status 2 and a one-line message naming what is wrong and what is allowed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from wbc_kick.errors import ConfigError, WbcKickError

Handler = Callable[[argparse.Namespace], int]


def _float_list(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"numbers must be finite (no nan/inf), got {text!r}")
    return values


def _finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _non_negative_float(text: str) -> float:
    value = _finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number ≥ 0, got {text!r}")
    return value


def emit_json(payload: dict[str, Any], path: Path | None, echo: bool = True) -> None:
    """Write ``payload`` as JSON to ``path`` (if given) and print it when ``echo``."""
    text = json.dumps(payload, indent=2, sort_keys=False)
    if path is not None:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text + "\n", encoding="utf-8")
    if echo:
        print(text)


# ------------------------------------------------------------------ stand


def _cmd_stand(args: argparse.Namespace) -> int:
    from wbc_kick.sim import NoiseConfig, SimConfig
    from wbc_kick.stand import run_stand

    noise = NoiseConfig.realistic() if args.noise else NoiseConfig()
    config = SimConfig(ball=args.ball, seed=args.seed, noise=noise)
    if args.viewer:
        return _viewer(config, args.duration)
    result = run_stand(args.duration, config, video=args.video, trajectory=args.trajectory)
    emit_json(result, args.json)
    return 0


def _viewer(config: Any, duration: float) -> int:
    if not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        raise ConfigError("--viewer needs a display (DISPLAY is not set); use --video PATH for headless video")
    import time

    import mujoco.viewer

    from wbc_kick.sim import Simulation

    sim = Simulation(config)
    with mujoco.viewer.launch_passive(sim.model, sim.data) as viewer:
        end = time.time() + duration
        while viewer.is_running() and time.time() < end:
            sim.step(sim.target)
            viewer.sync()
            time.sleep(sim.config.control_dt)
    return 0


# ------------------------------------------------------------------ model


def _cmd_model_generate(args: argparse.Namespace) -> int:
    from wbc_kick.model.generate import write_model_files
    from wbc_kick.paths import models_dir

    out = args.out if args.out is not None else models_dir() / "nao"
    for path in write_model_files(Path(out)):
        print(path)
    return 0


def _cmd_model_check(args: argparse.Namespace) -> int:
    from wbc_kick.model.generate import stale_files
    from wbc_kick.paths import models_dir

    stale = stale_files(models_dir() / "nao")
    if stale:
        print(f"stale model files: {', '.join(stale)}; run `wbc-kick model generate`", file=sys.stderr)
        return 1
    print("model files are up to date")
    return 0


# ------------------------------------------------------------------ parser


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``wbc-kick`` (exposed for tests and docs)."""
    from wbc_kick import __version__
    from wbc_kick.balls import BALLS

    parser = argparse.ArgumentParser(
        prog="wbc-kick",
        description="Adaptive whole-body kick for a simulated NAO H25 (one optimisation problem per 10 ms tick).")
    parser.add_argument("--version", action="version", version=f"wbc-kick {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    stand = sub.add_parser("stand", help="hold the stand pose in simulation",
                           description="Hold the stand keyframe; print a JSON summary.")
    stand.add_argument("--duration", type=_non_negative_float, default=10.0, help="simulated seconds [s] (default 10)")
    stand.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    stand.add_argument("--ball", choices=sorted(BALLS), default="orange", help="ball model")
    stand.add_argument("--noise", action="store_true", help="add realistic sensor noise")
    stand.add_argument("--video", type=Path, help="write an mp4/gif video (headless, MUJOCO_GL=egl)")
    stand.add_argument("--trajectory", type=Path, help="write the trajectory (.npz or .csv)")
    stand.add_argument("--json", type=Path, help="also write the JSON summary to this file")
    stand.add_argument("--viewer", action="store_true", help="open the interactive MuJoCo viewer (needs a display)")
    stand.set_defaults(handler=_cmd_stand)

    model = sub.add_parser("model", help="generate or check the NAO model files")
    msub = model.add_subparsers(dest="model_command", required=True, metavar="ACTION")
    gen = msub.add_parser("generate", help="write nao.urdf, nao.xml and the scenes from nao_data.py")
    gen.add_argument("--out", type=Path, help="output folder (default: the models/nao folder in use)")
    gen.set_defaults(handler=_cmd_model_generate)
    chk = msub.add_parser("check", help="exit 1 when the committed model files are stale")
    chk.set_defaults(handler=_cmd_model_check)

    from wbc_kick import cli_kick, cli_reachable

    cli_reachable.register(sub, _float_list, _finite_float)
    cli_kick.register(sub, _float_list, _finite_float)
    try:  # the benchmark command lives in its own module
        from wbc_kick import cli_bench
    except ImportError:
        pass
    else:
        cli_bench.register(sub, _float_list, _finite_float)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``wbc-kick``; returns the exit status."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Handler = args.handler
    try:
        return handler(args)
    except WbcKickError as exc:
        print(f"wbc-kick: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("wbc-kick: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
