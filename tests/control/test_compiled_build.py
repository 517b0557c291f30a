"""The tick QP's compiled build against the numpy build it replaces, and its hand-back near θ = π."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from wbc_kick.control import compiled_build as cb
from wbc_kick.control import limits
from wbc_kick.control.config import KickConfig
from wbc_kick.control.kinematics_backend import CompiledTickKinematics
from wbc_kick.control.phase import Targets
from wbc_kick.control.problem import ROW_BLOCKS, TickQP
from wbc_kick.model import nao_data as nd
from wbc_kick.model.kinematics import NaoKinematics
from wbc_kick.model.stance import single_support_stance, sole_footprint
from wbc_kick.model.support import SupportPolygon


def test_the_compiled_layout_repeats_the_limits_constants() -> None:
    assert (cb.POLYGON_ROWS, cb.INF, cb.COM_RECOVERY_STEP, cb.GRAVITY) == (
        limits.POLYGON_ROWS, limits.INF, limits.COM_RECOVERY_STEP, limits.GRAVITY)
    assert cb.ROWS == sum(rows for _, rows in ROW_BLOCKS)
    assert (cb.JOINTS, cb.TASK_ROWS) == (len(nd.ACTUATED_JOINTS), 13)


@pytest.fixture(scope="module", params=["left", "right"])
def pair(request: pytest.FixtureRequest) -> tuple[CompiledTickKinematics, TickQP, TickQP]:
    """(the compiled kinematics, the QP built by them compiled, the same QP built by numpy)."""
    kin, support = NaoKinematics(), request.param
    kinematics = CompiledTickKinematics(kin, support)
    u_stance = kin.actuated_from_q(single_support_stance(kin, support, 0.02))
    config = KickConfig()
    compiled = TickQP(kin, config, u_stance, support, 0.01, qp_function=kinematics.qp_function)
    reference = TickQP(kin, config, u_stance, support, 0.01)
    assert compiled.compiled and not reference.compiled
    return kinematics, compiled, reference


def _targets(rng: np.random.Generator, tk, polygon: SupportPolygon, ascent: bool) -> Targets:
    return Targets(toe=tk.toe + rng.normal(0.0, 0.02, 3), com_xy=tk.com[:2] + rng.normal(0.0, 0.01, 2),
                   polygon=polygon, foot_yaw=float(rng.uniform(-0.5, 0.5)), foot_weight=float(rng.uniform(0, 1e4)),
                   foot_tilt=float(rng.choice([0.0, 50.0])), toe_step=float(rng.uniform(0.001, 0.02)),
                   ascent_gradient=rng.normal(size=3) if ascent else None, ascent_step=0.004 if ascent else 0.0,
                   toe_height_min=float(tk.toe[2] - rng.uniform(0.0, 0.02)), posture_legs=float(rng.choice([0.0, 3.0])),
                   com_height=float(tk.com[2] + rng.normal(0.0, 0.005)),
                   torso_attitude=pin.rpy.rpyToMatrix(*rng.normal(0.0, 0.05, 3)))


def _assert_same(got, expected, exact: bool) -> None:
    for name in ("H", "c", "A", "lower", "upper"):
        a, b = getattr(got, name), getattr(expected, name)
        scale = 1.0 if name in ("lower", "upper", "A") else max(1.0, float(np.abs(b).max()))
        np.testing.assert_allclose(a, b, rtol=0, atol=0.0 if exact else 1e-12 * scale, err_msg=name)
    np.testing.assert_array_equal(got.H, got.H.T)  # exactly symmetric, as numpy's


def test_the_compiled_build_equals_the_numpy_build(pair) -> None:
    """Random joint configurations, targets (the ascent term on every other tick), polygons of
    4 to 16 half-planes and the posture's leg weight: the same H, c, A and bounds to rounding."""
    kinematics, compiled, reference = pair
    rng = np.random.default_rng(5)
    footprint = sole_footprint(kinematics.support)
    for trial in range(16):
        u = compiled.u_stance + rng.normal(0.0, 0.1, 25)
        tk = kinematics(u)
        points = np.vstack([footprint, rng.normal(0.0, 0.05, (rng.integers(0, 14), 2))])
        polygon = SupportPolygon.from_points(points)
        targets = _targets(rng, tk, polygon, ascent=trial % 2 == 1)
        torso = pin.rpy.rpyToMatrix(*rng.normal(0.0, 0.05, 3))
        last_step = rng.normal(0.0, 0.02, 25)
        got = compiled.build(tk, targets, torso, 0.25, None, False, last_step)
        expected = reference.build(tk, targets, torso, 0.25, None, False, last_step)
        _assert_same(got, expected, exact=False)
        assert got.objectives == expected.objectives
    assert 4 <= len(polygon.b) <= 16


def test_a_rotation_error_near_pi_is_built_by_numpy(pair) -> None:
    """Where a rotation error is within 10⁻² of π (the formula's precision is gone there) the tick
    is handed to the numpy build: the problem is numpy's bit for bit."""
    kinematics, compiled, reference = pair
    tk = kinematics(compiled.u_stance)
    targets = Targets(toe=tk.toe, com_xy=tk.com[:2], polygon=SupportPolygon.from_points(
        sole_footprint(kinematics.support)))
    flipped = tk.torso_rotation @ pin.exp3(np.array([0.0, 0.0, math.pi - 1e-3]))  # the torso error ≈ π − 10⁻³
    assert math.pi - np.linalg.norm(pin.log3(flipped @ tk.torso_rotation.T)) < 1e-2
    _assert_same(compiled.build(tk, targets, flipped, 0.25, None, False, np.zeros(25)),
                 reference.build(tk, targets, flipped, 0.25, None, False, np.zeros(25)), exact=True)
