"""STOP -> stopJ / stopL sent, against the ur_rtde double: p99 over N runs (default 100).

Run: PYTHONPATH=src python scripts/stop_latency.py [--runs N]
A halt from another thread at a random moment of an asynchronous moveJ / moveL (the UR
adapter watching it); the time until the controller double receives the stop command.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from lightgrasp.bench.realpath import stop_latency


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=100)
    args = p.parse_args(argv)
    if args.runs < 1:
        print("--runs must be >= 1", file=sys.stderr)
        return 2
    lat = np.asarray(stop_latency(args.runs)) * 1000.0
    p99 = float(np.percentile(lat, 99))
    print(
        f"STOP -> stopJ/stopL sent: {len(lat)} runs, median {np.median(lat):.3f} ms, "
        f"p99 {p99:.3f} ms, max {lat.max():.3f} ms (limit 50 ms)"
    )
    return 0 if p99 < 50.0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
