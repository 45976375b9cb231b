"""The real-hardware configuration (``configs/robot-real.yaml``) as frozen pydantic models.

Device addresses, ports, timeouts, the camera to use and the IK source of the UR
adapter. The robot model, task and site map stay in their own files; this one names
them (paths relative to the hardware YAML). Unknown keys are errors that name the key.
"""

from __future__ import annotations

import math
import os
import typing
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BeforeValidator, Field, ValidationInfo, WithJsonSchema
from pydantic.json_schema import SkipJsonSchema

from lightgrasp.config.loader import load_yaml, validate
from lightgrasp.config.types import (
    Bool,
    FieldError,
    Int,
    Items,
    Num,
    Pair,
    Str,
    config_model,
)

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "robot-real.yaml"

IkSource = Literal["ours", "controller", "both"]
CameraType = Literal["zed", "realsense", "replay"]
PerceptionKind = Literal["auto", "model", "mask_files"]
IK_SOURCES: tuple[str, ...] = typing.get_args(IkSource)
CAMERA_TYPES: tuple[str, ...] = typing.get_args(CameraType)
PERCEPTION_KINDS: tuple[str, ...] = typing.get_args(PerceptionKind)


def _host(v: str) -> str:
    if not v or any(c.isspace() for c in v) or "/" in v:
        raise ValueError(f"expected a host name or IP address, got {v!r}")
    return v


def _resolve(v: str, info: ValidationInfo) -> str:
    """A path relative to the YAML's folder (``context["base_dir"]``, else the cwd)."""
    if not v:
        return ""
    base = Path((info.context or {}).get("base_dir") or Path.cwd())
    p = Path(v)
    return os.path.normpath(p if p.is_absolute() else base / p)


Host = Annotated[Str, AfterValidator(_host)]
Port = Annotated[Int, Field(ge=0, le=65535)]
Folder = Annotated[Str, AfterValidator(_resolve)]
"""A file or folder relative to the hardware YAML; ``""`` = none."""


def _path(v: Any, info: ValidationInfo) -> Path:
    if not isinstance(v, str | Path):
        raise ValueError(f"expected a file path, got {v!r}")
    return Path(_resolve(str(v), info))


ConfigPath = Annotated[Path, BeforeValidator(_path), WithJsonSchema({"type": "string"})]
"""Another config file, relative to the hardware YAML."""


@config_model
class URConfig:
    """UR e-series through ur_rtde (RTDE on port 30004 of ``host``)."""

    enabled: Bool = True
    host: Host
    frequency_hz: Num = Field(-1.0, ge=-1.0, le=1000.0, description="-1 = ur_rtde's default")
    ik_source: IkSource = Field("ours", validation_alias="ik", description="IK of move_l")
    ik_tolerance_deg: Num = Field(1.0, ge=0.0, le=180.0, description="both: joint agreement")
    fk_tolerance_mm: Num = Field(2.0, ge=0.0, le=1000.0, description="our FK vs the controller")
    stop_deceleration: Num = Field(2.0, ge=0.1, le=40.0, description="stopL m/s^2, stopJ rad/s^2")

    @property
    def ik_tolerance_rad(self) -> float:
        return math.radians(self.ik_tolerance_deg)

    @property
    def fk_tolerance_m(self) -> float:
        return self.fk_tolerance_mm / 1000.0


@config_model
class RobotiqCalibration:
    """POS <-> width: ``pos_open`` is fully open (``stroke_mm``), ``pos_closed`` shut."""

    pos_open: Int = Field(0, ge=0, le=255)
    pos_closed: Int = Field(255, ge=0, le=255)
    stroke_mm: Num = Field(85.0, ge=1.0, le=500.0)

    def __post_init__(self) -> None:
        if self.pos_closed <= self.pos_open:
            raise FieldError(
                "pos_closed", f"must be above pos_open ({self.pos_open}), got {self.pos_closed}"
            )


