"""Typed values of one attempt: a capture, a detection, the state carried between the
state machine's states, and the result the caller gets."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from lightgrasp.hardware.protocols import Frame
from lightgrasp.perception import Grasp, ObjectPoints, ObjectPose2D
from lightgrasp.task.outcomes import Outcome
from lightgrasp.task.perceivers import ItemObservation

T = TypeVar("T")


def need(value: T | None, what: str) -> T:
    """``value``, which an earlier state must have set (a bug in the table otherwise)."""
    if value is None:
        raise RuntimeError(f"state machine: {what} used before a state set it")
    return value


@dataclass(frozen=True, eq=False)
class Capture:
    """A frame and the camera pose read when it came in (arm base frame)."""

    frame: Frame
    cam2base: np.ndarray
    side: str  # the sensor that gave it ("left" / "right")


@dataclass
class Detection:
    """One detection: the frame, what was seen and where (arm base and world)."""

    frame: Frame
    observation: ItemObservation
    cam2base: np.ndarray
    P_base: np.ndarray  # item centre (median of its 3D points), arm base frame
    P_world: np.ndarray
    time_s: float  # frame in hand -> observation + 3D position
    pose2d: ObjectPose2D | None = None  # the mask's PCA pose
    points: ObjectPoints | None = None  # its 3-D points (the grasp planner reuses them)
    arm2world: np.ndarray | None = None  # the arm base frame in the world at the frame


@dataclass
class AttemptResult:
    """What the task believes happened (the benchmark checks the world separately)."""

    item: str
    outcome: Outcome
    reason: str = ""
    exec_time_s: float | None = None  # image captured -> grasp pose generated
    perception_times_s: list[float] = field(default_factory=list)
    grasp: Grasp | None = None
    camera_side: str = ""
    near: Detection | None = None
    last_frame: Frame | None = None  # the attempt's last captured frame (any view)
    last_cam2base: np.ndarray | None = None  # its camera pose (for reports only)
    states: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass
class Attempt:
    """What one state hands to the next (each field set by the state named after it)."""

    item: str
    result: AttemptResult
    far: Detection | None = None  # detect_far
    near: Detection | None = None  # detect_near
    grasp: Grasp | None = None  # plan_grasp
    q_pregrasp: np.ndarray | None = None  # plan_grasp
    grasp_height_m: float = 0.0  # lift: TCP height above the board at the grasp
    table_in_arm_z: float = 0.0  # lift: the table top in the arm frame
    carry_tcp: np.ndarray | None = None  # lift
    place_tcp: np.ndarray | None = None  # place
