"""``lightgrasp hw record``: save camera frames with depth and the camera pose (no motion).

    lightgrasp hw record --out DIR [--frames N] [--every S] [--side left|right|both]
                         [--config HW.yaml | --replay FOLDER | --sim [--level L --seed S]]

The source: the camera and arm of the hardware YAML (default; the arm through ur_rtde's
receive interface only), a replay folder (``--replay``: re-record it, joints from its
frames), or the simulator (``--sim``: a benchmark scene, the arm in the observe pose;
its instance labels are saved too). Writes replay frames (docs/realdata.md).
"""

from __future__ import annotations

import argparse
import os
from contextlib import ExitStack
from pathlib import Path
from typing import Any

from lightgrasp.errors import InputError


def register_record(hsub: Any) -> None:
    """Add ``hw record`` to the ``hw`` subcommands."""
    rec = hsub.add_parser(
        "record",
        help="save camera frames + depth + camera pose (FK) as replay folders (no motion)",
        description="Grab frames from the camera with the arm's joints read before and "
        "after each grab, and write them as replay frames with intrinsics, cam2flange, q, "
        "flange2base and cam2base. Nothing is commanded: the arm is read through the "
        "receive interface only. Pre-label them with `lightgrasp dataset prelabel`.",
    )
    rec.add_argument("--out", required=True, type=Path, help="recording folder (created)")
    rec.add_argument("--frames", type=int, default=10, help="captures to take (10)")
    rec.add_argument("--every", type=float, default=1.0, help="seconds between captures (1)")
    rec.add_argument("--side", default="left", help="left, right or both (left)")
    rec.add_argument("--prefix", default="rec", help="frame name prefix (rec)")
    src = rec.add_mutually_exclusive_group()
    src.add_argument("--config", type=Path, default=None, help="hardware YAML "
                     "(default: configs/robot-real.yaml)")  # fmt: skip
    src.add_argument("--replay", type=Path, default=None, help="re-record a replay folder")
    src.add_argument("--sim", action="store_true", help="record the simulated camera")
    rec.add_argument("--level", type=int, default=1, help="--sim: benchmark level (1)")
    rec.add_argument("--seed", type=int, default=1, help="--sim: scene seed (1)")
    rec.add_argument("--items", default=None, help="--sim: comma list of items")
    rec.add_argument("--no-labels", action="store_true", help="--sim: do not save labels")
    rec.set_defaults(func=run_record)


def run_record(args: argparse.Namespace) -> int:
    from lightgrasp.hardware.recorder import RecordOptions, parse_sides, record_frames

    opts = RecordOptions(
        frames=args.frames, every_s=args.every, sides=parse_sides(args.side), prefix=args.prefix
    )
    if args.out.exists() and not args.out.is_dir():
        raise InputError(f"--out {args.out} exists and is not a folder")
    with ExitStack() as stack:
        camera, joints, arm_model, base = _source(args, stack)
        frames = record_frames(
            camera, joints, arm_model, args.out, opts, base=base,
            labels=not args.no_labels, on_frame=_print_frame,
        )  # fmt: skip
    moving = sum(f.moving for f in frames)
    print(
        f"recorded {len(frames)} frames to {args.out} ({moving} with the arm moving); "
        "nothing was commanded"
    )
    return 0


def _print_frame(rec: Any) -> None:
    warn = f"  WARNING: the arm moved {rec.arm_moved_rad:.4f} rad during the grab" * rec.moving
    print(f"{rec.path.name}{warn}", flush=True)


def _source(args: argparse.Namespace, stack: ExitStack) -> tuple[Any, Any, Any, Any]:
    """(camera, joint reader, arm model, base pose reader or None) for the chosen source."""
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.kinematics import arm_from_config

    if args.sim:
        return _sim_source(args, stack)
    if args.replay is not None:
        from lightgrasp.hardware.recorder import ReplayJoints
        from lightgrasp.hardware.replay import ReplayCamera

        camera = ReplayCamera(args.replay)
        model = arm_from_config(load_robot_config().arm)
        return camera, ReplayJoints(camera), model, None
    from lightgrasp.config.hardware import load_hardware_config
    from lightgrasp.hardware.factory import make_camera
    from lightgrasp.hardware.recorder import ReceiveOnlyUR

    hw = load_hardware_config(args.config)
    robot_cfg = load_robot_config(hw.robot_config)
    real_camera = make_camera(hw, robot_cfg)
    stack.callback(getattr(real_camera, "close", lambda: None))
    arm = ReceiveOnlyUR.connect(hw.arm)
    stack.callback(arm.close)
    return real_camera, arm, arm_from_config(robot_cfg.arm), None


def _sim_source(args: argparse.Namespace, stack: ExitStack) -> tuple[Any, Any, Any, Any]:
    os.environ.setdefault("MUJOCO_GL", "egl")
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.sim import DepthNoise, SimWorld, make_scene
    from lightgrasp.sim.devices import SimArm, SimBase

    robot_cfg, world_cfg = load_robot_config(), load_world_config()
    catalogue = load_item_catalogue()
    items = [s.strip() for s in args.items.split(",") if s.strip()] if args.items else None
    scene = make_scene(args.level, args.seed, catalogue, world_cfg, items=items)
    world = stack.enter_context(
        SimWorld(robot_cfg, world_cfg, catalogue, scene, depth_noise=DepthNoise(seed=args.seed))
    )
    base = SimBase(world)
    return world.camera, SimArm(world), world.arm_model, base.pose
