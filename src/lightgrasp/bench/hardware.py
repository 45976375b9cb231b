"""What the benchmark ran on, and how much power it drew (the paper's section 2.5 asks
for CPU, GPU and RAM alongside every timing).

``hardware_report()`` reads /proc, cgroups, ``platform`` and package metadata; it
imports no optional package (versions come from ``importlib.metadata``).

``PowerMeter`` averages power over a ``with`` span from two sources only:
- Intel/AMD RAPL package counters, ``/sys/class/powercap/intel-rapl:N/energy_uj``
  (top-level zones only, so sub-zones are not counted twice; wraparound handled by
  sampling every ``interval_s`` against ``max_energy_range_uj``). RAPL measures the
  whole CPU package, including other processes' load;
- NVIDIA GPUs through ``nvidia-smi --query-gpu=index,power.draw -lms ...``.
Anything else (Jetson tegrastats, battery indicators, wall meters) is not supported:
``watts`` stays None and the caller records the declared ``--power-watts`` value with
source "declared" (:func:`resolve_power`).
"""

from __future__ import annotations

import os
import platform
import re
import shutil
import subprocess
import threading
import time
from collections import defaultdict
from importlib import metadata
from pathlib import Path
from types import TracebackType
from typing import Any

from lightgrasp.cpuinfo import parse_cpuinfo
from lightgrasp.errors import InputError

POWERCAP_ROOT = Path("/sys/class/powercap")
_PACKAGES = (
    "numpy",
    "opencv-python-headless",
    "opencv-python",
    "onnxruntime",
    "onnxruntime-gpu",
    "mujoco",
    "ultralytics",
    "torch",
)
_RAPL_ZONE = re.compile(r"intel-rapl:\d+$")


def _read(path: str | Path) -> str | None:
    try:
        return Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError:
        return None


# ----------------------------------------------------------------------------- parsers


def parse_meminfo_total_gb(text: str) -> float | None:
    """MemTotal of /proc/meminfo in GiB."""
    match = re.search(r"^MemTotal:\s+(\d+)\s*kB", text, re.MULTILINE)
    return None if match is None else round(int(match.group(1)) / 2**20, 2)


def parse_cgroup_cpu_max(text: str) -> float | None:
    """cgroup v2 cpu.max ("200000 100000" -> 2.0 CPUs; "max 100000" -> None)."""
    parts = text.split()
    if len(parts) != 2 or parts[0] == "max":
        return None
    return round(int(parts[0]) / int(parts[1]), 2)


