"""The real task on a simulated robot: a ``SimWorld`` with the task of
:func:`lightgrasp.task.build.build_task` on top."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from lightgrasp.config.items import ItemCatalogue
from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.task import TaskConfig
from lightgrasp.config.world import WorldConfig
from lightgrasp.task import EventLog, GatedArm, OraclePerceiver, PickAndPlace
from lightgrasp.task.build import build_task
from lightgrasp.task.site import site_from_world


@dataclass
class SimTask:
    """A simulated world with the task on top; close it (or use ``with``) when done."""

    world: Any  # lightgrasp.sim.SimWorld
    task: PickAndPlace
    gated: GatedArm
    log: EventLog

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> SimTask:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def build_sim_task(
    robot_cfg: RobotConfig,
    task_cfg: TaskConfig,
    world_cfg: WorldConfig,
    catalogue: ItemCatalogue,
    scene: Any,
    *,
    perceiver: Any = None,
    camera: Any = None,
) -> SimTask:
    """World from ``scene`` with the arm in the observe pose, and the task on it
    (oracle perception unless ``perceiver`` is given; ``camera`` wraps the sim camera)."""
    from lightgrasp.sim import SimWorld

    site = site_from_world(world_cfg)
    world = SimWorld(robot_cfg, world_cfg, catalogue, scene, q_init=site.observe_q_array)
    log = EventLog(clock=lambda: world.sim_time)
    task = build_task(
        world,
        robot_cfg=robot_cfg,
        task_cfg=task_cfg,
        site=site,
        perceiver=perceiver or OraclePerceiver(min_pixels=task_cfg.perception.min_mask_pixels),
        log=log,
        item_masses_kg=catalogue.masses_kg(),
        camera=camera(world) if camera is not None else None,
    )
    return SimTask(world, task, task.arm, log)
