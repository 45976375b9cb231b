"""SimWorld: model frames equal the kinematics, protocols, camera frames, ground truth."""

import time

import numpy as np
import pytest

from lightgrasp.config import load_robot_config
from lightgrasp.config.items import load_item_catalogue
from lightgrasp.config.world import load_world_config
from lightgrasp.geometry import invert, project, transform_points
from lightgrasp.hardware.protocols import (
    Arm,
    BasePose,
    Camera,
    CameraUnavailableError,
    Gripper,
    MobileBase,
)
from lightgrasp.kinematics import arm_base2world, camera2world, forward
from lightgrasp.sim import DepthNoise, SimWorld, make_scene
from lightgrasp.sim.world import UPRIGHT_COS

ROBOT = load_robot_config()
WORLD = load_world_config()
CAT = load_item_catalogue()


@pytest.fixture(scope="module")
def world():
    w = SimWorld(ROBOT, WORLD, CAT, make_scene(1, 0, CAT, WORLD))
    yield w
    w.close()


def _set_state(w: SimWorld, q: np.ndarray, bp: BasePose) -> None:
    w.data.qpos[w.arm_qadr] = q
    w.data.qpos[w.base_qadr] = (bp.x, bp.y, bp.yaw)
    w.refresh()


def test_devices_implement_the_protocols(world: SimWorld) -> None:
    assert isinstance(world.arm, Arm)
    assert isinstance(world.gripper, Gripper)
    assert isinstance(world.base, MobileBase)
    assert isinstance(world.camera, Camera)


def test_camera_and_flange_poses_equal_the_kinematics() -> None:
    w = SimWorld(ROBOT, WORLD, CAT, make_scene(1, 0, CAT, WORLD), settle_s=0.0)
    rng = np.random.default_rng(42)
    m, d = w.model, w.data
    for _ in range(50):
        q = rng.uniform(-2 * np.pi, 2 * np.pi, 6)
        bp = BasePose(*rng.uniform(-4, 4, 2), float(rng.uniform(-np.pi, np.pi)))
        _set_state(w, q, bp)
        for side in ("left", "right"):
            cam2world = camera2world(q, bp, ROBOT, side)
            cid = m.camera(f"cam_{side}").id
            R_cv = d.cam_xmat[cid].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
            assert np.abs(d.cam_xpos[cid] - cam2world[:3, 3]).max() < 1e-6
            assert np.abs(R_cv - cam2world[:3, :3]).max() < 1e-6
        flange2world = arm_base2world(bp, ROBOT) @ forward(q)
        b = m.body("flange").id
        assert np.abs(d.xpos[b] - flange2world[:3, 3]).max() < 1e-9
        assert np.abs(d.xmat[b].reshape(3, 3) - flange2world[:3, :3]).max() < 1e-9
        tcp = m.site("tcp").id
        expected = transform_points(flange2world, np.array(ROBOT.frames.flange2tcp_xyz))
        assert np.abs(d.site_xpos[tcp] - expected).max() < 1e-9
        assert np.allclose(w.arm.joint_positions(), q)
        assert np.allclose(w.arm.flange_pose(), forward(q))
    w.close()


def test_start_state(world: SimWorld) -> None:
    start = WORLD.robot.start
    p = world.base.pose()
    assert (p.x, p.y, p.yaw) == pytest.approx((start.x, start.y, start.yaw), abs=1e-3)
    assert np.allclose(world.arm.joint_positions(), WORLD.robot.observe_q, atol=5e-3)
    assert world.gripper.width_mm() == pytest.approx(85.0, abs=0.5)
    for name in world.item_names():
        assert world.item_on_shelf(name) and not world.dropped(name)
        assert not world.delivered(name) and not world.in_gripper(name)


