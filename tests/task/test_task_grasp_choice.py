"""choose_grasp: q-near over a grasp and its half-turn twin, re-planning with the next
option, and ``unreachable`` (never a halting outcome) for planning limits."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from lightgrasp.config import load_robot_config
from lightgrasp.geometry import invert
from lightgrasp.kinematics import arm_from_config, flange2tcp, inverse
from lightgrasp.perception.grasp_options import plan_grasp_options
from lightgrasp.perception.synthetic import SHELF_TOP_Z, Box, shelf_scene
from lightgrasp.task.grasp_choice import choose_grasp
from lightgrasp.task.outcomes import Outcome, TaskFault

ROBOT = load_robot_config()
MODEL = arm_from_config(ROBOT.arm)
F2T = flange2tcp(ROBOT)
Q_OBSERVE = np.radians([0.0, -90.0, -120.0, 30.0, 90.0, 180.0])
MAX_JUMP = np.radians(175.0)  # configs/robot.yaml max_joint_jump_deg


@pytest.fixture(scope="module")
def groups():
    butter = Box((0.55, 0.0, SHELF_TOP_Z + 0.016), (0.115, 0.065, 0.032), yaw_deg=10.0)
    sc = shelf_scene([(1, butter)], target=butter.center)
    options = plan_grasp_options(
        sc.labels == 1, sc.depth, sc.intrinsics, sc.cam2base, gripper=ROBOT.gripper
    )
    return tuple(options)


def _q_pre(grasp, q_near):
    return inverse(grasp.pregrasp_tcp2base @ invert(F2T), q_near, MODEL)


def _choose(groups, q_now, max_jump=MAX_JUMP):
    return choose_grasp(
        groups,
        q_now,
        model=MODEL,
        flange2tcp=F2T,
        envelope=ROBOT.envelope,
        max_joint_jump=max_jump,
    )


@pytest.mark.parametrize("variant", [0, 1])
def test_the_variant_nearest_the_current_joints_wins(groups, variant):
    g, twin = groups[0]
    target = (g, twin)[variant]
    q_now = _q_pre(target, Q_OBSERVE)  # the arm already sits at that variant's pre-grasp
    choice = _choose(groups, q_now)
    assert choice.twin == bool(variant) and choice.group == 0
    assert choice.grasp is target
    assert np.allclose(choice.q_pre, q_now, atol=1e-6)
    assert choice.jump_rad < np.radians(20.0)


def test_a_big_joint_jump_is_replanned_with_the_equivalent(groups):
    """From joints where the primary needs joint 6 turned half a revolution, the twin
    (the same grasp turned 180 deg about the approach) is chosen with a small move."""
    g, twin = groups[0]
    q_now = _q_pre(twin, Q_OBSERVE)
    q_primary = _q_pre(g, q_now)
    assert np.max(np.abs(q_primary - q_now)) > np.radians(150.0)  # the 180 deg turn
    choice = _choose([(g,), (twin,)], q_now, max_jump=np.radians(90.0))
    assert choice.group == 1 and choice.grasp is twin
    assert any("joint move" in t for t in choice.tried)


def test_unreachable_grasps_end_the_attempt_without_a_halt(groups):
    with pytest.raises(TaskFault) as info:
        _choose(groups, Q_OBSERVE, max_jump=np.radians(1.0))
    assert info.value.outcome is Outcome.UNREACHABLE and not info.value.outcome.halts
    assert "joint move" in info.value.reason
    g = groups[0][0]
    far = dataclasses.replace(g, tcp2base=g.tcp2base.copy(), pregrasp_tcp2base=g.tcp2base.copy())
    far.tcp2base[0, 3] = far.pregrasp_tcp2base[0, 3] = 5.0  # far outside the envelope
    with pytest.raises(TaskFault, match="outside|envelope|x ") as info:
        _choose([(far,)], Q_OBSERVE)
    assert info.value.outcome is Outcome.UNREACHABLE
