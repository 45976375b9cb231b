"""Grasp options: the half-turn equivalent of a grasp from above closes on the same
points; several orientations are offered; body / release collision checks."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.config import load_robot_config
from lightgrasp.errors import NoGraspError
from lightgrasp.perception import plan_grasp
from lightgrasp.perception.grasp_options import HALF_TURN, plan_grasp_options
from lightgrasp.perception.synthetic import SHELF_TOP_Z, Box, shelf_scene

GRIPPER = load_robot_config().gripper
Z0 = SHELF_TOP_Z


def _scene(objects, target):
    scene = shelf_scene(objects, target=target)
    others = scene.labels >= 2
    kw = {"gripper": GRIPPER, "obstacles": others if others.any() else None}
    return (scene.labels == 1, scene.depth, scene.intrinsics, scene.cam2base), kw


@pytest.mark.parametrize("yaw_deg", [0.0, 20.0, -25.0])
def test_lying_box_offers_its_half_turn_twin(yaw_deg):
    butter = Box((0.55, 0.0, Z0 + 0.016), (0.115, 0.065, 0.032), yaw_deg=yaw_deg)
    args, kw = _scene([(1, butter)], butter.center)
    groups = tuple(plan_grasp_options(*args, **kw))
    first = plan_grasp(*args, **kw)
    g, twin = groups[0]
    assert np.allclose(g.tcp2base, first.tcp2base) and g.strategy == first.strategy
    assert np.allclose(twin.tcp2base[:3, :3], g.tcp2base[:3, :3] @ HALF_TURN)
    assert np.allclose(twin.tcp2base[:3, 3], g.tcp2base[:3, 3], atol=1e-9)
    assert twin.object_width_m == pytest.approx(g.object_width_m)
    assert np.allclose(twin.closing, -g.closing) and np.allclose(twin.approach, g.approach)
    assert any("symmetric equivalent" in n for n in twin.notes)


def test_further_groups_have_other_orientations():
    butter = Box((0.55, 0.0, Z0 + 0.016), (0.070, 0.060, 0.032))
    args, kw = _scene([(1, butter)], butter.center)
    groups = tuple(plan_grasp_options(*args, **kw, max_groups=3))
    assert len(groups) >= 2
    closings = [abs(grp[0].closing) for grp in groups]
    assert not np.allclose(closings[0], closings[1], atol=0.05)
    assert len(tuple(plan_grasp_options(*args, **kw, max_groups=1))) == 1


def test_front_grasps_have_no_twin():
    can_box = Box((0.55, 0.0, Z0 + 0.06), (0.05, 0.06, 0.12))
    args, kw = _scene([(1, can_box)], can_box.center)
    groups = tuple(plan_grasp_options(*args, **kw))
    assert groups[0][0].strategy == "centroid" and len(groups[0]) == 1


def test_no_option_raises_like_plan_grasp():
    wide = Box((0.60, 0.0, Z0 + 0.05), (0.10, 0.10, 0.10))
    args, kw = _scene([(1, wide)], wide.center)
    with pytest.raises(NoGraspError, match="no feasible grasp"):
        plan_grasp_options(*args, **kw)


def test_front_grasp_keeps_open_fingers_clear_of_a_handle_above():
    """A bar sticking out sideways just above the grasp (a handle, a lip): the fully
    opened fingers at the release would catch it, so the grasp moves down."""
    body = Box((0.55, 0.0, Z0 + 0.10), (0.05, 0.06, 0.20))
    bar = Box((0.55, 0.045, Z0 + 0.105), (0.014, 0.04, 0.01))  # 100-110 mm up, to the side
    plain, kw0 = _scene([(1, body)], body.center)
    g0 = plan_grasp(*plain, **kw0)
    with_bar, kw = _scene([(1, body), (1, bar)], body.center)
    g = plan_grasp(*with_bar, **kw)
    pad_top = g.tcp2base[2, 3] + GRIPPER.finger_width_mm / 2000.0
    assert g0.tcp2base[2, 3] + GRIPPER.finger_width_mm / 2000.0 > Z0 + 0.10  # unobstructed
    assert pad_top < Z0 + 0.100 - 0.010  # below the bar by more than the pad-only 7 mm


def test_later_groups_are_searched_only_when_asked_for():
    butter = Box((0.55, 0.0, Z0 + 0.016), (0.070, 0.060, 0.032))
    args, kw = _scene([(1, butter)], butter.center)
    options = plan_grasp_options(*args, **kw)
    assert options.planned == 1  # only the first group planned so far
    groups = tuple(options)
    assert groups[0] is options.first and len(groups) >= 2
    assert tuple(options) == groups  # iterating again gives the same groups


@pytest.mark.parametrize(
    ("s_mm", "steep"), [(0.0, False), (8.0, False), (23.3, True), (30.0, True)]
)
def test_taper_of_a_round_outline(s_mm, steep):
    """Pads on a chord of a 86.6 mm disc: near the diameter the sides are parallel, the
    73 mm chord (23.3 mm off-centre) a lying ring slipped out of slopes ~33 deg."""
    from types import SimpleNamespace

    from lightgrasp.perception.grasp_clearance import taper
    from lightgrasp.perception.grasp_setup import MAX_TAPER

    st = SimpleNamespace(fw=GRIPPER.finger_width_mm / 1000.0)
    r, s = 0.0433, s_mm / 1000.0
    S = np.linspace(s - st.fw / 2, s + st.fw / 2, 200)
    half = np.sqrt(np.clip(r**2 - S**2, 0.0, None))
    S2, W2 = np.concatenate([S, S]), np.concatenate([half, -half])
    assert (taper(st, S2, W2, s) > MAX_TAPER) == steep
    box = np.full_like(S, 0.03)
    assert taper(st, S2, np.concatenate([box, -box]), s) == pytest.approx(0.0)


def test_pads_stay_above_a_blister_card():
    """The pads span half their length either side of the TCP: a bubble on a card is
    pinched with the fingertips (the pads' lowest part) above the card."""
    reach = GRIPPER.finger_depth_mm / 2000.0
    card = Box((0.55, 0.0, Z0 + 0.00175), (0.12, 0.10, 0.0035))
    bubble = Box((0.55, 0.0, Z0 + 0.0035 + 0.0175), (0.040, 0.030, 0.035))
    args, kw = _scene([(1, card), (1, bubble)], bubble.center)
    g = plan_grasp(*args, **kw)
    assert g.approach[2] < -0.99
    assert g.tcp2base[2, 3] - reach >= Z0 + 0.0035 + 0.002  # pad bottoms above the card


@pytest.mark.parametrize("bubble_mm", [18.0, 22.0, 26.0])
def test_a_low_blister_bubble_is_pinched_with_the_tips_just_above_the_card(bubble_mm):
    """One pad model: only what lies above the fingertips is in the pads' way. The old
    double count (pads reaching another half pad past the tips) refused every bubble
    lower than ~26 mm, although the pads clear the card."""
    reach = GRIPPER.finger_depth_mm / 2000.0
    h = bubble_mm / 1000.0
    card = Box((0.55, 0.0, Z0 + 0.0015), (0.12, 0.10, 0.003))
    bubble = Box((0.55, 0.0, Z0 + 0.003 + h / 2), (0.045, 0.035, h))
    args, kw = _scene([(1, card), (1, bubble)], bubble.center)
    g = plan_grasp(*args, **kw)
    tip_z = g.tcp2base[2, 3] - reach
    assert g.approach[2] < -0.99
    assert tip_z >= Z0 + 0.003 + 0.002  # the tips above the card
    assert tip_z <= Z0 + 0.003 + h - 0.008  # and at least 8 mm down the bubble's sides


def test_one_pad_model_the_boxes_span_half_a_pad_either_side_of_the_tcp():
    """finger_boxes and the TCP share one pad model: the pads centred on the TCP."""
    from lightgrasp.perception import grasp_geometry as gg

    fd, m = GRIPPER.finger_depth_mm / 1000.0, 0.002
    assert gg.pad_span(fd) == pytest.approx((-fd / 2, fd / 2))
    boxes = gg.finger_boxes(
        0.05, 0.04, finger_width=0.022, finger_thickness=0.01, finger_depth=fd, clearance=m
    )
    for lo, hi in boxes:
        assert lo[2] == pytest.approx(-fd / 2 - m) and hi[2] == pytest.approx(fd / 2 + m)


def test_front_grasp_checks_the_fingertips_half_a_pad_past_the_tcp():
    """A card standing 4 mm behind a 30 mm deep product: the TCP goes to the product's
    middle (15 mm in), so the fingertips reach 34 mm in and would hit the card beside
    it. The old check ended the finger boxes at the TCP and sent this grasp."""
    half_pad = GRIPPER.finger_depth_mm / 2000.0
    body = Box((0.55, 0.0, Z0 + 0.075), (0.030, 0.040, 0.15))  # front face x = 0.535
    card = Box((0.569, 0.0, Z0 + 0.07), (0.006, 0.12, 0.14))  # 34 .. 40 mm behind it
    args, kw = _scene([(1, body), (2, card)], body.center)
    g = plan_grasp(*args, **kw)
    assert any(r.startswith("centroid (front") and "neighbouring" in r for r in g.rejected)
    if abs(g.approach[2]) < 0.5:  # a front grasp further along: its tips stay off the card
        tip = g.tcp2base[:3, 3] + half_pad * g.approach
        assert tip[0] < 0.566 - 0.002
