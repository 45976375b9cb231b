"""The motion gate: every arm command is checked and logged; halts are final."""

import numpy as np
import pytest

from lightgrasp.config.robot import load_robot_config
from lightgrasp.hardware.protocols import MotionResult
from lightgrasp.kinematics import arm_from_config, forward, inverse
from lightgrasp.task import EventLog, GatedArm, UnsafeCommandError

CFG = load_robot_config()
MODEL = arm_from_config(CFG.arm)
Q_OK = np.radians([0.0, -90.0, -120.0, 30.0, 90.0, 180.0])


class RecordingArm:
    """Records what reaches the device; moves instantly."""

    def __init__(self) -> None:
        self.q = Q_OK.copy()
        self.calls: list[str] = []

    def joint_positions(self):
        return self.q.copy()

    def flange_pose(self):
        return forward(self.q, MODEL)

    def move_j(self, q, *, speed, acceleration):
        self.calls.append("move_j")
        self.q = np.asarray(q, float)
        return MotionResult(True)

    def move_l(self, flange2base, *, speed, acceleration):
        self.calls.append("move_l")
        self.q = inverse(flange2base, self.q, MODEL)
        return MotionResult(True)

    def stop(self):
        self.calls.append("stop")

    def is_protective_stopped(self):
        return False


def _gate():
    arm = RecordingArm()
    log = EventLog()
    return arm, GatedArm(arm, CFG, MODEL, log), log


def test_accepts_a_valid_move_and_logs_the_verdict() -> None:
    arm, gate, log = _gate()
    target = gate.tcp_pose()
    target[2, 3] -= 0.05
    gate.move_l_tcp(target, speed=0.25, acceleration=0.5)
    assert arm.calls == ["move_l"]
    assert log.of_kind("gate")[-1]["verdict"] == "accepted"
    assert np.allclose(gate.tcp_pose(), target, atol=1e-6)


@pytest.mark.parametrize(
    "dx, dz, speed, acc, match",
    [
        (0.5, 0.0, 0.25, 0.5, "no possible solutions"),
        (0.0, 1.0, 0.25, 0.5, "no possible solutions"),
        (0.0, 0.0, 0.30, 0.5, "above the limits"),
        (0.0, 0.0, 0.25, 0.6, "above the limits"),
        (0.0, 0.0, -1.0, 0.5, "must be positive"),
        (0.0, 0.0, float("nan"), 0.5, "must be positive"),
    ],
)
def test_refuses_unsafe_linear_moves(dx, dz, speed, acc, match) -> None:
    arm, gate, log = _gate()
    target = gate.tcp_pose()
    target[0, 3] += dx
    target[2, 3] += dz
    with pytest.raises(UnsafeCommandError, match=match):
        gate.move_l_tcp(target, speed=speed, acceleration=acc)
    assert arm.calls == []  # nothing reached the device
    assert log.of_kind("gate")[-1]["verdict"] == "refused"


def test_refuses_joint_targets_outside_limits_or_envelope() -> None:
    arm, gate, _ = _gate()
    with pytest.raises(UnsafeCommandError, match="outside its limits"):
        gate.move_j(Q_OK + np.array([0, 0, 0, 0, 0, 7.0]), speed=1.0, acceleration=1.0)
    with pytest.raises(UnsafeCommandError, match="no possible solutions"):
        gate.move_j(np.zeros(6), speed=1.0, acceleration=1.0)  # arm stretched out: TCP far
    with pytest.raises(UnsafeCommandError, match="6 finite"):
        gate.move_j(np.full(6, np.nan), speed=1.0, acceleration=1.0)
    assert arm.calls == []


def test_nothing_moves_after_a_halt() -> None:
    arm, gate, log = _gate()
    gate.halt("emergency_stop")
    with pytest.raises(UnsafeCommandError, match="halted"):
        gate.move_j(Q_OK, speed=1.0, acceleration=1.0)
    assert arm.calls == ["stop"]
    assert log.of_kind("halt")
