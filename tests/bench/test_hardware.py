"""Hardware report and power meter (RAPL / nvidia-smi, else None -> declared)."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import pytest

from lightgrasp.bench.hardware import (
    PowerMeter,
    hardware_report,
    parse_cgroup_cpu_max,
    parse_cpuinfo,
    parse_gpu_power_line,
    parse_meminfo_total_gb,
    rapl_delta_uj,
    rapl_zones,
    resolve_power,
)

X86_CPUINFO = """processor\t: 0
vendor_id\t: AuthenticAMD
model\t\t: 1
model name\t: AMD EPYC 7B13
physical id\t: 0
core id\t\t: 0

processor\t: 1
model\t\t: 1
model name\t: AMD EPYC 7B13
physical id\t: 0
core id\t\t: 0

processor\t: 2
model name\t: AMD EPYC 7B13
physical id\t: 0
core id\t\t: 1
"""

ARM_CPUINFO = """processor\t: 0
BogoMIPS\t: 62.50
CPU part\t: 0xd42

processor\t: 1
BogoMIPS\t: 62.50

Model\t: NVIDIA Jetson Orin Nano Developer Kit
"""


def test_hardware_report_keys():
    report = hardware_report()
    for key in (
        "cpu_model",
        "cpu_id",
        "cpu_isa",
        "cpu_physical_cores",
        "cpu_logical_cores",
        "cpu_affinity",
        "ram_total_gb",
        "gpu",
        "os",
        "python",
        "packages",
        "power_sources",
    ):
        assert key in report, key
    assert report["cpu_logical_cores"] >= 1 and report["cpu_affinity"] >= 1
    assert report["ram_total_gb"] > 0
    assert report["gpu"] == "none" or isinstance(report["gpu"], list)
    assert "numpy" in report["packages"]
    json.dumps(report)  # goes into results.json as is


def test_parsers():
    x86 = parse_cpuinfo(X86_CPUINFO)
    assert (x86["model"], x86["logical"], x86["physical"]) == ("AMD EPYC 7B13", 3, 2)
    arm = parse_cpuinfo(ARM_CPUINFO)
    assert (arm["model"], arm["logical"], arm["physical"]) == (
        "NVIDIA Jetson Orin Nano Developer Kit", 2, None
    )  # fmt: skip
    assert parse_meminfo_total_gb("MemTotal:       8388608 kB\nMemFree: 1 kB\n") == 8.0
    assert parse_cgroup_cpu_max("200000 100000\n") == 2.0
    assert parse_cgroup_cpu_max("max 100000\n") is None
    assert parse_gpu_power_line("0, 72.31\n") == ("0", 72.31)
    assert parse_gpu_power_line("0, [N/A]") is None
    assert parse_gpu_power_line("") is None


def test_rapl_wraparound():
    assert rapl_delta_uj(100, 250, 1000) == 150
    assert rapl_delta_uj(900, 50, 1000) == 150
    assert rapl_delta_uj(900, 50, None) == 0


def test_power_meter_measures_or_returns_none():
    with PowerMeter(interval_s=0.1) as meter:
        time.sleep(0.3)
    assert meter.duration_s is not None and meter.duration_s >= 0.3
    if meter.watts is None:
        assert meter.source is None
        assert resolve_power(meter, 17.0) == (17.0, "declared")
    else:
        assert math.isfinite(meter.watts) and meter.watts > 0
        assert meter.source.startswith("measured: ")
        assert resolve_power(meter, 17.0) == (meter.watts, meter.source)


def fake_rapl(root: Path, energy_uj: int) -> Path:
    zone = root / "intel-rapl:0"
    zone.mkdir(parents=True, exist_ok=True)
    (zone / "energy_uj").write_text(f"{energy_uj}\n")
    (zone / "max_energy_range_uj").write_text("1000000000\n")
    sub = root / "intel-rapl:0:0"  # a sub-zone (core): must not be counted twice
    sub.mkdir(exist_ok=True)
    (sub / "energy_uj").write_text(f"{energy_uj}\n")
    return zone


def test_power_meter_reads_rapl_counters(tmp_path: Path):
    zone = fake_rapl(tmp_path, 999_000_000)
    assert rapl_zones(tmp_path) == [zone]
    with PowerMeter(powercap_root=tmp_path, use_nvidia_smi=False, interval_s=0.05) as meter:
        time.sleep(0.12)
        # 10 J later, across the wraparound at 1000 J
        (zone / "energy_uj").write_text(f"{(999_000_000 + 10_000_000) % 1_000_000_000}\n")
        time.sleep(0.08)
    assert meter.source == "measured: RAPL"
    assert meter.watts == pytest.approx(10.0 / meter.duration_s)


def test_power_meter_without_sources(tmp_path: Path):
    with PowerMeter(powercap_root=tmp_path, nvidia_smi="no-such-nvidia-smi") as meter:
        pass
    assert meter.watts is None and meter.source is None
    assert resolve_power(None, None) == (None, "declared")


FAKE_NVIDIA_SMI = """#!/bin/sh
# Stand-in for nvidia-smi --query-gpu=index,power.draw ... [-lms N]: two GPUs.
case "$*" in
  *-lms*) while true; do echo "0, 50.0"; echo "1, [N/A]"; echo "1, 30.0"; sleep 0.05; done ;;
  *power.draw*) echo "0, 50.0"; echo "1, 30.0" ;;
  *) echo "Fake GPU, 81559 MiB, 550.00" ;;
esac
"""


def test_power_meter_reads_nvidia_smi(tmp_path: Path):
    fake = tmp_path / "nvidia-smi"
    fake.write_text(FAKE_NVIDIA_SMI)
    fake.chmod(0o755)
    with PowerMeter(powercap_root=tmp_path, nvidia_smi=str(fake), interval_s=0.1) as meter:
        time.sleep(0.3)
    assert meter.source == "measured: nvidia-smi"
    assert meter.watts == pytest.approx(80.0)  # sum over GPUs of each GPU's mean
    # a span too short for a sample falls back to one query at the end
    with PowerMeter(powercap_root=tmp_path, nvidia_smi=str(fake)) as quick:
        pass
    assert quick.watts == pytest.approx(80.0)


PARTIAL_NVIDIA_SMI = """#!/bin/sh
# The stream reports GPU 0, then GPU 1 only a long while later (a span shorter than one
# sampling round sees one GPU); the one-shot query reports both.
case "$*" in
  *-lms*) echo "0, 50.0"; sleep 1; echo "1, 30.0" ;;
  *power.draw*) echo "0, 50.0"; echo "1, 30.0" ;;
  *) echo "Fake GPU, 81559 MiB, 550.00" ;;
esac
"""


def test_power_meter_fills_in_gpus_the_stream_missed(tmp_path: Path):
    fake = tmp_path / "nvidia-smi"
    fake.write_text(PARTIAL_NVIDIA_SMI)
    fake.chmod(0o755)
    with PowerMeter(powercap_root=tmp_path, nvidia_smi=str(fake), interval_s=0.1) as meter:
        time.sleep(0.3)  # GPU 0's line has arrived, GPU 1's has not
    assert meter.watts == pytest.approx(80.0)
