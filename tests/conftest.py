"""Shared fixtures: the shipped configs and a simulated world with the real task on top."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import pytest

from lightgrasp.config.items import load_item_catalogue
from lightgrasp.config.robot import load_robot_config
from lightgrasp.config.task import load_task_config
from lightgrasp.config.world import load_world_config
from lightgrasp.kinematics import arm_from_config
from lightgrasp.task import EventLog, GatedArm, OraclePerceiver, PickAndPlace
from lightgrasp.task.site import site_from_world


@dataclass
class Rig:
    world: object
    task: PickAndPlace
    gated: GatedArm
    log: EventLog


@pytest.fixture(scope="session")
def configs():
    return load_robot_config(), load_task_config(), load_world_config(), load_item_catalogue()


@pytest.fixture
def make_rig(configs) -> Iterator:
    from lightgrasp.sim import SimWorld, make_scene

    worlds = []

    def build(level: int = 1, seed: int = 7, items: tuple[str, ...] | None = None) -> Rig:
        rc, tc, wc, cat = configs
        scene = make_scene(level, seed, cat, wc, items=items)
        site = site_from_world(wc)
        world = SimWorld(rc, wc, cat, scene, q_init=site.observe_q_array)
        worlds.append(world)
        log = EventLog(clock=lambda: world.sim_time)
        model = arm_from_config(rc.arm)
        gated = GatedArm(world.arm, rc, model, log)
        task = PickAndPlace(
            arm=gated,
            gripper=world.gripper,
            base=world.base,
            camera=world.camera,
            perceiver=OraclePerceiver(min_pixels=tc.perception.min_mask_pixels),
            robot_cfg=rc,
            arm_model=model,
            task_cfg=tc,
            site=site,
            log=log,
        )
        return Rig(world, task, gated, log)

    yield build
    for w in worlds:
        w.close()
