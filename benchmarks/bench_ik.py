"""Microseconds per call of forward, inverse_all and inverse on random UR16e poses.

Run: ``python benchmarks/bench_ik.py [N]`` (default N = 10,000 poses, seed 0). Each call
is timed on its own with ``time.perf_counter_ns``; prints median and p90 per function.
"""

from __future__ import annotations

import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from lightgrasp.kinematics import forward, inverse, inverse_all


def cpu_name() -> str:
    """The CPU model name (Linux /proc/cpuinfo, else platform.processor())."""
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        for line in cpuinfo.read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def time_calls(fn: Callable[[int], object], n: int) -> np.ndarray:
    """Per-call wall time in microseconds of ``fn(i)`` for i = 0..n-1."""
    out = np.empty(n)
    clock = time.perf_counter_ns
    for i in range(n):
        t0 = clock()
        fn(i)
        out[i] = (clock() - t0) / 1000.0
    return out


def main(n: int = 10_000) -> None:
    rng = np.random.default_rng(0)
    Q = rng.uniform(-np.pi, np.pi, (n, 6))
    poses = [forward(q) for q in Q]
    Q_near = Q + rng.normal(0.0, 0.05, Q.shape)
    for i in range(min(n, 200)):  # warm-up
        inverse(poses[i], Q_near[i])
    results = {
        "forward": time_calls(lambda i: forward(Q[i]), n),
        "inverse_all": time_calls(lambda i: inverse_all(poses[i]), n),
        "inverse": time_calls(lambda i: inverse(poses[i], Q_near[i]), n),
    }
    print(f"CPU: {cpu_name()}; Python {platform.python_version()}, numpy {np.__version__}")
    print(f"{n} random UR16e poses (seed 0), microseconds per call:")
    print(f"  {'function':<12} {'median':>8} {'p90':>8}")
    for name, us in results.items():
        print(f"  {name:<12} {np.median(us):8.1f} {np.percentile(us, 90):8.1f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10_000)
