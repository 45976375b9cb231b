"""The task's commands to the arm and the base, each failure a typed outcome.

Arm moves go through the :class:`~lightgrasp.task.gate.GatedArm` at the configured
speeds; a move that does not complete becomes a :class:`TaskFault` by its
:class:`MotionFailure` (a halt keeps the outcome and reason the halt stands for); no
base move starts after a halt.
"""

from __future__ import annotations

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.hardware.protocols import BasePose, MobileBase, MotionResult
from lightgrasp.kinematics import ArmModel
from lightgrasp.task import geometry as geo
from lightgrasp.task.events import EventLog
from lightgrasp.task.gate import GatedArm
from lightgrasp.task.halt import HaltSwitch
from lightgrasp.task.outcomes import Ended, MotionFailure, Outcome, TaskFault


class Moves:
    """Blocking arm / base commands of one task (the state machine's only mover)."""

    def __init__(
        self,
        *,
        arm: GatedArm,
        base: MobileBase,
        robot_cfg: RobotConfig,
        model: ArmModel,
        log: EventLog,
        halt: HaltSwitch,
    ) -> None:
        self.arm, self.base, self.robot, self.model = arm, base, robot_cfg, model
        self.log, self.halt = log, halt

    def halt_ended(self) -> Ended:
        """The outcome and reason of the halt (an emergency stop when unknown)."""
        return Ended(self.halt.outcome or Outcome.EMERGENCY_STOP, self.halt.reason or "halted")

    def check_halt(self) -> None:
        """Raise the halt's outcome once halted (from any source)."""
        if self.halt.is_set():
            ended = self.halt_ended()
            raise TaskFault(ended.outcome, ended.reason)

    def ik(self, tcp2base: np.ndarray, q_near: np.ndarray) -> np.ndarray:
        """:func:`geometry.ik_near`; no solution -> unreachable."""
        try:
            return geo.ik_near(tcp2base, q_near, self.robot, self.model)
        except geo.UnreachableError as exc:
            raise TaskFault(Outcome.UNREACHABLE, str(exc)) from exc

    def move_j(self, q: np.ndarray) -> None:
        s = self.robot.speeds
        self.check_motion(self.arm.move_j(q, speed=s.joint_rad_s, acceleration=s.joint_acc_rad_s2))

    def move_l_tcp(self, tcp2base: np.ndarray) -> None:
        s = self.robot.speeds
        self.check_motion(
            self.arm.move_l_tcp(tcp2base, speed=s.linear_m_s, acceleration=s.linear_acc_m_s2)
        )

    def check_motion(self, res: MotionResult) -> None:
        if res.completed:
            return
        failure = MotionFailure.of(res.reason)
        if failure is MotionFailure.HALTED:
            self.check_halt()
        outcome = failure.outcome
        if outcome is Outcome.UNREACHABLE:
            raise TaskFault(outcome, "no possible solutions along the path")
        if outcome is Outcome.EMERGENCY_STOP:
            raise TaskFault(outcome, f"arm stopped: {res.reason}")
        raise TaskFault(outcome, f"motion did not complete: {res.reason}")

    def move_base(self, goal: BasePose) -> None:
        self.check_halt()  # halted: the base may not move
        self.log.add("base", command="move_to", goal=[goal.x, goal.y, goal.yaw])
        res = self.base.move_to(goal)
        if not res.completed:
            if MotionFailure.of(res.reason) is MotionFailure.HALTED:
                self.check_halt()
            raise TaskFault(Outcome.EMERGENCY_STOP, f"base stopped: {res.reason}")
