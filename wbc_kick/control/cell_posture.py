"""The posture the reachable grid's stage 1 found for the cell the toe is heading to.

Stage 1's IK reaches low and far cells by bending the support leg and leaning the torso (median
34° on the cells the controller stopped short of, against 3.5° in the controller). A one-step QP
that keeps the torso upright and the CoM at stand height stalls there against a joint limit the
IK went around. So on one leg the controller draws the legs to the stage-1 joint solution of the
cell one cell edge ahead of the toe towards its target, and takes that solution's foot yaw, CoM
height and torso attitude as its targets; the arms and head keep the stance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from wbc_kick.arrays import FloatArray
from wbc_kick.model import nao_data as nd
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import SOLE_FRAME
from wbc_kick.reach.grid import ReachableGrid

#: The legs' joints (the posture the cell gives them).
LEGS = np.array([("Hip" in n or "Knee" in n or "Ankle" in n) for n in nd.ACTUATED_JOINT_NAMES])


@dataclass(frozen=True)
class CellPose:
    """A cell's stage-1 posture and what follows from it, in Σ_sup.

    Attributes:
        posture: the 25 joint angles [rad] (legs from the cell, the rest left to the caller).
        foot_yaw: the kicking sole's yaw [rad].
        com_height: the CoM height above the support sole [m].
        torso: the torso attitude (3×3).
    """

    posture: FloatArray
    foot_yaw: float
    com_height: float
    torso: FloatArray


class CellPostures:
    """Looks up, per tick, the cell posture the legs are drawn to (cached per cell).

    Args:
        kin: the controller's kinematic model.
        grid: the grid whose stage-1 postures are used (the kicking foot's, or the one being verified).
        foot: the kicking foot.
    """

    def __init__(self, kin: NaoKinematics, grid: ReachableGrid | None, foot: str) -> None:
        self.kin = kin
        self.grid = grid if grid is not None and grid.postures is not None else None
        self._data = kin.model.createData()  # own data: the tick's kinematics stay untouched
        self._sole = kin.frame_id(SOLE_FRAME[foot])
        self._support = kin.frame_id(SOLE_FRAME["right" if foot == "left" else "left"])
        self._poses: dict[tuple[int, int, int], CellPose] = {}
        self._index: tuple[int, int, int] | None = None

    def forget(self) -> None:
        """Off one leg: the next lookup starts afresh."""
        self._index = None

    def ahead(self, toe: FloatArray, target: FloatArray) -> CellPose | None:
        """The pose of the cell at most one cell edge ahead of ``toe`` towards ``target`` [m]; a
        point farther than two cells from any solved cell keeps the last cell (none yet: None).
        The reference moves with the foot instead of jumping to a far target's posture at once."""
        grid = self.grid
        if grid is None:
            return None
        error = np.asarray(target, dtype=float) - toe
        distance = float(np.linalg.norm(error))
        point = toe + (error * (grid.resolution / distance) if distance > grid.resolution else error)
        index = grid.nearest_posture(point, 2.0 * grid.resolution)
        if index is not None:
            self._index = index
        return None if self._index is None else self._pose(self._index)

    def _pose(self, index: tuple[int, int, int]) -> CellPose:
        pose = self._poses.get(index)
        if pose is None:
            assert self.grid is not None
            posture = self.grid.posture_at(index)
            assert posture is not None
            model, data = self.kin.model, self._data
            q = self.kin.q_from_actuated(posture)
            com = pin.centerOfMass(model, data, q)
            pin.updateFramePlacements(model, data)
            support = data.oMf[self._support]
            rotation = support.rotation.T @ data.oMf[self._sole].rotation
            height = float((support.rotation.T @ (com - support.translation))[2])
            pose = self._poses[index] = CellPose(np.asarray(posture, dtype=float),
                                                 math.atan2(rotation[1, 0], rotation[0, 0]), height,
                                                 support.rotation.T @ data.oMi[1].rotation)
        return pose
