"""The robot configuration (``configs/robot.yaml``) as frozen dataclasses."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lightgrasp.config.loader import ConfigReader, load_yaml

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "robot.yaml"


def default_robot_config_path() -> Path:
    """Path of the shipped ``configs/robot.yaml`` (source checkout)."""
    return _DEFAULT


@dataclass(frozen=True)
class ArmConfig:
    model: str
    dh_a: tuple[float, ...]
    dh_alpha: tuple[float, ...]
    dh_d: tuple[float, ...]
    dh_theta_offset: tuple[float, ...]
    joint_limits: tuple[tuple[float, float], ...]  # radians
    link_masses_kg: tuple[float, ...]
    max_joint_jump: float  # radians


@dataclass(frozen=True)
class FramesConfig:
    mobile2arm_base_xyz: tuple[float, float, float]
    mobile2arm_base_yaw: float  # radians
    tool2camera_xyz: tuple[float, float, float]
    camera_pitch: float  # radians, positive = looking down towards the fingers
    flange2tcp_xyz: tuple[float, float, float]


@dataclass(frozen=True)
class EnvelopeConfig:
    x: tuple[float, float]
    y: tuple[float, float]
    z: tuple[float, float]


@dataclass(frozen=True)
class GripperConfig:
    model: str
    stroke_mm: tuple[float, float]
    force_n: tuple[float, float]
    default_force_n: float
    speed_mm_s: tuple[float, float]
    finger_width_mm: float
    finger_thickness_mm: float
    finger_depth_mm: float
    clearance_mm: float
    palm_width_mm: float = 92.0  # gripper body, along the closing direction
    palm_height_mm: float = 64.0  # gripper body, across the closing direction
    palm_setback_mm: float = 55.0  # from the TCP back to the body's front face

    @property
    def max_opening_m(self) -> float:
        return self.stroke_mm[1] / 1000.0


@dataclass(frozen=True)
class SpeedsConfig:
    linear_m_s: float
    linear_acc_m_s2: float
    joint_rad_s: float
    joint_acc_rad_s2: float
    base_m_s: float
    base_acc_m_s2: float
    base_yaw_rad_s: float


@dataclass(frozen=True)
class CameraConfig:
    model: str
    width: int
    height: int
    fovy_deg: float
    baseline_m: float
    depth_range_m: tuple[float, float]
    # housing box (x along the baseline, y, z along the optical axis), centred between
    # the two sensors and housing_back_mm behind them
    housing_mm: tuple[float, float, float] = (175.0, 32.0, 30.0)
    housing_back_mm: float = 18.0


@dataclass(frozen=True)
class RobotConfig:
    name: str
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


def _xyz(r: ConfigReader, lo: float = -5.0, hi: float = 5.0) -> tuple[float, float, float]:
    return (
        r.number("x", lo=lo, hi=hi),
        r.number("y", 0.0, lo=lo, hi=hi),
        r.number("z", lo=lo, hi=hi),
    )


def robot_config_from_dict(data: dict[str, Any], *, source: str = "robot config") -> RobotConfig:
    top = ConfigReader(data, source=source)
    name = top.string("name")

    a = top.section("arm")
    dh = a.section("dh")
    dh_a = dh.numbers("a", length=6, lo=-3.0, hi=3.0)
    dh_alpha = dh.numbers("alpha", length=6, lo=-math.pi, hi=math.pi)
    dh_d = dh.numbers("d", length=6, lo=-3.0, hi=3.0)
    dh_off = dh.numbers("theta_offset", [0.0] * 6, length=6, lo=-math.pi, hi=math.pi)
    dh.done()
    raw_limits = a.raw("joint_limits_deg")
    if not isinstance(raw_limits, list) or len(raw_limits) != 6:
        raise a.error("joint_limits_deg", "expected 6 [min, max] pairs")
    limits = []
    for i, pair in enumerate(raw_limits):
        lr = ConfigReader({"j": pair}, a.key("joint_limits_deg"), source)
        lo_d, hi_d = lr.interval("j", lo=-720.0, hi=720.0)
        del i
        limits.append((math.radians(lo_d), math.radians(hi_d)))
    arm = ArmConfig(
        model=a.string("model"),
        dh_a=dh_a,
        dh_alpha=dh_alpha,
        dh_d=dh_d,
        dh_theta_offset=dh_off,
        joint_limits=tuple(limits),
        link_masses_kg=a.numbers("link_masses_kg", length=6, lo=0.0, hi=100.0),
        max_joint_jump=math.radians(a.number("max_joint_jump_deg", 90.0, lo=1.0, hi=360.0)),
    )
    a.done()

    f = top.section("frames")
    m2a = f.section("mobile2arm_base")
    m2a_xyz = _xyz(m2a)
    m2a_yaw = math.radians(m2a.number("yaw_deg", 0.0, lo=-180.0, hi=180.0))
    m2a.done()
    t2c = f.section("tool2camera")
    t2c_xyz = _xyz(t2c, -1.0, 1.0)
    pitch = math.radians(t2c.number("pitch_deg", lo=-90.0, hi=90.0))
    t2c.done()
    f2t = f.section("flange2tcp")
    f2t_xyz = (
        f2t.number("x", 0.0, lo=-1.0, hi=1.0),
        f2t.number("y", 0.0, lo=-1.0, hi=1.0),
        f2t.number("z", lo=0.0, hi=1.0),
    )
    f2t.done()
    f.done()
    frames = FramesConfig(m2a_xyz, m2a_yaw, t2c_xyz, pitch, f2t_xyz)

    e = top.section("envelope")
    envelope = EnvelopeConfig(
        x=e.interval("x", lo=-3.0, hi=3.0),
        y=e.interval("y", lo=-3.0, hi=3.0),
        z=e.interval("z", lo=-3.0, hi=3.0),
    )
    e.done()

    g = top.section("gripper")
    stroke = g.interval("stroke_mm", lo=0.0, hi=500.0)
    force = g.interval("force_n", lo=0.0, hi=2000.0)
    gripper = GripperConfig(
        model=g.string("model"),
        stroke_mm=stroke,
        force_n=force,
        default_force_n=g.number("default_force_n", lo=force[0], hi=force[1]),
        speed_mm_s=g.interval("speed_mm_s", lo=0.0, hi=1000.0),
        finger_width_mm=g.number("finger_width_mm", lo=1.0, hi=200.0),
        finger_thickness_mm=g.number("finger_thickness_mm", lo=1.0, hi=100.0),
        finger_depth_mm=g.number("finger_depth_mm", lo=1.0, hi=200.0),
        clearance_mm=g.number("clearance_mm", lo=0.0, hi=100.0),
        palm_width_mm=g.number("palm_width_mm", 92.0, lo=1.0, hi=500.0),
        palm_height_mm=g.number("palm_height_mm", 64.0, lo=1.0, hi=500.0),
        palm_setback_mm=g.number("palm_setback_mm", 55.0, lo=0.0, hi=500.0),
    )
    g.done()

    s = top.section("speeds")
    speeds = SpeedsConfig(
        linear_m_s=s.number("linear_m_s", lo=0.001, hi=3.0),
        linear_acc_m_s2=s.number("linear_acc_m_s2", lo=0.001, hi=10.0),
        joint_rad_s=s.number("joint_rad_s", lo=0.001, hi=6.3),
        joint_acc_rad_s2=s.number("joint_acc_rad_s2", lo=0.001, hi=40.0),
        base_m_s=s.number("base_m_s", lo=0.01, hi=2.0),
        base_acc_m_s2=s.number("base_acc_m_s2", lo=0.01, hi=5.0),
        base_yaw_rad_s=s.number("base_yaw_rad_s", lo=0.01, hi=3.0),
    )
    s.done()

    c = top.section("camera")
    camera = CameraConfig(
        model=c.string("model"),
        width=c.integer("width", lo=16, hi=8192),
        height=c.integer("height", lo=16, hi=8192),
        fovy_deg=c.number("fovy_deg", lo=1.0, hi=179.0),
        baseline_m=c.number("baseline_m", lo=0.0, hi=1.0),
        depth_range_m=c.interval("depth_range_m", lo=0.0, hi=100.0),
        housing_mm=_triple(
            c.numbers("housing_mm", [175.0, 32.0, 30.0], length=3, lo=1.0, hi=1000.0)
        ),
        housing_back_mm=c.number("housing_back_mm", 18.0, lo=-500.0, hi=500.0),
    )
    c.done()
    top.done()
    return RobotConfig(name, arm, frames, envelope, gripper, speeds, camera)


def _triple(v: tuple[float, ...]) -> tuple[float, float, float]:
    """A 3-tuple (the reader checked the length)."""
    return (float(v[0]), float(v[1]), float(v[2]))
