"""UR adapter: ur_rtde's own "could not connect" on 127.0.0.1, and the command
translation checked against :mod:`lightgrasp.hardware.rtde_double` (written from
ur_rtde's documentation; a test here compares its signatures with the installed
ur_rtde's): asynchronous moves watched until done, a STOP from another thread that
interrupts a move, the safety status bits, the halt latch. Also: the task's fault
outcomes when the arm protective-stops or loses the connection mid-pick."""

from __future__ import annotations

import inspect
import io
import re
import threading
import time
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from lightgrasp.config.hardware import load_hardware_config
from lightgrasp.config.robot import load_robot_config
from lightgrasp.geometry import matrix_to_pose, pose_to_matrix
from lightgrasp.hardware.protocols import Arm, HardwareError
from lightgrasp.hardware.rtde_double import FakeController, install
from lightgrasp.hardware.ur import URArm, probe
from lightgrasp.kinematics import arm_from_config, forward

ROBOT = load_robot_config()
MODEL = arm_from_config(ROBOT.arm)
UR_CFG = replace(load_hardware_config().arm, host="127.0.0.1")
Q0 = np.radians([0.0, -90.0, -120.0, 30.0, 90.0, 180.0])


@pytest.fixture
def ctl():
    c = FakeController(MODEL, Q0, time_scale=0.2)
    with install(c):
        yield c


def _arm(ctl: FakeController, **cfg: Any) -> URArm:
    return URArm.connect(replace(UR_CFG, **cfg), MODEL)


def _target() -> np.ndarray:
    T = forward(Q0, MODEL)
    T[0, 3] += 0.05
    return T


def _pybind_params(doc: str, name: str) -> list[list[tuple[str, str | None]]]:
    """Each overload's (parameter, default) list from a pybind11 docstring."""
    out = []
    for m in re.finditer(rf"{name}\(self: [\w.]+(.*?)\) -> ", doc):
        params = []
        for part in filter(None, (x.strip() for x in m.group(1).split(", ") if x.strip())):
            pname, _, rest = part.partition(": ")
            default = rest.split(" = ", 1)[1] if " = " in rest else None
            params.append((pname.lstrip(", "), default))
        out.append(params)
    return out


def _ours(fn: Any) -> list[tuple[str, str | None]]:
    sig = inspect.signature(fn)
    return [
        (n, None if p.default is inspect.Parameter.empty else repr(p.default).replace("'", ""))
        for n, p in list(sig.parameters.items())[1:]
    ]


@pytest.mark.parametrize("module", ["rtde_control", "rtde_receive"])
def test_the_rtde_double_has_ur_rtde_s_own_signatures(module: str) -> None:
    real = pytest.importorskip(module, reason="ur-rtde (the 'robot' extra) is not installed")
    from lightgrasp.hardware import rtde_double

    cls_name = "RTDEControlInterface" if module == "rtde_control" else "RTDEReceiveInterface"
    real_cls, fake_cls = getattr(real, cls_name), getattr(rtde_double, cls_name)
    names = [n for n in vars(fake_cls) if not n.startswith("_")]
    assert len(names) >= 8
    for name in names + ["__init__"]:
        doc = getattr(real_cls, name).__doc__ or ""
        overloads = _pybind_params(doc, name)
        assert overloads, f"{cls_name}.{name} not documented by the installed ur_rtde"
        ours = _ours(getattr(fake_cls, name))
        if name == "__init__":  # compare names only (pybind shows enum defaults as <...>)
            assert [p for p, _ in ours] in [[p for p, _ in o] for o in overloads], name
            continue
        assert ours in overloads, f"{name}: ours {ours} vs ur_rtde {overloads}"


def test_real_ur_rtde_could_not_connect_becomes_hardware_error() -> None:
    pytest.importorskip("rtde_control", reason="ur-rtde (the 'robot' extra) is not installed")
    with pytest.raises(HardwareError, match="ur: 127.0.0.1: .*Could not connect to: 127.0.0.1"):
        URArm.connect(UR_CFG, MODEL)
    with pytest.raises(HardwareError, match="Could not connect"):
        probe(UR_CFG, MODEL)


def test_connect_reads_only_and_enable_zeroes_the_tcp(ctl: FakeController) -> None:
    arm = _arm(ctl)
    assert isinstance(arm, Arm)
    assert ctl.commands() == []  # connecting sends nothing
    arm.enable()
    assert ctl.commands() == ["setTcp"] and ctl.calls[-1][2] == ([0.0] * 6,)


