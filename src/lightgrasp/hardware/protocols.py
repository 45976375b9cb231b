"""The four device interfaces the task drives: arm, gripper, mobile base, camera.

Conventions:
- The arm is commanded in its own base frame with *flange* poses (``flange2base``,
  4x4); the TCP offset is applied by the caller. ``move_j`` takes joint angles.
- All motion calls block until the motion ends (or stops) and report what happened.
- The mobile base pose is (x, y, yaw) of the mobile base frame in the world.
- Camera frames carry the OpenCV camera frame's pose relative to the flange, so the
  task can chain ``cam2base = flange2base @ cam2flange``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Protocol, runtime_checkable

import numpy as np

from lightgrasp.errors import LightgraspError
from lightgrasp.geometry import CameraIntrinsics

Side = Literal["left", "right"]


class HardwareError(LightgraspError):
    """A device did not answer, refused a command or reported a fault."""


class CameraUnavailableError(HardwareError):
    """The requested camera sensor cannot deliver frames."""


@dataclass(frozen=True)
class BasePose:
    """Mobile base pose in the world: metres and radians."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class MotionResult:
    """Outcome of one blocking motion command."""

    completed: bool
    reason: str = ""  # why it did not complete: "contact", "protective_stop", "stopped"
    duration_s: float = 0.0


@dataclass(frozen=True)
class GripResult:
    """Outcome of a gripper close: ``object_detected`` mirrors Robotiq's OBJ 2."""

    object_detected: bool
    width_mm: float


@dataclass(frozen=True)
class GroundTruth:
    """Simulator-only instance labels for a frame (used by ``--perception oracle``).

    ``instance_ids`` (H, W) int32: 0 is background, k > 0 is the item named
    ``names[k]``.
    """

    instance_ids: np.ndarray
    names: dict[int, str]


@dataclass(frozen=True)
class Frame:
    """One captured image with metric depth (planar z, metres; NaN where invalid)."""

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32
    intrinsics: CameraIntrinsics
    cam2flange: np.ndarray  # (4, 4) OpenCV camera frame -> flange
    side: Side
    timestamp_s: float
    ground_truth: GroundTruth | None = field(default=None, compare=False)


@runtime_checkable
class Arm(Protocol):
    def joint_positions(self) -> np.ndarray:
        """Actual joints q (6,), radians."""
        ...

    def flange_pose(self) -> np.ndarray:
        """Actual flange2base (4, 4)."""
        ...

    def move_j(self, q: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        """Joint-space move to q (rad/s, rad/s^2)."""
        ...

    def move_l(self, flange2base: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        """Straight-line TCP move of the flange to ``flange2base`` (m/s, m/s^2)."""
        ...

    def stop(self) -> None:
        """Stop any motion now."""
        ...

    def is_protective_stopped(self) -> bool: ...


@runtime_checkable
class Gripper(Protocol):
    def open(self, *, width_mm: float | None = None) -> GripResult: ...

    def close(self, *, force_n: float, speed_mm_s: float | None = None) -> GripResult: ...

    def object_detected(self) -> bool: ...

    def width_mm(self) -> float: ...


@runtime_checkable
class MobileBase(Protocol):
    def pose(self) -> BasePose: ...

    def move_to(self, goal: BasePose) -> MotionResult: ...

    def stop(self) -> None: ...


@runtime_checkable
class Camera(Protocol):
    def available(self, side: Side) -> bool: ...

    def capture(self, side: Side = "left") -> Frame:
        """Grab one frame; CameraUnavailableError when that sensor is down."""
        ...
