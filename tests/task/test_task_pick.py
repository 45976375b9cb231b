"""The pick-and-place state machine driving the simulator (verdicts from physics)."""

import numpy as np
import pytest

from lightgrasp.task import Outcome, State
from lightgrasp.task.poses import upright_tool_rotation, wrist_turn_to


def test_one_item_is_delivered_through_every_state(make_rig) -> None:
    rig = make_rig(items=("soup_can", "water_bottle"))
    res = rig.task.run_item("soup_can")
    assert res.outcome is Outcome.DELIVERED, res.reason
    assert rig.world.delivered("soup_can")  # the simulator agrees
    assert rig.world.item_on_shelf("water_bottle")  # the neighbour was not disturbed
    expected = [
        s.value
        for s in (
            State.DETECT_FAR,
            State.ALIGN_BASE,
            State.DETECT_NEAR,
            State.PLAN_GRASP,
            State.APPROACH,
            State.GRASP,
            State.LIFT,
            State.CARRY,
            State.PLACE,
            State.RETURN,
            State.DONE,
        )
    ]
    assert res.states == expected
    assert res.exec_time_s is not None and 0 < res.exec_time_s < 1.0
    assert res.grasp is not None and res.grasp.posture == "upright"
    gates = rig.log.of_kind("gate")
    assert gates and all(g["verdict"] == "accepted" for g in gates)
    # grip force from the catalogue mass (337 g x 80 N/kg), the paper's 20 N at least
    (close,) = [g for g in rig.log.of_kind("gripper") if g["command"] == "close"]
    assert close["force_n"] == pytest.approx(max(20.0, 80.0 * 0.337))
    # released fully open; the arm rose above the placed items before swinging back
    assert rig.world.gripper.width_mm() > 84.0
    table_in_arm = rig.task.site.table_top_z - rig.task.arm2world()[2, 3]
    last_linear = [g for g in gates if g["command"] == "move_l"][-1]
    assert last_linear["tcp"][2] == pytest.approx(table_in_arm + 0.30, abs=1e-6)
    assert gates[-1]["command"] == "move_j"


def test_grip_force_grows_with_the_item_mass(make_rig) -> None:
    rig = make_rig(items=("cereal",))
    task = rig.task
    assert task.grip_force("cereal") == 20.0  # 32 g: the paper's 20 N
    assert task.grip_force("cleaner_spray") == pytest.approx(80.0 * 0.550)
    assert task.grip_force("not_in_the_catalogue") == 20.0
    task.item_masses_kg["anvil"] = 50.0
    assert task.grip_force("anvil") == task.robot.gripper.force_n[1]  # the device's limit


def test_left_camera_down_switches_to_the_right_sensor(make_rig) -> None:
    rig = make_rig(items=("sparkling_can",))
    rig.world.camera.set_available("left", False)
    res = rig.task.run_item("sparkling_can")
    assert res.camera_side == "right"
    assert res.outcome is Outcome.DELIVERED, res.reason
    assert rig.world.delivered("sparkling_can")
    assert any(e.get("what") == "camera" for e in rig.log.of_kind("fallback"))


def test_no_camera_halts_before_any_motion(make_rig) -> None:
    rig = make_rig(items=("cereal", "soup_can"))
    for side in ("left", "right"):
        rig.world.camera.set_available(side, False)
    q0 = rig.world.arm.joint_positions().copy()
    res = rig.task.run_item("cereal")
    assert res.outcome is Outcome.CAMERA_FAULT
    assert not rig.gated.commands  # not a single arm command was issued
    assert np.allclose(rig.world.arm.joint_positions(), q0, atol=1e-3)
    # halted: the next item is refused without moving
    again = rig.task.run_item("soup_can")
    assert again.outcome is Outcome.CAMERA_FAULT and not rig.gated.commands


def test_absent_item_is_reported_after_repositioning(make_rig) -> None:
    rig = make_rig(items=("soup_can",))
    res = rig.task.run_item("water_bottle")  # not on this shelf
    assert res.outcome is Outcome.ITEM_ABSENT
    assert "not found after 2 views" in res.reason
    assert len(rig.log.of_kind("fallback")) == 2
    # the far-view retry moved sideways and closer to the shelf (the base faces +x)
    goals = [e["goal"] for e in rig.log.of_kind("base") if e.get("command") == "move_to"]
    approach = rig.task.cfg.retries.far_retry_approach_m
    assert approach > 0 and len(goals) >= 1
    first = np.asarray(goals[0][:2])
    assert np.allclose(first - [0.5, 0.0], [approach, 0.15], atol=0.02), goals


def test_upright_tool_rotation_is_the_design_frame() -> None:
    R = upright_tool_rotation(np.array([1.0, 0.0, 0.0]))
    assert np.allclose(R[:, 2], [1, 0, 0]) and np.allclose(R[:, 1], [0, 0, 1])
    assert np.allclose(R[:, 0], [0, 1, 0]) and np.isclose(np.linalg.det(R), 1.0)


@pytest.mark.parametrize("angle_deg", [0.0, 30.0, 90.0, -90.0, -135.0, 180.0])
def test_wrist_turn_points_tool_y_along_a_direction(angle_deg) -> None:
    from lightgrasp.geometry import rot_z

    # top-down tool, closing along base x, camera (tool y) pointing to -y
    R = np.column_stack([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]])
    a = np.radians(angle_deg)
    turn = wrist_turn_to(R, np.array([np.cos(a), np.sin(a), 0.0]))
    assert -np.pi < turn <= np.pi
    assert np.allclose((rot_z(turn) @ R)[:2, 1], [np.cos(a), np.sin(a)], atol=1e-9)


def test_joint6_turns_a_top_down_tool_the_other_way(configs) -> None:
    """The place step's sign: +d on joint 6 of a top-down tool turns it by -d about
    the vertical (joint 6 is the flange z, pointing down)."""
    from lightgrasp.geometry import rot_z
    from lightgrasp.kinematics import arm_from_config, forward

    model = arm_from_config(configs[0].arm)
    q = np.array([0.275, -3.086, -4.837, 3.21, np.pi / 2, 5.279])  # a place pose
    R = forward(q, model)[:3, :3]
    assert R[2, 2] < -0.99
    q2 = q.copy()
    q2[5] -= 0.7
    assert np.allclose(forward(q2, model)[:3, :3], rot_z(0.7)[:3, :3] @ R, atol=2e-3)