def test_reads_are_q_and_the_flange_pose(ctl: FakeController) -> None:
    arm = _arm(ctl)
    np.testing.assert_allclose(arm.joint_positions(), Q0)
    np.testing.assert_allclose(arm.flange_pose(), forward(Q0, MODEL), atol=1e-9)
    assert not arm.is_protective_stopped()


def test_moves_are_asynchronous_and_watched_until_done(ctl: FakeController) -> None:
    arm = _arm(ctl)
    q = Q0 + 0.1
    res = arm.move_j(q, speed=1.05, acceleration=1.4)
    assert res.completed
    (_, name, args) = next(c for c in ctl.calls if c[1] == "moveJ")
    assert args[1:] == (1.05, 1.4, True)
    np.testing.assert_allclose(args[0], q)
    np.testing.assert_allclose(arm.joint_positions(), q, atol=1e-9)
    assert "getAsyncOperationProgress" in {c[1] for c in ctl.calls}
    T = _target()
    assert arm.move_l(T, speed=0.25, acceleration=0.5).completed
    (_, name, args) = [c for c in ctl.calls if c[1] == "moveL"][-1]
    assert args[1:] == (0.25, 0.5, True)
    np.testing.assert_allclose(pose_to_matrix(np.array(args[0])), T, atol=1e-9)
    np.testing.assert_allclose(arm.flange_pose(), T, atol=1e-6)


@pytest.mark.parametrize(("kind", "stop"), [("move_j", "stopJ"), ("move_l", "stopL")])
def test_stop_from_another_thread_interrupts_a_move(ctl: FakeController, kind: str, stop: str):
    ctl.time_scale = 1.0
    arm = _arm(ctl)
    threading.Timer(0.1, arm.halt, args=("operator stop",)).start()
    t0 = time.monotonic()
    if kind == "move_j":
        res = arm.move_j(Q0 + 0.8, speed=0.5, acceleration=1.0)
    else:
        T = forward(Q0, MODEL)
        T[2, 3] -= 0.3
        res = arm.move_l(T, speed=0.1, acceleration=0.5)
    assert (res.completed, res.reason) == (False, "stopped")
    assert time.monotonic() - t0 < 0.5  # it did not wait for the end of the move
    t_stop = ctl.first(stop)
    assert t_stop is not None and t_stop - arm.stop_sent_at[0] < 0.05
    assert not ctl.moving()
    n = len(ctl.commands())
    assert arm.move_j(Q0, speed=0.5, acceleration=1.0).reason == "halted"  # latched
    assert len(ctl.commands()) == n
    arm.reset()
    assert arm.move_j(arm.joint_positions(), speed=0.5, acceleration=1.0).completed


def test_a_blocking_move_cannot_be_stopped_which_is_why_moves_are_async(ctl):
    """The double follows ur_rtde: a blocking moveJ holds the channel, stopJ waits."""
    from lightgrasp.hardware.rtde_double import RTDEControlInterface

    ctl.time_scale = 1.0
    c = RTDEControlInterface("127.0.0.1")
    t0 = time.monotonic()
    threading.Timer(0.05, c.stopJ).start()
    assert c.moveJ(list(Q0 + 0.2), 1.0, 2.0) is True  # blocked to the end
    t_move_end = time.monotonic()
    time.sleep(0.02)
    assert ctl.first("stopJ") >= t_move_end - 0.01 and t_move_end - t0 > 0.2


def test_unreachable_move_l_is_not_sent(ctl: FakeController) -> None:
    far = forward(Q0, MODEL)
    far[:3, 3] = [3.0, 0.0, 0.5]
    res = _arm(ctl).move_l(far, speed=0.25, acceleration=0.5)
    assert (res.completed, res.reason) == (False, "no_ik")
    assert "moveL" not in ctl.commands()


def test_controller_ik_is_asked_with_qnear(ctl: FakeController) -> None:
    T = _target()
    assert _arm(ctl, ik_source="controller").move_l(T, speed=0.2, acceleration=0.5).completed
    (_, _, (x, qnear)) = next(c for c in ctl.calls if c[1] == "getInverseKinematics")
    np.testing.assert_allclose(qnear, Q0)
    np.testing.assert_allclose(x, matrix_to_pose(T), atol=1e-12)


