"""The "how to add an item / a robot" recipes of docs/DESIGN.md, each done here."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest
import yaml

from lightgrasp.config.items import default_items_path, item_catalogue_from_dict
from lightgrasp.config.robot import default_robot_config_path, robot_config_from_dict
from lightgrasp.task import Outcome

TEA_BOX = {
    "level": 1,
    "display_name": "Tea box",
    "mass_g": 90,
    "mass_source": "a typical retail tea box (recipe test)",
    "friction": 0.6,
    "poses": ["upright"],
    "color": "#2e7d32",
    "parts": [{"shape": "box", "size_mm": [55, 70, 110], "pos_mm": [0, 0, 55]}],
}


def _yaml(path) -> dict:
    with open(path, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def test_recipe_add_an_item(configs) -> None:
    """Recipe: one entry under ``items:`` in configs/items.yaml; no code."""
    from lightgrasp.bench.simtask import build_sim_task
    from lightgrasp.sim import make_scene

    robot, task_cfg, world_cfg, _ = configs
    data = _yaml(default_items_path())
    data["items"]["tea_box"] = TEA_BOX
    catalogue = item_catalogue_from_dict(data, source="items + tea_box")
    scene = make_scene(1, 11, catalogue, world_cfg, items=("tea_box",))
    with build_sim_task(robot, task_cfg, world_cfg, catalogue, scene) as sim:
        res = sim.task.run_item("tea_box")
        assert res.outcome is Outcome.DELIVERED, res.reason
        assert sim.world.delivered("tea_box")


def test_recipe_add_a_robot(configs) -> None:
    """Recipe: a robot YAML (here the UR16e's sibling UR10e: a2, a3 differ), observe
    joints for it in the world YAML, drivers behind the hardware Protocols (here the
    simulator built from that YAML), then the one factory ``build_task``: the same task
    picks with the other arm."""
    from lightgrasp.bench.simtask import build_sim_task
    from lightgrasp.kinematics import arm_from_config, flange2tcp, forward
    from lightgrasp.sim import make_scene
    from lightgrasp.task.geometry import ik_near

    _, task_cfg, world_cfg, catalogue = configs
    data = copy.deepcopy(_yaml(default_robot_config_path()))
    data["name"] = "ur10e-mir100-2f85-zed2i"
    data["arm"]["model"] = "UR10e"
    data["arm"]["dh"]["a"] = [0.0, -0.6127, -0.57155, 0.0, 0.0, 0.0]
    ur10e = robot_config_from_dict(data, source="robot.yaml as UR10e")
    # the observe joints of configs/world.yaml: the UR16e's observe TCP, solved for the UR10e
    robot16 = configs[0]
    q16 = np.asarray(world_cfg.robot.observe_q, float)
    tcp = forward(q16, arm_from_config(robot16.arm)) @ flange2tcp(robot16)
    q10 = ik_near(tcp, q16, ur10e, arm_from_config(ur10e.arm))
    robot_at = dataclasses.replace(
        world_cfg.robot, observe_q_deg=tuple(math.degrees(float(v)) for v in q10)
    )
    world10 = dataclasses.replace(world_cfg, robot=robot_at)
    scene = make_scene(1, 11, catalogue, world10, items=("soup_can",))
    with build_sim_task(ur10e, task_cfg, world10, catalogue, scene) as sim:
        assert sim.task.model.chain.a[1] == pytest.approx(-0.6127)
        res = sim.task.run_item("soup_can")
        assert res.outcome is Outcome.DELIVERED, res.reason
        assert sim.world.delivered("soup_can")
