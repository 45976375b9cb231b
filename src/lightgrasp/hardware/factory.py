"""Devices from a hardware config: the real drivers, the dry-run set, the read-only check.

``build_devices(hw, robot_cfg, arm_model)`` connects the arm, gripper, base and camera
the hardware YAML names (a disabled base becomes a :class:`FixedBase`: a UR on a table).
``build_dry_run(...)`` gives the dry-run devices over a replay camera.
``check_devices(...)`` is ``lightgrasp hw check``: each enabled device is probed with
read-only requests, each in its own thread with a deadline, and reported up or down.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.config.hardware import HardwareConfig
from lightgrasp.config.robot import RobotConfig
from lightgrasp.errors import ConfigError, LightgraspError
from lightgrasp.geometry import pose_to_matrix
from lightgrasp.hardware.protocols import (
    Arm,
    BasePose,
    Camera,
    Gripper,
    HardwareError,
    MobileBase,
    MotionResult,
)
from lightgrasp.kinematics import ArmModel, tool2camera


class FixedBase:
    """``MobileBase`` for an arm without a mobile base: stays at ``pose``, refuses moves."""

    def __init__(self, pose: BasePose) -> None:
        self._pose = pose

    def pose(self) -> BasePose:
        return self._pose

    def move_to(self, goal: BasePose) -> MotionResult:
        same = abs(goal.x - self._pose.x) < 1e-6 and abs(goal.y - self._pose.y) < 1e-6
        return MotionResult(True, "") if same else MotionResult(False, "no_mobile_base")

    def stop(self) -> None:
        pass


@dataclass
class Devices:
    arm: Arm
    gripper: Gripper
    base: MobileBase
    camera: Camera
    dry_run: bool = False
    printer: Any = None
    extra: dict[str, Any] = field(default_factory=dict)

    def close(self) -> None:
        for dev in (self.camera, self.base, self.arm):
            closer = getattr(dev, "close", None)
            if closer is not None:
                try:
                    closer()
                except (LightgraspError, RuntimeError, OSError):
                    pass
        link_closer = getattr(self.gripper, "close_link", None)
        if link_closer is not None:
            link_closer()


def cam2flange_for(hw: HardwareConfig, robot_cfg: RobotConfig) -> dict[str, np.ndarray]:
    """Camera -> flange per side: the robot config's ``tool2camera`` or the hardware
    YAML's ``camera.cam2flange`` UR pose (then used for both sides)."""
    pose = hw.camera.cam2flange_pose
    if pose is None:
        return {s: tool2camera(robot_cfg, s) for s in ("left", "right")}
    T = pose_to_matrix(np.asarray(pose, dtype=float))
    return {"left": T, "right": T}


def make_camera(
    hw: HardwareConfig, robot_cfg: RobotConfig, *, replay_folder: str | Path | None = None
) -> Camera:
    """The configured camera (not opened yet); ``replay_folder`` forces a replay."""
    from lightgrasp.hardware.cameras import RealSenseCamera, ReplayCamera, ZedCamera

    c = hw.camera
    if replay_folder is not None or c.type == "replay":
        folder = replay_folder if replay_folder is not None else c.replay_folder
        return ReplayCamera(folder)
    c2f = cam2flange_for(hw, robot_cfg)
    if c.type == "zed":
        return ZedCamera(
            cam2flange=c2f,
            serial=c.zed_serial,
            resolution=c.zed_resolution,
            depth_mode=c.zed_depth_mode,
            fps=c.zed_fps,
            depth_range=robot_cfg.camera.depth_range_m,
        )
    return RealSenseCamera(
        cam2flange=c2f["left"],
        serial=c.realsense_serial,
        size=c.realsense_size,
        fps=c.realsense_fps,
        bag=c.realsense_bag,
        timeout_s=c.timeout_s,
        depth_range=robot_cfg.camera.depth_range_m,
    )


def build_devices(
    hw: HardwareConfig,
    robot_cfg: RobotConfig,
    arm_model: ArmModel,
    *,
    start: BasePose,
    printer: Any = None,
) -> Devices:
    """Connect the real devices (HardwareError naming the one that failed); with a
    ``printer`` (:class:`~lightgrasp.hardware.dryrun.CommandPrinter`) every command sent
    is also printed."""
    from lightgrasp.hardware.mir import MiRBase
    from lightgrasp.hardware.robotiq import RobotiqGripper
    from lightgrasp.hardware.ur import URArm

    for name, dev in (("arm", hw.arm), ("gripper", hw.gripper)):
        if not dev.enabled:
            raise ConfigError(f"{hw.source}: {name}.enabled is false: pick needs the {name}")
    camera = make_camera(hw, robot_cfg)
    opened: list[Any] = []
    try:

        def echo(device: str) -> Any:
            return None if printer is None else printer.for_device(device)

        arm = URArm.connect(hw.arm, arm_model, echo=echo("arm"))
        opened.append(arm)
        gripper = RobotiqGripper.connect(hw.gripper, echo=echo("gripper"))
        opened.append(gripper)
        base: MobileBase = (
            MiRBase.connect(hw.base, echo=echo("base"), max_speed_m_s=robot_cfg.speeds.base_m_s)
            if hw.base.enabled
            else FixedBase(start)
        )
    except HardwareError:
        for dev in opened:
            getattr(dev, "close", getattr(dev, "close_link", lambda: None))()
        raise
    return Devices(arm, gripper, base, camera, printer=printer)


