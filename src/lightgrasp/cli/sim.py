"""``lightgrasp sim render``: images of a benchmark scene from the simulated robot.

Builds the scene of ``--level`` / ``--seed``, puts the robot at its start pose (or
``--base-x/--base-y/--base-yaw-deg``) with the arm in the observe configuration
(``robot.observe_q_deg`` in configs/world.yaml) and writes, per camera side:
``<side>_rgb.png``, ``<side>_depth.npy`` (float32 metres, NaN invalid),
``<side>_depth.png`` (colour map), ``<side>_seg.png`` (one colour per item), plus
``overview.png`` and ``scene.json`` (item names, poses, footprints).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.errors import InputError


def register(subparsers: Any) -> None:
    """Add ``sim`` with its ``render`` subcommand (see :mod:`lightgrasp.cli.main`)."""
    sim = subparsers.add_parser(
        "sim",
        help="simulated world: render a benchmark scene",
        description="The MuJoCo benchmark world (shelf, table, mobile manipulator).",
    )
    sub = sim.add_subparsers(dest="sim_command", metavar="SUBCOMMAND")
    render = sub.add_parser(
        "render",
        help="write camera images (RGB, depth, segmentation) and an overview of a scene",
        description="Render a benchmark scene from the robot's eye-in-hand stereo camera "
        "in the observe configuration, plus an overview image.",
    )
    render.add_argument("--level", type=int, default=1, help="benchmark level (1-3)")
    render.add_argument("--seed", type=int, default=0, help="scene seed (default 0)")
    render.add_argument("--out", required=True, help="output directory (created)")
    render.add_argument("--side", choices=("left", "right", "both"), default="both")
    render.add_argument("--base-x", type=float, default=None, help="base x (m)")
    render.add_argument("--base-y", type=float, default=None, help="base y (m)")
    render.add_argument("--base-yaw-deg", type=float, default=None, help="base yaw (deg)")
    render.add_argument(
        "--items", default=None, help="comma-separated item names instead of the level's"
    )
    render.add_argument("--noise", action="store_true", help="apply the depth noise model")
    render.add_argument("--shadows", action="store_true", help="render shadows (slower)")
    render.add_argument("--robot-config", default=None, help="robot YAML")
    render.add_argument("--world-config", default=None, help="world YAML")
    render.add_argument("--items-config", default=None, help="item catalogue YAML")
    render.set_defaults(func=run_render)
    sim.set_defaults(func=lambda args: _no_subcommand(sim))


def _no_subcommand(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 2


def depth_colormap(depth: np.ndarray, lo: float | None = None, hi: float = 3.0) -> np.ndarray:
    """Depth (NaN invalid) -> BGR uint8 colour image (turbo, near = red, ``hi`` metres
    and beyond = blue); invalid pixels black."""
    import cv2

    valid = np.isfinite(depth)
    out = np.zeros(depth.shape + (3,), np.uint8)
    if not valid.any():
        return out
    lo = float(np.nanpercentile(depth, 1)) if lo is None else lo
    scaled = np.clip((np.nan_to_num(depth, nan=hi) - lo) / max(hi - lo, 1e-6), 0.0, 1.0)
    img = cv2.applyColorMap((255 * (1.0 - scaled)).astype(np.uint8), cv2.COLORMAP_TURBO)
    out[valid] = img[valid]
    return out


def segmentation_colormap(ids: np.ndarray) -> np.ndarray:
    """Instance ids (0 background) -> BGR uint8, one fixed bright colour per id."""
    palette = np.array(
        [
            [0, 0, 0],
            [40, 39, 214],
            [44, 160, 44],
            [180, 119, 31],
            [14, 127, 255],
            [189, 103, 148],
            [34, 189, 188],
            [194, 119, 227],
            [75, 86, 140],
            [207, 190, 23],
            [127, 127, 127],
        ],
        np.uint8,
    )
    return palette[np.where(ids > 0, (ids - 1) % (len(palette) - 1) + 1, 0)]


def run_render(args: argparse.Namespace) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.sim import DepthNoise, SimWorld, make_scene

    robot_cfg = load_robot_config(args.robot_config)
    world_cfg = load_world_config(args.world_config)
    catalogue = load_item_catalogue(args.items_config)
    items = [s.strip() for s in args.items.split(",") if s.strip()] if args.items else None
    scene = make_scene(args.level, args.seed, catalogue, world_cfg, items=items)
    base = _render_base_pose(args, world_cfg.robot.start)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create output directory {out}: {exc}") from None
    sides = ("left", "right") if args.side == "both" else (args.side,)
    noise = DepthNoise(seed=args.seed) if args.noise else None
    with SimWorld(
        robot_cfg,
        world_cfg,
        catalogue,
        scene,
        base_pose=base,
        depth_noise=noise,
        render_shadows=args.shadows,
    ) as world:
        for side in sides:
            _write_side(world, side, out)
        _write_rgb(out / "overview.png", world.render_overview())
        info = _scene_info(world, scene, base, world_cfg.robot.observe_q)
        (out / "scene.json").write_text(json.dumps(info, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {len(sides) * 4 + 2} files to {out}")
    return 0


def _render_base_pose(args: argparse.Namespace, start: Any) -> Any:
    """The robot's start pose with the --base-x / --base-y / --base-yaw-deg overrides."""
    from lightgrasp.hardware.protocols import BasePose

    return BasePose(
        start.x if args.base_x is None else args.base_x,
        start.y if args.base_y is None else args.base_y,
        start.yaw if args.base_yaw_deg is None else math.radians(args.base_yaw_deg),
    )


def _write_rgb(path: Path, rgb: np.ndarray) -> None:
    import cv2

    cv2.imwrite(str(path), rgb[:, :, ::-1])


def _write_side(world: Any, side: str, out: Path) -> None:
    """Capture one camera side and write its RGB, depth and instance images."""
    import cv2

    t0 = time.perf_counter()
    frame = world.camera.capture(side)
    dt = time.perf_counter() - t0
    _write_rgb(out / f"{side}_rgb.png", frame.rgb)
    np.save(out / f"{side}_depth.npy", frame.depth)
    cv2.imwrite(str(out / f"{side}_depth.png"), depth_colormap(frame.depth))
    if frame.ground_truth is None:
        raise InputError(f"the simulated {side} camera returned no instance labels")
    ids = frame.ground_truth.instance_ids
    cv2.imwrite(str(out / f"{side}_seg.png"), segmentation_colormap(ids))
    visible = sorted(frame.ground_truth.names[k] for k in np.unique(ids) if k > 0)
    print(
        f"{side}: {frame.rgb.shape[1]}x{frame.rgb.shape[0]} captured in "
        f"{dt * 1000:.0f} ms; items visible: {', '.join(visible) or 'none'}"
    )


def _scene_info(world: Any, scene: Any, base: Any, observe_q: Any) -> dict[str, Any]:
    """scene.json: the level, seed, base pose and each item's settled pose."""
    return {
        "level": scene.level,
        "seed": scene.seed,
        "base_pose": {"x": base.x, "y": base.y, "yaw": base.yaw},
        "observe_q": list(observe_q),
        "items": [
            {
                "name": p.name,
                "pose": p.pose,
                "position": list(world.item_pose(p.name)[0]),
                "quat": list(world.item_pose(p.name)[1]),
                "footprint": list(p.footprint),
            }
            for p in scene.items
        ],
    }
