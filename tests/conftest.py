"""Shared fixtures: the shipped configs and a simulated world with the real task on top."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import pytest

from lightgrasp.config.items import load_item_catalogue
from lightgrasp.config.robot import load_robot_config
from lightgrasp.config.task import load_task_config
from lightgrasp.config.world import load_world_config
from lightgrasp.task import EventLog, GatedArm, PickAndPlace


@dataclass
class Rig:
    world: object
    task: PickAndPlace
    gated: GatedArm
    log: EventLog


@pytest.fixture(scope="session", autouse=True)
def _precision_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """``precision: auto`` remembers its timings in the test session's own file (child
    processes inherit it), not in the user's cache."""
    with pytest.MonkeyPatch.context() as mp:
        path = tmp_path_factory.mktemp("precision") / "precision.json"
        mp.setenv("LIGHTGRASP_PRECISION_CACHE", str(path))
        yield


@pytest.fixture(scope="session")
def configs():
    return load_robot_config(), load_task_config(), load_world_config(), load_item_catalogue()


@pytest.fixture
def make_rig(configs) -> Iterator:
    from lightgrasp.bench.simtask import build_sim_task
    from lightgrasp.sim import make_scene

    worlds = []

    def build(level: int = 1, seed: int = 7, items: tuple[str, ...] | None = None) -> Rig:
        rc, tc, wc, cat = configs
        sim = build_sim_task(rc, tc, wc, cat, make_scene(level, seed, cat, wc, items=items))
        worlds.append(sim.world)
        return Rig(sim.world, sim.task, sim.gated, sim.log)

    yield build
    for w in worlds:
        w.close()
