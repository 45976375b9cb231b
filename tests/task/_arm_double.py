"""A recording arm double for the gate tests: what reaches the device, moving instantly."""

import numpy as np

from lightgrasp.config.robot import load_robot_config
from lightgrasp.hardware.protocols import MotionResult
from lightgrasp.kinematics import arm_from_config, forward, inverse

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
