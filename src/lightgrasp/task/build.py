"""The one wiring of devices -> motion gate -> halt switch -> task.

``devices`` is anything with ``arm``, ``gripper``, ``base`` and ``camera`` (a
``SimWorld``, the real or dry-run device bundle of ``lightgrasp.hardware.factory``).
A simulated world also offers ``watch_halt``: its devices then poll the halt signal
between physics steps, and a halt from another thread (the console's STOP) does not
touch the simulator itself. Real drivers are stopped at once from any thread.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.task import TaskConfig
from lightgrasp.kinematics import arm_from_config
from lightgrasp.task.events import EventLog
from lightgrasp.task.gate import GatedArm
from lightgrasp.task.halt import HaltSwitch
from lightgrasp.task.perceivers import Perceiver
from lightgrasp.task.pick import PickAndPlace
from lightgrasp.task.site import Site


def build_task(
    devices: Any,
    *,
    robot_cfg: RobotConfig,
    task_cfg: TaskConfig,
    site: Site,
    perceiver: Perceiver,
    log: EventLog,
    item_masses_kg: Mapping[str, float] | None = None,
    camera: Any = None,
) -> PickAndPlace:
    """The task on ``devices``: every arm command through a :class:`GatedArm`, every
    stop through one :class:`HaltSwitch` (``task.halt_switch``); ``camera`` replaces
    ``devices.camera`` (a wrapper, e.g. the console's frame tap)."""
    model = arm_from_config(robot_cfg.arm)
    gated = GatedArm(devices.arm, robot_cfg, model, log)
    watch = getattr(devices, "watch_halt", None)
    halt = HaltSwitch(arm=gated, base=devices.base, log=log, thread_safe_devices=watch is None)
    if watch is not None:
        watch(halt.is_set)
    return PickAndPlace(
        arm=gated,
        gripper=devices.gripper,
        base=devices.base,
        camera=camera if camera is not None else devices.camera,
        perceiver=perceiver,
        robot_cfg=robot_cfg,
        arm_model=model,
        task_cfg=task_cfg,
        site=site,
        log=log,
        item_masses_kg=item_masses_kg,
        halt=halt,
    )
