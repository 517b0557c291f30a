"""The kicking foot's grid and the variants of it a kick plans, checks and swings in.

The committed grids hold, besides the cells a straight foot reaches, the turned-in cells: in front
of the support foot's toe, where stage 1 reached only with the sole turned in
(:mod:`~wbc_kick.reach.kinematic_grid`). Which of them a kick may use depends on the request and
on the swing (:class:`~wbc_kick.control.config.KickConfig`'s ``turned_in_*`` switches,
:func:`~wbc_kick.control.foot_yaw.turns_in`), so the controller keeps each variant prepared once.
"""

from __future__ import annotations

from dataclasses import dataclass

from wbc_kick.control.config import KickConfig
from wbc_kick.control.foot_yaw import FootYawTarget, turns_in
from wbc_kick.reach.grid import ReachableGrid
from wbc_kick.reach.obstacle import Obstacle, mask_obstacle
from wbc_kick.reach.planner import KickPlan, turned_in_only, without_turned_in


@dataclass(frozen=True, eq=False)
class KickGrids:
    """The grids of one kick, each prepared.

    Attributes:
        free: the kicking foot's grid as loaded.
        planning: ``free`` without the cells an obstacle blocks: where the request is planned.
        reach: ``free`` without the turned-in cells: whether the request needs them
            (``turned_in_swing`` without ``turned_in_cells``; else None).
        straight: ``planning`` without the turned-in cells: where a swing that does not turn the
            foot in moves, since there its heel would lie on the support foot's toe (None with ``reach``).
        turned_in: the turned-in cells of ``planning`` alone, the follow-through's space in a swing
            across the body to one of them (``KickConfig.plans_in_turned_in_cells``; else None).
    """

    free: ReachableGrid
    planning: ReachableGrid
    reach: ReachableGrid | None
    straight: ReachableGrid | None
    turned_in: ReachableGrid | None

    @classmethod
    def build(cls, free: ReachableGrid, obstacle: Obstacle | None, config: KickConfig) -> KickGrids:
        planning = (free if obstacle is None else mask_obstacle(free, obstacle)).prepare()
        gate = config.turned_in_swing and not config.turned_in_cells and planning.required_yaw is not None
        reach = without_turned_in(free).prepare() if gate else None
        straight = reach if reach is None or obstacle is None else without_turned_in(planning).prepare()
        turned_in = turned_in_only(planning) if config.plans_in_turned_in_cells else None
        return cls(free, planning, reach, straight, turned_in)


class SwingGridChoice:
    """The grid a swing moves in: ``cells.straight`` when the request does not need the turned-in
    cells and the swing to its plan in ``cells.planning`` does not turn the sole in
    (:func:`~wbc_kick.control.foot_yaw.turns_in`, the yaw ``foot_yaw`` gives that plan's geometry),
    else ``cells.planning``. Decided once per plan: the plan memo hands the same plan back while the
    ball stays put, and the yaw's look-up (a nearest-cell search) need not run every tick."""

    def __init__(self, cells: KickGrids, foot_yaw: FootYawTarget, foot: str) -> None:
        self.cells, self.foot_yaw, self.foot = cells, foot_yaw, foot
        self._decided: tuple[KickPlan | None, bool] = (None, False)

    def __call__(self, plan: KickPlan, needed: bool) -> ReachableGrid:
        """The grid for ``plan`` (made in ``cells.planning``); ``needed``: only the turned-in cells reach it."""
        cells = self.cells
        if needed or not plan.reachable or cells.straight is None:
            return cells.planning
        if plan is not self._decided[0]:
            self._decided = (plan, not turns_in(self.foot_yaw(cells.planning, plan.geometry), self.foot))
        return cells.straight if self._decided[1] else cells.planning
