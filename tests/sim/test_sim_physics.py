"""Physics of the simulated robot: friction grasps (no welds), motion results,
ground-truth events, determinism."""

import time

import numpy as np
import pytest

from lightgrasp.config import load_robot_config
from lightgrasp.config.items import load_item_catalogue
from lightgrasp.config.world import load_world_config
from lightgrasp.geometry import invert, transform_points
from lightgrasp.hardware.protocols import BasePose
from lightgrasp.kinematics import arm_base2world, flange2base_for_tcp, forward, inverse
from lightgrasp.sim import SimWorld, make_scene

ROBOT = load_robot_config()
WORLD = load_world_config()
CAT = load_item_catalogue()
# Upright grasp: tool z along the base +x, tool y up, tool x = base +y.
R_UPRIGHT = np.column_stack([(0, 1, 0), (0, 0, 1), (1, 0, 0)]).astype(float)
SPEED = {"speed": 0.25, "acceleration": 0.5}


def _world(items: list[str], seed: int = 0) -> SimWorld:
    return SimWorld(ROBOT, WORLD, CAT, make_scene(1, seed, CAT, WORLD, items=items))


def _tcp(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _flange_for_tcp(w: SimWorld, p_world: np.ndarray) -> np.ndarray:
    world2base = invert(arm_base2world(w.base.pose(), ROBOT))
    return flange2base_for_tcp(_tcp(R_UPRIGHT, transform_points(world2base, p_world)), ROBOT)


def _pick(w: SimWorld, name: str, force_n: float) -> np.ndarray:
    """Drive in front of the item, grasp it at its centre from the front, lift 8 cm.

    Returns the grasp point (world)."""
    lo, hi = w.item_bounds(name)
    centre = 0.5 * (lo + hi)
    goal = BasePose(centre[0] - 0.735, centre[1], 0.0)
    # arm to the pre-grasp joints first (clear of the shelf), then drive up
    w2b = invert(arm_base2world(goal, ROBOT))
    pre = flange2base_for_tcp(_tcp(R_UPRIGHT, transform_points(w2b, centre - [0.12, 0, 0])), ROBOT)
    q = inverse(pre, w.arm.joint_positions(), w.arm_model)
    assert w.arm.move_j(q, speed=1.05, acceleration=1.4).completed
    assert w.base.move_to(goal).completed
    w.gripper.open()
    assert w.arm.move_l(_flange_for_tcp(w, centre), **SPEED).completed
    w.gripper.close(force_n=force_n)
    assert w.arm.move_l(_flange_for_tcp(w, centre + [0, 0, 0.08]), **SPEED).completed
    return centre


def _item_in_flange(w: SimWorld, name: str) -> np.ndarray:
    pos, _ = w.item_pose(name)
    flange2world = arm_base2world(w.base.pose(), ROBOT) @ forward(w.arm.joint_positions())
    return transform_points(invert(flange2world), pos)


def test_bottle_held_at_20n_while_base_and_arm_move() -> None:
    w = _world(["water_bottle"])
    t0, s0 = time.perf_counter(), w.sim_time
    _pick(w, "water_bottle", 20.0)
    assert w.in_gripper("water_bottle") and w.gripper.object_detected()
    assert 55.0 < w.gripper.width_mm() < 66.0  # 65 mm bottle, slightly squeezed pads
    ref = _item_in_flange(w, "water_bottle")
    # arm moves sideways at 0.25 m/s, then the base accelerates at 0.5 m/s^2
    flange = w.arm.flange_pose()
    flange[1, 3] += 0.2
    assert w.arm.move_l(flange, **SPEED).completed
    p = w.base.pose()
    assert ROBOT.speeds.base_acc_m_s2 == 0.5
    res = w.base.move_to(BasePose(p.x - 1.5, p.y + 0.3, 0.4))
    assert res.completed and res.duration_s > 1.5 / ROBOT.speeds.base_m_s
    slip = np.linalg.norm(_item_in_flange(w, "water_bottle") - ref)
    assert slip < 0.004, f"bottle slipped {slip * 1000:.1f} mm in the gripper"
    assert w.in_gripper("water_bottle") and not w.dropped("water_bottle")
    wall, sim = time.perf_counter() - t0, w.sim_time - s0
    print(
        f"\npick + carry: {sim:.1f} s simulated in {wall:.2f} s wall "
        f"(real-time factor {sim / wall:.0f})"
    )
    w.close()


def test_one_newton_cannot_lift_the_bottle() -> None:
    w = _world(["water_bottle"])
    z0 = w.item_pose("water_bottle")[0][2]
    _pick(w, "water_bottle", 1.0)  # the gripper rises 8 cm
    assert w.item_pose("water_bottle")[0][2] - z0 < 0.005  # the bottle stays on the board
    assert not w.dropped("water_bottle")
    w.close()


def test_close_on_nothing_and_open_width() -> None:
    w = _world(["soup_can"])
    res = w.gripper.close(force_n=20.0)
    assert not res.object_detected and res.width_mm < 1.0
    assert not w.gripper.object_detected()
    res = w.gripper.open(width_mm=40.0)
    assert res.width_mm == pytest.approx(40.0, abs=0.5)
    with pytest.raises(ValueError, match="gripper width"):
        w.gripper.open(width_mm=120.0)
    with pytest.raises(ValueError, match="grip force"):
        w.gripper.close(force_n=500.0)
    w.close()


def test_contact_and_unreachable_moves_report_why() -> None:
    w = _world(["soup_can"])
    far = w.arm.flange_pose()
    far[0, 3] += 2.0
    res = w.arm.move_l(far, **SPEED)
    assert not res.completed and res.reason == "no_ik"
    q = w.arm.joint_positions()
    q[1], q[2] = 0.6, 0.0  # stretch the arm forward and down into the floor
    res = w.arm.move_j(q, speed=1.0, acceleration=1.4)
    assert not res.completed and res.reason == "contact"
    assert w.arm.is_protective_stopped()
    assert w.arm.move_j(WORLD.robot.observe_q, speed=1.0, acceleration=1.4).completed
    assert not w.arm.is_protective_stopped()
    w.close()


def test_drop_and_delivery_ground_truth() -> None:
    w = _world(["soup_can", "cereal"])
    t = WORLD.table
    slot = t.slots[0]
    w.set_item_pose("soup_can", np.array([slot[0], slot[1], t.top_z + 0.002]), [1, 0, 0, 0])
    w.set_item_pose("cereal", np.array([0.0, 2.0, 0.3]), [1, 0, 0, 0])
    w.step_seconds(0.6)
    assert w.delivered("soup_can") and not w.item_on_shelf("soup_can")
    assert w.dropped("cereal") and not w.delivered("cereal")
    # lying on the table when it stood upright on the shelf: not delivered
    w.set_item_pose(
        "soup_can",
        np.array([slot[0], slot[1], t.top_z + 0.04]),
        [np.cos(np.pi / 4), np.sin(np.pi / 4), 0, 0],
    )
    w.step_seconds(0.5)
    assert w.item_pose_class("soup_can") == "lying" and not w.delivered("soup_can")
    w.close()


def test_same_seed_same_run_bit_for_bit() -> None:
    def run() -> np.ndarray:
        w = SimWorld(ROBOT, WORLD, CAT, make_scene(2, 11, CAT, WORLD))
        q = w.arm.joint_positions() + np.array([0.3, -0.2, 0.25, 0.1, -0.2, 0.4])
        w.arm.move_j(q, speed=1.0, acceleration=1.4)
        w.gripper.close(force_n=20.0)
        p = w.base.pose()
        w.base.move_to(BasePose(p.x + 0.4, p.y - 0.2, 0.3))
        w.camera.capture("left")
        w.step(50)
        out = w.data.qpos.copy()
        w.close()
        return out

    a, b = run(), run()
    assert np.array_equal(a, b)
