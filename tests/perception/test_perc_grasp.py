"""plan_grasp on ray-cast shelf scenes: frames, TCP placement, the width-aware search,
clearance boxes against neighbours, and NoGraspError / bad-input cases."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.config import load_robot_config
from lightgrasp.errors import DepthError, InputError, NoGraspError
from lightgrasp.geometry import matrix_to_pose, pose_to_matrix
from lightgrasp.perception import plan_grasp
from lightgrasp.perception.synthetic import SHELF_TOP_Z, Box, Cylinder, shelf_scene

GRIPPER = load_robot_config().gripper
MAX_W = (GRIPPER.stroke_mm[1] - 2 * GRIPPER.clearance_mm) / 1000.0  # 0.075 with 5 mm clearance
Z0 = SHELF_TOP_Z
CAN = Cylinder((0.55, 0.0, Z0 + 0.061), 0.033, 0.122)  # soup can, 66 x 122 mm


def _plan(objects, target, *, view=None, **kw):
    scene = shelf_scene(objects, target=target, **(view or {}))
    mask = scene.labels == 1
    others = scene.labels >= 2
    kw.setdefault("obstacles", others if others.any() else None)
    return plan_grasp(
        mask, scene.depth, scene.intrinsics, scene.cam2base, gripper=GRIPPER, **kw
    ), scene


def _check_frame(g):
    R = g.tcp2base[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-9) and np.linalg.det(R) > 0
    assert np.allclose(R[:, 2], g.approach) and np.allclose(R[:, 0], g.closing)
    assert np.allclose(g.command, matrix_to_pose(g.tcp2base))
    assert np.allclose(pose_to_matrix(g.command), g.tcp2base, atol=1e-9)
    assert np.allclose(g.pregrasp_tcp2base[:3, 3], g.tcp2base[:3, 3] - 0.10 * g.approach)
    assert np.allclose(g.pregrasp_tcp2base[:3, :3], R)
    clear = 2 * GRIPPER.clearance_mm / 1000.0
    assert g.opening_width_m == pytest.approx(min(g.object_width_m + clear, 0.085))
    assert g.object_width_m <= MAX_W + 1e-12
    assert g.finger_boxes_base.shape == (2, 8, 3)
    assert g.finger_boxes_px is not None and g.finger_boxes_px.shape == (2, 8, 2)
    for v in (g.command, g.P_grasp_base, g.finger_boxes_base, g.grasp_pixel):
        assert np.all(np.isfinite(v))


def test_upright_can_front_grasp_at_the_centroid():
    g, scene = _plan([(1, CAN)], CAN.center)
    _check_frame(g)
    assert g.posture == "upright" and g.strategy == "centroid"
    assert g.posture_result is not None and g.posture_result.method == "depth"
    assert np.allclose(g.approach, [1.0, 0.0, 0.0])
    assert abs(g.closing[1]) > 0.99  # fingers close horizontally, along base y
    assert g.tcp2base[2, 1] > 0.99  # tool y up
    assert g.object_width_m == pytest.approx(0.066, abs=0.006)
    # TCP at the can's centre: front surface + half the thickness from the top face.
    assert np.allclose(g.tcp2base[:3, 3], [0.55, 0.0, Z0 + 0.061], atol=0.008)
    assert g.P_grasp_base[0] == pytest.approx(0.517, abs=0.003)
    assert g.roll_3d_deg is not None and abs(g.roll_3d_deg) < 2.0 and g.roll_source == "3d"
    u, v = g.grasp_pixel
    assert scene.labels[int(round(v)), int(round(u))] == 1


def test_custom_upright_approach_direction():
    g, _ = _plan([(1, CAN)], CAN.center, approach_upright=(1.0, 0.2, 0.0))
    assert np.allclose(g.approach, np.array([1.0, 0.2, 0.0]) / np.hypot(1.0, 0.2))


@pytest.mark.parametrize("yaw_deg", [0.0, 25.0, 60.0, 90.0, 120.0, 160.0])
def test_lying_can_top_grasp_across_its_axis(yaw_deg):
    a = np.radians(yaw_deg)
    axis = (np.sin(a), np.cos(a), 0.0)  # yaw 0: lying along base y, across the view
    can = Cylinder((0.55, 0.0, Z0 + 0.033), 0.033, 0.122, axis=axis)
    g, _ = _plan([(1, can)], can.center)
    _check_frame(g)
    assert g.posture == "lying" and g.strategy == "centroid"
    assert np.allclose(g.approach, [0.0, 0.0, -1.0])
    assert abs(g.closing @ np.array(axis)) < 0.05  # across the can's axis
    y_tool = g.tcp2base[:3, 1]
    assert y_tool[0] < 1e-9  # the camera side (tool y) points away from the shelf
    # fingertips at top - min(finger depth - 6 mm, half the height + 6 mm): at the equator
    assert g.tcp2base[2, 3] == pytest.approx(Z0 + 0.066 - (0.038 - 0.006), abs=0.003)
    assert np.hypot(g.tcp2base[0, 3] - 0.55, g.tcp2base[1, 3]) < 0.008
    assert 0.05 < g.object_width_m <= MAX_W
    # 3-D roll matches the true axis; the 2-D one suffers perspective (paper fig. 7).
    expected = ((np.degrees(np.arctan2(-axis[0], -axis[1])) + 90.0) % 180.0) - 90.0
    assert g.roll_3d_deg is not None
    assert abs(((g.roll_3d_deg - expected) + 90.0) % 180.0 - 90.0) < 2.0
    assert g.roll_deg == pytest.approx(g.roll_3d_deg, abs=1e-6)


def test_2d_roll_of_a_diagonal_item_is_distorted_3d_is_not():
    bar = Box((0.55, 0.0, Z0 + 0.02), (0.19, 0.05, 0.04), yaw_deg=30.0)  # toothpaste box
    g, _ = _plan([(1, bar)], bar.center)
    assert g.posture == "lying"
    assert abs(g.roll_3d_deg - 60.0) < 1.5
    assert abs(g.roll_2d_deg - g.roll_3d_deg) > 5.0
    assert abs(g.closing @ np.array([np.cos(np.radians(30)), np.sin(np.radians(30)), 0])) < 0.03


def test_wide_body_narrow_neck_shifts_along_the_axis():
    """Centroid too wide (96 mm): the search moves up the primary axis to the neck."""
    body = Box((0.55, 0.0, Z0 + 0.06), (0.10, 0.10, 0.12))
    neck = Cylinder((0.55, 0.0, Z0 + 0.16), 0.02, 0.08)
    g, scene = _plan([(1, body), (1, neck)], (0.55, 0.0, Z0 + 0.09))
    _check_frame(g)
    assert g.posture == "upright" and g.strategy == "shifted_along_axis"
    assert g.object_width_m <= MAX_W and g.object_width_m == pytest.approx(0.04, abs=0.006)
    z = g.tcp2base[2, 3]
    assert Z0 + 0.12 + 0.011 <= z + 1e-6 and z <= Z0 + 0.20 - 0.011 + 1e-6  # pads on the neck
    assert any("wide" in r for r in g.rejected)
    # The shifted point is the nearest fitting one: just above the body.
    assert z < Z0 + 0.12 + 0.025


def test_upright_box_too_wide_from_the_front_is_grasped_from_above_across_58mm():
    box = Box((0.55, 0.0, Z0 + 0.075), (0.058, 0.10, 0.15))
    g, _ = _plan([(1, box)], box.center)
    _check_frame(g)
    assert g.posture == "upright" and g.strategy == "rotated_90"
    assert np.allclose(g.approach, [0, 0, -1]) and abs(g.closing[0]) > 0.99
    assert g.object_width_m == pytest.approx(0.058, abs=0.006)
    assert g.tcp2base[2, 3] == pytest.approx(Z0 + 0.15 - (0.038 - 0.006), abs=0.003)


def test_top_face_not_in_view_means_no_top_grasp():
    box = Box((0.55, 0.0, Z0 + 0.075), (0.058, 0.10, 0.15))
    with pytest.raises(NoGraspError, match="wide") as exc:
        _plan([(1, box)], box.center, view={"height_offset": -0.10})
    assert "rotated_90" not in exc.value.reason


def test_roll_of_tape_lying_is_grasped_on_its_rim():
    tape = Cylinder((0.55, 0.0, Z0 + 0.025), 0.05, 0.05, inner_radius=0.038)
    g, _ = _plan([(1, tape)], tape.center)
    _check_frame(g)
    assert g.posture == "lying" and g.strategy == "top"
    assert g.object_width_m == pytest.approx(0.012, abs=0.004)  # the wall
    r = np.hypot(g.tcp2base[0, 3] - 0.55, g.tcp2base[1, 3])
    assert 0.038 <= r <= 0.05


def test_neighbour_blocks_the_front_grasp_then_top_grasp():
    neighbour = Cylinder((0.55, 0.06, Z0 + 0.061), 0.02, 0.122)  # 7 mm gap
    g, _ = _plan([(1, CAN), (2, neighbour)], CAN.center)
    assert g.strategy == "rotated_90"
    assert any("neighbouring" in r for r in g.rejected)
    boxes = g.finger_boxes_base
    assert np.all(np.abs(boxes[:, :, 1]) < 0.04)  # the finger boxes avoid y >= 0.04
    g_free, _ = _plan([(1, CAN), (2, neighbour)], CAN.center, obstacles=None)
    assert g_free.strategy == "centroid"


def test_far_neighbours_do_not_block():
    far = [(2, Cylinder((0.55, y, Z0 + 0.061), 0.033, 0.122)) for y in (-0.15, 0.15)]
    g, _ = _plan([(1, CAN), *far], CAN.center)
    assert g.strategy == "centroid"


def test_obstacle_without_depth_is_checked_in_the_image():
    neighbour = Cylinder((0.55, 0.06, Z0 + 0.061), 0.02, 0.122)
    scene = shelf_scene([(1, CAN), (2, neighbour)], target=CAN.center)
    depth = scene.depth.copy()
    depth[scene.labels == 2] = np.nan
    mask, ob = scene.labels == 1, scene.labels == 2
    g = plan_grasp(mask, depth, scene.intrinsics, scene.cam2base, gripper=GRIPPER, obstacles=ob)
    assert g.strategy != "centroid"
    assert any("neighbouring" in r for r in g.rejected)


def test_no_grasp_when_everything_is_too_wide():
    box = Box((0.55, 0.0, Z0 + 0.02), (0.10, 0.12, 0.04))
    with pytest.raises(NoGraspError) as exc:
        _plan([(1, box)], box.center)
    reason = exc.value.reason
    assert "lying" in reason and "wide" in reason and "rotated_90" in reason


def test_no_grasp_when_neighbours_block_everything():
    others = [
        (2, Cylinder((0.55, 0.06, Z0 + 0.061), 0.02, 0.122)),
        (3, Cylinder((0.55, -0.06, Z0 + 0.061), 0.02, 0.122)),
        (4, Box((0.62, 0.0, Z0 + 0.10), (0.04, 0.10, 0.20))),
    ]
    with pytest.raises(NoGraspError, match="neighbouring"):
        _plan([(1, CAN), *others], CAN.center)


def test_given_posture_overrides_the_classifier():
    g, _ = _plan([(1, CAN)], CAN.center, posture="lying")
    assert g.posture == "lying" and g.posture_result is None
    assert np.allclose(g.approach, [0, 0, -1])


def test_paper_posture_method():
    g, _ = _plan([(1, CAN)], CAN.center, posture_method="paper")
    assert g.posture_result is not None and g.posture_result.method == "paper"
    assert g.posture == "upright"


@pytest.fixture(scope="module")
def can_scene():
    return shelf_scene([(1, CAN)], target=CAN.center)


def test_missing_depth_raises_depth_error(can_scene):
    s = can_scene
    with pytest.raises(DepthError, match="valid depth"):
        plan_grasp(
            s.labels == 1, np.full_like(s.depth, np.nan), s.intrinsics, s.cam2base, gripper=GRIPPER
        )
    with pytest.raises(DepthError):  # everything closer than min_depth
        plan_grasp(
            s.labels == 1,
            s.depth,
            s.intrinsics,
            s.cam2base,
            gripper=GRIPPER,
            min_depth=5.0,
            max_depth=20.0,
        )


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"approach_upright": (0.0, 0.0, 1.0)}, "horizontal"),
        ({"approach_upright": (0.0, 0.0, 0.0)}, "approach_upright"),
        ({"approach_upright": (1.0, 0.0)}, "approach_upright"),
        ({"posture": "sideways"}, "posture"),
        ({"pregrasp_distance": -0.1}, "pregrasp_distance"),
        ({"search_step": 0.0}, "search_step"),
        ({"min_depth": 2.0, "max_depth": 1.0}, "min_depth"),
        ({"obstacles": np.zeros((10, 10), bool)}, "obstacles shape"),
        ({"obstacles": np.full((376, 672), 0.5)}, "obstacles"),
    ],
)
def test_bad_arguments(can_scene, kwargs, match):
    s = can_scene
    with pytest.raises(InputError, match=match):
        plan_grasp(s.labels == 1, s.depth, s.intrinsics, s.cam2base, gripper=GRIPPER, **kwargs)


def test_bad_shapes(can_scene):
    s = can_scene
    mask = s.labels == 1
    with pytest.raises(InputError, match="depth shape"):
        plan_grasp(mask, s.depth[:, :-2], s.intrinsics, s.cam2base, gripper=GRIPPER)
    with pytest.raises(InputError, match="depth must be a 2-D"):
        plan_grasp(mask, s.depth[..., None], s.intrinsics, s.cam2base, gripper=GRIPPER)
    bad = s.cam2base.copy()
    bad[0, 0] = 3.0
    with pytest.raises(InputError, match="cam2base"):
        plan_grasp(mask, s.depth, s.intrinsics, bad, gripper=GRIPPER)


def _camera_box():
    from lightgrasp.task.poses import wrist_camera_box

    return wrist_camera_box(load_robot_config())


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_wrist_camera_goes_to_the_free_side_of_a_lying_item(side):
    """A soap bar lying across the view (long axis along base y), a tall neighbour on one
    side: the top grasp keeps the wrist camera (13 cm beside the TCP) over the free side."""
    soap = Box((0.55, 0.0, Z0 + 0.015), (0.06, 0.09, 0.03))
    tall = Box((0.55, side * 0.14, Z0 + 0.095), (0.04, 0.04, 0.19))
    g, _ = _plan([(1, soap), (2, tall)], soap.center, camera_box=_camera_box())
    _check_frame(g)
    assert g.approach[2] < -0.9  # from above
    camera_y = g.tcp2base[:3, 1][1]  # tool y: the camera's side
    assert camera_y * side < -0.9, g.rejected
    assert any("wrist camera" in r for r in g.rejected) or camera_y * side < 0


def test_wrist_camera_blocked_on_both_sides_means_no_grasp():
    soap = Box((0.55, 0.0, Z0 + 0.015), (0.06, 0.09, 0.03))
    walls = [(2, Box((0.55, s * 0.14, Z0 + 0.095), (0.04, 0.04, 0.19))) for s in (1, -1)]
    with pytest.raises(NoGraspError, match="hit a neighbouring object"):
        _plan([(1, soap), *walls], soap.center, camera_box=_camera_box())


def test_precomputed_points_give_the_same_grasp():
    from lightgrasp.perception import estimate_pose, object_points

    scene = shelf_scene([(1, CAN)], target=CAN.center)
    mask = scene.labels == 1
    pose = estimate_pose(mask)
    pts = object_points(pose, scene.depth, scene.intrinsics, scene.cam2base)
    args = (mask, scene.depth, scene.intrinsics, scene.cam2base)
    a = plan_grasp(*args, gripper=GRIPPER)
    b = plan_grasp(*args, gripper=GRIPPER, pose2d=pose, points=pts)
    assert np.allclose(a.tcp2base, b.tcp2base) and a.strategy == b.strategy
    with pytest.raises(InputError, match="pose2d"):
        plan_grasp(*args, gripper=GRIPPER, points=pts)