def build_dry_run(
    hw: HardwareConfig,
    robot_cfg: RobotConfig,
    arm_model: ArmModel,
    *,
    printer: Any,
    q0: np.ndarray,
    start: BasePose,
    replay_folder: str | Path,
) -> Devices:
    """Dry-run arm, gripper and base (:mod:`lightgrasp.hardware.dryrun`) + a replay camera.

    The arm starts at the replay's recorded joints and the base at its recorded pose
    when the first frame carries them, else at ``q0`` / ``start``.
    """
    from lightgrasp.hardware.cameras import ReplayCamera
    from lightgrasp.hardware.dryrun import DryRunBase, DryRunGripper, dry_run_arm

    camera = ReplayCamera(replay_folder)
    q_rec, base_rec = camera.initial_state()
    q_init = q_rec if q_rec is not None else q0
    base_init = base_rec if base_rec is not None else start
    arm = dry_run_arm(hw.arm, arm_model, q_init, printer)
    gripper = DryRunGripper(hw.gripper, printer, clearance_mm=robot_cfg.gripper.clearance_mm)
    base = DryRunBase(hw.base, base_init, printer, max_speed_m_s=robot_cfg.speeds.base_m_s)
    return Devices(arm, gripper, base, camera, dry_run=True, printer=printer)


# ---------------------------------------------------------------------------- check


@dataclass(frozen=True)
class DeviceCheck:
    device: str
    driver: str
    address: str
    enabled: bool
    up: bool
    detail: dict[str, Any]
    error: str = ""
    elapsed_s: float = 0.0

    @property
    def status(self) -> str:
        return "disabled" if not self.enabled else ("up" if self.up else "down")


def _with_deadline(fn: Any, timeout_s: float) -> dict[str, Any]:
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["value"] = fn()
        except Exception as exc:  # noqa: BLE001 - reported, never raised
            box["error"] = exc

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(timeout_s)
    if t.is_alive():
        raise HardwareError(f"no answer within {timeout_s:g} s")
    if "error" in box:
        raise box["error"]
    return box["value"]


def _camera_probe(hw: HardwareConfig, robot_cfg: RobotConfig) -> dict[str, Any]:
    cam = make_camera(hw, robot_cfg)
    try:
        info = dict(cam.describe())  # type: ignore[attr-defined]
        info["sides"] = [s for s in ("left", "right") if cam.available(s)]  # type: ignore[arg-type]
        return info
    finally:
        cam.close()  # type: ignore[attr-defined]


def check_devices(
    hw: HardwareConfig,
    robot_cfg: RobotConfig,
    arm_model: ArmModel,
    *,
    only: tuple[str, ...] = ("arm", "gripper", "base", "camera"),
    timeout_s: float = 10.0,
) -> list[DeviceCheck]:
    """Probe every configured device read-only (no motion, no activation, no TCP change)."""
    from lightgrasp.hardware import mir, robotiq, ur

    c = hw.camera
    cam_addr = {
        "replay": c.replay_folder,
        "zed": f"serial {c.zed_serial or 'any'}",
        "realsense": c.realsense_bag or f"serial {c.realsense_serial or 'any'}",
    }[c.type]
    plan = [
        ("arm", "ur_rtde", f"{hw.arm.host}:30004", hw.arm.enabled,
         lambda: ur.probe(hw.arm, arm_model)),
        ("gripper", "robotiq-urcap", f"{hw.gripper.host}:{hw.gripper.port}", hw.gripper.enabled,
         lambda: robotiq.probe(hw.gripper)),
        ("base", "mir-rest-v2", hw.base.base_url, hw.base.enabled,
         lambda: mir.probe(hw.base)),
        ("camera", c.type, cam_addr, True, lambda: _camera_probe(hw, robot_cfg)),
    ]  # fmt: skip
    out = []
    for name, driver, addr, enabled, fn in plan:
        if name not in only:
            continue
        if not enabled:
            out.append(DeviceCheck(name, driver, addr, False, False, {}))
            continue
        t0 = time.monotonic()
        try:
            detail = _with_deadline(fn, timeout_s)
            out.append(
                DeviceCheck(name, driver, addr, True, True, detail, "", time.monotonic() - t0)
            )
        except Exception as exc:  # noqa: BLE001 - a down device is a result, not a crash
            msg = str(exc).strip().replace("\n", " ") or type(exc).__name__
            out.append(DeviceCheck(name, driver, addr, True, False, {}, msg, time.monotonic() - t0))
    return out
