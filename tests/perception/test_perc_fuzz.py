"""Fuzz mask -> pose -> posture -> grasp: no crash, no NaN; only typed errors."""

from __future__ import annotations

import cv2
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lightgrasp.config import load_robot_config
from lightgrasp.errors import DepthError, NoGraspError, PerceptionError
from lightgrasp.geometry import CameraIntrinsics
from lightgrasp.perception import classify_posture, draw_pose, estimate_pose, plan_grasp
from lightgrasp.perception.synthetic import shelf_camera

GRIPPER = load_robot_config().gripper
H, W = 120, 200  # small frames keep the fuzz fast; the math does not depend on the size
K = CameraIntrinsics(fx=110.0, fy=110.0, cx=W / 2, cy=H / 2, width=W, height=H)

shape_st = st.tuples(
    st.sampled_from(["rect", "ellipse", "line"]),
    st.floats(-20, W + 20),
    st.floats(-20, H + 20),  # centre (may leave the image)
    st.floats(0.5, 120),
    st.floats(0.5, 60),  # size
    st.floats(-180, 180),  # angle
)


def _mask(shapes) -> np.ndarray:
    m = np.zeros((H, W), np.uint8)
    for kind, cx, cy, a, b, ang in shapes:
        if kind == "rect":
            box = cv2.boxPoints(((cx, cy), (a, b), ang))
            cv2.fillPoly(m, [np.round(box).astype(np.int32)], 1)
        elif kind == "ellipse":
            cv2.ellipse(m, (int(cx), int(cy)), (int(a / 2), int(b / 2)), ang, 0, 360, 1, -1)
        else:
            d = np.array([np.cos(np.radians(ang)), np.sin(np.radians(ang))]) * a / 2
            p0, p1 = np.array([cx, cy]) - d, np.array([cx, cy]) + d
            cv2.line(m, (int(p0[0]), int(p0[1])), (int(p1[0]), int(p1[1])), 1, 1 + int(b) % 5)
    return m


@settings(
    max_examples=120, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(
    shapes=st.lists(shape_st, min_size=0, max_size=3),
    base=st.floats(0.15, 1.5),
    slope=st.tuples(st.floats(-0.004, 0.004), st.floats(-0.004, 0.004)),
    bumps=st.floats(0.0, 0.08),
    nan_frac=st.sampled_from([0.0, 0.0, 0.1, 0.5, 0.95, 1.0]),
    pitch=st.floats(-10, 80),
    yaw=st.floats(-180, 180),
    cam_z=st.floats(-0.2, 0.8),
    obstacle=st.booleans(),
    seed=st.integers(0, 2**16),
)
def test_fuzz_mask_pose_grasp(
    shapes, base, slope, bumps, nan_frac, pitch, yaw, cam_z, obstacle, seed
):
    rng = np.random.default_rng(seed)
    mask = _mask(shapes)
    v, u = np.mgrid[0:H, 0:W]
    depth = base + slope[0] * (u - W / 2) + slope[1] * (v - H / 2)
    depth = depth - bumps * mask * rng.random((H, W)) ** 4
    depth[rng.random((H, W)) < nan_frac] = np.nan
    cam2base = shelf_camera((0.1, 0.0, cam_z), pitch_deg=pitch, yaw_deg=yaw)
    obstacles = None
    if obstacle:
        obstacles = np.roll(mask, 25, axis=1) & ~mask.astype(bool)
    try:
        pose = estimate_pose(mask)
    except PerceptionError:
        assert not mask.any()
        return
    for val in (*pose.centroid, pose.angle_deg, *pose.eigenvalues, *pose.enhanced_point):
        assert np.isfinite(val)
    assert -90.0 <= pose.angle_deg < 90.0
    assert np.all(np.isfinite(pose.min_area_rect.corners()))
    out = draw_pose(np.zeros((H, W, 3), np.uint8), pose)
    assert out.shape == (H, W, 3)
    for method in ("depth", "paper"):
        try:
            res = classify_posture(mask, depth, K, cam2base, method=method, pose2d=pose)
        except DepthError:
            continue
        assert res.posture in ("upright", "lying")
        assert np.isfinite(res.vertical_m) and np.isfinite(res.horizontal_m)
    try:
        g = plan_grasp(mask, depth, K, cam2base, gripper=GRIPPER, obstacles=obstacles, pose2d=pose)
    except (DepthError, NoGraspError) as exc:
        assert str(exc)
        return
    R = g.tcp2base[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-8)
    for arr in (
        g.tcp2base,
        g.pregrasp_tcp2base,
        g.command,
        g.pregrasp_command,
        g.approach,
        g.closing,
        g.P_grasp_base,
        g.finger_boxes_base,
        np.array(g.grasp_pixel),
    ):
        assert np.all(np.isfinite(arr))
    for val in (g.opening_width_m, g.object_width_m, g.roll_2d_deg, g.roll_deg):
        assert np.isfinite(val)
    max_w = (GRIPPER.stroke_mm[1] - 2 * GRIPPER.clearance_mm) / 1000.0
    assert 0.0 <= g.object_width_m <= max_w + 1e-9
    assert g.opening_width_m <= 0.085 + 1e-12
    assert g.strategy in ("centroid", "shifted_along_axis", "rotated_90", "top")
    draw_pose(np.zeros((H, W), np.uint8), pose, grasp=g, intrinsics=K, cam2base=cam2base)