def test_both_cross_checks_ik_and_fk(ctl: FakeController) -> None:
    from lightgrasp.kinematics import inverse

    arm = _arm(ctl, ik_source="both")
    T = _target()
    assert arm.move_l(T, speed=0.2, acceleration=0.5).completed
    q_off = inverse(forward(Q0, MODEL), arm.joint_positions(), MODEL) + np.radians(5.0)
    arm._c.getInverseKinematics = lambda x, qnear=[], *a: list(q_off)  # noqa: B006
    res = arm.move_l(forward(Q0, MODEL), speed=0.2, acceleration=0.5)
    assert (res.completed, res.reason) == (False, "ik_mismatch")
    assert ctl.commands().count("moveL") == 1
    arm._c.getForwardKinematics = lambda q=[], tcp=[]: [9.0, 0, 0, 0, 0, 0]  # noqa: B006
    assert arm.move_j(Q0, speed=1.0, acceleration=1.0).reason == "ik_mismatch"


@pytest.mark.parametrize(
    ("fault", "reason"),
    [
        ("protective_stop", "protective_stop"),
        ("emergency_stop", "emergency_stop"),
        ("safeguard_stop", "safeguard_stop"),
        ("violation", "safety_violation"),
        ("fault", "safety_fault"),
        ("disconnect", "connection_lost"),
    ],
)
def test_safety_states_refuse_before_and_stop_during_a_move(ctl, fault: str, reason: str):
    ctl.inject(fault)
    arm = URArm(*_ifaces(), arm_model=MODEL, cfg=UR_CFG)
    assert arm.move_j(Q0, speed=1.0, acceleration=1.0).reason == reason
    assert arm.move_l(_target(), speed=0.2, acceleration=0.5).reason == reason
    assert not {"moveJ", "moveL"} & set(ctl.commands())
    ctl.inject("clear")
    ctl.connected = True
    ctl.time_scale = 1.0
    ctl.inject_after(0.08, fault)
    res = arm.move_j(Q0 + 0.6, speed=0.5, acceleration=1.0)
    assert (res.completed, res.reason) == (False, reason)
    assert not ctl.moving()


def _ifaces() -> tuple[Any, Any]:
    from lightgrasp.hardware import rtde_double

    ctl = rtde_double.CONTROLLERS["127.0.0.1"]
    was, ctl.connected = ctl.connected, True
    out = (
        rtde_double.RTDEControlInterface("127.0.0.1"),
        rtde_double.RTDEReceiveInterface("127.0.0.1"),
    )
    ctl.connected = was
    return out


def test_a_failed_control_connection_closes_the_receive_interface(monkeypatch) -> None:
    import sys
    import types

    closed: list[str] = []

    class Recv:
        def __init__(self, *a: Any) -> None:
            pass

        def disconnect(self) -> None:
            closed.append("receive")

    def no_control(*a: Any) -> None:
        raise RuntimeError("Could not connect to: 127.0.0.1 at 30004")

    monkeypatch.setitem(
        sys.modules, "rtde_receive", types.SimpleNamespace(RTDEReceiveInterface=Recv)
    )
    monkeypatch.setitem(
        sys.modules, "rtde_control", types.SimpleNamespace(RTDEControlInterface=no_control)
    )
    with pytest.raises(HardwareError, match="Could not connect"):
        URArm.connect(UR_CFG, MODEL)
    assert closed == ["receive"]


def test_set_tcp_runtime_error_is_typed(ctl: FakeController) -> None:
    arm = _arm(ctl)
    ctl.connected = False
    with pytest.raises(HardwareError, match="setTcp failed"):
        arm.enable()


@pytest.mark.parametrize(
    ("fault", "outcome"),
    [("protective_stop", "emergency_stop"), ("connection_lost", "critical_error")],
)
def test_task_maps_arm_faults_to_its_outcomes(fault: str, outcome: str) -> None:
    """The dry-run set with its planning RTDE failing the first grasp approach (moveL)."""
    from lightgrasp.hardware.dryrun import PlanningRTDE
    from lightgrasp.task.real import build_run, enable, prepare, run_item

    run = build_run(None, dry_run=True, perception="mask_files", stream=io.StringIO())
    rtde = run.devices.arm._c
    assert isinstance(rtde, PlanningRTDE)

    def failing_move_l(pose, speed=0.25, acceleration=1.2, asynchronous=False):
        assert asynchronous  # every move is sent asynchronously
        if fault == "connection_lost":
            raise RuntimeError("RTDE connection lost")
        rtde.getSafetyStatusBits = lambda: 1 << 2 | 1 << 10  # protective stop
        return False

    rtde.moveL = failing_move_l
    enable(run)
    prepare(run)
    res = run_item(run, "soup_can")
    assert res.outcome.value == outcome
    assert res.states[-1] == "fault" and run.task.arm.halted is not None
    assert run.task.run_item("soup_can").reason.startswith("robot halted")
