"""UR adapter: ur_rtde's own "could not connect" on 127.0.0.1, and the command
translation checked against a *recording fake* of RTDEControlInterface and
RTDEReceiveInterface (:class:`RecordingRTDE` below: it records every call with its
arguments and replays scripted answers; it is not a robot simulation). Also: the task's
fault outcomes when the arm protective-stops or loses the connection mid-pick."""

from __future__ import annotations

import io
import sys
import types
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from lightgrasp.config.hardware import load_hardware_config
from lightgrasp.config.robot import load_robot_config
from lightgrasp.geometry import matrix_to_pose, pose_to_matrix
from lightgrasp.hardware.protocols import Arm, HardwareError
from lightgrasp.hardware.ur import URArm, probe
from lightgrasp.kinematics import arm_from_config, forward

ROBOT = load_robot_config()
MODEL = arm_from_config(ROBOT.arm)
UR_CFG = replace(load_hardware_config().arm, host="127.0.0.1")
Q0 = np.radians([0.0, -90.0, -120.0, 30.0, 90.0, 180.0])


class RecordingRTDE:
    """Recording fake of both RTDE interfaces: ``calls`` lists (name, args); the
    ``ok`` / ``pstop`` / ``estop`` / ``connected`` / ``raise_on`` attributes script the
    answers; ``moveJ`` lands on its target, ``moveL`` leaves the joints alone."""

    def __init__(self, q: np.ndarray = Q0) -> None:
        self.calls: list[tuple[str, tuple[Any, ...]]] = []
        self.q = np.asarray(q, float)
        self.ok, self.pstop, self.estop, self.connected = True, False, False, True
        self.pstop_after_move = False
        self.raise_on: set[str] = set()
        self.ik_answer: list[float] | None = None
        self.ik_has_solution = True
        self.fk_offset = 0.0

    def _rec(self, name: str, *args: Any) -> None:
        self.calls.append((name, args))
        if name in self.raise_on:
            raise RuntimeError("RTDE control script is not running!")

    def names(self) -> list[str]:
        return [n for n, _ in self.calls]

    def getActualQ(self):  # noqa: N802
        self._rec("getActualQ")
        return list(self.q)

    def getActualTCPPose(self):  # noqa: N802
        self._rec("getActualTCPPose")
        return list(matrix_to_pose(forward(self.q, MODEL)))

    def isProtectiveStopped(self):  # noqa: N802
        return self.pstop

    def isEmergencyStopped(self):  # noqa: N802
        return self.estop

    def isConnected(self):  # noqa: N802
        return self.connected

    def setTcp(self, tcp):  # noqa: N802
        self._rec("setTcp", list(tcp))
        return True

    def moveJ(self, q, speed, acceleration):  # noqa: N802
        self._rec("moveJ", list(q), speed, acceleration)
        if self.ok:
            self.q = np.asarray(q, float)
        self.pstop = self.pstop or self.pstop_after_move
        return self.ok

    def moveL(self, pose, speed, acceleration):  # noqa: N802
        self._rec("moveL", list(pose), speed, acceleration)
        self.pstop = self.pstop or self.pstop_after_move
        return self.ok

    def stopL(self, a):  # noqa: N802
        self._rec("stopL", a)

    def getInverseKinematicsHasSolution(self, x, qnear):  # noqa: N802
        self._rec("getInverseKinematicsHasSolution", list(x), list(qnear))
        return self.ik_has_solution

    def getInverseKinematics(self, x, qnear):  # noqa: N802
        self._rec("getInverseKinematics", list(x), list(qnear))
        return self.ik_answer

    def getForwardKinematics(self, q, tcp):  # noqa: N802
        self._rec("getForwardKinematics", list(q), list(tcp))
        pose = matrix_to_pose(forward(np.asarray(q, float), MODEL))
        pose[0] += self.fk_offset
        return list(pose)

    def isPoseWithinSafetyLimits(self, pose):  # noqa: N802
        self._rec("isPoseWithinSafetyLimits", list(pose))
        return True

    def disconnect(self):
        self._rec("disconnect")


