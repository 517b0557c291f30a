"""Kick request validation and the kick geometry of eqs 1–3."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbc_kick.errors import InvalidRequestError, WbcKickError
from wbc_kick.reach.request import MIN_DIRECTION_NORM, KickGeometry, KickRequest, kick_geometry


def test_direction_is_normalised_and_arrays_are_read_only() -> None:
    request = KickRequest(np.array([0.2, 0.0, 0.05]), np.array([3.0, 4.0, 0.0]), foot="left")
    np.testing.assert_allclose(request.direction, [0.6, 0.8, 0.0])
    assert request.ball_position.dtype == np.float64
    with pytest.raises(ValueError):
        request.direction[0] = 1.0
    with pytest.raises(ValueError):
        request.ball_position[0] = 1.0


def test_default_foot_is_auto() -> None:
    assert KickRequest(np.array([0.1, 0.0, 0.03]), np.array([1.0, 0.0, 0.0])).foot == "auto"


def test_eqs_1_to_3_straight_kick() -> None:
    # Ball at (0.20, 0.05, 0.0325), kicked along +x: the foot touches the ball r_b behind its centre,
    # and the foot front's centre is r_f further back.
    request = KickRequest(np.array([0.20, 0.05, 0.0325]), np.array([1.0, 0.0, 0.0]))
    geometry = kick_geometry(request, ball_radius=0.0325, foot_front_radius=0.0444)
    np.testing.assert_allclose(geometry.hitting_spot, [0.1675, 0.05, 0.0325], atol=1e-15)
    np.testing.assert_allclose(geometry.foot_target, [0.1231, 0.05, 0.0325], atol=1e-15)
    np.testing.assert_array_equal(geometry.hit_direction, [1.0, 0.0, 0.0])


def test_eqs_1_to_3_diagonal_kick() -> None:
    # v_b = (1, 1, 0)/√2, r_b = 0.05, r_f = 0.04: p_h = p_b − 0.05 v_b, p_f = p_b − 0.09 v_b.
    request = KickRequest(np.array([0.3, -0.1, 0.05]), np.array([2.0, 2.0, 0.0]))
    geometry = kick_geometry(request, 0.05, 0.04)
    s = math.sqrt(0.5)
    np.testing.assert_allclose(geometry.hitting_spot, [0.3 - 0.05 * s, -0.1 - 0.05 * s, 0.05], atol=1e-15)
    np.testing.assert_allclose(geometry.foot_target, [0.3 - 0.09 * s, -0.1 - 0.09 * s, 0.05], atol=1e-15)
    np.testing.assert_allclose(geometry.hit_direction, [s, s, 0.0], atol=1e-15)
    assert isinstance(geometry, KickGeometry)


def test_default_foot_front_radius_is_nao_value() -> None:
    geometry = kick_geometry(KickRequest(np.array([0.2, 0.0, 0.05]), np.array([1.0, 0.0, 0.0])), 0.05)
    np.testing.assert_allclose(geometry.foot_target, [0.2 - 0.05 - 0.0444, 0.0, 0.05])


def test_planar_constructor() -> None:
    request = KickRequest.planar(0.15, -0.02, 90.0, 0.0325, foot="right")
    np.testing.assert_allclose(request.ball_position, [0.15, -0.02, 0.0325])
    np.testing.assert_allclose(request.direction, [0.0, 1.0, 0.0], atol=1e-15)  # +90° = to the left
    assert request.foot == "right"
    diagonal = KickRequest.planar(0.1, 0.0, -45.0, 0.05).direction
    np.testing.assert_allclose(diagonal, [math.sqrt(0.5), -math.sqrt(0.5), 0])


@pytest.mark.parametrize(
    ("position", "direction", "match"),
    [
        ([np.nan, 0.0, 0.05], [1.0, 0.0, 0.0], r"ball_position must be finite"),
        ([0.1, np.inf, 0.05], [1.0, 0.0, 0.0], r"ball_position must be finite"),
        ([0.1, 0.0, 0.05], [1.0, np.nan, 0.0], r"direction must be finite"),
        ([0.1, 0.0, 0.05], [-np.inf, 0.0, 0.0], r"direction must be finite"),
        ([0.1, 0.0, 0.05], [0.0, 0.0, 0.0], r"direction must be a non-zero vector, got \[0\.0, 0\.0, 0\.0\]"),
        ([0.1, 0.0, 0.05], [1e-7, 0.0, 0.0], r"direction must be a non-zero vector"),
        ([0.1, 0.0, -0.001], [1.0, 0.0, 0.0], r"ball centre is below the ground.*must be >= 0"),
        ([0.1, 0.0], [1.0, 0.0, 0.0], r"ball_position must have shape \(3,\), got shape \(2,\)"),
        ([0.1, 0.0, 0.05], [[1.0, 0.0, 0.0]], r"direction must have shape \(3,\), got shape \(1, 3\)"),
        (["a", 0.0, 0.05], [1.0, 0.0, 0.0], r"ball_position must be a 3-vector of numbers"),
    ],
)
def test_rejections(position: list[object], direction: list[object], match: str) -> None:
    with pytest.raises(InvalidRequestError, match=match):
        KickRequest(position, direction)  # type: ignore[arg-type]


def test_minimum_direction_norm_is_accepted() -> None:
    request = KickRequest(np.array([0.1, 0.0, 0.05]), np.array([0.0, 2 * MIN_DIRECTION_NORM, 0.0]))
    np.testing.assert_allclose(request.direction, [0.0, 1.0, 0.0])


def test_unknown_foot_lists_valid_names() -> None:
    with pytest.raises(InvalidRequestError, match=r"unknown kicking foot 'middle'; valid feet: left, right, auto"):
        KickRequest(np.array([0.1, 0.0, 0.05]), np.array([1.0, 0.0, 0.0]), foot="middle")


def test_errors_share_the_root() -> None:
    with pytest.raises(WbcKickError):
        KickRequest(np.array([0.1, 0.0, 0.05]), np.array([0.0, 0.0, 0.0]))


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((math.nan, 0.0, 0.0, 0.05), r"x must be a finite number"),
        ((0.1, math.inf, 0.0, 0.05), r"y must be a finite number"),
        ((0.1, 0.0, math.nan, 0.05), r"direction_deg must be a finite number"),
        ((0.1, 0.0, 0.0, 0.0), r"ball_radius must be > 0 m"),
        ((0.1, 0.0, 0.0, math.inf), r"ball_radius must be a finite number"),
    ],
)
def test_planar_rejections(args: tuple[float, float, float, float], match: str) -> None:
    with pytest.raises(InvalidRequestError, match=match):
        KickRequest.planar(*args)


@pytest.mark.parametrize(
    ("ball_radius", "foot_radius", "match"),
    [
        (0.0, 0.04, r"ball_radius must be a finite number > 0 m, got 0\.0"),
        (-0.1, 0.04, r"ball_radius must be a finite number > 0 m"),
        (0.05, math.nan, r"foot_front_radius must be a finite number > 0 m"),
        (0.05, math.inf, r"foot_front_radius must be a finite number > 0 m"),
    ],
)
def test_geometry_rejects_bad_radii(ball_radius: float, foot_radius: float, match: str) -> None:
    request = KickRequest(np.array([0.2, 0.0, 0.05]), np.array([1.0, 0.0, 0.0]))
    with pytest.raises(InvalidRequestError, match=match):
        kick_geometry(request, ball_radius, foot_radius)
