"""A kick's set-up: :class:`KickSetup`, a frozen dataclass validated on construction."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import formulations
from wbc_kick.control.config import KickConfig
from wbc_kick.errors import ConfigError, InvalidRequestError, KickModelError, UnknownNameError
from wbc_kick.model.balls import get_ball
from wbc_kick.model.frames import STAND_HALF_WIDTH
from wbc_kick.model.support import SupportPolygon, sole_footprint
from wbc_kick.perception.camera import CameraConfig
from wbc_kick.reach.grid import GRID_STAGES
from wbc_kick.reach.kick_model import DEFAULT_KICK_MODEL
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
#: Largest |x| and |y| of a ball or obstacle [m]: a field-sized box around the robot.
FIELD_HALF_SIZE = 10.0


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
        kick_model: the kick model that aims the swing: "default" (the committed one, none if
            there is none), a file path, or None (the swing along the requested direction).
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
    kick_model: str | Path | None = DEFAULT_KICK_MODEL

    def __post_init__(self) -> None:
        if isinstance(self.ball_xy, (str, bytes)) or np.ndim(self.ball_xy) != 1 or len(self.ball_xy) != 2:
            raise InvalidRequestError(f"ball_xy must be two numbers x, y [m], got {self.ball_xy!r}")
        ball_xy = (real_number("ball_xy x [m]", self.ball_xy[0]), real_number("ball_xy y [m]", self.ball_xy[1]))
        object.__setattr__(self, "ball_xy", ball_xy)
        object.__setattr__(self, "direction_deg", real_number("direction_deg", self.direction_deg))
        if max(abs(v) for v in ball_xy) > FIELD_HALF_SIZE:
            raise InvalidRequestError(f"ball_xy {ball_xy} is outside the field: |x| and |y| must be at most "
                                      f"{FIELD_HALF_SIZE:g} m")
        if self.foot not in ("left", "right", "auto"):
            raise InvalidRequestError(f"foot must be 'left', 'right' or 'auto', got {self.foot!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, numbers.Integral) or self.seed < 0:
            raise ConfigError(f"seed must be an integer ≥ 0, got {self.seed!r}")
        object.__setattr__(self, "seed", int(self.seed))
        for name in ("formulation", "ball", "vision", "grid_stage"):
            if not isinstance(getattr(self, name), str):
                raise InvalidRequestError(f"{name} must be a name (str), got {getattr(self, name)!r}")
        radius = get_ball(self.ball).radius
        formulations.get(self.formulation)
        if isinstance(self.mismatch, str):
            mismatch_preset(self.mismatch)
        elif not isinstance(self.mismatch, MismatchConfig):
            raise ConfigError(f"mismatch must be a preset name or a MismatchConfig, got {self.mismatch!r}")
        for name, kind in (("config", KickConfig), ("noise", NoiseConfig), ("camera", CameraConfig)):
            if not isinstance(getattr(self, name), kind):
                raise ConfigError(f"{name} must be a {kind.__module__}.{kind.__name__}, got {getattr(self, name)!r}")
        if self.vision not in VISIONS:
            raise UnknownNameError("vision", self.vision, VISIONS)
        if self.grid_stage not in GRID_STAGES:
            raise UnknownNameError("grid stage", self.grid_stage, GRID_STAGES)
        if self.obstacle is not None and not isinstance(self.obstacle, Obstacle):
            raise InvalidRequestError(f"obstacle must be a wbc_kick.reach.obstacle.Obstacle or None, "
                                      f"got {self.obstacle!r}")
        if self.obstacle is not None and max(abs(self.obstacle.x), abs(self.obstacle.y)) > FIELD_HALF_SIZE:
            raise InvalidRequestError(f"the obstacle at ({self.obstacle.x:g}, {self.obstacle.y:g}) m is outside "
                                      f"the field: |x| and |y| must be at most {FIELD_HALF_SIZE:g} m")
        if self.kick_model is not None and not isinstance(self.kick_model, (str, Path)):
            raise ConfigError(f"kick_model must be 'default', a file path or None, got {self.kick_model!r}")
        if self.kick_model not in (None, DEFAULT_KICK_MODEL) and not Path(self.kick_model).is_file():
            raise KickModelError(f"kick_model file {self.kick_model} does not exist; use 'default', None or "
                                 f"a file made by `wbc-kick kickmodel fit`")
        inside_by = robot_footprint(self.foot).signed_distance(np.array(ball_xy)) + radius
        if inside_by > 0.0:
            raise InvalidRequestError(
                f"the ball at ({ball_xy[0]:g}, {ball_xy[1]:g}) m is inside the robot: it overlaps the feet's "
                f"footprint by {inside_by * 1000:.0f} mm (ball radius {radius * 1000:.1f} mm); place it clear "
                f"of both feet, e.g. the default {DEFAULT_BALL_XY} in front of the left foot")


def real_number(what: str, value: Any) -> float:
    """``value`` as a finite float (Python, NumPy and 0-d array numbers alike); else an
    :class:`InvalidRequestError` naming ``what``."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise InvalidRequestError(f"{what} must be a finite number, got {value!r}")
    return float(value)


def robot_footprint(foot: str) -> SupportPolygon:
    """The convex hull of both soles standing, in the frame of a set-up with ``foot``: Σ_sup of the
    support foot for "left"/"right", the stand frame midway between the soles for "auto"."""
    if foot == "auto":
        shift = np.array([0.0, STAND_HALF_WIDTH])
        soles = [sole_footprint("left") + shift, sole_footprint("right") - shift]
    else:  # the support sole at the origin, the kicking sole beside it
        side = 1.0 if foot == "left" else -1.0
        support = "right" if foot == "left" else "left"
        soles = [sole_footprint(support), sole_footprint(foot) + np.array([0.0, side * 2 * STAND_HALF_WIDTH])]
    return SupportPolygon.from_points(np.vstack(soles))
