"""The task on the real robot (or a dry run): what ``lightgrasp pick`` / ``pack``, the
console and the ROS node share.

The same :class:`~lightgrasp.task.PickAndPlace` that runs in the simulator drives the
devices built from the hardware YAML (``configs/robot-real.yaml``). Before the first
item the gripper is activated and opened, the arm goes to the observe joints and the
base to the start pose of the site map. ``--dry-run`` swaps in the dry-run devices over
a replay camera (``lightgrasp.hardware.dryrun``) and prints every command (UR poses and
joints, gripper lines, base missions) without moving anything.

Perception: a model perceiver when one is installed; until then (and for replay
frames in any case) :class:`MaskFilePerceiver`, which reads the instance labels a
replay frame ships. The simulator's oracle is never used on hardware.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.errors import InputError, ModelNotInstalledError, PerceptionError
from lightgrasp.hardware.protocols import Frame, HardwareError
from lightgrasp.task import EventLog, ItemNotFoundError, ItemObservation
from lightgrasp.task.outcomes import Outcome
from lightgrasp.task.perceivers import box_of
from lightgrasp.task.pick import AttemptResult


class MaskFilePerceiver:
    """Item masks from the instance labels shipped with replay frames.

    A replay frame's ``S_labels.png`` (pixel value k = item ``names[k]``) gives the
    wanted item's mask and every other labelled item as obstacles; a frame without
    labels raises :class:`PerceptionError`. For offline and dry runs only: a live
    camera has no label files.
    """

    name = "mask_files"

    def __init__(self, camera: Any, *, min_pixels: int = 150) -> None:
        self.camera = camera
        self.min_pixels = int(min_pixels)

    def observe(
        self, frame: Frame, item: str, *, min_confidence: float | None = None
    ) -> ItemObservation:
        from lightgrasp.hardware.replay import read_labels

        rec = self.camera.record_for(frame)
        labels = read_labels(rec)
        if labels is None:
            raise PerceptionError(f"replay frame {rec.stem} ships no labels for mask_files")
        if labels.shape != frame.depth.shape:
            raise PerceptionError(f"replay frame {rec.stem}: labels and depth differ in size")
        ids = [k for k, v in rec.names.items() if v == item]
        mask = np.isin(labels, ids) if ids else np.zeros(labels.shape, bool)
        n = int(mask.sum())
        if n < self.min_pixels:
            raise ItemNotFoundError(f"{item} not in {rec.stem} ({n} px < {self.min_pixels})")
        return ItemObservation(item, mask, (labels > 0) & ~mask, 1.0, box_of(mask))


class EchoLog(EventLog):
    """The task's event log that also prints state changes and verdicts as notes."""

    def __init__(self, printer: Any) -> None:
        super().__init__()
        self._p = printer
        self.listeners: list[Any] = []  # callables(event dict), e.g. the ROS status topic

    def add(self, kind: str, **fields: Any) -> dict[str, Any]:
        ev = super().add(kind, **fields)
        for listener in self.listeners:
            listener(ev)
        note = self._p.note
        if kind == "state":
            note(f"-- {ev['state']}")
        elif kind == "detection":
            P = ", ".join(f"{v:.3f}" for v in ev["P_base"])
            note(f"   {ev['item']}: {ev['pixels']} px, centre ({P}) m in the arm base frame")
        elif kind == "gripper":
            held = "object held" if ev["object_detected"] else "no object"
            note(f"   gripper {ev['command']}: {held}, {ev['width_mm']:.1f} mm")
        elif kind == "grasp":
            cmd = ", ".join(f"{v:.4f}" for v in ev["command"])
            note(f"   grasp {ev['posture']} / {ev['strategy']}: TCP [{cmd}]")
        elif kind in ("fallback", "halt", "recover_failed"):
            note(f"   {kind}: {', '.join(f'{k}={v}' for k, v in fields.items())}")
        elif kind == "gate" and ev.get("verdict") == "refused":
            note(f"   gate refused {ev['command']}: {ev['reason']}")
        elif kind == "outcome":
            note(f"== {ev['item']}: {ev['outcome']} {ev['reason']}".rstrip())
        return ev


@dataclass
class RealRun:
    """Everything one pick / pack session needs, built from the hardware YAML."""

    task: Any
    devices: Any
    log: EchoLog
    printer: Any
    site: Any
    robot_cfg: Any
    catalogue: Any

    def close(self) -> None:
        self.devices.close()


def _model_perceiver(hw: Any, task_cfg: Any) -> Any:
    """The ONNX detector + segmenter (ModelNotInstalledError when the files are missing)."""
    from lightgrasp.task.model_perceiver import ModelPerceiver

    kw: dict[str, Any] = {"models_dir": hw.perception.model_dir or None}
    if hw.perception.pipeline:
        kw["pipeline"] = hw.perception.pipeline
    return ModelPerceiver.from_task_config(task_cfg, **kw)


def make_perceiver(hw: Any, task_cfg: Any, camera: Any, kind: str | None = None) -> Any:
    """``model``: the ONNX models; ``mask_files``: a replay frame's labels; ``auto``: the
    models when their files exist, else the labels of a replay camera."""
    from lightgrasp.hardware.replay import ReplayCamera

    kind = kind or hw.perception.kind
    is_replay = isinstance(camera, ReplayCamera)
    if kind == "model":
        return _model_perceiver(hw, task_cfg)
    if kind == "auto":
        try:
            return _model_perceiver(hw, task_cfg)
        except (ModelNotInstalledError, ImportError) as exc:
            if not is_replay:
                raise ModelNotInstalledError(
                    f"perception auto: no model for the live camera ({exc}); install the "
                    "models, or use a replay camera whose frames ship labels"
                ) from None
    if not is_replay:
        raise InputError("perception mask_files needs a replay camera (camera.type: replay)")
    return MaskFilePerceiver(camera, min_pixels=task_cfg.perception.min_mask_pixels)


