"""How much of a timing's spread the machine made: steal time, load, repeats of one input.

A virtual machine loses CPU time to its neighbours (``steal`` in ``/proc/stat``): a burst
of it makes the same frame take twice as long, which reads as a tail of the pipeline's
own. ``lightgrasp perf`` reports, beside its figures:

- ``steal_pct``: the share of the CPUs' time stolen while the timed runs ran (None where
  ``/proc/stat`` is absent);
- ``load_1min``: the 1-minute load average when the runs began;
- ``repeat_p90_over_median``: every run's time over the median of the runs of the same
  frame, at its 90th percentile: the tail that identical work shows on this machine.
  When it is about as large as the total p90 / median, the tail is the machine's, not
  a kind of frame's.

    before = cpu_times()
    ...  # the timed runs
    steal = steal_pct(before, cpu_times())
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

PROC_STAT = Path("/proc/stat")


def cpu_times(path: Path = PROC_STAT) -> tuple[int, ...] | None:
    """The aggregate ``cpu`` line of ``/proc/stat`` (user, nice, system, idle, iowait,
    irq, softirq, steal, ...) in clock ticks; None where it cannot be read."""
    try:
        first = path.read_text(encoding="ascii", errors="replace").splitlines()[0]
    except (OSError, IndexError):
        return None
    parts = first.split()
    if not parts or parts[0] != "cpu" or len(parts) < 9:
        return None
    try:
        return tuple(int(v) for v in parts[1:])
    except ValueError:
        return None


def steal_pct(before: tuple[int, ...] | None, after: tuple[int, ...] | None) -> float | None:
    """Percent of the CPUs' time stolen between two :func:`cpu_times` readings. Guest
    time (fields 9-10) is already inside user / nice, so it is not added again."""
    if before is None or after is None:
        return None
    delta = [b - a for a, b in zip(before[:8], after[:8], strict=True)]
    total = sum(delta)
    return round(100.0 * delta[7] / total, 2) if total > 0 else None


def load_1min() -> float | None:
    try:
        return round(os.getloadavg()[0], 2)
    except OSError:
        return None


def repeat_spread(keys: Sequence[object], times: Sequence[float], q: float = 90.0) -> float | None:
    """The ``q``-th percentile of each time over the median of the times with its key
    (frames run once only are left out); None when no key repeats."""
    by: dict[object, list[float]] = {}
    for k, t in zip(keys, times, strict=True):
        by.setdefault(k, []).append(float(t))
    ratios = [t / med for v in by.values() if len(v) > 1 for t in v if (med := np.median(v)) > 0]
    return round(float(np.percentile(ratios, q)), 3) if ratios else None