@config_model
class RobotiqConfig:
    """Robotiq 2F-85 through its URCap socket (ASCII SET / GET on ``port``)."""

    enabled: Bool = True
    host: Host
    port: Port = 63352
    timeout_s: Num = Field(2.0, ge=0.01, le=60.0, description="one request -> reply")
    motion_timeout_s: Num = Field(5.0, ge=0.05, le=120.0, description="until the fingers stop")
    poll_s: Num = Field(0.02, ge=0.001, le=5.0)
    speed_mm_s: Num | None = Field(None, description="default: the top of speed_range_mm_s")
    force_n: Annotated[Pair, Items(0.0, 2000.0)] = Field(
        (20.0, 235.0), validation_alias="force_range_n", description="FOR 0 .. FOR 255"
    )
    speed_range_mm_s: Annotated[Pair, Items(0.0, 1000.0)] = Field(
        (20.0, 150.0), description="SPE 0 .. SPE 255"
    )
    calibration: RobotiqCalibration = RobotiqCalibration()

    def __post_init__(self) -> None:
        lo, hi = self.speed_range_mm_s
        v = hi if self.speed_mm_s is None else self.speed_mm_s
        if not lo <= v <= hi:
            side, bound = ("below the minimum", lo) if v < lo else ("above the maximum", hi)
            raise FieldError("speed_mm_s", f"value {v} is {side} {bound}")
        object.__setattr__(self, "speed_mm_s", float(v))


@config_model
class MissionParams:
    """Mission variable names of the "Move to coordinate" action."""

    x: Str = "x"
    y: Str = "y"
    yaw: Str = "orientation"
    speed: Str = Field("speed", description="mission variable of the max speed setting")


@config_model
class MiRMissionConfig:
    """The MiR mission that drives to a coordinate: its GUID and parameter ids."""

    guid: Str
    parameters: MissionParams = MissionParams()
    priority: Int = Field(0, ge=0, le=1000)

    @property
    def param_x(self) -> str:
        return self.parameters.x

    @property
    def param_y(self) -> str:
        return self.parameters.y

    @property
    def param_yaw(self) -> str:
        return self.parameters.yaw

    @property
    def param_speed(self) -> str:
        return self.parameters.speed


@config_model
class MiRConfig:
    """MiR100 REST API v2.0.0 at ``http://host:port/api/v2.0.0/``."""

    enabled: Bool = True
    host: Host
    port: Port = 80
    user: Str = "distributor"
    password: Str = Field("", repr=False, description="used when password_env is unset")
    password_env: Str = Field("", description="environment variable holding the password")
    timeout_s: Num = Field(5.0, ge=0.01, le=120.0, description="one HTTP request")
    poll_s: Num = Field(0.5, ge=0.001, le=60.0, description="mission queue polling period")
    move_timeout_s: Num = Field(120.0, ge=0.01, le=3600.0)
    goal_tolerance_m: Num = Field(0.05, ge=0.0, le=5.0)
    goal_tolerance_deg: Num = Field(3.0, ge=0.0, le=180.0)
    orientation_units: Literal["deg", "rad"] = Field("deg", description="of /status and yaw")
    move_mission: MiRMissionConfig

    @property
    def goal_tolerance_rad(self) -> float:
        return math.radians(self.goal_tolerance_deg)

    @property
    def base_url(self) -> str:
        return f"http://{self.host}:{self.port}/api/v2.0.0/"

    def resolve_password(self) -> str | None:
        """The password: ``$password_env`` when set there, else ``password`` (None: none)."""
        if self.password_env and self.password_env in os.environ:
            return os.environ[self.password_env]
        return self.password or None


@config_model
class ZedConfig:
    serial: Int = Field(0, ge=0, description="0 = the first ZED found")
    resolution: Str = Field("VGA", description="sl.RESOLUTION name (VGA = 672 x 376)")
    depth_mode: Str = Field("NEURAL", description="sl.DEPTH_MODE name")
    fps: Int = Field(30, ge=1, le=120)


@config_model
class RealSenseConfig:
    serial: Annotated[str, BeforeValidator(str)] = ""
    size: Annotated[tuple[Int, Int], Items(16, 8192)] = (640, 480)
    fps: Int = Field(30, ge=1, le=120)
    bag: Folder = Field("", description="a .bag recording to play instead of a device")


@config_model
class ReplayConfig:
    folder: Folder = ""


