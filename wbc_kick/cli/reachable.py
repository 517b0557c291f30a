"""``wbc-kick reachable ...`` and ``wbc-kick retract``: the reachable space and the reference solver."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from wbc_kick.cli.args import finite_float, float_list, float_within, jobs_count, output_file
from wbc_kick.errors import ConfigError
from wbc_kick.paths import FIGURE_SUFFIXES


def _cmd_generate(args: argparse.Namespace) -> int:
    from wbc_kick.reach.planner import grid_file

    if args.stage == "physical":
        from wbc_kick.experiments.physical_grid import PhysicalGridSpec, generate_physical_grid
        from wbc_kick.reach.planner import load_grids

        kinematic = load_grids("kinematic", path=args.source)[args.foot]
        extend = None if args.extend is None else load_grids("physical", path=args.extend, foot=args.foot)[args.foot]
        grid = generate_physical_grid(kinematic, PhysicalGridSpec(mismatch=args.mismatch), jobs=args.jobs,
                                      layers=args.layers, extend=extend)
    else:
        from wbc_kick.reach.kinematic_grid import KinematicGridSpec, generate_kinematic_grid

        grid = generate_kinematic_grid(KinematicGridSpec(foot=args.foot, resolution=args.resolution),
                                       jobs=args.jobs)
    out = args.out if args.out is not None else grid_file(args.stage, args.foot)
    grid.save(out)
    print(f"{out}: {grid.reachable_count} reachable cells of {grid.occupancy.size}")
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from wbc_kick.reach.grid import ReachableGrid

    info = ReachableGrid.load(args.path).info_dict()
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        for key in ("stage", "foot", "resolution_m", "shape", "reachable_cells", "bounds_m", "model_hash",
                    "generator_version", "has_postures", "turned_in_cells"):
            print(f"{key:18s} {info[key]}")
        if info["reason_counts"] is not None:
            print("cells per reason:")
            for name, count in info["reason_counts"].items():
                print(f"  {name:16s} {count}")
        if info["blocked_joint_counts"]:
            print("short cells per blocking joint limit:")
            for name, count in info["blocked_joint_counts"].items():
                print(f"  {name:20s} {count}")
    return 0


def _request_from_args(args: argparse.Namespace, ball_radius: float) -> Any:
    from wbc_kick.reach.request import KickRequest

    if len(args.ball) not in (2, 3):
        raise ConfigError(f"--ball takes X,Y or X,Y,Z [m], got {len(args.ball)} numbers")
    request = KickRequest.planar(args.ball[0], args.ball[1], args.direction, ball_radius, foot=args.foot)
    if len(args.ball) == 3:
        request = KickRequest(np.array(args.ball), request.direction, args.foot)
    return request


def _cmd_plot(args: argparse.Namespace) -> int:
    from wbc_kick.model.balls import get_ball
    from wbc_kick.plots.grid import save_reachable_figure
    from wbc_kick.reach.grid import ReachableGrid

    grid = ReachableGrid.load(args.grid)
    ball = get_ball(args.ball_model)
    geometry = retraction = None
    if args.ball is not None:
        from wbc_kick.reach.planner import plan_for_foot

        args.foot = grid.foot
        plan = plan_for_foot(_request_from_args(args, ball.radius), grid.foot, grid, ball.radius, args.delta)
        geometry, retraction = plan.geometry, plan.retraction
    save_reachable_figure(grid, args.out, geometry=geometry, retraction=retraction, height=ball.radius)
    print(args.out)
    return 0


def _cmd_retract(args: argparse.Namespace) -> int:
    from wbc_kick.model.balls import get_ball
    from wbc_kick.reach.planner import load_grids, plan_kick

    ball = get_ball(args.ball_model)
    # What `wbc-kick kick` plans: the same grids (physical by default), δ, toe lift and foot rule.
    def plan_in(turned_in: bool) -> Any:
        grids = load_grids(args.stage, path=args.grid, foot=None if args.foot == "auto" else args.foot,
                           turned_in=turned_in)
        return plan_kick(_request_from_args(args, ball.radius), grids, ball.radius, delta=args.delta,
                         planar=not args.three_d, toe_lift=args.toe_lift)

    plan = plan_in(args.turned_in)
    # KickConfig.turned_in_fallback: a request no foot reaches without the turned-in cells is planned in them.
    needed = not plan.reachable and not args.turned_in and args.grid is None
    if needed:
        plan = plan_in(True)
        needed = plan.reachable
    result = {**plan.to_dict(), "grid": str(args.grid) if args.grid is not None else args.stage,
              "toe_lift_m": args.toe_lift, "turned_in_needed": needed}
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        for key, value in result.items():
            print(f"{key:20s} {value}")
    return 0


def register(sub: Any) -> None:
    """Add the ``reachable`` and ``retract`` subcommands to the ``wbc-kick`` parser."""
    from wbc_kick.control.config import KickConfig
    from wbc_kick.model.balls import BALLS
    from wbc_kick.reach.grid import GRID_STAGES
    from wbc_kick.reach.retraction import DEFAULT_DELTA

    kick_config = KickConfig()

    reachable = sub.add_parser("reachable", help="generate, inspect and plot reachable-space grids")
    rsub = reachable.add_subparsers(dest="reachable_command", required=True, metavar="ACTION")
    gen = rsub.add_parser("generate", help="generate a grid (parallel, with a progress bar)")
    gen.add_argument("--stage", choices=GRID_STAGES, default="kinematic")
    gen.add_argument("--foot", choices=("left", "right"), default="left", help="the kicking foot")
    gen.add_argument("--resolution", type=finite_float, default=0.01, help="cell edge [m] (default 0.01)")
    gen.add_argument("--jobs", type=jobs_count, default=-1, help="worker processes (default: all cores)")
    gen.add_argument("--out", type=output_file(".npz"), help="output .npz (default: the committed grid under models/)")
    gen.add_argument("--source", type=Path, help="physical stage: the kinematic grid to verify (default: committed)")
    gen.add_argument("--mismatch", default="none", help="physical stage: model-mismatch preset of the robot")
    gen.add_argument("--layers", type=lambda text: [int(k) for k in text.split(",")],
                     help="physical stage: verify only these z-layer indices K,K,... (a partial grid)")
    gen.add_argument("--extend", type=Path, metavar="GRID",
                     help="physical stage: keep this physical grid's verdicts, verify only the stage-1 cells it "
                          "never visited (e.g. the committed grid after stage 1 gained cells)")
    gen.set_defaults(handler=_cmd_generate)
    info = rsub.add_parser("info", help="print a grid's metadata")
    info.add_argument("path", type=Path)
    info.add_argument("--json", action="store_true", help="JSON output")
    info.set_defaults(handler=_cmd_info)
    plot = rsub.add_parser("plot", help="3-D view and ball-height slice of a grid (paper Figs. 3 and 4)")
    plot.add_argument("grid", type=Path)
    plot.add_argument("--out", type=output_file(*FIGURE_SUFFIXES), required=True,
                      help="figure file (.png, .svg or .pdf)")
    plot.add_argument("--ball", type=float_list, help="mark p_f and p_r for a ball at X,Y [m] (Σ_sup)")
    plot.add_argument("--direction", type=finite_float, default=0.0, help="kick direction [deg]")
    plot.add_argument("--delta", type=float_within(0.0, 1.0), default=DEFAULT_DELTA)
    plot.add_argument("--ball-model", choices=sorted(BALLS), default="orange")
    plot.set_defaults(handler=_cmd_plot)

    retract = sub.add_parser(
        "retract", help="the reference solver: hitting spot, retraction point and path for a request",
        description="Coordinates in metres in the support-foot frame Σ_sup (with --foot auto: in the stand frame "
                    "midway between the soles); direction in degrees, 0 = straight ahead, positive to the left.")
    retract.add_argument("--ball", type=float_list, required=True, help="ball centre X,Y[,Z] [m]")
    retract.add_argument("--direction", type=finite_float, required=True, help="kick direction [deg]")
    retract.add_argument("--foot", choices=("left", "right", "auto"), default="left",
                         help="kicking foot (default left, as `wbc-kick kick`)")
    retract.add_argument("--stage", choices=GRID_STAGES, default="physical",
                         help="which committed grids to plan in (default physical, as `wbc-kick kick`)")
    retract.add_argument("--grid", type=Path, help="a grid file instead of the committed grids of --stage")
    retract.add_argument("--delta", type=float_within(0.0, 1.0), default=kick_config.delta,
                         help=f"δ of f_δ (default {kick_config.delta:g}, as `wbc-kick kick`)")
    retract.add_argument("--toe-lift", type=float_within(0.0, 0.0149), default=kick_config.toe_lift,
                         help=f"toe centre above the ball centre at contact [m] (default {kick_config.toe_lift:g}, "
                              f"as `wbc-kick kick`)")
    retract.add_argument("--ball-model", choices=sorted(BALLS), default="orange")
    retract.add_argument("--three-d", action="store_true", help="search the whole 3-D grid, not the ball-height slice")
    retract.add_argument("--turned-in", action="store_true",
                         help="plan in the turned-in cells too (as `wbc-kick kick --turned-in`)")
    retract.add_argument("--json", action="store_true", help="JSON output")
    retract.set_defaults(handler=_cmd_retract)
