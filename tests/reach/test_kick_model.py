"""The kick model: features, fit, file checks, and the aiming that inverts it (a tiny synthetic model)."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest

from wbc_kick.errors import KickModelError
from wbc_kick.geometry import direction_vector
from wbc_kick.model.files import model_hash
from wbc_kick.reach import kick_model as km
from wbc_kick.reach.aim import aim_kick
from wbc_kick.reach.kick_model import FEATURES, KickModel, fit_kick_model, resolve_kick_model, swing_features
from wbc_kick.reach.request import KickRequest, kick_geometry

RADIUS = 0.0325


def _training(n: int = 120, seed: int = 0, law=lambda x: 2.0 + 10.0 * x[:, 0] - 300.0 * x[:, 1]):
    rng = np.random.default_rng(seed)
    x = np.column_stack([rng.uniform(-0.8, 0.8, n), rng.uniform(-0.05, 0.05, n), rng.uniform(0.02, 0.15, n),
                         rng.uniform(0.07, 0.17, n), rng.uniform(0.0, 0.2, n)])
    return x, law(x)


def _model(law=None, **kw) -> KickModel:
    x, e = _training(law=law) if law is not None else _training()
    return fit_kick_model(x, e, training={"seed": 1}, **kw)


def test_features_are_mirrored_for_the_right_foot():
    left = kick_geometry(KickRequest.planar(0.16, 0.10, 20.0, RADIUS), RADIUS)
    right = kick_geometry(KickRequest.planar(0.16, -0.10, -20.0, RADIUS), RADIUS)
    toe_left, toe_right = np.array([0.02, 0.12, 0.04]), np.array([0.02, -0.12, 0.04])
    assert swing_features(toe_left, left, "left") == pytest.approx(swing_features(toe_right, right, "right"))
    direction, _, _, x, y = swing_features(toe_left, left, "left")
    assert direction == pytest.approx(math.radians(20.0))
    assert y == pytest.approx(left.foot_target[1]) and x == pytest.approx(left.foot_target[0])
    # A toe straight behind p_f along v_h: no lateral offset, its distance along the line.
    behind = left.foot_target - 0.1 * left.hit_direction
    assert swing_features(behind, left, "left")[1:3] == pytest.approx([0.0, 0.1])
    with pytest.raises(KickModelError, match="foot"):
        swing_features(toe_left, left, "middle")


def test_the_fit_recovers_a_smooth_law_and_reports_held_out_residuals():
    model = _model()
    x, e = _training(40, seed=5)
    assert model.error_deg(x) == pytest.approx(e, abs=0.5)
    assert model.training["heldout_residual_median_deg"] < 0.5
    assert model.training["kicks"] == 120 and model.training["seed"] == 1
    assert np.all(model.spread_deg(x) >= km.MIN_SPREAD_DEG)
    with pytest.raises(KickModelError, match="at least"):
        fit_kick_model(x[:5], e[:5])


def test_the_file_round_trips_and_foreign_files_are_refused(tmp_path):
    model = _model()
    path = tmp_path / "kick_model.json"
    model.save(path)
    loaded = KickModel.load(path, foot="right")
    x, _ = _training(10, seed=2)
    assert loaded.error_deg(x) == pytest.approx(model.error_deg(x))
    assert loaded.identity == model.identity
    with pytest.raises(KickModelError, match="fitted on model"):
        KickModel.load(path, expected_model_hash="another")
    data = json.loads(path.read_text())
    for change, message in (({"version": 99}, "format version"), ({"feet": ["left"]}, "not the 'right' foot"),
                            ({"mean": [0.0]}, "mean"), ({"format": "grid"}, "not a wbc_kick kick model")):
        path.write_text(json.dumps({**data, **change}))
        with pytest.raises(KickModelError, match=message):
            KickModel.load(path, foot="right")
    path.write_text("{not json")
    with pytest.raises(KickModelError, match="not readable"):
        KickModel.load(path)
    with pytest.raises(KickModelError, match="kickmodel fit"):
        KickModel.load(tmp_path / "none.json")


def test_resolving_the_set_up_choice(tmp_path, monkeypatch):
    assert resolve_kick_model(None, "left") is None
    monkeypatch.setattr(km, "default_kick_model_file", lambda: tmp_path / "missing.json")
    assert resolve_kick_model("default", "left") is None  # no committed model: no correction
    path = tmp_path / "model.json"
    _model().save(path)
    monkeypatch.setattr(km, "default_kick_model_file", lambda: path)
    assert resolve_kick_model("default", "left") is not None
    assert resolve_kick_model(path, "right").model_hash == model_hash()


def _request(direction_deg: float) -> KickRequest:
    return KickRequest(np.array([0.16, 0.10, RADIUS]), direction_vector(direction_deg), "left")


def test_aiming_inverts_a_constant_turn():
    # The ball always leaves 5° to the left of v_h: to send it to 10°, command 5°.
    model = _model(law=lambda x: np.full(len(x), 5.0))
    toe = np.array([-0.05, 0.10, 0.04])
    aimed = aim_kick(model, _request(10.0), toe, "left", RADIUS, reachable=lambda p: True)
    assert aimed.corrected and aimed.commanded_deg == pytest.approx(5.0, abs=0.3)
    assert aimed.predicted_deg == pytest.approx(10.0, abs=0.3)
    assert math.degrees(math.atan2(aimed.geometry.hit_direction[1], aimed.geometry.hit_direction[0])) == \
        pytest.approx(aimed.commanded_deg)
    # The ball point stays: p_f turns about p_b.
    assert np.linalg.norm(aimed.geometry.foot_target[:2] - _request(10.0).ball_position[:2]) == \
        pytest.approx(RADIUS + km_foot_radius(), abs=1e-9)
    # Mirrored for the right foot: the ball leaves 5° to the right, so command 5° more to the left.
    right = KickRequest(np.array([0.16, -0.10, RADIUS]), direction_vector(-10.0), "right")
    aimed_right = aim_kick(model, right, toe * np.array([1, -1, 1]), "right", RADIUS, reachable=lambda p: True)
    assert aimed_right.commanded_deg == pytest.approx(-5.0, abs=0.3)


def km_foot_radius() -> float:
    from wbc_kick.model.nao_data import FOOT_FRONT_RADIUS

    return FOOT_FRONT_RADIUS


def test_aiming_keeps_the_request_where_it_cannot_help():
    model = _model(law=lambda x: np.full(len(x), 5.0))
    toe = np.array([-0.05, 0.10, 0.04])
    blocked = aim_kick(model, _request(10.0), toe, "left", RADIUS, reachable=lambda p: False)
    assert not blocked.corrected and blocked.commanded_deg == pytest.approx(10.0)
    # A toe far outside the training range: the model is not trusted there.
    outside = aim_kick(model, _request(10.0), np.array([-0.9, 0.9, 0.04]), "left", RADIUS, reachable=lambda p: True)
    assert not outside.corrected
    assert len(FEATURES) == 5


def test_aiming_never_makes_the_swing_more_crooked():
    # The toe 12 cm straight behind p_f on the request's line: turning v_h by Δθ about the ball puts
    # it 12 cm · sin Δθ beside the new line, so only corrections up to ≈ asin(5 mm / 12 cm) ≈ 2.4° pass.
    from wbc_kick.reach.aim import MAX_EXTRA_OFFSET

    model = _model(law=lambda x: np.full(len(x), 5.0))
    request = _request(10.0)
    nominal = kick_geometry(request, RADIUS)
    toe = nominal.foot_target - 0.12 * nominal.hit_direction
    aimed = aim_kick(model, request, toe, "left", RADIUS, reachable=lambda g: True)
    assert aimed.corrected and 0.0 < 10.0 - aimed.commanded_deg <= math.degrees(math.asin(MAX_EXTRA_OFFSET / 0.12))
    loose = aim_kick(model, request, toe, "left", RADIUS, reachable=lambda g: True, max_extra_offset=0.1)
    assert loose.commanded_deg == pytest.approx(5.0, abs=0.3)


def test_aiming_keeps_the_foot_target_away_from_the_support_sole():
    # A ball 4 cm left of the right (support) sole kicked across the body at −30° with the left foot:
    # the model says the ball turns 5° further right, so it asks for −25°, which moves p_f towards the
    # support foot. Within MIN_SUPPORT_CLEARANCE of the sole that correction is refused.
    from wbc_kick.model.support import sole_footprint
    from wbc_kick.reach.aim import MIN_SUPPORT_CLEARANCE, support_clearance

    model = _model(law=lambda x: np.full(len(x), -5.0))
    request = KickRequest(np.array([0.15, 0.04, RADIUS]), direction_vector(-30.0), "left")
    nominal = kick_geometry(request, RADIUS)
    support = sole_footprint("right")
    assert support_clearance(nominal.foot_target, support) < MIN_SUPPORT_CLEARANCE
    toe = nominal.foot_target - 0.12 * nominal.hit_direction
    free = aim_kick(model, request, toe, "left", RADIUS, reachable=lambda g: True, max_extra_offset=0.1,
                    min_support_clearance=0.0)
    assert free.commanded_deg == pytest.approx(-25.0, abs=0.3)
    kept = aim_kick(model, request, toe, "left", RADIUS, reachable=lambda g: True, max_extra_offset=0.1)
    assert not kept.corrected and kept.commanded_deg == pytest.approx(-30.0)
    assert support_clearance(kept.geometry.foot_target, support) >= support_clearance(nominal.foot_target, support)
    assert support_clearance(np.array([0.0, 0.0]), support) == 0.0  # inside the sole
    assert support_clearance(np.array([0.0, 0.1]), support) == pytest.approx(0.1 - 0.03877, abs=1e-4)


def test_support_clearances_are_distances_to_the_outline():
    """Each row's clearance is the distance to the sole's outline (sampled every 0.1 mm), 0 inside."""
    from wbc_kick.model.support import sole_footprint
    from wbc_kick.reach.aim import support_clearance, support_clearances

    outline = sole_footprint("right")
    corners = np.vstack([outline, outline[:1]])
    samples = np.vstack([np.linspace(a, b, max(2, int(np.linalg.norm(b - a) / 1e-4)))
                         for a, b in itertools.pairwise(corners)])
    points = np.random.default_rng(3).uniform(-0.15, 0.15, (200, 2))
    clearance = support_clearances(points, outline)
    inside = np.array([support_clearance(p, outline) == 0.0 for p in points])
    assert 5 < inside.sum() < 195
    for p, c, is_inside in zip(points, clearance, inside, strict=True):
        assert c == support_clearance(p, outline)
        if not is_inside:
            assert c == pytest.approx(np.min(np.linalg.norm(samples - p, axis=1)), abs=1e-4)


def test_aiming_picks_the_best_usable_candidate_of_the_exhaustive_scan():
    """The reachability is asked lazily, in the order of the predicted miss; the command is the one
    the exhaustive definition picks: the smallest |θ_pred − θ*| among all usable candidates, the
    smallest correction among equals."""
    from wbc_kick.model.support import sole_footprint
    from wbc_kick.reach.aim import MAX_EXTRA_OFFSET, MIN_SUPPORT_CLEARANCE, _geometry, support_clearance

    model = _model()
    rng = np.random.default_rng(7)
    found = 0
    for _ in range(12):
        request = KickRequest(np.array([rng.uniform(0.13, 0.2), rng.uniform(0.0, 0.14), RADIUS]),
                              direction_vector(rng.uniform(-40.0, 40.0)), "left")
        nominal = kick_geometry(request, RADIUS)
        toe = nominal.foot_target - rng.uniform(0.06, 0.14) * nominal.hit_direction
        blocked = set(rng.integers(-40, 41, 30).tolist())  # some corrections (in 0.5° steps) unreachable
        wanted = math.degrees(math.atan2(request.direction[1], request.direction[0]))
        asked: list[float] = []

        def reachable(g, _wanted=wanted, _asked=asked, _blocked=blocked):
            turn = math.degrees(math.atan2(g.hit_direction[1], g.hit_direction[0])) - _wanted
            _asked.append(turn)
            return round(turn / 0.5) not in _blocked

        aimed = aim_kick(model, request, toe, "left", RADIUS, reachable)
        offsets = np.arange(-40, 41) * 0.5
        offsets = offsets[np.argsort(np.abs(offsets), kind="stable")]
        best, best_miss = None, math.inf
        support = sole_footprint("right")
        lateral0 = abs(swing_features(toe, nominal, "left")[1])
        clear0 = support_clearance(nominal.foot_target, support)
        for o in offsets:
            g = _geometry(request, wanted + o, RADIUS, 0.0)
            f = swing_features(toe, g, "left")
            usable = (model.in_domain(f)[0] and abs(f[1]) <= lateral0 + MAX_EXTRA_OFFSET
                      and support_clearance(g.foot_target, support) >= min(clear0, MIN_SUPPORT_CLEARANCE)
                      and round(float(o) / 0.5) not in blocked)
            miss = abs(wanted + o + float(model.error_deg(f)[0]) - wanted)
            if usable and miss < best_miss:
                best, best_miss = wanted + o, miss
        assert aimed.commanded_deg == pytest.approx(wanted if best is None else best, abs=1e-9)
        assert len(asked) < 81 or best is None
        found += best is not None and best != wanted
    assert found >= 6  # most requests are corrected, past some blocked candidates


def test_a_request_outside_the_training_range_is_aimed_only_where_the_model_expects_to_reach_it():
    # Training directions end at feature_max[0]; the request lies 2° past it, so its own swing is out
    # of the model's domain. Where the ball always leaves 5° to the left, the command 5° to the right
    # is in the domain and predicted to reach the request: taken. Where it always leaves 15° to the
    # right, every candidate in the domain is predicted to miss by more than σ̂: none is taken, and
    # the request is kicked as asked (a guess the model cannot check beats one it expects to miss).
    for turn, corrected in ((5.0, True), (-15.0, False)):
        model = _model(law=lambda x, turn=turn: np.full(len(x), turn))
        wanted = math.degrees(float(model.feature_max[0])) + 2.0
        request = _request(wanted)
        nominal = kick_geometry(request, RADIUS)
        toe = nominal.foot_target - 0.12 * nominal.hit_direction
        aimed = aim_kick(model, request, toe, "left", RADIUS, reachable=lambda g: True, max_extra_offset=0.1)
        assert aimed.corrected is corrected
        if corrected:
            assert aimed.commanded_deg == pytest.approx(wanted - 5.0, abs=0.3)
        else:
            assert aimed.commanded_deg == pytest.approx(wanted)
