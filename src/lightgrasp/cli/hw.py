"""``lightgrasp hw check``: which configured devices answer; changes nothing.

Each enabled device of the hardware YAML is probed with read-only requests: the UR
through RTDE's receive interface only (no control script, no TCP change), the Robotiq
with GET requests only (no activation), the MiR with GET status / missions, the camera
by opening it and reading its settings. Exit 0 when every enabled device is up, 1
otherwise.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from lightgrasp.errors import InputError

DEVICES = ("arm", "gripper", "base", "camera")


def register(sub: argparse._SubParsersAction) -> None:
    hw = sub.add_parser(
        "hw",
        help="real hardware: check which configured devices answer",
        description="Real-hardware utilities (see docs/hardware.md).",
    )
    hsub = hw.add_subparsers(dest="hw_command", metavar="SUBCOMMAND")
    check = hsub.add_parser(
        "check",
        help="connect to each configured device and report what answered (no motion)",
        description="Probe every enabled device of the hardware YAML with read-only "
        "requests and report up / down. Nothing moves, the gripper is not activated, the "
        "controller's TCP is not changed. Exit 0 when all enabled devices are up.",
    )
    check.add_argument("--config", type=Path, default=None, help="hardware YAML "
                       "(default: configs/robot-real.yaml)")  # fmt: skip
    check.add_argument("--only", default=None, help="comma list of arm,gripper,base,camera")
    check.add_argument("--timeout", type=float, default=10.0, help="seconds per device (10)")
    check.add_argument("--json", action="store_true", help="print the report as JSON")
    check.set_defaults(func=run_check)
    hw.set_defaults(func=lambda args: _no_subcommand(hw))


def _no_subcommand(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 2


def _detail_text(detail: dict[str, Any]) -> str:
    return ", ".join(f"{k} {v}" for k, v in detail.items())


def run_check(args: argparse.Namespace) -> int:
    from lightgrasp.config.hardware import load_hardware_config
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.hardware.factory import check_devices
    from lightgrasp.kinematics import arm_from_config

    only = DEVICES
    if args.only:
        only = tuple(s.strip() for s in args.only.split(",") if s.strip())
        bad = [d for d in only if d not in DEVICES]
        if bad or not only:
            raise InputError(f"--only takes {','.join(DEVICES)}, got {args.only!r}")
    if not args.timeout > 0:
        raise InputError(f"--timeout must be > 0, got {args.timeout}")
    hw = load_hardware_config(args.config)
    robot_cfg = load_robot_config(hw.robot_config)
    checks = check_devices(
        hw, robot_cfg, arm_from_config(robot_cfg.arm), only=only, timeout_s=args.timeout
    )
    ok = all(c.up for c in checks if c.enabled)
    if args.json:
        report = {
            "config": hw.source,
            "all_up": ok,
            "devices": [
                {
                    "device": c.device,
                    "driver": c.driver,
                    "address": c.address,
                    "status": c.status,
                    "detail": c.detail,
                    "error": c.error,
                    "elapsed_s": round(c.elapsed_s, 3),
                }
                for c in checks
            ],
        }
        print(json.dumps(report, indent=2))
        return 0 if ok else 1
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"lightgrasp hw check: {hw.name}", show_lines=False)
    for col in ("device", "driver", "address", "status", "answer"):
        table.add_column(col, overflow="fold")
    style = {"up": "green", "down": "red", "disabled": "dim"}
    for c in checks:
        answer = _detail_text(c.detail) if c.up else c.error
        st = f"[{style[c.status]}]{c.status}[/]"
        table.add_row(c.device, c.driver, c.address, st, answer)
    Console(width=140).print(table)
    n_up = sum(c.up for c in checks)
    n_en = sum(c.enabled for c in checks)
    print(f"{n_up} of {n_en} enabled devices up; nothing was moved or changed")
    return 0 if ok else 1
