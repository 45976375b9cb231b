"""The robot configuration (``configs/robot.yaml``) as frozen pydantic models.

Fields mirror the YAML keys (degrees where the key says ``_deg``); properties give the
values the code uses (radians, flattened tuples).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

from pydantic import Field

from lightgrasp.config.loader import load_yaml, validate
from lightgrasp.config.types import (
    FieldError,
    Int,
    Items,
    Num,
    Pair,
    Str,
    config_model,
)

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "robot.yaml"
Vec6 = tuple[Num, Num, Num, Num, Num, Num]


def default_robot_config_path() -> Path:
    """Path of the shipped ``configs/robot.yaml`` (source checkout)."""
    return _DEFAULT


@config_model
class DHConfig:
    """Standard DH parameters (metres, radians), one value per joint."""

    a: Annotated[Vec6, Items(-3.0, 3.0)] = Field(description="link lengths a_i (m)")
    alpha: Annotated[Vec6, Items(-math.pi, math.pi)] = Field(description="twists (rad)")
    d: Annotated[Vec6, Items(-3.0, 3.0)] = Field(description="link offsets d_i (m)")
    theta_offset: Annotated[Vec6, Items(-math.pi, math.pi)] = Field(
        (0.0,) * 6, description="joint angle offsets (rad)"
    )


JointLimit = Annotated[Pair, Items(-720.0, 720.0)]


@config_model
class ArmConfig:
    model: Str = Field(description="arm model name, e.g. UR16e")
    dh: DHConfig
    joint_limits_deg: Annotated[
        tuple[JointLimit, JointLimit, JointLimit, JointLimit, JointLimit, JointLimit], Items()
    ] = Field(description="[min, max] per joint (deg)")
    link_masses_kg: Annotated[Vec6, Items(0.0, 100.0)]
    max_joint_jump_deg: Num = Field(
        90.0, ge=1.0, le=360.0, description="larger q-near jumps count as out of range"
    )

    @property
    def dh_a(self) -> tuple[float, ...]:
        return self.dh.a

    @property
    def dh_alpha(self) -> tuple[float, ...]:
        return self.dh.alpha

    @property
    def dh_d(self) -> tuple[float, ...]:
        return self.dh.d

    @property
    def dh_theta_offset(self) -> tuple[float, ...]:
        return self.dh.theta_offset

    @property
    def joint_limits(self) -> tuple[tuple[float, float], ...]:
        """Radians."""
        return tuple((math.radians(lo), math.radians(hi)) for lo, hi in self.joint_limits_deg)

    @property
    def max_joint_jump(self) -> float:
        """Radians."""
        return math.radians(self.max_joint_jump_deg)


@config_model
class MountConfig:
    """Mobile base frame -> arm base frame (metres, degrees)."""

    x: Num = Field(ge=-5.0, le=5.0)
    y: Num = Field(0.0, ge=-5.0, le=5.0)
    z: Num = Field(ge=-5.0, le=5.0)
    yaw_deg: Num = Field(0.0, ge=-180.0, le=180.0)


@config_model
class CameraMountConfig:
    """Tool -> left camera optical frame (metres); pitched down by ``pitch_deg``."""

    x: Num = Field(ge=-1.0, le=1.0)
    y: Num = Field(0.0, ge=-1.0, le=1.0)
    z: Num = Field(ge=-1.0, le=1.0)
    pitch_deg: Num = Field(ge=-90.0, le=90.0, description="positive looks down")


@config_model
class TcpConfig:
    """Flange -> TCP (the centre between the fingertip pads), metres."""

    x: Num = Field(0.0, ge=-1.0, le=1.0)
    y: Num = Field(0.0, ge=-1.0, le=1.0)
    z: Num = Field(ge=0.0, le=1.0)


@config_model
class FramesConfig:
    mobile2arm_base: MountConfig
    tool2camera: CameraMountConfig
    flange2tcp: TcpConfig

    @property
    def mobile2arm_base_xyz(self) -> tuple[float, float, float]:
        m = self.mobile2arm_base
        return (m.x, m.y, m.z)

    @property
    def mobile2arm_base_yaw(self) -> float:
        return math.radians(self.mobile2arm_base.yaw_deg)

    @property
    def tool2camera_xyz(self) -> tuple[float, float, float]:
        c = self.tool2camera
        return (c.x, c.y, c.z)

    @property
    def camera_pitch(self) -> float:
        """Radians, positive = looking down towards the fingers."""
        return math.radians(self.tool2camera.pitch_deg)

    @property
    def flange2tcp_xyz(self) -> tuple[float, float, float]:
        t = self.flange2tcp
        return (t.x, t.y, t.z)


Span3 = Annotated[Pair, Items(-3.0, 3.0)]


@config_model
class EnvelopeConfig:
    """TCP work envelope in the arm base frame, [min, max] per axis (metres)."""

    x: Span3
    y: Span3
    z: Span3


Mm = Annotated[Num, Field(ge=1.0, le=200.0)]


@config_model
class GripperConfig:
    model: Str
    stroke_mm: Annotated[Pair, Items(0.0, 500.0)]
    force_n: Annotated[Pair, Items(0.0, 2000.0)]
    default_force_n: Num = Field(description="within force_n")
    speed_mm_s: Annotated[Pair, Items(0.0, 1000.0)]
    finger_width_mm: Mm = Field(description="pad extent across the approach")
    finger_thickness_mm: Num = Field(ge=1.0, le=100.0, description="along the closing axis")
    finger_depth_mm: Mm = Field(description="pad length along the approach")
    clearance_mm: Num = Field(ge=0.0, le=100.0, description="free space around each finger")
    palm_width_mm: Num = Field(92.0, ge=1.0, le=500.0, description="body along the closing")
    palm_height_mm: Num = Field(64.0, ge=1.0, le=500.0, description="body across the closing")
    palm_setback_mm: Num = Field(55.0, ge=0.0, le=500.0, description="TCP -> body front face")

    def __post_init__(self) -> None:
        lo, hi = self.force_n
        if not lo <= self.default_force_n <= hi:
            side = "below the minimum" if self.default_force_n < lo else "above the maximum"
            bound = lo if self.default_force_n < lo else hi
            raise FieldError("default_force_n", f"value {self.default_force_n} is {side} {bound}")

    @property
    def max_opening_m(self) -> float:
        return self.stroke_mm[1] / 1000.0


@config_model
class SpeedsConfig:
    linear_m_s: Num = Field(ge=0.001, le=3.0, description="TCP speed of linear moves")
    linear_acc_m_s2: Num = Field(ge=0.001, le=10.0)
    joint_rad_s: Num = Field(ge=0.001, le=6.3)
    joint_acc_rad_s2: Num = Field(ge=0.001, le=40.0)
    base_m_s: Num = Field(ge=0.01, le=2.0)
    base_acc_m_s2: Num = Field(ge=0.01, le=5.0)
    base_yaw_rad_s: Num = Field(ge=0.01, le=3.0)


@config_model
class CameraConfig:
    model: Str
    width: Int = Field(ge=16, le=8192)
    height: Int = Field(ge=16, le=8192)
    fovy_deg: Num = Field(ge=1.0, le=179.0)
    baseline_m: Num = Field(ge=0.0, le=1.0)
    depth_range_m: Annotated[Pair, Items(0.0, 100.0)] = Field(
        description="the sensor's [min, max] depth; perception uses it"
    )
    housing_mm: Annotated[tuple[Num, Num, Num], Items(1.0, 1000.0)] = Field(
        (175.0, 32.0, 30.0), description="housing box (x along the baseline, y, z optical)"
    )
    housing_back_mm: Num = Field(18.0, ge=-500.0, le=500.0, description="behind the sensors")


@config_model
class RobotConfig:
    name: Str
    arm: ArmConfig
    frames: FramesConfig
    envelope: EnvelopeConfig
    gripper: GripperConfig
    speeds: SpeedsConfig
    camera: CameraConfig


def load_robot_config(path: str | Path | None = None) -> RobotConfig:
    """Load and validate a robot YAML (default: the shipped ``configs/robot.yaml``)."""
    p = Path(path) if path is not None else _DEFAULT
    return robot_config_from_dict(load_yaml(p), source=str(p))


def robot_config_from_dict(data: dict[str, Any], *, source: str = "robot config") -> RobotConfig:
    return validate(RobotConfig, data, source=source)
