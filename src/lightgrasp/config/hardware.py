"""The real-hardware configuration (``configs/robot-real.yaml``) as frozen dataclasses.

Device addresses, ports, timeouts, the camera to use and the IK source of the UR
adapter. The robot model, task and site map stay in their own files; this one names
them (paths relative to the hardware YAML). Loaded strictly like every other config:
unknown keys are errors that name the key.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lightgrasp.config.loader import ConfigReader, load_yaml

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "robot-real.yaml"

IK_SOURCES = ("ours", "controller", "both")
CAMERA_TYPES = ("zed", "realsense", "replay")
PERCEPTION_KINDS = ("auto", "model", "mask_files")


@dataclass(frozen=True)
class URConfig:
    """UR e-series through ur_rtde (RTDE on port 30004 of ``host``)."""

    enabled: bool
    host: str
    frequency_hz: float  # RTDE frequency; -1 = ur_rtde's default (500 Hz on e-series)
    ik_source: str  # ours | controller | both
    ik_tolerance_rad: float  # both: largest joint disagreement accepted
    fk_tolerance_m: float  # both / hw check: our FK vs the controller's TCP pose
    stop_deceleration: float  # stopL (m/s^2) and stopJ (rad/s^2)


@dataclass(frozen=True)
class RobotiqCalibration:
    """POS <-> width: ``pos_open`` is fully open (``stroke_mm``), ``pos_closed`` shut."""

    pos_open: int = 0
    pos_closed: int = 255
    stroke_mm: float = 85.0


@dataclass(frozen=True)
class RobotiqConfig:
    """Robotiq 2F-85 through its URCap socket (ASCII SET / GET on ``port``)."""

    enabled: bool
    host: str
    port: int
    timeout_s: float  # one request -> reply
    motion_timeout_s: float  # open / close / activate until the fingers settle
    poll_s: float
    speed_mm_s: float  # default finger speed
    force_n: tuple[float, float]  # FOR 0 .. FOR 255
    speed_range_mm_s: tuple[float, float]  # SPE 0 .. SPE 255
    calibration: RobotiqCalibration


@dataclass(frozen=True)
class MiRMissionConfig:
    """The MiR mission that drives to a coordinate: its GUID and parameter ids."""

    guid: str
    param_x: str
    param_y: str
    param_yaw: str
    priority: int
    param_speed: str = "speed"  # mission variable of a "Set planner settings" max speed


@dataclass(frozen=True)
class MiRConfig:
    """MiR100 REST API v2.0.0 at ``http://host:port/api/v2.0.0/``."""

    enabled: bool
    host: str
    port: int
    user: str
    password: str = field(repr=False)  # used when ``password_env`` is unset or empty
    password_env: str  # environment variable holding the password ("" = none)
    timeout_s: float  # one HTTP request
    poll_s: float  # mission queue polling period
    move_timeout_s: float
    goal_tolerance_m: float
    goal_tolerance_rad: float
    orientation_units: str  # deg | rad, of /status position.orientation and the yaw param
    move_mission: MiRMissionConfig

    @property
    def base_url(self) -> str:
        return f"http://{self.host}:{self.port}/api/v2.0.0/"

    def resolve_password(self) -> str | None:
        """The password: ``$password_env`` when set there, else ``password`` (None: none)."""
        if self.password_env and self.password_env in os.environ:
            return os.environ[self.password_env]
        return self.password or None


@dataclass(frozen=True)
class CameraDeviceConfig:
    """Which camera: ZED (pyzed.sl), RealSense (pyrealsense2) or a folder replay."""

    type: str
    cam2flange_pose: tuple[float, ...] | None  # UR pose; None = robot config tool2camera
    timeout_s: float
    zed_serial: int  # 0 = the first ZED found
    zed_resolution: str  # sl.RESOLUTION name (VGA = 672 x 376)
    zed_depth_mode: str  # sl.DEPTH_MODE name
    zed_fps: int
    realsense_serial: str
    realsense_size: tuple[int, int]
    realsense_fps: int
    realsense_bag: str  # a .bag recording to play back instead of a device ("" = device)
    replay_folder: str


