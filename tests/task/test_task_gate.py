"""The motion gate: every arm command is checked and logged; halts are final."""

import numpy as np
import pytest
from _arm_double import CFG, MODEL, Q_OK, RecordingArm  # tests/task/_arm_double.py

from lightgrasp.kinematics import forward
from lightgrasp.task import EventLog, GatedArm, UnsafeCommandError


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


def _tcp_speed_acc_of_joint_move(q0, q1, v, a, dt=0.002):
    """Independent check: the simulator's own moveJ profile, sampled, through our FK."""
    from lightgrasp.kinematics import flange2tcp
    from lightgrasp.sim.trajectory import joint_path

    Q, _ = joint_path(q0, q1, v, a, dt)
    Q = np.vstack([q0, Q])
    f2t = flange2tcp(CFG)
    P = np.array([(forward(q, MODEL) @ f2t)[:3, 3] for q in Q])
    vel = np.diff(P, axis=0) / dt
    acc = np.linalg.norm(np.diff(vel, axis=0), axis=1) / dt
    return float(np.linalg.norm(vel, axis=1).max()), float(acc.max())


@pytest.mark.parametrize("seed", range(6))
def test_joint_moves_are_scaled_so_the_tcp_stays_within_the_paper_limits(seed: int) -> None:
    rng = np.random.default_rng(seed)
    s = CFG.speeds
    for _ in range(50):  # a random target whose whole path is inside the envelope
        arm, gate, log = _gate()
        q1 = Q_OK + rng.uniform(-0.6, 0.6, 6) * np.array([1, 0.3, 0.3, 1, 1, 1])
        try:
            gate.move_j(q1, speed=s.joint_rad_s, acceleration=s.joint_acc_rad_s2)
            break
        except UnsafeCommandError as exc:
            assert "envelope" in str(exc)
    else:
        pytest.fail("no random target inside the envelope")
    ev = [e for e in log.events if e["kind"] == "gate"][-1]
    assert ev["speed"] <= s.joint_rad_s and ev["acceleration"] <= s.joint_acc_rad_s2
    v_tcp, a_tcp = _tcp_speed_acc_of_joint_move(Q_OK, q1, ev["speed"], ev["acceleration"])
    assert v_tcp <= 0.25 + 1e-6 and a_tcp <= 0.5 + 1e-6, (v_tcp, a_tcp)
    # not needlessly slow: one of the gate's own bounds is at its margin, or no scaling
    from lightgrasp.task.gate import ACC_MARGIN, MARGIN

    unscaled = ev["speed"] == s.joint_rad_s and ev["acceleration"] == s.joint_acc_rad_s2
    at_v = ev["tcp_speed_max"] >= 0.25 * MARGIN - 1e-9
    at_a = ev["tcp_acc_max"] >= 0.5 * ACC_MARGIN - 1e-9
    assert unscaled or at_v or at_a
    assert max(v_tcp / 0.25, a_tcp / 0.5) >= 0.3
    assert ev["tcp_speed_max"] <= 0.25 and ev["tcp_acc_max"] <= 0.5


def test_unscaled_joint_speed_would_be_too_fast_at_the_tcp() -> None:
    """Why the gate scales: 1.05 rad/s on the lead joint moves the TCP well above 0.25."""
    q1 = Q_OK + np.array([0.8, 0.0, 0.0, 0.0, 0.0, 0.0])
    v_tcp, _ = _tcp_speed_acc_of_joint_move(Q_OK, q1, 1.05, 1.4)
    assert v_tcp > 0.4


def test_a_path_that_leaves_the_envelope_is_refused_even_if_the_target_is_inside() -> None:
    """A full turn of joint 1 lands where it started (inside) and sweeps the TCP all the
    way round the base (far outside): only the sampled path shows it."""
    from lightgrasp.kinematics import flange2tcp, within_envelope

    q1 = Q_OK.copy()
    q1[0] += 2 * np.pi - 1e-3
    assert q1[0] <= MODEL.joint_limits[0][1]
    assert within_envelope((forward(q1, MODEL) @ flange2tcp(CFG))[:3, 3], CFG.envelope)
    arm, gate, log = _gate()
    with pytest.raises(UnsafeCommandError, match="path leaves the envelope"):
        gate.move_j(q1, speed=0.5, acceleration=1.0)
    assert "move_j" not in arm.calls


def test_halt_refuses_until_reset_and_tells_the_listeners() -> None:
    arm, gate, log = _gate()
    heard: list[str] = []
    gate.on_halt.append(heard.append)
    gate.halt("console stop")
    assert arm.calls == ["stop"] and heard == ["console stop"]
    with pytest.raises(UnsafeCommandError, match="halted"):
        gate.move_j(Q_OK, speed=0.5, acceleration=1.0)
    gate.reset()
    gate.move_j(Q_OK, speed=0.5, acceleration=1.0)
    assert arm.calls[-1] == "move_j"


def test_a_tcp_limit_override_is_logged() -> None:
    arm = RecordingArm()
    log = EventLog()
    gate = GatedArm(arm, CFG, MODEL, log, tcp_limits=(0.1, 0.2))
    assert [e for e in log.events if e["kind"] == "gate_override"][0]["tcp_speed_m_s"] == 0.1
    q1 = Q_OK + np.array([0.5, 0, 0, 0, 0, 0])
    gate.move_j(q1, speed=1.05, acceleration=1.4)
    ev = [e for e in log.events if e["kind"] == "gate"][-1]
    v_tcp, a_tcp = _tcp_speed_acc_of_joint_move(Q_OK, q1, ev["speed"], ev["acceleration"])
    assert v_tcp <= 0.1 + 1e-6 and a_tcp <= 0.2 + 1e-6
