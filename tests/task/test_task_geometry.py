"""The task's geometry as pure functions: no simulator, no devices, seeded properties."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from lightgrasp.geometry import invert, transform_points
from lightgrasp.hardware.protocols import BasePose
from lightgrasp.kinematics import arm_from_config, flange2tcp, forward, tool2camera
from lightgrasp.task import geometry as geo
from lightgrasp.task.outcomes import ValueRangeError


@pytest.fixture(scope="module")
def robot(configs):
    return configs[0]


@pytest.fixture(scope="module")
def model(robot):
    return arm_from_config(robot.arm)


def test_base_goal_puts_the_point_where_asked(robot) -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        P_world = rng.uniform([-3, -3, 0.2], [3, 3, 1.5])
        yaw, dx, dy = rng.uniform(-np.pi, np.pi), rng.uniform(0.3, 0.9), rng.uniform(-0.2, 0.2)
        goal = geo.base_goal_for(P_world, yaw, dx, dy, robot)
        assert goal.yaw == pytest.approx(yaw)
        P_arm = transform_points(invert(geo.arm2world(goal, robot)), P_world)
        assert np.allclose(P_arm[:2], [dx, dy], atol=1e-12)


def test_near_view_puts_the_point_on_the_left_camera_axis(robot) -> None:
    rng = np.random.default_rng(4)
    for _ in range(20):
        P = rng.uniform([0.5, -0.2, 0.0], [0.8, 0.2, 0.5])
        d = rng.uniform(0.2, 0.6)
        tcp = geo.near_view_tcp(P, robot, d)
        cam2base = tcp @ invert(flange2tcp(robot)) @ tool2camera(robot, "left")
        P_cam = transform_points(invert(cam2base), P)
        assert np.allclose(P_cam, [0.0, 0.0, d], atol=1e-12)
        assert np.allclose(tcp[:3, 2], [1.0, 0.0, 0.0])  # tool level, towards the shelf


def test_ik_near_round_trips_and_stays_near(robot, model) -> None:
    rng = np.random.default_rng(5)
    q0 = np.radians([0, -100, -110, -60, 90, 180])
    for _ in range(30):
        q_true = q0 + rng.uniform(-0.3, 0.3, 6)
        tcp = forward(q_true, model) @ flange2tcp(robot)
        q = geo.ik_near(tcp, q_true + rng.uniform(-0.02, 0.02, 6), robot, model)
        assert np.allclose(forward(q, model) @ flange2tcp(robot), tcp, atol=1e-9)
        assert np.max(np.abs(q - q_true)) < 0.1


@pytest.mark.parametrize("q", [np.zeros(5), np.array([0, 0, np.inf, 0, 0, 0])])
def test_checked_joints_rejects_readings_that_are_not_six_finite_numbers(q) -> None:
    with pytest.raises(ValueRangeError, match="joint readings out of range"):
        geo.checked_joints(q)


def test_ik_near_rejects_bad_readings_far_poses_and_big_jumps(robot, model) -> None:
    q0 = np.radians([0, -100, -110, -60, 90, 180])
    tcp = forward(q0, model) @ flange2tcp(robot)
    with pytest.raises(ValueRangeError, match="joint readings out of range"):
        geo.ik_near(tcp, np.array([0, 0, 0, np.nan, 0, 0]), robot, model)
    far = tcp.copy()
    far[:3, 3] = [3.0, 0.0, 0.5]
    with pytest.raises(geo.UnreachableError, match="no possible solutions"):
        geo.ik_near(far, q0, robot, model)
    strict = dataclasses.replace(
        robot, arm=dataclasses.replace(robot.arm, max_joint_jump_deg=math.degrees(0.05))
    )
    assert np.allclose(geo.ik_near(tcp, q0 + 0.01, strict, model), q0, atol=1e-9)
    with pytest.raises(ValueRangeError, match="6 deg away from q_near .limit 3 deg"):
        geo.ik_near(tcp, q0 + 0.1, strict, model)


def test_aligned_near_view_is_solved_near_the_observe_joints(configs, model) -> None:
    from lightgrasp.task.site import site_from_world

    robot, task_cfg, world_cfg, _ = configs
    site = site_from_world(world_cfg)
    P_world = np.array([site.start.x + 1.4, site.start.y + 0.1, 0.9])
    view = geo.aligned_near_view(
        P_world, shelf_yaw=site.shelf_yaw, alignment=task_cfg.alignment, robot_cfg=robot,
        model=model, q_near=site.observe_q_array,
    )  # fmt: skip
    a = task_cfg.alignment
    P_arm = transform_points(invert(geo.arm2world(view.base, robot)), P_world)
    assert np.allclose(P_arm[:2], [a.designed_x_m, a.designed_y_m], atol=1e-12)
    assert view.P_expected[2] == pytest.approx(P_arm[2])
    tcp = forward(view.q, model) @ flange2tcp(robot)
    assert np.allclose(tcp, geo.near_view_tcp(view.P_expected, robot, a.near_view_distance_m))


def test_base_waypoints() -> None:
    start = BasePose(0.5, 0.0, 0.0)
    assert geo.backed_out(BasePose(1.2, 0.3, 0.0), start) == BasePose(0.5, 0.3, 0.0)
    behind = BasePose(0.2, 0.0, 0.0)
    assert geo.backed_out(behind, start) is behind  # already behind the start distance
    here = BasePose(1.0, 2.0, np.pi / 2)  # facing +y
    p0 = geo.reposition(here, 0, step_m=0.15, ahead_m=0.4)
    p1 = geo.reposition(here, 1, step_m=0.15, ahead_m=0.0)
    assert np.allclose([p0.x, p0.y], [1.0 - 0.15, 2.4]) and p0.yaw == here.yaw
    assert np.allclose([p1.x, p1.y], [1.0 + 0.15, 2.0])


def test_motion_poses(configs) -> None:
    robot, task_cfg = configs[0], configs[1]
    m = task_cfg.motion
    grasp = np.eye(4)
    grasp[:3, 3] = [0.6, 0.0, 0.2]
    approach = np.array([1.0, 0.0, 0.0])
    lift = geo.lift_pose(grasp, m)
    assert lift[2, 3] == pytest.approx(0.2 + m.lift_height_m)
    front = geo.retreat_pose(lift, approach, False, m)
    top = geo.retreat_pose(lift, np.array([0, 0, -1.0]), True, m)
    assert front[0, 3] == pytest.approx(0.6 - m.pregrasp_distance_m) and front[2, 3] == lift[2, 3]
    assert top[2, 3] == pytest.approx(lift[2, 3] + m.pregrasp_distance_m)
    carry = geo.carry_pose(front, grasp_height_m=0.1, table_in_arm_z=-0.2, robot_cfg=robot, m=m)
    env = robot.envelope
    assert carry[0, 3] == pytest.approx(max(env.x[0] + m.carry_envelope_margin_m, 0.5 - 0.05))
    assert carry[2, 3] >= -0.2 + 0.1 + m.carry_clearance_m - 1e-12
    assert carry[2, 3] <= env.z[1]
    back = geo.back_off_pose(grasp, approach, False, m)
    assert back[2, 3] == pytest.approx(0.2 + m.return_rise_m)
    assert m.return_rise_m == 0.0  # straight back: a rise would lift a lip over a finger
    clear = geo.clear_pose(back, 0.0, robot, m)
    assert clear[2, 3] == pytest.approx(min(max(back[2, 3], m.return_clearance_m), env.z[1]))
    assert geo.clear_pose(back, -0.5, robot, m)[2, 3] == back[2, 3]  # already clear
    up, away = geo.recover_poses(grasp, robot, m)
    assert up[2, 3] == pytest.approx(0.2 + m.recover_lift_m)
    assert np.allclose(away[:3, 3], up[:3, 3])  # tool z vertical here: no horizontal back-off
    assert geo.above_pose(grasp, m)[2, 3] == pytest.approx(
        0.2 + m.place_above_fraction * m.pregrasp_distance_m
    )


@pytest.mark.parametrize(
    ("value", "expected"), [(0.5, 0.5), (4.0, 4.0 - 2 * np.pi), (-4.0, -4.0 + 2 * np.pi)]
)
def test_wrap_into_limits(value, expected) -> None:
    assert geo.wrap_into_limits(value, (-np.pi, np.pi)) == pytest.approx(expected)
    assert geo.wrap_into_limits(10.0, (-1.0, 1.0)) == 10.0  # no full turn helps: unchanged
