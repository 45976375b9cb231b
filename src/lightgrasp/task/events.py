"""The task's event log: named states, transitions, motion commands and verdicts.

Kept in memory as plain dicts and written as JSON lines by the benchmark. Each event
has ``t_sim`` (simulated or robot time, when known), ``t_wall`` (seconds since the log
started), ``kind`` and free fields.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.io import atomic_writer


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return [_jsonable(x) for x in v.tolist()]
    if isinstance(v, np.floating | float):
        f = float(v)
        return round(f, 6) if np.isfinite(f) else str(f)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    return v


class EventLog:
    """Append-only list of events; ``clock`` returns the robot/simulation time."""

    def __init__(self, clock: Callable[[], float] | None = None) -> None:
        self._clock = clock
        self._t0 = time.perf_counter()
        self.events: list[dict[str, Any]] = []

    def add(self, kind: str, **fields: Any) -> dict[str, Any]:
        ev: dict[str, Any] = {"t_wall": round(time.perf_counter() - self._t0, 4), "kind": kind}
        if self._clock is not None:
            ev["t_sim"] = round(float(self._clock()), 4)
        ev.update({k: _jsonable(v) for k, v in fields.items()})
        self.events.append(ev)
        return ev

    def of_kind(self, kind: str) -> list[dict[str, Any]]:
        return [e for e in self.events if e["kind"] == kind]

    def mark(self) -> int:
        return len(self.events)

    def since(self, mark: int) -> list[dict[str, Any]]:
        return self.events[mark:]


def write_jsonl(path: str | Path, events: Iterable[dict[str, Any]]) -> None:
    """Write events as JSON lines atomically (see :mod:`lightgrasp.io`)."""
    with atomic_writer(path) as fh:
        for ev in events:
            fh.write(json.dumps(_jsonable(ev), separators=(",", ":")) + "\n")