def _arm(fake: RecordingRTDE, **cfg: Any) -> URArm:
    return URArm(fake, fake, arm_model=MODEL, cfg=replace(UR_CFG, **cfg))


def _target() -> np.ndarray:
    T = forward(Q0, MODEL)
    T[0, 3] += 0.05
    return T


def test_real_ur_rtde_could_not_connect_becomes_hardware_error() -> None:
    pytest.importorskip("rtde_control", reason="ur-rtde (the 'robot' extra) is not installed")
    with pytest.raises(HardwareError, match="ur: 127.0.0.1: .*Could not connect to: 127.0.0.1"):
        URArm.connect(UR_CFG, MODEL)
    with pytest.raises(HardwareError, match="Could not connect"):
        probe(UR_CFG, MODEL)


def test_connect_zeroes_the_tcp(monkeypatch: pytest.MonkeyPatch) -> None:
    fake = RecordingRTDE()
    made: list[tuple[str, tuple]] = []
    ctrl = types.SimpleNamespace(RTDEControlInterface=lambda *a: made.append(("c", a)) or fake)
    recv = types.SimpleNamespace(RTDEReceiveInterface=lambda *a: made.append(("r", a)) or fake)
    monkeypatch.setitem(sys.modules, "rtde_control", ctrl)
    monkeypatch.setitem(sys.modules, "rtde_receive", recv)
    arm = URArm.connect(UR_CFG, MODEL)
    assert isinstance(arm, Arm)
    assert made == [("r", ("127.0.0.1", -1.0)), ("c", ("127.0.0.1", -1.0))]
    assert fake.calls == [("setTcp", ([0.0] * 6,))]


def test_reads_are_q_and_the_flange_pose() -> None:
    arm = _arm(RecordingRTDE())
    np.testing.assert_allclose(arm.joint_positions(), Q0)
    np.testing.assert_allclose(arm.flange_pose(), forward(Q0, MODEL), atol=1e-9)
    assert not arm.is_protective_stopped()


def test_move_j_and_move_l_translate_to_rtde_calls() -> None:
    fake = RecordingRTDE()
    arm = _arm(fake)
    q = Q0 + 0.1
    assert arm.move_j(q, speed=1.05, acceleration=1.4).completed
    name, args = fake.calls[-1]
    assert name == "moveJ" and args[1:] == (1.05, 1.4)
    np.testing.assert_allclose(args[0], q)
    T = _target()
    assert arm.move_l(T, speed=0.25, acceleration=0.5).completed
    name, args = fake.calls[-1]
    assert name == "moveL" and args[1:] == (0.25, 0.5)
    np.testing.assert_allclose(pose_to_matrix(np.array(args[0])), T, atol=1e-9)
    assert "getInverseKinematics" not in fake.names()  # ours by default
    arm.stop()
    assert fake.calls[-1] == ("stopL", (UR_CFG.stop_deceleration,))


def test_unreachable_move_l_is_not_sent() -> None:
    fake = RecordingRTDE()
    far = forward(Q0, MODEL)
    far[:3, 3] = [3.0, 0.0, 0.5]
    res = _arm(fake).move_l(far, speed=0.25, acceleration=0.5)
    assert (res.completed, res.reason) == (False, "no_ik")
    assert "moveL" not in fake.names()


def test_controller_ik_is_asked_with_qnear() -> None:
    fake = RecordingRTDE()
    T = _target()
    from lightgrasp.kinematics import inverse

    fake.ik_answer = list(inverse(T, Q0, MODEL))
    assert _arm(fake, ik_source="controller").move_l(T, speed=0.2, acceleration=0.5).completed
    (name, (x, qnear)) = next(c for c in fake.calls if c[0] == "getInverseKinematics")
    np.testing.assert_allclose(qnear, Q0)
    np.testing.assert_allclose(x, matrix_to_pose(T), atol=1e-12)
    fake.ik_has_solution = False
    res = _arm(fake, ik_source="controller").move_l(T, speed=0.2, acceleration=0.5)
    assert res.reason == "no_ik"