def build_run(
    config: str | Path | None,
    *,
    dry_run: bool,
    replay: str | Path | None = None,
    stream: Any = None,
    perception: str | None = None,
) -> RealRun:
    """Load the configs, build the devices (real or dry run) and the task on top."""
    from lightgrasp.config.hardware import load_hardware_config
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.hardware.dryrun import CommandPrinter
    from lightgrasp.hardware.factory import build_devices, build_dry_run
    from lightgrasp.kinematics import arm_from_config
    from lightgrasp.task.build import build_task
    from lightgrasp.task.site import site_from_world

    hw = load_hardware_config(config)
    robot_cfg = load_robot_config(hw.robot_config)
    task_cfg = load_task_config(hw.task_config)
    site = site_from_world(load_world_config(hw.world_config))
    catalogue = load_item_catalogue(hw.items_config)
    model = arm_from_config(robot_cfg.arm)
    printer = CommandPrinter(stream)
    if dry_run:
        folder = replay if replay is not None else hw.dry_run_replay
        if not folder:
            raise InputError("--dry-run needs a replay folder (--replay or dry_run.replay_folder)")
        devices = build_dry_run(
            hw,
            robot_cfg,
            model,
            printer=printer,
            q0=site.observe_q_array,
            start=site.start,
            replay_folder=folder,
        )
    else:
        if replay is not None or hw.camera.type == "replay":
            raise InputError(
                "a replay camera with the real devices would move the robot on recorded "
                "images: use --dry-run (or a live camera)"
            )
        devices = build_devices(hw, robot_cfg, model, start=site.start, printer=printer)
    log = EchoLog(printer)
    task = build_task(
        devices,
        robot_cfg=robot_cfg,
        task_cfg=task_cfg,
        site=site,
        perceiver=make_perceiver(hw, task_cfg, devices.camera, perception),
        log=log,
        item_masses_kg=catalogue.masses_kg(),
    )
    return RealRun(task, devices, log, printer, site, robot_cfg, catalogue)


def prepare(run: RealRun) -> None:
    """Activate and open the gripper, arm to the observe joints, base to the start."""
    t, s = run.task, run.robot_cfg.speeds
    run.printer.note("-- prepare")
    activate = getattr(run.devices.gripper, "activate", None)
    if activate is not None:
        activate()
    run.devices.gripper.open()
    res = t.arm.move_j(
        run.site.observe_q_array, speed=s.joint_rad_s, acceleration=s.joint_acc_rad_s2
    )
    if not res.completed:
        raise HardwareError(f"arm could not reach the observe joints: {res.reason}")
    res = run.devices.base.move_to(run.site.start)
    if not res.completed:
        raise HardwareError(f"base could not reach the start pose: {res.reason}")


def run_item(run: RealRun, item: str) -> AttemptResult:
    """One attempt; a device error mid-task halts the robot and is a critical error."""
    select = getattr(run.devices.camera, "select_item", None)
    if select is not None:
        select(item)  # a replay plays the frames recorded for this item
    try:
        return run.task.run_item(item)
    except KeyboardInterrupt:  # Ctrl-C: the one halt path, then let the CLI end
        run.task.halt("operator interrupt (Ctrl-C)", source="cli")
        raise
    except HardwareError as exc:  # outside the state machine (e.g. selecting the replay)
        run.task.halt(f"hardware error: {exc}", outcome=Outcome.CRITICAL_ERROR, source="device")
        run.log.add("outcome", item=item, outcome="critical_error", reason=str(exc))
        return AttemptResult(item=item, outcome=Outcome.CRITICAL_ERROR, reason=str(exc))


def result_summary(res: AttemptResult) -> dict[str, Any]:
    out: dict[str, Any] = {
        "item": res.item,
        "outcome": res.outcome.value,
        "reason": res.reason,
        "states": res.states,
        "exec_time_s": res.exec_time_s,
    }
    if res.grasp is not None:
        g = res.grasp
        out["grasp"] = {
            "tcp_pose": [round(float(v), 5) for v in g.command],
            "posture": g.posture,
            "strategy": g.strategy,
            "opening_mm": round(g.opening_width_m * 1000.0, 1),
        }
    return out


def annotated_image(res: AttemptResult) -> np.ndarray | None:
    """The near frame (RGB) with the mask contour, PCA axes and the grasp, or None."""
    from lightgrasp.errors import LightgraspError
    from lightgrasp.perception import draw_pose, estimate_pose

    near = res.near
    if near is None:
        return None
    try:
        pose2d = res.grasp.pose2d if res.grasp is not None else estimate_pose(near.observation.mask)
    except LightgraspError:
        return None
    return draw_pose(
        near.frame.rgb,
        pose2d,
        grasp=res.grasp,
        intrinsics=near.frame.intrinsics,
        cam2base=near.cam2base,
        order="rgb",
    )


def read_order(path: Path) -> list[str]:
    """Item names from a YAML / JSON list (or ``{items: [...]}``) or one name a line."""
    import yaml

    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read the order file {path}: {exc}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        data = None
    if isinstance(data, dict):
        data = data.get("items")
    if not isinstance(data, list):
        lines = (ln.split("#", 1)[0].strip() for ln in text.splitlines())
        data = [ln for ln in lines if ln]
    items = [str(x).strip() for x in data if str(x).strip()]
    if not items:
        raise InputError(f"order file {path} names no items")
    return items
