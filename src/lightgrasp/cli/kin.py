"""``lightgrasp fk`` and ``lightgrasp ik``: UR16e forward / inverse kinematics.

Poses are UR poses ``[x, y, z, rx, ry, rz]`` of the flange in the arm base frame
(metres, rotation vector in radians); joint angles are radians unless ``--deg``.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

import numpy as np

from lightgrasp.config.robot import RobotConfig, load_robot_config
from lightgrasp.errors import InputError
from lightgrasp.geometry.transforms import matrix_to_pose, pose_to_matrix
from lightgrasp.kinematics import (
    arm_from_config,
    check_joints,
    flange2tcp,
    forward,
    inverse,
    inverse_all,
    tool2camera,
)


def register(subparsers: Any) -> None:
    """Add the ``fk`` and ``ik`` subcommands (see :mod:`lightgrasp.cli.main`)."""
    fk = subparsers.add_parser(
        "fk",
        help="forward kinematics: joints -> flange, TCP and left camera poses",
        description="Forward kinematics of the configured arm. Prints the flange pose "
        "[x, y, z, rx, ry, rz] and 4x4 in the arm base frame, and the TCP and left "
        "camera poses.",
    )
    fk.add_argument("q", nargs=6, type=float, metavar="Q", help="joint angles q1..q6")
    _common(fk)
    fk.set_defaults(func=run_fk)

    ik = subparsers.add_parser(
        "ik",
        help="inverse kinematics: flange pose -> nearest (or all) joint solutions",
        description="Closed-form inverse kinematics. The pose is the flange in the arm "
        "base frame: x y z in metres, rx ry rz a rotation vector in radians.",
    )
    ik.add_argument("pose", nargs=6, type=float, metavar="P", help="X Y Z RX RY RZ")
    ik.add_argument(
        "--near",
        nargs=6,
        type=float,
        metavar="Q",
        help="reference joints q1..q6 for the nearest solution (default: all zeros)",
    )
    ik.add_argument("--all", action="store_true", help="print every solution (up to 8)")
    _common(ik)
    ik.set_defaults(func=run_ik)


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--deg", action="store_true", help="joint angles in degrees")
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    parser.add_argument("--config", default=None, help="robot YAML (default: configs/robot.yaml)")


def _config(path: str | None) -> RobotConfig:
    return load_robot_config(path)


def _joints_in(values: list[float], deg: bool, name: str) -> np.ndarray:
    q = check_joints(values, name=name)
    return np.radians(q) if deg else q


def _joints_out(q: np.ndarray, deg: bool) -> list[float]:
    return [float(v) for v in (np.degrees(q) if deg else q)]


def _fmt(values: list[float]) -> str:
    return "[" + ", ".join(f"{v: .6f}" for v in values) + "]"


def run_fk(args: argparse.Namespace) -> int:
    cfg = _config(args.config)
    arm = arm_from_config(cfg.arm)
    q = _joints_in(args.q, args.deg, "joint angles")
    flange2base = forward(q, arm)
    out = {
        "q": _joints_out(q, args.deg),
        "unit": "deg" if args.deg else "rad",
        "flange_pose": matrix_to_pose(flange2base).tolist(),
        "flange2base": flange2base.tolist(),
        "tcp_pose": matrix_to_pose(flange2base @ flange2tcp(cfg)).tolist(),
        "camera_left_pose": matrix_to_pose(flange2base @ tool2camera(cfg, "left")).tolist(),
    }
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{arm.name} q ({out['unit']}): {_fmt(out['q'])}")
    print(f"flange pose [x, y, z, rx, ry, rz]: {_fmt(out['flange_pose'])}")
    print("flange2base:")
    for row in flange2base:
        print("  " + _fmt(row.tolist()))
    print(f"TCP pose:         {_fmt(out['tcp_pose'])}")
    print(f"left camera pose: {_fmt(out['camera_left_pose'])}")
    return 0


def run_ik(args: argparse.Namespace) -> int:
    cfg = _config(args.config)
    arm = arm_from_config(cfg.arm)
    pose = np.asarray(args.pose, dtype=float)
    if not np.all(np.isfinite(pose)):
        raise InputError(f"pose must be 6 finite numbers, got {args.pose}")
    flange2base = pose_to_matrix(pose)
    unit = "deg" if args.deg else "rad"
    if args.all:
        solutions = inverse_all(flange2base, arm)
        rows = [_joints_out(q, args.deg) for q in solutions]
        if args.json:
            print(json.dumps({"pose": pose.tolist(), "unit": unit, "solutions": rows}))
        else:
            print(f"{len(rows)} solutions ({unit}, each joint wrapped into (-pi, pi]):")
            for i, row in enumerate(rows):
                print(f"  {i}: {_fmt(row)}")
        return 0
    near = np.zeros(6) if args.near is None else _joints_in(args.near, args.deg, "--near")
    q = inverse(flange2base, near, arm)
    if args.json:
        print(json.dumps({"pose": pose.tolist(), "unit": unit, "q": _joints_out(q, args.deg)}))
    else:
        print(f"q ({unit}) nearest {_fmt(_joints_out(near, args.deg))}:")
        print(f"  {_fmt(_joints_out(q, args.deg))}")
    return 0


__all__ = ["register", "run_fk", "run_ik"]
