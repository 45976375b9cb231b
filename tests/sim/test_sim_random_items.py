"""Procedural items in the simulator: every level's row fits the board and the items rest
stably where the scene generator puts them."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.config.random_items import random_catalogue
from lightgrasp.config.robot import load_robot_config
from lightgrasp.config.world import load_world_config
from lightgrasp.sim.scene import make_scene

WORLD = load_world_config()


@pytest.mark.parametrize("seed", [1, 5, 12, 17])
def test_each_level_fits_the_shelf_row(seed):
    rc = random_catalogue(seed, 16, row_length_m=WORLD.shelf.row.length)
    for level, n in zip((1, 2, 3), (6, 5, 5), strict=True):
        for trial in (1, 2):
            scene = make_scene(level, seed * 1000 + level * 100 + trial, rc.catalogue, WORLD)
            assert len(scene.items) == n


@pytest.mark.parametrize("level", [1, 2, 3])
def test_random_items_rest_stably_on_the_board(level):
    pytest.importorskip("mujoco")
    from lightgrasp.sim import SimWorld

    rc = random_catalogue(8, 16)
    scene = make_scene(level, 8000 + level * 100 + 1, rc.catalogue, WORLD)
    world = SimWorld(load_robot_config(), WORLD, rc.catalogue, scene, settle_s=0.3)
    try:
        before = {n: world.item_pose(n) for n in scene.names()}
        world.step_seconds(1.0)
        for n in scene.names():
            p, q = world.item_pose(n)
            assert np.linalg.norm(p - before[n][0]) < 0.003, n
            assert abs(float(np.dot(q, before[n][1]))) > 1 - 1e-4, n
            assert world.item_on_shelf(n), n
    finally:
        world.close()