@dataclass(frozen=True)
class PerceptionSourceConfig:
    kind: str  # auto | model | mask_files
    model_dir: str  # "" = the perception package's default (models/ or $LIGHTGRASP_MODELS)
    pipeline: str  # "" = the perception package's default pipeline


@dataclass(frozen=True)
class HardwareConfig:
    name: str
    source: str  # the YAML it came from
    robot_config: Path
    task_config: Path
    world_config: Path
    items_config: Path
    arm: URConfig
    gripper: RobotiqConfig
    base: MiRConfig
    camera: CameraDeviceConfig
    perception: PerceptionSourceConfig
    dry_run_replay: str  # replay folder the dry run uses


def default_hardware_config_path() -> Path:
    return _DEFAULT


def load_hardware_config(path: str | Path | None = None) -> HardwareConfig:
    """Load and validate a hardware YAML (default: the shipped ``configs/robot-real.yaml``)."""
    p = Path(path) if path is not None else _DEFAULT
    return hardware_config_from_dict(load_yaml(p), source=str(p), base_dir=p.resolve().parent)


def _path(r: ConfigReader, name: str, default: str, base_dir: Path) -> Path:
    p = Path(r.string(name, default))
    return Path(os.path.normpath(p if p.is_absolute() else base_dir / p))


def _folder(r: ConfigReader, name: str, base_dir: Path) -> str:
    v = r.string(name, "")
    if not v:
        return ""
    p = Path(v)
    return os.path.normpath(p if p.is_absolute() else base_dir / p)


def _host(r: ConfigReader, name: str = "host") -> str:
    v = r.string(name)
    if not v or any(c.isspace() for c in v) or "/" in v:
        raise r.error(name, f"expected a host name or IP address, got {v!r}")
    return v


def _ur(r: ConfigReader) -> URConfig:
    cfg = URConfig(
        enabled=r.boolean("enabled", True),
        host=_host(r),
        frequency_hz=r.number("frequency_hz", -1.0, lo=-1.0, hi=1000.0),
        ik_source=r.string("ik", "ours", choices=IK_SOURCES),
        ik_tolerance_rad=math.radians(r.number("ik_tolerance_deg", 1.0, lo=0.0, hi=180.0)),
        fk_tolerance_m=r.number("fk_tolerance_mm", 2.0, lo=0.0, hi=1000.0) / 1000.0,
        stop_deceleration=r.number("stop_deceleration", 2.0, lo=0.1, hi=40.0),
    )
    r.done()
    return cfg


def _robotiq(r: ConfigReader) -> RobotiqConfig:
    c = r.section("calibration", optional=True)
    pos_open = c.integer("pos_open", 0, lo=0, hi=255)
    pos_closed = c.integer("pos_closed", 255, lo=0, hi=255)
    if pos_closed <= pos_open:
        raise c.error("pos_closed", f"must be above pos_open ({pos_open}), got {pos_closed}")
    cal = RobotiqCalibration(pos_open, pos_closed, c.number("stroke_mm", 85.0, lo=1.0, hi=500.0))
    c.done()
    speeds = r.interval("speed_range_mm_s", [20.0, 150.0], lo=0.0, hi=1000.0)
    cfg = RobotiqConfig(
        enabled=r.boolean("enabled", True),
        host=_host(r),
        port=r.integer("port", 63352, lo=0, hi=65535),
        timeout_s=r.number("timeout_s", 2.0, lo=0.01, hi=60.0),
        motion_timeout_s=r.number("motion_timeout_s", 5.0, lo=0.05, hi=120.0),
        poll_s=r.number("poll_s", 0.02, lo=0.001, hi=5.0),
        speed_mm_s=r.number("speed_mm_s", speeds[1], lo=speeds[0], hi=speeds[1]),
        force_n=r.interval("force_range_n", [20.0, 235.0], lo=0.0, hi=2000.0),
        speed_range_mm_s=speeds,
        calibration=cal,
    )
    r.done()
    return cfg