def _nvidia_smi_query(nvidia_smi: str, fields: str, fmt: str) -> str | None:
    """stdout of ``nvidia-smi --query-gpu=FIELDS --format=FMT``, None when unavailable."""
    if shutil.which(nvidia_smi) is None:
        return None
    try:
        return subprocess.run(
            [nvidia_smi, f"--query-gpu={fields}", f"--format={fmt}"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return None


def _gpus(nvidia_smi: str = "nvidia-smi") -> list[str]:
    out = _nvidia_smi_query(nvidia_smi, "name,memory.total,driver_version", "csv,noheader")
    if out is None:
        return []
    gpus = []
    for line in out.strip().splitlines():
        name, memory, driver = ([*(p.strip() for p in line.split(",")), "", ""])[:3]
        gpus.append(f"{name} ({memory}, driver {driver})")
    return gpus


def _version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def hardware_report() -> dict[str, Any]:
    """CPU, cores, affinity, RAM, GPU, OS, Python, key package versions, power sources."""
    cpu = parse_cpuinfo(_read("/proc/cpuinfo") or "")
    model = cpu["model"] or (_read("/proc/device-tree/model") or "").strip("\x00\n ")
    meminfo = _read("/proc/meminfo")
    ram_gb = parse_meminfo_total_gb(meminfo) if meminfo else None
    if ram_gb is None and hasattr(os, "sysconf"):
        try:
            ram_gb = round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30, 2)
        except (ValueError, OSError):
            ram_gb = None
    mem_max = (_read("/sys/fs/cgroup/memory.max") or "max").strip()
    cpu_max = _read("/sys/fs/cgroup/cpu.max")
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    gpus = _gpus()
    return {
        "cpu_model": model or platform.processor() or platform.machine(),
        # "AMD EPYC" names several generations: the numbers and instruction sets tell them
        "cpu_id": cpu["id"],
        "cpu_isa": list(cpu["isa"]),
        "cpu_physical_cores": cpu["physical"],
        "cpu_logical_cores": os.cpu_count(),
        "cpu_affinity": affinity,
        "cpu_quota": parse_cgroup_cpu_max(cpu_max) if cpu_max else None,
        "ram_total_gb": ram_gb,
        "ram_limit_gb": round(int(mem_max) / 2**30, 2) if mem_max.isdigit() else None,
        "gpu": gpus or "none",
        "os": platform.platform(),
        "machine": platform.machine(),
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "packages": {name: version for name in _PACKAGES if (version := _version(name))},
        "power_sources": available_power_sources() or "none",
    }


# ----------------------------------------------------------------------------- power


def rapl_zones(root: str | Path = POWERCAP_ROOT) -> list[Path]:
    """Top-level RAPL zones whose energy counter this process can read."""
    root = Path(root)
    if not root.is_dir():
        return []
    zones = []
    for zone in sorted(root.iterdir()):
        if _RAPL_ZONE.match(zone.name) and _read_int(zone / "energy_uj") is not None:
            zones.append(zone)
    return zones


def _read_int(path: Path) -> int | None:
    text = _read(path)
    try:
        return None if text is None else int(text.strip())
    except ValueError:
        return None


def _nvidia_smi_ok(nvidia_smi: str) -> bool:
    return bool(_query_gpu_power(nvidia_smi))


def _query_gpu_power(nvidia_smi: str) -> dict[str, float]:
    out = _nvidia_smi_query(nvidia_smi, "index,power.draw", "csv,noheader,nounits")
    if out is None:
        return {}
    readings = {}
    for line in out.splitlines():
        parsed = parse_gpu_power_line(line)
        if parsed is not None:
            readings[parsed[0]] = parsed[1]
    return readings


def parse_gpu_power_line(line: str) -> tuple[str, float] | None:
    """``"0, 72.31"`` -> ("0", 72.31); "[N/A]" or malformed lines -> None."""
    index, _, value = (part.strip() for part in line.partition(","))
    try:
        watts = float(value)
    except ValueError:
        return None
    return (index, watts) if index and watts >= 0.0 else None


def available_power_sources(
    *, powercap_root: str | Path = POWERCAP_ROOT, nvidia_smi: str = "nvidia-smi"
) -> list[str]:
    """["RAPL", "nvidia-smi"], the subset this machine exposes to this process."""
    sources = []
    if rapl_zones(powercap_root):
        sources.append("RAPL")
    if _nvidia_smi_ok(nvidia_smi):
        sources.append("nvidia-smi")
    return sources


def rapl_delta_uj(before: int, after: int, max_range_uj: int | None) -> int:
    """Energy between two counter readings, allowing one wraparound at ``max_range``."""
    if after >= before:
        return after - before
    if not max_range_uj:
        return 0
    return after + max_range_uj - before


class PowerMeter:
    """Average power over a ``with`` span (RAPL and/or nvidia-smi); see the module doc.

    >>> with PowerMeter() as meter:
    ...     run_benchmark()
    >>> meter.watts, meter.source   # (31.5, "measured: RAPL") or (None, None)

    With both sources the watts are their sum (CPU package + GPU boards);
    ``breakdown`` gives each. Sampling every ``interval_s`` runs on a daemon thread
    (RAPL) and one ``nvidia-smi -lms`` child process.
    """

    def __init__(
        self,
        *,
        use_rapl: bool = True,
        use_nvidia_smi: bool = True,
        interval_s: float = 1.0,
        powercap_root: str | Path = POWERCAP_ROOT,
        nvidia_smi: str = "nvidia-smi",
    ) -> None:
        if interval_s <= 0:
            raise InputError(f"interval_s must be > 0, got {interval_s}")
        self._use_rapl = use_rapl
        self._use_gpu = use_nvidia_smi
        self._interval_s = interval_s
        self._root = Path(powercap_root)
        self._nvidia_smi = nvidia_smi
        self._zones: list[Path] = []
        self._last: dict[Path, int] = {}
        self._ranges: dict[Path, int | None] = {}
        self._energy_uj = 0
        self._gpu_samples: dict[str, list[float]] = defaultdict(list)
        self._gpu_proc: subprocess.Popen[str] | None = None
        self._threads: list[threading.Thread] = []
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._t0 = 0.0
        self.duration_s: float | None = None
        self.breakdown: dict[str, float] = {}
        self.watts: float | None = None
        self.source: str | None = None

    # -- span
    def __enter__(self) -> PowerMeter:
        self._stop.clear()
        self._t0 = time.monotonic()
        if self._use_rapl:
            self._zones = rapl_zones(self._root)
            for zone in self._zones:
                self._ranges[zone] = _read_int(zone / "max_energy_range_uj")
                self._last[zone] = _read_int(zone / "energy_uj") or 0
            if self._zones:
                self._spawn(self._rapl_loop)
        if self._use_gpu and shutil.which(self._nvidia_smi) is not None:
            self._start_gpu()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._stop.set()
        if self._gpu_proc is not None:
            self._gpu_proc.terminate()
        for thread in self._threads:
            thread.join(timeout=5)
        if self._gpu_proc is not None:
            try:
                self._gpu_proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._gpu_proc.kill()
                self._gpu_proc.wait()
        self.duration_s = time.monotonic() - self._t0
        if self._zones:
            self._sample_rapl()
            if self.duration_s > 0:
                self.breakdown["RAPL"] = self._energy_uj / 1e6 / self.duration_s
        if self._use_gpu and self._gpu_proc is not None:
            # a span shorter than one sampling round may have streamed only some GPUs
            # (or none): one query at the end fills in those the stream did not report
            samples = {k: list(v) for k, v in self._gpu_samples.items()}
            for k, v in _query_gpu_power(self._nvidia_smi).items():
                samples.setdefault(k, [v])
            if samples:
                self.breakdown["nvidia-smi"] = sum(sum(v) / len(v) for v in samples.values())
        if self.breakdown:
            self.watts = sum(self.breakdown.values())
            self.source = "measured: " + "+".join(self.breakdown)

    # -- RAPL
    def _spawn(self, target: Any) -> None:
        thread = threading.Thread(target=target, name=f"PowerMeter-{target.__name__}", daemon=True)
        thread.start()
        self._threads.append(thread)

    def _rapl_loop(self) -> None:
        while not self._stop.wait(self._interval_s):
            self._sample_rapl()

    def _sample_rapl(self) -> None:
        with self._lock:
            for zone in self._zones:
                now = _read_int(zone / "energy_uj")
                if now is None:
                    continue
                self._energy_uj += rapl_delta_uj(self._last[zone], now, self._ranges[zone])
                self._last[zone] = now

    # -- nvidia-smi
    def _start_gpu(self) -> None:
        command = [
            self._nvidia_smi,
            "--query-gpu=index,power.draw",
            "--format=csv,noheader,nounits",
            "-lms",
            str(max(int(self._interval_s * 1000), 100)),
        ]
        try:
            self._gpu_proc = subprocess.Popen(
                command, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True
            )
        except OSError:
            self._gpu_proc = None
            return
        self._spawn(self._gpu_reader)

    def _gpu_reader(self) -> None:
        assert self._gpu_proc is not None and self._gpu_proc.stdout is not None
        for line in self._gpu_proc.stdout:
            parsed = parse_gpu_power_line(line)
            if parsed is not None:
                self._gpu_samples[parsed[0]].append(parsed[1])


def resolve_power(
    meter: PowerMeter | None, declared_watts: float | None
) -> tuple[float | None, str]:
    """(watts, source) for :class:`~lightgrasp.bench.records.BenchMeta`: the measured
    value when ``meter`` measured one, else ``declared_watts`` with source "declared"."""
    if meter is not None and meter.watts is not None and meter.source is not None:
        return meter.watts, meter.source
    return declared_watts, "declared"
