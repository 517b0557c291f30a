"""Finding the ball in a camera image: colour segmentation, then a circle fit per blob.

Both SPL balls (:data:`wbc_kick.model.balls.BALLS`) are supported:

* ``orange``: HSV segmentation of the ball's orange (hue ≤ 25° of OpenCV's 0–180 scale, saturated).
* ``spl`` (black and white): every pixel that is neither carpet green nor the robot's blue-tinted
  grey is a candidate; thin field lines are removed by a morphological opening, and a blob counts
  as the ball only if it is round and holds both black and white patches. This relies on the
  scene's colours (the ball's white is neutral, the robot's is not); a ball overlapping a white
  field line wider than the opening merges with it and scores lower.

Per blob the circle comes from the blob's pixel moments when the blob is a whole disc (sub-pixel
centre, radius from the area), and from a least-squares circle fit to its outline otherwise: a
ball cut by the image border is fitted to the outline points off the border, a ball partly
hidden by something else to the outline points on its enclosing circle. The confidence is the
overlap (IoU) of the blob with the fitted disc times the part of the disc inside the image, so
a clipped or odd-shaped blob scores lower.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from wbc_kick.arrays import FloatArray, ImageArray
from wbc_kick.model.balls import get_ball

#: Detections with a lower confidence are not reported.
MIN_CONFIDENCE = 0.5
#: Blobs with fewer pixels are noise.
MIN_BLOB_PIXELS = 8
#: A blob filling at least this part of its enclosing disc is a whole, unoccluded ball.
WHOLE_DISC_FILL = 0.85
#: Outline points within this distance [px] (or share of the radius) of a fitted circle lie on its edge.
ARC_TOLERANCE_PX = 1.5
ARC_TOLERANCE_SHARE = 0.08
#: Rounds of refitting the circle to the outline points near the last fit (drops the outline of
#: whatever hides or touches the ball).
FIT_ROUNDS = 3
#: The contour runs through boundary pixel centres, half a pixel inside the blob's edge [px].
EDGE_OFFSET_PX = 0.5

# HSV bounds (OpenCV: H 0–179, S and V 0–255).
_ORANGE_LOW = np.array([0, 120, 50], dtype=np.uint8)
_ORANGE_HIGH = np.array([25, 255, 255], dtype=np.uint8)
_ORANGE_WRAP_LOW = np.array([170, 120, 50], dtype=np.uint8)
_ORANGE_WRAP_HIGH = np.array([179, 255, 255], dtype=np.uint8)
_GREEN_LOW = np.array([35, 60, 75], dtype=np.uint8)
_GREEN_HIGH = np.array([90, 255, 255], dtype=np.uint8)
#: The robot's grey (rgba 0.85 0.85 0.88, soles 0.25 0.25 0.28) has a faint blue tint; the SPL
#: ball's black and white are neutral (S ≈ 0).
_ROBOT_LOW = np.array([100, 4, 0], dtype=np.uint8)
_ROBOT_HIGH = np.array([140, 60, 255], dtype=np.uint8)
#: SPL ball patches: black below this value, white above ``_WHITE_V`` with low saturation.
_BLACK_V = 60
_WHITE_V = 150
_WHITE_S = 70
#: Least share of black and of white pixels inside an SPL-ball candidate.
_SPL_PATCH_SHARE = 0.08


@dataclass(frozen=True)
class Detection:
    """A ball in an image.

    Attributes:
        u, v: centre of the ball's image [px] (column, row of OpenCV pixel coordinates).
        radius: radius of the ball's image [px].
        confidence: in [0, 1]: IoU of the blob with the fitted disc × the disc's part inside the image.
        clipped: the ball's image is cut by the image border.
    """

    u: float
    v: float
    radius: float
    confidence: float
    clipped: bool


def detect_ball(image_rgb: ImageArray, ball_name: str) -> Detection | None:
    """The most confident ball of type ``ball_name`` in an RGB image (H×W×3, uint8), or None.

    Raises:
        UnknownNameError: ``ball_name`` is not a registered ball.
    """
    get_ball(ball_name)
    image = np.ascontiguousarray(image_rgb)
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8 or image.size == 0:
        return None
    hsv = np.asarray(cv2.cvtColor(image, cv2.COLOR_RGB2HSV), dtype=np.uint8)
    mask = _orange_mask(hsv) if ball_name == "orange" else _spl_mask(hsv)
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    best: Detection | None = None
    for contour in contours:
        if cv2.contourArea(contour) < MIN_BLOB_PIXELS / 2:
            continue
        # Each blob is filled, measured and compared with its disc in a window around it, not in
        # a full-size image: the same pixels and moments, a fraction of the cost.
        left, top, width, height = cv2.boundingRect(contour)
        blob = np.zeros((height, width), dtype=np.uint8)
        cv2.drawContours(blob, [contour], -1, 255, thickness=cv2.FILLED, offset=(-left, -top))
        if cv2.countNonZero(blob) < MIN_BLOB_PIXELS:
            continue
        candidate = _fit_disc(np.asarray(contour, dtype=np.int32), _Window(blob, left, top, mask.shape))
        if candidate is None:
            continue
        if ball_name != "orange" and not _has_black_and_white(hsv, candidate):
            continue
        if best is None or candidate.confidence > best.confidence:
            best = candidate
    return best if best is not None and best.confidence >= MIN_CONFIDENCE else None


@dataclass(frozen=True)
class _Window:
    """A blob's pixels (255) in the window of the image whose top-left pixel is (left, top)."""

    pixels: ImageArray
    left: int
    top: int
    image_shape: tuple[int, ...]