def test_both_cross_checks_ik_and_fk() -> None:
    from lightgrasp.kinematics import inverse

    fake = RecordingRTDE()
    T = _target()
    q_ours = inverse(T, Q0, MODEL)
    fake.ik_answer = list(q_ours + 2 * np.pi * np.array([0, 0, 0, 0, 0, 1]))  # same, wrapped
    arm = _arm(fake, ik_source="both")
    assert arm.move_l(T, speed=0.2, acceleration=0.5).completed
    fake.ik_answer = list(q_ours + np.radians(5.0))
    res = arm.move_l(T, speed=0.2, acceleration=0.5)
    assert (res.completed, res.reason) == (False, "ik_mismatch")
    assert fake.names().count("moveL") == 1
    assert arm.move_j(Q0 + 0.05, speed=1.0, acceleration=1.0).completed
    fake.fk_offset = 0.01  # controller's FK 10 mm away from ours
    assert arm.move_j(Q0, speed=1.0, acceleration=1.0).reason == "ik_mismatch"


@pytest.mark.parametrize(
    ("script", "reason"),
    [
        ({"pstop": True}, "protective_stop"),
        ({"estop": True}, "emergency_stop"),
        ({"connected": False}, "connection_lost"),
    ],
)
def test_stopped_arm_sends_nothing(script: dict, reason: str) -> None:
    fake = RecordingRTDE()
    for k, v in script.items():
        setattr(fake, k, v)
    arm = _arm(fake)
    assert arm.move_j(Q0, speed=1.0, acceleration=1.0).reason == reason
    assert arm.move_l(_target(), speed=0.2, acceleration=0.5).reason == reason
    assert not {"moveJ", "moveL"} & set(fake.names())


def test_failures_during_a_move() -> None:
    fake = RecordingRTDE()
    arm = _arm(fake)
    fake.ok, fake.pstop_after_move = False, True
    assert arm.move_l(_target(), speed=0.2, acceleration=0.5).reason == "protective_stop"
    fake2 = RecordingRTDE()
    fake2.raise_on = {"moveJ"}
    assert _arm(fake2).move_j(Q0, speed=1.0, acceleration=1.0).reason == "connection_lost"
    fake3 = RecordingRTDE()
    fake3.ok = False  # refused with no stop state
    assert _arm(fake3).move_j(Q0, speed=1.0, acceleration=1.0).reason == "stopped"
    fake4 = RecordingRTDE()
    fake4.raise_on = {"getActualQ"}
    with pytest.raises(HardwareError, match="reading q failed"):
        _arm(fake4).joint_positions()


@pytest.mark.parametrize(
    ("fault", "outcome"),
    [("protective_stop", "emergency_stop"), ("connection_lost", "critical_error")],
)
def test_task_maps_arm_faults_to_its_outcomes(fault: str, outcome: str) -> None:
    """The dry-run set with its planning RTDE failing the first grasp approach (moveL)."""
    from lightgrasp.hardware.dryrun import PlanningRTDE
    from lightgrasp.task.real import build_run, prepare, run_item

    run = build_run(None, dry_run=True, perception="mask_files", stream=io.StringIO())
    rtde = run.devices.arm._c
    assert isinstance(rtde, PlanningRTDE)

    def failing_move_l(pose, speed, acceleration):
        if fault == "connection_lost":
            raise RuntimeError("RTDE connection lost")
        rtde.isProtectiveStopped = lambda: True
        return False

    rtde.moveL = failing_move_l
    prepare(run)
    res = run_item(run, "soup_can")
    assert res.outcome.value == outcome
    assert res.states[-1] == "fault" and run.task.arm.halted is not None
    assert run.task.run_item("soup_can").reason.startswith("robot halted")