def _mir(r: ConfigReader) -> MiRConfig:
    password = r.string("password", "")
    env = r.string("password_env", "")
    m = r.section("move_mission")
    params = m.section("parameters", optional=True)
    mission = MiRMissionConfig(
        guid=m.string("guid"),
        param_x=params.string("x", "x"),
        param_y=params.string("y", "y"),
        param_yaw=params.string("yaw", "orientation"),
        priority=m.integer("priority", 0, lo=0, hi=1000),
        param_speed=params.string("speed", "speed"),
    )
    params.done()
    m.done()
    cfg = MiRConfig(
        enabled=r.boolean("enabled", True),
        host=_host(r),
        port=r.integer("port", 80, lo=0, hi=65535),
        user=r.string("user", "distributor"),
        password=password,
        password_env=env,
        timeout_s=r.number("timeout_s", 5.0, lo=0.01, hi=120.0),
        poll_s=r.number("poll_s", 0.5, lo=0.001, hi=60.0),
        move_timeout_s=r.number("move_timeout_s", 120.0, lo=0.01, hi=3600.0),
        goal_tolerance_m=r.number("goal_tolerance_m", 0.05, lo=0.0, hi=5.0),
        goal_tolerance_rad=math.radians(r.number("goal_tolerance_deg", 3.0, lo=0.0, hi=180.0)),
        orientation_units=r.string("orientation_units", "deg", choices=("deg", "rad")),
        move_mission=mission,
    )
    r.done()
    return cfg


def _camera(r: ConfigReader, base_dir: Path) -> CameraDeviceConfig:
    raw = r.raw("cam2flange", "robot")
    if raw == "robot":
        pose = None
    else:
        pose = r.numbers("cam2flange", length=6, lo=-10.0, hi=10.0)
    z = r.section("zed", optional=True)
    rs = r.section("realsense", optional=True)
    rp = r.section("replay", optional=True)
    size = rs.numbers("size", [640, 480], length=2, lo=16, hi=8192)
    cfg = CameraDeviceConfig(
        type=r.string("type", "zed", choices=CAMERA_TYPES),
        cam2flange_pose=pose,
        timeout_s=r.number("timeout_s", 2.0, lo=0.01, hi=60.0),
        zed_serial=z.integer("serial", 0, lo=0),
        zed_resolution=z.string("resolution", "VGA"),
        zed_depth_mode=z.string("depth_mode", "NEURAL"),
        zed_fps=z.integer("fps", 30, lo=1, hi=120),
        realsense_serial=str(rs.raw("serial", "")),
        realsense_size=(int(size[0]), int(size[1])),
        realsense_fps=rs.integer("fps", 30, lo=1, hi=120),
        realsense_bag=_folder(rs, "bag", base_dir),
        replay_folder=_folder(rp, "folder", base_dir),
    )
    z.done()
    rs.done()
    rp.done()
    r.done()
    if cfg.type == "replay" and not cfg.replay_folder:
        raise r.error("replay", "folder: required for camera type replay")
    return cfg


def hardware_config_from_dict(
    data: dict[str, Any], *, source: str = "hardware config", base_dir: Path | None = None
) -> HardwareConfig:
    """Validate a hardware mapping; relative paths are resolved against ``base_dir``."""
    bd = base_dir if base_dir is not None else Path.cwd()
    top = ConfigReader(data, source=source)
    name = top.string("name")
    robot = _path(top, "robot_config", "robot.yaml", bd)
    task = _path(top, "task_config", "task.yaml", bd)
    world = _path(top, "world_config", "world.yaml", bd)
    items = _path(top, "items_config", "items.yaml", bd)
    arm = _ur(top.section("arm"))
    gripper = _robotiq(top.section("gripper"))
    base = _mir(top.section("base"))
    camera = _camera(top.section("camera"), bd)
    p = top.section("perception", optional=True)
    perception = PerceptionSourceConfig(
        kind=p.string("kind", "auto", choices=PERCEPTION_KINDS),
        model_dir=_folder(p, "model_dir", bd),
        pipeline=p.string("pipeline", ""),
    )
    p.done()
    d = top.section("dry_run", optional=True)
    replay = _folder(d, "replay_folder", bd) or camera.replay_folder
    d.done()
    top.done()
    return HardwareConfig(
        name=name,
        source=source,
        robot_config=robot,
        task_config=task,
        world_config=world,
        items_config=items,
        arm=arm,
        gripper=gripper,
        base=base,
        camera=camera,
        perception=perception,
        dry_run_replay=replay,
    )
