"""A sweep on a local Ray cluster on 127.0.0.1 whose worker is killed mid-run gives the
serial run's attempts (Ray re-runs the dead worker's job)."""

from __future__ import annotations

import functools
import os
import sys
from pathlib import Path

import pytest

import lightgrasp
from lightgrasp.bench.executor import ExecutorSpec
from lightgrasp.bench.sweep import SweepConfigs, SweepGrid, run_sweep
from lightgrasp.bench.trial import run_trial

ray = pytest.importorskip("ray", reason="the cluster extra (ray) is not installed")

TIMES = {"exec_time_s", "perception_times_s", "wall_time_s", "cycle_time_s"}
GRID = SweepGrid(seeds=(921, 922), levels=(1,), trials=1, items=("soup_can", "cereal"))


def kill_own_worker_once(marker: Path, victim: tuple[int, int], job):
    """Run the trial, then, the first time the ``victim`` (seed, trial) comes up, kill
    this worker process before the result is returned: the work is lost mid-run."""
    result = run_trial(job)
    if (job.seed, job.trial) == victim and not marker.exists():
        marker.write_text(str(os.getpid()))
        os._exit(9)
    return result


def _attempts(doc: dict) -> list[dict]:
    return [
        {k: v for k, v in r.items() if k not in TIMES} for c in doc["cells"] for r in c["trials"]
    ]


@pytest.fixture
def local_cluster():
    """A Ray head on 127.0.0.1 owned by this test (ray.shutdown stops exactly it)."""
    src = str(Path(lightgrasp.__file__).resolve().parents[1])
    path = os.pathsep.join([src, *filter(None, os.environ.get("PYTHONPATH", "").split(":"))])
    env = {"PYTHONPATH": path, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    # the killer job lives in this test module: ship it by value to the Ray workers
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    ray.init(
        address="local",  # a new head of our own, never a cluster already on this machine
        _node_ip_address="127.0.0.1",
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        runtime_env={"env_vars": env},
    )
    try:
        yield
    finally:
        ray.shutdown()
        ray.cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def test_ray_sweep_with_a_killed_worker_matches_the_serial_run(
    local_cluster, configs, tmp_path
) -> None:
    rc, tc, wc, cat = configs
    cfg = SweepConfigs(robot_cfg=rc, task_cfg=tc, world_cfg=wc, catalogues={"default": cat})
    marker = tmp_path / "killed"
    killer = functools.partial(kill_own_worker_once, marker, (922, 1))
    on_ray = run_sweep(
        GRID,
        cfg,
        tmp_path / "ray",
        executor=ExecutorSpec(ray=True, retries=2),
        show_progress=False,
        job_fn=killer,
    )
    assert marker.is_file() and int(marker.read_text()) != os.getpid()  # a Ray worker died
    serial = run_sweep(GRID, cfg, tmp_path / "serial", show_progress=False)
    assert len(_attempts(serial)) == 4
    assert _attempts(on_ray) == _attempts(serial)
    assert [c["successes"] for c in on_ray["cells"]] == [c["successes"] for c in serial["cells"]]
    assert on_ray["meta"]["executor"] == "ray (local cluster)"
