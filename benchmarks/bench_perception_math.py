"""Milliseconds per call of the perception math on 672 x 376 ray-cast shelf frames.

Run: ``python benchmarks/bench_perception_math.py [N]`` (default N = 200 calls per
scene). Per scene: estimate_pose, classify_posture (depth rule) and plan_grasp (which
repeats the posture internally) timed separately, and the pipeline a caller runs,
``estimate_pose`` then ``plan_grasp(pose2d=...)``. Prints median and p90.
"""

from __future__ import annotations

import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from lightgrasp.config import load_robot_config
from lightgrasp.config.robot import GripperConfig
from lightgrasp.perception import classify_posture, estimate_pose, plan_grasp
from lightgrasp.perception.synthetic import SHELF_TOP_Z, Box, Cylinder, shelf_scene

Z0 = SHELF_TOP_Z
SCENES = {
    "can upright (centroid)": (
        [(1, Cylinder((0.55, 0, Z0 + 0.061), 0.033, 0.122))],
        (0.55, 0, Z0 + 0.061),
    ),
    "soap lying (top)": (
        [(1, Box((0.55, 0, Z0 + 0.015), (0.06, 0.09, 0.03), yaw_deg=30))],
        (0.55, 0, Z0 + 0.015),
    ),
    "jug (shifted to neck)": (
        [
            (1, Box((0.55, 0, Z0 + 0.06), (0.07, 0.10, 0.12))),
            (1, Cylinder((0.55, 0, Z0 + 0.155), 0.02, 0.07)),
        ],
        (0.55, 0, Z0 + 0.08),
    ),
    "can + neighbour (rotated_90)": (
        [
            (1, Cylinder((0.55, 0, Z0 + 0.061), 0.033, 0.122)),
            (2, Cylinder((0.55, 0.06, Z0 + 0.061), 0.02, 0.122)),
        ],
        (0.55, 0, Z0 + 0.061),
    ),
}


def cpu_name() -> str:
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def time_ms(fn: Callable[[], object], n: int) -> np.ndarray:
    fn()  # warm-up
    out = np.empty(n)
    for i in range(n):
        t0 = time.perf_counter_ns()
        fn()
        out[i] = (time.perf_counter_ns() - t0) / 1e6
    return out


def bench_scene(name: str, objects: list, target: tuple, gripper: GripperConfig, n: int) -> None:
    s = shelf_scene(objects, target=target)
    mask, others = s.labels == 1, s.labels >= 2
    ob = others if others.any() else None
    k, c2b, depth = s.intrinsics, s.cam2base, s.depth
    pose = estimate_pose(mask)
    grasp = plan_grasp(mask, depth, k, c2b, gripper=gripper, obstacles=ob, pose2d=pose)
    steps = {
        "estimate_pose": lambda: estimate_pose(mask),
        "classify_posture": lambda: classify_posture(mask, depth, k, c2b, pose2d=pose),
        "plan_grasp (pose given)": lambda: plan_grasp(
            mask, depth, k, c2b, gripper=gripper, obstacles=ob, pose2d=pose
        ),
        "pose + plan_grasp (total)": lambda: plan_grasp(
            mask, depth, k, c2b, gripper=gripper, obstacles=ob, pose2d=estimate_pose(mask)
        ),
    }
    for step, fn in steps.items():
        t = time_ms(fn, n)
        print(f"{name:30s} {step:26s} {np.median(t):10.2f} {np.percentile(t, 90):8.2f}")
    print(f"{'':30s} -> {grasp.strategy}, width {grasp.object_width_m * 1000:.1f} mm")


def main(argv: list[str]) -> int:
    n = int(argv[1]) if len(argv) > 1 else 200
    gripper = load_robot_config().gripper
    print(
        f"perception math, 672x376 frames, {n} calls each; {cpu_name()}, "
        f"numpy {np.__version__}, python {platform.python_version()}"
    )
    print(f"{'scene':30s} {'step':26s} {'median ms':>10s} {'p90 ms':>8s}")
    for name, (objects, target) in SCENES.items():
        bench_scene(name, objects, target, gripper, n)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
