"""Dry-run devices: plan and print every command, move nothing.

The arm and the gripper are the *real* adapters (:class:`~lightgrasp.hardware.ur.URArm`,
:class:`~lightgrasp.hardware.robotiq.RobotiqGripper`) over in-process stand-ins for the
robot, so the printed lines are exactly what a real run would send:

- :class:`PlanningRTDE` stands in for both RTDE interfaces: it keeps the joints, lands
  every ``moveJ`` on its target and every ``moveL`` on the project's IK solution near
  the current joints (its ``getInverseKinematics`` is that same IK: the dry run has no
  controller to ask), reports no stops and accepts every pose as within the safety
  limits.
- the gripper talks to a :class:`~lightgrasp.hardware.loopback.RobotiqEmulator` in
  process; the dry run assumes the item is held: closing stops at the width the last
  ``open`` left room for, less the finger clearance on both sides (OBJ 2).
- :class:`DryRunBase` prints the MiR ``POST mission_queue`` body a real move would send
  and lands on the goal.

Every line goes through a :class:`CommandPrinter` (numbered, device-tagged).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import IO, Any

import numpy as np

from lightgrasp.config.hardware import MiRConfig, RobotiqConfig, URConfig
from lightgrasp.geometry import matrix_to_pose, pose_to_matrix
from lightgrasp.hardware.loopback import RobotiqEmulator
from lightgrasp.hardware.mir import mission_payload
from lightgrasp.hardware.protocols import BasePose, GripResult, MotionResult
from lightgrasp.hardware.robotiq import RobotiqGripper
from lightgrasp.hardware.ur import URArm
from lightgrasp.kinematics import ArmModel, NoSolutionError, forward, inverse


class CommandPrinter:
    """Collects and prints numbered command lines: ``  12 arm   rtde_c.moveL(...)``."""

    def __init__(self, stream: IO[str] | None = None, *, enabled: bool = True) -> None:
        self.stream = stream if stream is not None else sys.stdout
        self.enabled = enabled
        self.lines: list[tuple[str, str]] = []

    def emit(self, device: str, text: str) -> None:
        self.lines.append((device, text))
        if self.enabled:
            print(f"{len(self.lines):4d} {device:<7} {text}", file=self.stream, flush=True)

    def note(self, text: str) -> None:
        """A line that is not a command (state changes, outcomes)."""
        if self.enabled:
            print(f"     {'':<7} {text}", file=self.stream, flush=True)

    def for_device(self, device: str) -> Callable[[str], None]:
        return lambda text: self.emit(device, text)

    def of(self, device: str) -> list[str]:
        return [t for d, t in self.lines if d == device]


class PlanningRTDE:
    """Both RTDE interfaces for the dry run: state only, no robot (see the module doc)."""

    def __init__(self, arm_model: ArmModel, q0: np.ndarray) -> None:
        self._model = arm_model
        self.q = np.asarray(q0, dtype=float).copy()
        self.tcp_offset = [0.0] * 6

    # receive interface
    def getActualQ(self) -> list[float]:  # noqa: N802 - ur_rtde's names
        return [float(v) for v in self.q]

    def getActualTCPPose(self) -> list[float]:  # noqa: N802
        return [float(v) for v in matrix_to_pose(forward(self.q, self._model))]

    def isProtectiveStopped(self) -> bool:  # noqa: N802
        return False

    def isEmergencyStopped(self) -> bool:  # noqa: N802
        return False

    def isConnected(self) -> bool:  # noqa: N802
        return True

    def getRobotMode(self) -> int:  # noqa: N802
        return 7  # RUNNING

    def getSafetyMode(self) -> int:  # noqa: N802
        return 1  # NORMAL

    # control interface
    def setTcp(self, tcp: list[float]) -> bool:  # noqa: N802
        self.tcp_offset = list(tcp)
        return True

    def getSafetyStatusBits(self) -> int:  # noqa: N802
        return 1  # normal mode

    def moveJ(self, q: list[float], speed: float = 1.05, acceleration: float = 1.4,  # noqa: N802
              asynchronous: bool = False) -> bool:  # fmt: skip
        self.q = np.asarray(q, dtype=float)
        return True

    def moveL(self, pose: list[float], speed: float = 0.25, acceleration: float = 1.2,  # noqa: N802
              asynchronous: bool = False) -> bool:  # fmt: skip
        try:
            self.q = inverse(pose_to_matrix(np.asarray(pose)), self.q, self._model)
        except NoSolutionError:
            return False
        return True

    def getAsyncOperationProgress(self) -> int:  # noqa: N802
        return -1  # every planned move has landed already

    def isSteady(self) -> bool:  # noqa: N802
        return True

    def stopJ(self, a: float = 2.0, asynchronous: bool = False) -> None:  # noqa: N802
        pass

    def stopL(self, a: float = 10.0, asynchronous: bool = False) -> None:  # noqa: N802
        pass

    def getInverseKinematicsHasSolution(self, x: list[float], qnear: list[float]) -> bool:  # noqa: N802
        try:
            self.getInverseKinematics(x, qnear)
        except NoSolutionError:
            return False
        return True

    def getInverseKinematics(self, x: list[float], qnear: list[float]) -> list[float]:  # noqa: N802
        q = inverse(pose_to_matrix(np.asarray(x)), np.asarray(qnear, float), self._model)
        return [float(v) for v in q]

    def getForwardKinematics(self, q: list[float], tcp: list[float]) -> list[float]:  # noqa: N802
        return [float(v) for v in matrix_to_pose(forward(np.asarray(q, float), self._model))]

    def isPoseWithinSafetyLimits(self, pose: list[float]) -> bool:  # noqa: N802
        return True

    def disconnect(self) -> None:
        pass


def dry_run_arm(
    cfg: URConfig, arm_model: ArmModel, q0: np.ndarray, printer: CommandPrinter
) -> URArm:
    """The real UR adapter over :class:`PlanningRTDE`, printing every command."""
    rtde = PlanningRTDE(arm_model, q0)
    arm = URArm(rtde, rtde, arm_model=arm_model, cfg=cfg, echo=printer.for_device("arm"))
    arm.enable()
    return arm


class _EmulatedLink:
    def __init__(self, emulator: RobotiqEmulator) -> None:
        self.emulator = emulator

    def request(self, line: str) -> str:
        reply = self.emulator.handle(line)
        return "" if reply is None else reply

    def close(self) -> None:
        pass


class DryRunGripper(RobotiqGripper):
    """The real Robotiq adapter over an in-process emulator that assumes a held item."""

    def __init__(self, cfg: RobotiqConfig, printer: CommandPrinter, *, clearance_mm: float) -> None:
        self.emulator = RobotiqEmulator(stroke_mm=cfg.calibration.stroke_mm)
        super().__init__(_EmulatedLink(self.emulator), cfg, echo=printer.for_device("gripper"))
        self.clearance_mm = float(clearance_mm)

    def open(self, *, width_mm: float | None = None) -> GripResult:
        stroke = self.cfg.calibration.stroke_mm
        w = stroke if width_mm is None else float(width_mm)
        self.emulator.object_width_mm = max(w - 2.0 * self.clearance_mm, 1.0)
        return super().open(width_mm=width_mm)


class DryRunBase:
    """``MobileBase`` that prints the MiR mission a move would queue and lands on the goal."""

    def __init__(
        self,
        cfg: MiRConfig,
        start: BasePose,
        printer: CommandPrinter,
        *,
        max_speed_m_s: float | None = None,
    ) -> None:
        self.cfg = cfg
        self.max_speed_m_s = max_speed_m_s
        self._pose = start
        self._echo = printer.for_device("base")

    def pose(self) -> BasePose:
        return self._pose

    def move_to(self, goal: BasePose) -> MotionResult:
        payload: dict[str, Any] = mission_payload(goal, self.cfg, max_speed_m_s=self.max_speed_m_s)
        self._echo(f"POST mission_queue {payload}")
        self._pose = goal
        return MotionResult(True, "", 0.0)

    def stop(self) -> None:
        self._echo('PUT status {"state_id": 4}   # pause')
        self._echo("DELETE mission_queue   # clear")

    def close(self) -> None:
        pass
