"""The robot's fixed frame chain (docs/DESIGN.md, "Frames").

``world <- mobile base <- arm base <- flange <- {TCP, left camera, right camera}``::

    camera2world = mobile2world(base_pose) @ mobile2arm_base(cfg) @ forward(q) @ tool2camera(cfg)

Tool = flange (d6 is already in the standard DH table). The cameras use the OpenCV
optical frame (x right, y down, z forward).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Literal, Protocol

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.errors import InputError
from lightgrasp.geometry.rotations import rot_x, rot_z
from lightgrasp.geometry.transforms import check_transform, make_transform, transform_points
from lightgrasp.kinematics.arm import ArmModel, arm_from_config, forward

Side = Literal["left", "right"]


class PlanarPose(Protocol):
    """Anything with ``x``, ``y`` (metres) and ``yaw`` (radians), e.g. ``BasePose``."""

    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def yaw(self) -> float: ...


def _planar(base_pose: PlanarPose | Sequence[float]) -> tuple[float, float, float]:
    vals: tuple[object, ...]
    if all(hasattr(base_pose, k) for k in ("x", "y", "yaw")):
        vals = (base_pose.x, base_pose.y, base_pose.yaw)  # type: ignore[union-attr]
    else:
        try:
            vals = tuple(base_pose)  # type: ignore[arg-type]
        except TypeError:
            raise InputError(
                f"base pose must have x, y, yaw or be 3 numbers, got {base_pose!r}"
            ) from None
        if len(vals) != 3:
            raise InputError(f"base pose must be (x, y, yaw), got {len(vals)} values")
    try:
        x, y, yaw = (float(v) for v in vals)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InputError(f"base pose values must be numbers, got {vals!r}") from None
    if not all(math.isfinite(v) for v in (x, y, yaw)):
        raise InputError(f"base pose contains NaN or inf: {(x, y, yaw)}")
    return x, y, yaw


def mobile2world(base_pose: PlanarPose | Sequence[float]) -> np.ndarray:
    """Mobile base frame -> world (floor level, yaw about the world z axis)."""
    x, y, yaw = _planar(base_pose)
    return make_transform(rot_z(yaw), np.array([x, y, 0.0]))


def mobile2arm_base(robot_cfg: RobotConfig) -> np.ndarray:
    """Arm base frame -> mobile base frame (``mobile2arm_base`` in the config)."""
    f = robot_cfg.frames
    return make_transform(rot_z(f.mobile2arm_base_yaw), np.array(f.mobile2arm_base_xyz))


def arm_base2world(base_pose: PlanarPose | Sequence[float], robot_cfg: RobotConfig) -> np.ndarray:
    """Arm base frame -> world."""
    return mobile2world(base_pose) @ mobile2arm_base(robot_cfg)


def flange2tcp(robot_cfg: RobotConfig) -> np.ndarray:
    """TCP -> flange: the point between the fingertip pads, in flange coordinates."""
    return make_transform(t=np.array(robot_cfg.frames.flange2tcp_xyz))


def tool2camera(robot_cfg: RobotConfig, side: Side = "left") -> np.ndarray:
    """Camera optical frame -> tool (= flange) frame.

    ``translation(xyz) @ Rz(pi) @ Rx(-pitch)`` for the left camera; the right one sits
    one stereo baseline further along the camera's +x axis.
    """
    if side not in ("left", "right"):
        raise InputError(f"camera side must be 'left' or 'right', got {side!r}")
    f = robot_cfg.frames
    tool2left = make_transform(rot_z(math.pi) @ rot_x(-f.camera_pitch), np.array(f.tool2camera_xyz))
    if side == "left":
        return tool2left
    return tool2left @ make_transform(t=np.array([robot_cfg.camera.baseline_m, 0.0, 0.0]))


def _arm(robot_cfg: RobotConfig, arm: ArmModel | None) -> ArmModel:
    return arm if arm is not None else arm_from_config(robot_cfg.arm)


def tcp2base(q: np.ndarray, robot_cfg: RobotConfig, arm: ArmModel | None = None) -> np.ndarray:
    """TCP -> arm base for joint angles ``q``."""
    return forward(q, _arm(robot_cfg, arm)) @ flange2tcp(robot_cfg)


def flange2base_for_tcp(tcp2base_target: np.ndarray, robot_cfg: RobotConfig) -> np.ndarray:
    """The flange pose that puts the TCP at ``tcp2base_target`` (feed this to IK)."""
    T = check_transform(tcp2base_target, name="tcp2base")
    ft = flange2tcp(robot_cfg)
    tcp2flange = make_transform(ft[:3, :3].T, -ft[:3, :3].T @ ft[:3, 3])
    return T @ tcp2flange


def camera2base(
    q: np.ndarray, robot_cfg: RobotConfig, side: Side = "left", arm: ArmModel | None = None
) -> np.ndarray:
    """Camera optical frame -> arm base for joint angles ``q``."""
    return forward(q, _arm(robot_cfg, arm)) @ tool2camera(robot_cfg, side)


def camera2world(
    q: np.ndarray,
    base_pose: PlanarPose | Sequence[float],
    robot_cfg: RobotConfig,
    side: Side = "left",
    arm: ArmModel | None = None,
) -> np.ndarray:
    """Camera optical frame -> world for joint angles ``q`` and a mobile base pose."""
    return arm_base2world(base_pose, robot_cfg) @ camera2base(q, robot_cfg, side, arm)


def points_camera_to_base(
    P_cam: np.ndarray,
    q: np.ndarray,
    robot_cfg: RobotConfig,
    side: Side = "left",
    arm: ArmModel | None = None,
) -> np.ndarray:
    """Camera-frame points (N, 3) or (3,) -> arm base frame."""
    return transform_points(camera2base(q, robot_cfg, side, arm), P_cam)


def points_camera_to_world(
    P_cam: np.ndarray,
    q: np.ndarray,
    base_pose: PlanarPose | Sequence[float],
    robot_cfg: RobotConfig,
    side: Side = "left",
    arm: ArmModel | None = None,
) -> np.ndarray:
    """Camera-frame points (N, 3) or (3,) -> world frame."""
    return transform_points(camera2world(q, base_pose, robot_cfg, side, arm), P_cam)