def _orange_mask(hsv: ImageArray) -> ImageArray:
    low = cv2.inRange(hsv, _ORANGE_LOW, _ORANGE_HIGH)
    wrap = cv2.inRange(hsv, _ORANGE_WRAP_LOW, _ORANGE_WRAP_HIGH)
    return np.asarray(cv2.bitwise_or(low, wrap))


def _spl_mask(hsv: ImageArray) -> ImageArray:
    background = cv2.bitwise_or(cv2.inRange(hsv, _GREEN_LOW, _GREEN_HIGH), cv2.inRange(hsv, _ROBOT_LOW, _ROBOT_HIGH))
    candidates = cv2.bitwise_not(background)
    # Field lines are one or two pixels wide in these images; the ball is much wider.
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))
    return np.asarray(cv2.morphologyEx(candidates, cv2.MORPH_OPEN, kernel))


def _fit_disc(contour: NDArray[np.int32], blob: _Window) -> Detection | None:
    """Circle of one blob (its outline ``contour`` in image pixels, its pixels ``blob``) and its confidence."""
    height, width = blob.image_shape[:2]
    points = contour.reshape(-1, 2).astype(np.float64)
    on_border = ((points[:, 0] <= 0) | (points[:, 0] >= width - 1)
                 | (points[:, 1] <= 0) | (points[:, 1] >= height - 1))
    clipped = bool(on_border.any())
    pixels = cv2.countNonZero(blob.pixels)
    (eu, ev), enclosing = cv2.minEnclosingCircle(contour)
    enclosing += EDGE_OFFSET_PX
    if not clipped and pixels >= WHOLE_DISC_FILL * np.pi * enclosing**2:
        m = cv2.moments(blob.pixels, binaryImage=True)
        # The window's moments shifted to the image (whole numbers, exact): the same centre as
        # the moments of the whole image.
        m10, m01 = m["m10"] + blob.left * m["m00"], m["m01"] + blob.top * m["m00"]
        u, v, radius = m10 / m["m00"], m01 / m["m00"], float(np.sqrt(pixels / np.pi))
    else:
        outline = points[~on_border]
        # Hidden by something: the enclosing circle is the ball's while more than half the outline
        # shows; cut by the border: start from a fit to the outline off the border.
        fitted = (eu, ev, enclosing - EDGE_OFFSET_PX) if not clipped else _least_squares_circle(outline)
        for _ in range(FIT_ROUNDS):
            if fitted is None:
                return None
            distance = np.hypot(outline[:, 0] - fitted[0], outline[:, 1] - fitted[1])
            tolerance = max(ARC_TOLERANCE_PX, ARC_TOLERANCE_SHARE * fitted[2])
            fitted = _least_squares_circle(outline[np.abs(distance - fitted[2]) <= tolerance])
        if fitted is None:
            return None
        u, v, radius = fitted[0], fitted[1], fitted[2] + EDGE_OFFSET_PX
    if not (np.isfinite(u) and np.isfinite(v) and 1.0 <= radius <= 2.0 * max(width, height)):
        return None
    return Detection(float(u), float(v), float(radius), _confidence(blob, u, v, radius), clipped)


