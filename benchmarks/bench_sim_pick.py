"""Wall time of the simulated task: one pick-and-place, and one Level 1 trial.

    python benchmarks/bench_sim_pick.py [--seed 5]

Prints the figures of issue 3's speed targets (one pick-and-place < 20 s of wall time,
the Level 1 benchmark with one trial < 5 min on 2 cores) with the CPU they ran on.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from lightgrasp.bench.hardware import hardware_report
from lightgrasp.bench.runner import BenchOptions, run_benchmark
from lightgrasp.bench.simtask import build_sim_task
from lightgrasp.config.items import load_item_catalogue
from lightgrasp.config.robot import load_robot_config
from lightgrasp.config.task import load_task_config
from lightgrasp.config.world import load_world_config
from lightgrasp.sim import make_scene


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=5)
    args = ap.parse_args()
    rc, tc, wc, cat = (
        load_robot_config(),
        load_task_config(),
        load_world_config(),
        load_item_catalogue(),
    )
    hw = hardware_report()
    print(f"CPU: {hw.get('cpu_model')} ({hw.get('cpu_affinity')} usable cores)")

    t0 = time.perf_counter()
    scene = make_scene(1, args.seed, cat, wc)
    sim = build_sim_task(rc, tc, wc, cat, scene)
    world, task = sim.world, sim.task
    t_build = time.perf_counter() - t0
    item = scene.items[0].name
    s0, t1 = world.sim_time, time.perf_counter()
    res = task.run_item(item)
    wall, sim = time.perf_counter() - t1, world.sim_time - s0
    ok = world.delivered(item)
    world.close()
    print(f"world build: {t_build:.2f} s")
    print(
        f"one pick-and-place ({item}): {wall:.2f} s wall for {sim:.1f} s simulated "
        f"({sim / wall:.1f}x real time), outcome {res.outcome.value}, delivered={ok}"
    )

    with tempfile.TemporaryDirectory() as tmp:
        opts = BenchOptions(
            levels=(1,),
            trials=1,
            seed=args.seed,
            perception="oracle",
            out_dir=Path(tmp),
            show_progress=False,
        )
        t2 = time.perf_counter()
        data = run_benchmark(
            opts, robot_cfg=rc, task_cfg=tc, world_cfg=wc, catalogue=cat, argv=["bench"]
        )
        t_l1 = time.perf_counter() - t2
    rate = data["levels"]["1"]["summary"]["success_rate"]
    print(f"Level 1 benchmark, 1 trial (6 items): {t_l1:.1f} s wall, success {rate:.0%}")


if __name__ == "__main__":
    main()
