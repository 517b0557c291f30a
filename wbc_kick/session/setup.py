"""A kick's set-up: :class:`KickSetup`, a frozen dataclass validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import formulations
from wbc_kick.control.config import KickConfig
from wbc_kick.errors import InvalidRequestError, UnknownNameError
from wbc_kick.model.balls import get_ball
from wbc_kick.perception.camera import CameraConfig
from wbc_kick.reach.grid import GRID_STAGES
from wbc_kick.reach.obstacle import Obstacle
from wbc_kick.sim.mismatch import MismatchConfig, mismatch_preset
from wbc_kick.sim.world import NoiseConfig

#: Default ball: in front of the left foot, in Σ_sup of the right (support) foot [m].
DEFAULT_BALL_XY = (0.16, 0.10)
VISIONS = ("camera", "truth")
#: Longest time the camera may take to find the ball before the kick starts [s].
ACQUISITION_TIME = 1.0
#: After the kick the ball is tracked until it rests, at most this long after contact [s].
BALL_TRACK_TIME = 4.0
MAX_KICK_TIME = 12.0


@dataclass(frozen=True)
class KickSetup:
    """One kick's set-up.

    Attributes:
        ball_xy: ball centre x, y [m] in Σ_sup of the support foot (with foot "auto": in the stand
            frame midway between the soles).
        direction_deg: requested direction [deg], 0 = straight ahead, positive to the left.
        foot: kicking foot: "left", "right" or "auto".
        formulation: registered formulation name.
        mismatch: model-mismatch preset name, or a MismatchConfig.
        seed: seed of the sensor noise and of the model mismatch.
        ball: ball model name.
        noise: sensor noise.
        grid_stage: which committed reachable grids to use ("physical": verified in simulation,
            stage 2; "kinematic": stage 1).
        vision: "camera" (the robot's camera sees the ball) or "truth" (the simulator's ball).
        camera: camera settings when vision is "camera".
        obstacle: an opponent's leg standing on the floor, in the frame of ``ball_xy``, or None.
    """

    ball_xy: tuple[float, float] = DEFAULT_BALL_XY
    direction_deg: float = 0.0
    foot: str = "left"
    formulation: str = formulations.DEFAULT
    config: KickConfig = field(default_factory=KickConfig)
    mismatch: str | MismatchConfig = "none"
    seed: int = 0
    ball: str = "orange"
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    grid_stage: str = "physical"
    vision: str = "truth"
    camera: CameraConfig = field(default_factory=CameraConfig)
    obstacle: Obstacle | None = None

    def __post_init__(self) -> None:
        values = (*self.ball_xy, self.direction_deg)
        if len(self.ball_xy) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
            raise InvalidRequestError(f"ball_xy must be two finite numbers and direction_deg finite, "
                                      f"got ball_xy={self.ball_xy!r}, direction_deg={self.direction_deg!r}")
        if self.foot not in ("left", "right", "auto"):
            raise InvalidRequestError(f"foot must be 'left', 'right' or 'auto', got {self.foot!r}")
        get_ball(self.ball)
        formulations.get(self.formulation)
        if isinstance(self.mismatch, str):
            mismatch_preset(self.mismatch)
        if self.vision not in VISIONS:
            raise UnknownNameError("vision", self.vision, VISIONS)
        if self.grid_stage not in GRID_STAGES:
            raise UnknownNameError("grid stage", self.grid_stage, GRID_STAGES)
        if self.obstacle is not None and not isinstance(self.obstacle, Obstacle):
            raise InvalidRequestError(f"obstacle must be a wbc_kick.reach.obstacle.Obstacle or None, "
                                      f"got {self.obstacle!r}")