def _least_squares_circle(points: FloatArray) -> tuple[float, float, float] | None:
    """Algebraic (Kåsa) circle fit: x² + y² + D x + E y + F = 0 in the least-squares sense."""
    if len(points) < 5:
        return None
    x, y = points[:, 0], points[:, 1]
    design = np.column_stack([x, y, np.ones_like(x)])
    (d, e, f), *_ = np.linalg.lstsq(design, -(x**2 + y**2), rcond=None)
    r2 = (d * d + e * e) / 4.0 - f
    if not r2 > 0.0:
        return None
    return -d / 2.0, -e / 2.0, float(np.sqrt(r2))


def _disc_window(shape: tuple[int, ...], u: float, v: float, radius: float,
                 blob: _Window | None = None) -> tuple[int, int, int, int]:
    """(left, top, right, bottom) [px] of the part of the image that holds the disc (u, v, radius)
    with a pixel to spare, and ``blob``'s window."""
    height, width = shape[:2]
    left, top = max(math.floor(u - radius) - 1, 0), max(math.floor(v - radius) - 1, 0)
    right, bottom = min(math.ceil(u + radius) + 2, width), min(math.ceil(v + radius) + 2, height)
    if blob is not None:
        rows, columns = blob.pixels.shape
        left, top = min(left, blob.left), min(top, blob.top)
        right, bottom = max(right, blob.left + columns), max(bottom, blob.top + rows)
    return left, top, max(right, left), max(bottom, top)


def _confidence(blob: _Window, u: float, v: float, radius: float) -> float:
    """IoU of the blob with the disc (u, v, radius) × the share of the disc inside the image.

    Counted in a window that holds the blob and the disc's part inside the image: the disc is
    drawn shifted by whole pixels, which gives the same pixels as drawing it in the whole image.
    """
    left, top, right, bottom = _disc_window(blob.image_shape, u, v, radius, blob)
    window = np.zeros((bottom - top, right - left), dtype=np.uint8)
    rows, columns = blob.pixels.shape
    window[blob.top - top:blob.top - top + rows, blob.left - left:blob.left - left + columns] = blob.pixels
    disc = np.zeros_like(window)
    shift = 4  # sub-pixel centre and radius for cv2.circle
    scale = 1 << shift
    cv2.circle(disc, (round(u * scale) - left * scale, round(v * scale) - top * scale),
               round((radius - EDGE_OFFSET_PX) * scale), 255, thickness=cv2.FILLED, shift=shift)
    inside = cv2.countNonZero(disc)
    union = cv2.countNonZero(cv2.bitwise_or(disc, window))
    if inside == 0 or union == 0:
        return 0.0
    iou = cv2.countNonZero(cv2.bitwise_and(disc, window)) / union
    visible = min(1.0, inside / (np.pi * radius**2))
    return float(np.clip(iou * visible, 0.0, 1.0))


def _has_black_and_white(hsv: ImageArray, detection: Detection) -> bool:
    """Does the disc of ``detection`` hold both black and white patches (the SPL ball's pattern)?"""
    radius = max(1, round(0.8 * detection.radius))
    left, top, right, bottom = _disc_window(hsv.shape, detection.u, detection.v, radius)
    if right <= left or bottom <= top:  # the disc lies outside the image
        return False
    disc = np.zeros((bottom - top, right - left), dtype=np.uint8)
    cv2.circle(disc, (round(detection.u) - left, round(detection.v) - top), radius, 255, thickness=cv2.FILLED)
    inside = disc > 0
    total = int(inside.sum())
    if total == 0:
        return False
    window = hsv[top:bottom, left:right]
    value, saturation = window[..., 2][inside], window[..., 1][inside]
    black = np.count_nonzero(value < _BLACK_V) / total
    white = np.count_nonzero((value > _WHITE_V) & (saturation < _WHITE_S)) / total
    return bool(black >= _SPL_PATCH_SHARE and white >= _SPL_PATCH_SHARE)


__all__ = ["MIN_CONFIDENCE", "Detection", "detect_ball"]
