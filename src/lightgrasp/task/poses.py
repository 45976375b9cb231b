"""Pose helpers of the task: tool orientations, base waypoints, the wrist camera's box."""

from __future__ import annotations

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.geometry import invert
from lightgrasp.hardware.protocols import BasePose
from lightgrasp.kinematics import wrap_to_pi


def upright_tool_rotation(approach: np.ndarray) -> np.ndarray:
    """Tool z along the horizontal ``approach``, tool y up, tool x = y x z."""
    z = np.asarray(approach, float).copy()
    z[2] = 0.0
    z /= np.linalg.norm(z)
    y = np.array([0.0, 0.0, 1.0])
    x = np.cross(y, z)
    return np.column_stack([x, y, z])


def midway(a: BasePose, b: BasePose) -> BasePose:
    """The base pose halfway from ``a`` to ``b`` (shortest turn)."""
    dyaw = float(np.remainder(b.yaw - a.yaw + np.pi, 2 * np.pi) - np.pi)
    return BasePose(0.5 * (a.x + b.x), 0.5 * (a.y + b.y), a.yaw + 0.5 * dyaw)


def wrist_turn_to(R: np.ndarray, direction: np.ndarray) -> float:
    """The turn about the vertical, in (-pi, pi], that points tool y of a top-down
    orientation ``R`` along the horizontal ``direction``."""
    y = np.asarray(R, float)[:2, 1]
    d = np.asarray(direction, float)[:2]
    return float(wrap_to_pi(np.arctan2(d[1], d[0]) - np.arctan2(y[1], y[0])))


def wrist_camera_box(robot_cfg: RobotConfig) -> tuple[np.ndarray, np.ndarray]:
    """The stereo camera housing as a box in the TCP frame (for the grasp planner)."""
    from lightgrasp.kinematics import flange2tcp, tool2camera
    from lightgrasp.perception.grasp_geometry import camera_box_in_tcp

    cam = robot_cfg.camera
    tcp2cam = invert(flange2tcp(robot_cfg)) @ tool2camera(robot_cfg, "left")
    half = np.asarray(cam.housing_mm, float) / 2000.0
    centre = np.array([cam.baseline_m / 2.0, 0.0, -cam.housing_back_mm / 1000.0])
    return camera_box_in_tcp(tcp2cam, half, centre)
