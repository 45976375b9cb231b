"""Importing lightgrasp and its hardware adapters imports no driver library."""

from __future__ import annotations

import subprocess
import sys

DRIVERS = ("rtde_control", "rtde_receive", "pyrealsense2", "httpx", "rclpy", "pyzed")
MODULES = (
    "lightgrasp",
    "lightgrasp.hardware.ur",
    "lightgrasp.hardware.robotiq",
    "lightgrasp.hardware.mir",
    "lightgrasp.hardware.cameras",
    "lightgrasp.hardware.factory",
    "lightgrasp.hardware.dryrun",
    "lightgrasp.hardware.loopback",
    "lightgrasp.cli.hw",
    "lightgrasp.cli.real",
    "lightgrasp.task.real",
    "lightgrasp.ros",
)


def test_no_driver_is_imported_at_import_time() -> None:
    code = (
        "import importlib, sys\n"
        f"for m in {MODULES!r}: importlib.import_module(m)\n"
        f"print(sorted(d for d in {DRIVERS!r} if sys.modules.get(d) is not None))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