def _robot_pose(v: Any) -> Any:
    if isinstance(v, str):
        if v != "robot":
            raise ValueError(f"expected 'robot' or a UR pose [x, y, z, rx, ry, rz], got {v!r}")
        return None
    return v


_CAM2FLANGE_SCHEMA = {
    "anyOf": [{"const": "robot"}, {"type": "array", "items": {"type": "number"}, "minItems": 6}],
    "default": "robot",
    "description": "robot = robot.yaml tool2camera; or a UR pose [x, y, z, rx, ry, rz]",
}
Vec6 = tuple[Num, Num, Num, Num, Num, Num]


@config_model
class CameraDeviceConfig:
    """Which camera: ZED (pyzed.sl), RealSense (pyrealsense2) or a folder replay."""

    type: CameraType = "zed"
    cam2flange: Annotated[
        Annotated[Vec6, Items(-10.0, 10.0)] | None,
        BeforeValidator(_robot_pose),
        WithJsonSchema(_CAM2FLANGE_SCHEMA),
    ] = None
    timeout_s: Num = Field(2.0, ge=0.01, le=60.0)
    zed: ZedConfig = ZedConfig()
    realsense: RealSenseConfig = RealSenseConfig()
    replay: ReplayConfig = ReplayConfig()

    def __post_init__(self) -> None:
        if self.type == "replay" and not self.replay.folder:
            raise FieldError("replay", "folder: required for camera type replay")

    @property
    def cam2flange_pose(self) -> tuple[float, ...] | None:
        """UR pose; None = the robot config's tool2camera."""
        return self.cam2flange

    zed_serial = property(lambda self: self.zed.serial)
    zed_resolution = property(lambda self: self.zed.resolution)
    zed_depth_mode = property(lambda self: self.zed.depth_mode)
    zed_fps = property(lambda self: self.zed.fps)
    realsense_serial = property(lambda self: self.realsense.serial)
    realsense_size = property(lambda self: self.realsense.size)
    realsense_fps = property(lambda self: self.realsense.fps)
    realsense_bag = property(lambda self: self.realsense.bag)
    replay_folder = property(lambda self: self.replay.folder)


@config_model
class PerceptionSourceConfig:
    kind: PerceptionKind = "auto"
    model_dir: Folder = Field("", description="'' = models/ or $LIGHTGRASP_MODELS")
    pipeline: Str = Field("", description="'' = the perception package's default")


@config_model
class DryRunConfig:
    replay_folder: Folder = Field("", description="'' = camera.replay.folder")


@config_model
class HardwareConfig:
    name: Str
    source: SkipJsonSchema[Str] = Field("", description="the YAML it came from")
    robot_config: ConfigPath = Field("robot.yaml", validate_default=True)
    task_config: ConfigPath = Field("task.yaml", validate_default=True)
    world_config: ConfigPath = Field("world.yaml", validate_default=True)
    items_config: ConfigPath = Field("items.yaml", validate_default=True)
    arm: URConfig
    gripper: RobotiqConfig
    base: MiRConfig
    camera: CameraDeviceConfig
    perception: PerceptionSourceConfig = PerceptionSourceConfig()
    dry_run: DryRunConfig = DryRunConfig()

    @property
    def dry_run_replay(self) -> str:
        """The replay folder the dry run uses."""
        return self.dry_run.replay_folder or self.camera.replay_folder


def default_hardware_config_path() -> Path:
    return _DEFAULT


def load_hardware_config(path: str | Path | None = None) -> HardwareConfig:
    """Load and validate a hardware YAML (default: the shipped ``configs/robot-real.yaml``)."""
    p = Path(path) if path is not None else _DEFAULT
    return hardware_config_from_dict(load_yaml(p), source=str(p), base_dir=p.resolve().parent)


def hardware_config_from_dict(
    data: dict[str, Any], *, source: str = "hardware config", base_dir: Path | None = None
) -> HardwareConfig:
    """Validate a hardware mapping; relative paths are resolved against ``base_dir``."""
    bd = base_dir if base_dir is not None else Path.cwd()
    body = {**data, "source": source} if isinstance(data, dict) else data
    return validate(HardwareConfig, body, source=source, context={"base_dir": bd})
