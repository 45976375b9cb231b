"""The one gate every arm command passes: envelope, joint limits, speeds, halts.

:class:`GatedArm` wraps any :class:`~lightgrasp.hardware.protocols.Arm`. Each command is
checked, the verdict is logged (``kind="gate"``) and only an accepted command reaches
the device. After :meth:`halt` nothing moves again.
"""

from __future__ import annotations

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.geometry import invert, matrix_to_pose
from lightgrasp.hardware.protocols import Arm, MotionResult
from lightgrasp.kinematics import (
    ArmModel,
    OutOfEnvelopeError,
    check_envelope,
    flange2tcp,
    forward,
)
from lightgrasp.task.events import EventLog
from lightgrasp.task.outcomes import Refusal, UnsafeCommandError


class GatedArm:
    """An Arm whose every command is checked against the robot's limits first."""

    def __init__(
        self, arm: Arm, robot_cfg: RobotConfig, arm_model: ArmModel, log: EventLog
    ) -> None:
        self._arm = arm
        self._cfg = robot_cfg
        self._model = arm_model
        self._log = log
        self._flange2tcp = flange2tcp(robot_cfg)
        self._tcp2flange = invert(self._flange2tcp)
        self.halted: str | None = None
        self.commands: list[dict[str, object]] = []

    # -- reads pass through ------------------------------------------------------
    def joint_positions(self) -> np.ndarray:
        return self._arm.joint_positions()

    def flange_pose(self) -> np.ndarray:
        return self._arm.flange_pose()

    def tcp_pose(self) -> np.ndarray:
        return self._arm.flange_pose() @ self._flange2tcp

    def is_protective_stopped(self) -> bool:
        return self._arm.is_protective_stopped()

    def stop(self) -> None:
        self._arm.stop()

    def halt(self, reason: str, *, stop: bool = True, **fields: object) -> None:
        """Refuse every later command (camera fault, critical error, emergency stop), then
        stop the arm (``stop=False``: the caller's thread may not touch the device; the
        device notices the halt itself). Called by :class:`~lightgrasp.task.halt.HaltSwitch`."""
        self.halted = reason
        self._log.add("halt", reason=reason, **fields)
        if stop:
            self._arm.stop()

    # -- checks ----------------------------------------------------------------------
    def _refuse(self, cmd: str, why: str, refusal: Refusal, **fields: object) -> UnsafeCommandError:
        self._log.add("gate", command=cmd, verdict="refused", reason=why, **fields)
        self.commands.append({"command": cmd, "verdict": "refused", "reason": why})
        return UnsafeCommandError(why, refusal)

    def _check_common(self, cmd: str, speed: float, acc: float, vmax: float, amax: float) -> None:
        if self.halted is not None:
            raise self._refuse(cmd, f"halted ({self.halted}): no further motion", Refusal.HALTED)
        if not (np.isfinite(speed) and np.isfinite(acc)) or speed <= 0 or acc <= 0:
            raise self._refuse(
                cmd, f"speed/acceleration must be positive, got {speed}, {acc}", Refusal.SPEED
            )
        if speed > vmax + 1e-12 or acc > amax + 1e-12:
            raise self._refuse(
                cmd,
                f"speed {speed} / acceleration {acc} above the limits {vmax} / {amax}",
                Refusal.SPEED,
            )

    def _check_q(self, cmd: str, q: np.ndarray) -> None:
        q = np.asarray(q, dtype=float)
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise self._refuse(
                cmd, f"joint target must be 6 finite values, got {q!r}", Refusal.BAD_TARGET
            )
        lim = np.asarray(self._model.joint_limits, dtype=float)
        bad = np.nonzero((q < lim[:, 0] - 1e-9) | (q > lim[:, 1] + 1e-9))[0]
        if bad.size:
            j = int(bad[0])
            why = f"joint {j + 1} target {q[j]:.3f} rad outside its limits"
            raise self._refuse(cmd, why, Refusal.JOINT_LIMITS)

    def _check_tcp(self, cmd: str, flange2base: np.ndarray) -> np.ndarray:
        tcp2base = flange2base @ self._flange2tcp
        try:
            check_envelope(tcp2base[:3, 3], self._cfg.envelope)
        except OutOfEnvelopeError as exc:
            tcp = matrix_to_pose(tcp2base)
            raise self._refuse(cmd, str(exc), Refusal.ENVELOPE, tcp=tcp) from exc
        return tcp2base

    # -- commands ----------------------------------------------------------------
    def move_j(self, q: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        s = self._cfg.speeds
        self._check_common("move_j", speed, acceleration, s.joint_rad_s, s.joint_acc_rad_s2)
        self._check_q("move_j", q)
        tcp2base = self._check_tcp("move_j", forward(np.asarray(q, float), self._model))
        self._log.add(
            "gate",
            command="move_j",
            verdict="accepted",
            q=q,
            tcp=matrix_to_pose(tcp2base),
            speed=speed,
            acceleration=acceleration,
        )
        self.commands.append(
            {"command": "move_j", "verdict": "accepted", "tcp": matrix_to_pose(tcp2base).tolist()}
        )
        res = self._arm.move_j(np.asarray(q, float), speed=speed, acceleration=acceleration)
        self._log.add(
            "motion",
            command="move_j",
            completed=res.completed,
            reason=res.reason,
            duration_s=res.duration_s,
        )
        return res

    def move_l(self, flange2base: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        s = self._cfg.speeds
        self._check_common("move_l", speed, acceleration, s.linear_m_s, s.linear_acc_m_s2)
        tcp2base = self._check_tcp("move_l", flange2base)
        self._log.add(
            "gate",
            command="move_l",
            verdict="accepted",
            tcp=matrix_to_pose(tcp2base),
            speed=speed,
            acceleration=acceleration,
        )
        self.commands.append(
            {"command": "move_l", "verdict": "accepted", "tcp": matrix_to_pose(tcp2base).tolist()}
        )
        res = self._arm.move_l(flange2base, speed=speed, acceleration=acceleration)
        self._log.add(
            "motion",
            command="move_l",
            completed=res.completed,
            reason=res.reason,
            duration_s=res.duration_s,
        )
        return res

    def move_l_tcp(
        self, tcp2base: np.ndarray, *, speed: float, acceleration: float
    ) -> MotionResult:
        """Straight-line move with the target given as a TCP pose."""
        return self.move_l(tcp2base @ self._tcp2flange, speed=speed, acceleration=acceleration)
