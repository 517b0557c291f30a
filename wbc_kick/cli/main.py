"""The ``wbc-kick`` command line.

Every subcommand validates its input at this edge; a :class:`WbcKickError` ends the program
with exit status 2 and a one-line message naming what is wrong and what is allowed.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from wbc_kick.cli import bench, experiment, kick, kickmodel, reachable, robot
from wbc_kick.cli.args import Handler, join_negative_values
from wbc_kick.errors import WbcKickError


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``wbc-kick`` (exposed for tests and docs)."""
    from wbc_kick import __version__

    parser = argparse.ArgumentParser(
        prog="wbc-kick",
        description="Adaptive whole-body kick for a simulated NAO H25 (one optimisation problem per 10 ms tick).")
    parser.add_argument("--version", action="version", version=f"wbc-kick {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    robot.register(sub)
    reachable.register(sub)
    kick.register(sub)
    experiment.register(sub)
    kickmodel.register(sub)
    bench.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``wbc-kick``; returns the exit status."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    parser = build_parser()
    args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else argv))
    handler: Handler = args.handler
    try:
        status = handler(args)
        sys.stdout.flush()
        return status
    except WbcKickError as exc:
        print(f"wbc-kick: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("wbc-kick: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (`wbc-kick retract ... | head`): end quietly, as a Unix tool does.
        # stdout is pointed at /dev/null so the interpreter's final flush does not fail again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
