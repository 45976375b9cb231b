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
        help="real hardware: check the devices, record camera frames",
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
    cal = hsub.add_parser(
        "calibrate-gripper",
        help="MOVES THE FINGERS: measure the 2F-85's open and closed POS, write them",
        description="Activate the gripper (reset handshake), open to the stop, close to "
        "the stop with nothing between the fingers, and write the measured POS values to "
        "gripper.calibration.pos_open / pos_closed of the hardware YAML. The fingers move: "
        "keep hands and objects clear. Asks for a typed 'yes' unless --yes.",
    )
    cal.add_argument("--config", type=Path, default=None, help="hardware YAML to update")
    cal.add_argument("--yes", action="store_true", help="do not ask before moving the fingers")
    cal.add_argument("--no-write", action="store_true", help="measure and print only")
    cal.set_defaults(func=run_calibrate)
    faults = hsub.add_parser(
        "faults",
        help="real-path fault campaign on the device doubles (nothing real moves)",
        description="Run the real drivers and task against the UR / Robotiq / MiR "
        "doubles with a fault injected mid-pick (STOP mid moveJ / moveL, each device's "
        "connection dropped, gripper fault, MiR e-stop, UR protective and safeguard "
        "stop) and print whether each ended halted, arm stopped, base paused, with no "
        "command after the halt. Exit 0 when every case passes.",
    )
    faults.add_argument("--case", action="append", default=None, help="run only this case")
    faults.add_argument("--latency-runs", type=int, default=0,
                        help="also measure STOP -> stopJ/stopL over this many runs")  # fmt: skip
    faults.set_defaults(func=run_faults)
    from lightgrasp.cli.record import register_record

    register_record(hsub)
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


def write_gripper_calibration(path: Path, pos_open: int, pos_closed: int) -> None:
    """Set gripper.calibration.pos_open / pos_closed in the YAML at ``path``, keeping its
    comments (line edit inside the gripper section; ConfigError when it has no such
    lines), then reload it to prove the values took."""
    import re

    from lightgrasp.config.hardware import load_hardware_config
    from lightgrasp.errors import ConfigError
    from lightgrasp.io import atomic_write_text

    lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    section, done = "", set()
    for i, ln in enumerate(lines):
        top = re.match(r"^([A-Za-z_]\w*):", ln)
        if top:
            section = top.group(1)
        m = re.match(r"^(\s+)(pos_open|pos_closed):\s*\d+(.*)$", ln.rstrip("\n"))
        if section == "gripper" and m:
            value = pos_open if m.group(2) == "pos_open" else pos_closed
            lines[i] = f"{m.group(1)}{m.group(2)}: {value}{m.group(3)}\n"
            done.add(m.group(2))
    if done != {"pos_open", "pos_closed"}:
        raise ConfigError(f"{path}: no gripper.calibration pos_open / pos_closed lines to update")
    atomic_write_text(path, "".join(lines))
    cal = load_hardware_config(path).gripper.calibration
    if (cal.pos_open, cal.pos_closed) != (pos_open, pos_closed):
        raise ConfigError(f"{path}: calibration written but read back as {cal}")


def run_calibrate(args: argparse.Namespace) -> int:
    from lightgrasp.config.hardware import default_hardware_config_path, load_hardware_config
    from lightgrasp.hardware.robotiq import RobotiqGripper, calibrate
    from lightgrasp.task.real import confirm

    path = args.config if args.config is not None else default_hardware_config_path()
    hw = load_hardware_config(path)
    g = hw.gripper
    print(f"calibrate-gripper: {g.host}:{g.port}; the fingers will open and close fully")
    if not args.yes and not confirm("type 'yes' to move the fingers: "):
        print("not confirmed: nothing sent")
        return 1
    gripper = RobotiqGripper.connect(g)
    try:
        cal = calibrate(gripper)
    finally:
        gripper.close_link()
    print(f"measured: pos_open {cal.pos_open}, pos_closed {cal.pos_closed}")
    if not args.no_write:
        write_gripper_calibration(Path(path), cal.pos_open, cal.pos_closed)
        print(f"wrote gripper.calibration to {path}")
    return 0


def run_faults(args: argparse.Namespace) -> int:
    import numpy as np

    from lightgrasp.bench.realpath import CASES, campaign, stop_latency, table

    cases = tuple(args.case) if args.case else CASES
    bad = [c for c in cases if c not in CASES]
    if bad:
        raise InputError(f"--case must be one of {', '.join(CASES)}; got {bad[0]!r}")
    if args.latency_runs < 0:
        raise InputError(f"--latency-runs must be >= 0, got {args.latency_runs}")
    results = campaign(cases)
    print(table(results))
    ok = all(r.ok for r in results)
    print(f"{sum(r.ok for r in results)} of {len(results)} cases ended halted, arm stopped, "
          "base paused, 0 commands after the halt")  # fmt: skip
    if args.latency_runs:
        lat = np.asarray(stop_latency(args.latency_runs)) * 1000.0
        print(
            f"STOP -> stopJ/stopL sent: {len(lat)} runs, median {np.median(lat):.2f} ms, "
            f"p99 {np.percentile(lat, 99):.2f} ms, max {lat.max():.2f} ms"
        )
        ok = ok and float(np.percentile(lat, 99)) < 50.0
    return 0 if ok else 1