def test_capture_rgb_depth_segmentation_align(world: SimWorld) -> None:
    frame = world.camera.capture("left")
    h, w = ROBOT.camera.height, ROBOT.camera.width
    assert frame.rgb.shape == (h, w, 3) and frame.rgb.dtype == np.uint8
    assert frame.depth.shape == (h, w) and frame.depth.dtype == np.float32
    assert frame.intrinsics.fy == pytest.approx((h / 2) / np.tan(np.radians(35.0)))
    assert np.allclose(frame.cam2flange, invert(invert(frame.cam2flange)))
    assert frame.timestamp_s == pytest.approx(world.sim_time)
    gt = frame.ground_truth
    assert gt is not None and gt.instance_ids.dtype == np.int32
    assert set(gt.names.values()) == set(world.item_names())
    # what sees nothing (the far clip) is NaN, everything else is in the sensor's range
    valid = ~np.isnan(frame.depth)
    assert (~valid).any() and valid.any()
    assert (frame.depth[valid] >= 0.3).all() and (frame.depth[valid] <= 20.0).all()
    assert (gt.instance_ids[~valid] == 0).all()
    # every item is visible from the start pose and lies where the kinematics project it
    q, bp = world.arm.joint_positions(), world.base.pose()
    world2cam = invert(camera2world(q, bp, ROBOT, "left"))
    for k, name in gt.names.items():
        mask = gt.instance_ids == k
        assert mask.sum() > 40, name
        lo, hi = world.item_bounds(name)
        centre_cam = transform_points(world2cam, 0.5 * (lo + hi))
        u, v = project(centre_cam, frame.intrinsics)
        vs, us = np.nonzero(mask)
        assert abs(us.mean() - u) < 6 and abs(vs.mean() - v) < 10, name
        d = frame.depth[mask]
        assert np.isfinite(d).all()
        assert abs(np.median(d) - centre_cam[2]) < 0.05, name


@pytest.mark.parametrize("level, seed", [(2, 5), (3, 9)])
def test_whole_row_is_in_the_left_view_from_the_start_pose(level: int, seed: int) -> None:
    with SimWorld(ROBOT, WORLD, CAT, make_scene(level, seed, CAT, WORLD)) as w:
        gt = w.camera.capture("left").ground_truth
        assert gt is not None
        counts = {name: int((gt.instance_ids == k).sum()) for k, name in gt.names.items()}
        assert min(counts.values()) > 100, counts


def test_capture_speed_and_right_camera(world: SimWorld) -> None:
    world.camera.capture("right")
    t0 = time.perf_counter()
    n = 3
    for _ in range(n):
        frame = world.camera.capture("right")
    per = (time.perf_counter() - t0) / n
    print(f"\ncapture (RGB + depth + segmentation, 672x376): {per * 1000:.0f} ms")
    assert frame.side == "right"
    world.camera.set_available("right", False)
    assert not world.camera.available("right") and world.camera.available("left")
    with pytest.raises(CameraUnavailableError):
        world.camera.capture("right")
    world.camera.set_available("right", True)
    world.camera.capture("right")


def test_depth_noise_is_seeded_and_drops_pixels() -> None:
    depth = np.full((40, 50), 1.5, np.float32)
    depth[:, 25:] = 3.0
    noise = DepthNoise(sigma_1m=0.002, dropout=0.05, seed=3)
    a, b = noise.apply(depth, 1), noise.apply(depth, 1)
    assert np.array_equal(a, b, equal_nan=True)
    assert not np.array_equal(a, noise.apply(depth, 2), equal_nan=True)
    assert 0.02 < np.isnan(a).mean() < 0.2
    good = np.isfinite(a[:, :20])
    assert abs(np.std(a[:, :20][good]) - 0.002 * 1.5**2) < 0.002


def test_item_queries(world: SimWorld) -> None:
    name = world.item_names()[0]
    pos, quat = world.item_pose(name)
    assert pos.shape == (3,) and quat.shape == (4,)
    assert world.item_pose_class(name) == "upright" and UPRIGHT_COS > 0.9
    with pytest.raises(ValueError, match="no item 'banana'"):
        world.item_pose("banana")
    img = world.render_overview(320, 180)
    assert img.shape == (180, 320, 3) and img.std() > 10
