"""What the robot looks like in videos: rounded primitives in NAO's colours, per link (MJCF only).

These geoms are for people watching; they never touch the physics. Every one has the ``look``
class: ``contype``/``conaffinity`` 0 (no contact) and ``density`` 0, and every body carries an
explicit ``<inertial>``, so mass, inertia and contacts are those of the collision primitives in
:mod:`wbc_kick.model.nao_data`. They live in geom group :data:`LOOK_GROUP`, which MuJoCo hides by
default: the robot's own head cameras (rendered with default options) keep seeing exactly the
scene the camera results were made with, and the video and the viewer switch the group on and
the plain box visuals (group 2) off. Nothing goes into the URDF, whose hash keys the grids.

No mesh is copied: the shapes are authored here from NAO H25's overall dimensions.
"""

from __future__ import annotations

from dataclasses import dataclass

from wbc_kick.model import nao_data as nd

#: Geom group of the look (hidden unless a renderer switches it on).
LOOK_GROUP = 4
#: Geom group of the plain box visuals the look replaces in videos.
BOX_GROUP = 2

WHITE = "0.94 0.94 0.95 1"
GREY = "0.55 0.56 0.60 1"
DARK = "0.18 0.19 0.22 1"
#: NAO comes with orange or blue trim; blue, so the trim never reads as the orange ball.
ACCENT = "0.12 0.38 0.85 1"


@dataclass(frozen=True)
class LookGeom:
    """One visual primitive in a link frame: ``kind`` capsule (``fromto``), ellipsoid or sphere
    (``size``: semi-axes / radius, at ``pos``), or cylinder (``size`` radius, half height; along z
    unless ``fromto``)."""

    link: str
    kind: str
    rgba: str
    size: tuple[float, ...]
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    fromto: tuple[float, float, float, float, float, float] | None = None


def _leg(side: float) -> list[LookGeom]:
    p, f = ("L", "l") if side > 0 else ("R", "r")
    y_c = side * nd.TOE_CENTER_Y_LEFT
    half_len = 0.5 * (nd.TOE_CENTER_X + nd.FOOT_FRONT_RADIUS - nd.SOLE_BACK_X)
    x_c = nd.SOLE_BACK_X + half_len
    top = -nd.FOOT_HEIGHT + nd.FOOT_THICKNESS
    return [
        LookGeom(f"{p}Hip", "sphere", GREY, (0.038,), (0, 0, -0.004)),
        LookGeom(f"{p}Thigh", "capsule", WHITE, (0.036,), fromto=(0.002, 0, -0.012, -0.006, 0, -0.082)),
        LookGeom(f"{p}Thigh", "ellipsoid", ACCENT, (0.012, 0.024, 0.03), (0.03, 0, -0.05)),
        LookGeom(f"{p}Tibia", "sphere", GREY, (0.03,), (0, 0, 0)),
        LookGeom(f"{p}Tibia", "capsule", WHITE, (0.032,), fromto=(0.004, 0, -0.018, -0.004, 0, -0.088)),
        LookGeom(f"{p}Tibia", "ellipsoid", ACCENT, (0.01, 0.022, 0.018), (0.032, 0, -0.012)),
        LookGeom(f"{f}_ankle", "sphere", GREY, (0.026,), (0, 0, -0.004)),
        # The foot shell sits just inside the collision sole, so the look never hides a contact.
        LookGeom(f"{f}_ankle", "ellipsoid", WHITE, (half_len, 0.042, 0.016), (x_c, y_c, top - 0.002)),
        LookGeom(f"{f}_ankle", "ellipsoid", ACCENT, (0.03, 0.03, 0.008), (x_c + 0.03, y_c, top + 0.01)),
    ]


def _arm(side: float) -> list[LookGeom]:
    p, f = ("L", "l") if side > 0 else ("R", "r")
    return [
        LookGeom(f"{p}Shoulder", "sphere", WHITE, (0.034,), (0, 0, 0)),
        LookGeom(f"{p}Bicep", "capsule", WHITE, (0.026,), fromto=(0.012, 0, 0, 0.09, side * 0.012, 0)),
        LookGeom(f"{p}Bicep", "ellipsoid", ACCENT, (0.03, 0.012, 0.018), (0.05, side * 0.022, 0)),
        LookGeom(f"{p}ForeArm", "sphere", GREY, (0.024,), (0, 0, 0)),
        LookGeom(f"{p}ForeArm", "capsule", WHITE, (0.023,), fromto=(0.008, 0, 0, 0.05, 0, 0)),
        LookGeom(f"{f}_wrist", "ellipsoid", GREY, (0.036, 0.018, 0.026), (0.04, 0, -0.004)),
    ]


#: The look, link by link (positions in the link frames of :mod:`nao_data`, metres).
LOOK: tuple[LookGeom, ...] = (
    LookGeom("torso", "ellipsoid", WHITE, (0.055, 0.068, 0.072), (0.004, 0, 0.04)),
    LookGeom("torso", "ellipsoid", GREY, (0.045, 0.058, 0.04), (0, 0, -0.04)),
    LookGeom("torso", "ellipsoid", ACCENT, (0.01, 0.036, 0.028), (0.054, 0, 0.05)),
    LookGeom("torso", "capsule", GREY, (0.018,), fromto=(0, 0, 0.1, 0, 0, 0.125)),
    LookGeom("Head", "ellipsoid", WHITE, (0.056, 0.058, 0.052), (0, 0, 0.06)),
    LookGeom("Head", "ellipsoid", DARK, (0.02, 0.046, 0.022), (0.04, 0, 0.062)),
    LookGeom("Head", "ellipsoid", ACCENT, (0.045, 0.02, 0.008), (0, 0, 0.11)),
    LookGeom("Head", "cylinder", GREY, (0.032, 0.008), fromto=(0, 0.05, 0.058, 0, 0.066, 0.058)),
    LookGeom("Head", "cylinder", GREY, (0.032, 0.008), fromto=(0, -0.05, 0.058, 0, -0.066, 0.058)),
    *_leg(+1.0), *_leg(-1.0), *_arm(+1.0), *_arm(-1.0),
)
