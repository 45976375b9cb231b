"""The benchmark's result model: one record per grasp attempt, run metadata, summaries.

Definitions follow the paper (Mansakul et al. 2025, section 2.5):
- success: the item was detected, grasped and delivered to the delivery area
  (``outcome == "delivered"``);
- execution time: from image capture until the grasp pose is generated (robot motion
  excluded); ``None`` when no grasp pose was generated (the paper's "-");
- CSR = FPS / W with FPS = 1 / mean execution time. The paper's 0.0130 is
  1 / (4.52 s x 17 W): its "frame" is the whole capture -> grasp-pose cycle.

Every record and summary converts to plain JSON types (``to_dict``/``from_dict``).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from datetime import UTC, datetime
from typing import Any

import numpy as np

from lightgrasp import __version__
from lightgrasp.errors import InputError

OUTCOMES: tuple[str, ...] = (
    "delivered",
    "item_absent",
    "unreachable",
    "grasp_failed",
    "camera_fault",
    "critical_error",
    "emergency_stop",
    "dropped",
    "misplaced",
    "detection_failed",
)

POWER_SOURCES_MEASURED_PREFIX = "measured: "
POWER_SOURCE_DECLARED = "declared"


def now_iso() -> str:
    """The current UTC time as ISO 8601 with seconds, e.g. ``2025-01-31T12:00:00+00:00``."""
    return datetime.now(UTC).isoformat(timespec="seconds")


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON types: numpy scalars/arrays and tuples become lists."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if value is None or isinstance(value, bool | int | float | str):
        return value
    raise InputError(f"value of type {type(value).__name__} is not JSON-serialisable: {value!r}")


def _check_time(name: str, value: Any, *, optional: bool) -> float | None:
    if value is None:
        if optional:
            return None
        raise InputError(f"{name} must be a number of seconds, got None")
    try:
        seconds = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number of seconds, got {value!r}") from None
    if not math.isfinite(seconds) or seconds < 0.0:
        raise InputError(f"{name} must be finite and >= 0 s, got {value!r}")
    return seconds


def _from_dict(cls: type, data: Mapping[str, Any]) -> dict[str, Any]:
    """Keyword arguments for ``cls`` from ``data``; unknown keys are an error."""
    if not isinstance(data, Mapping):
        raise InputError(f"{cls.__name__} expects a mapping, got {type(data).__name__}")
    names = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise InputError(f"{cls.__name__}: unknown keys {unknown}")
    return dict(data)


@dataclass(frozen=True, kw_only=True)
class AttemptRecord:
    """One grasp attempt of one item in one trial of one level.

    ``grasp`` holds the commanded grasp, by convention ``{"command": [X, Y, Z, rx, ry,
    rz]}`` (metres, rotation vector in the arm base frame) plus widths such as
    ``planned_width_mm`` and ``gripper_width_mm``. ``cycle_time_s`` is an optional
    whole-cycle time (e.g. capture -> grasp pose including delays and the second
    detection) used for the paper's whole-cycle CSR variant.
    """

    level: int
    trial: int
    item: str
    seed: int
    success: bool
    outcome: str
    failure_reason: str = ""
    exec_time_s: float | None = None
    perception_times_s: tuple[float, ...] = ()
    motion_time_s: float = 0.0
    wall_time_s: float = 0.0
    strategy: str = ""
    posture: str = ""
    grasp: dict[str, Any] = field(default_factory=dict)
    camera_side: str = "left"
    annotated_image: str | None = None
    cycle_time_s: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("level", "trial", "seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer):
                raise InputError(f"AttemptRecord.{name} must be an int, got {value!r}")
            object.__setattr__(self, name, int(value))
        if self.level < 1 or self.trial < 1:
            raise InputError(f"level and trial start at 1, got {self.level}, {self.trial}")
        if not self.item:
            raise InputError("AttemptRecord.item must be a non-empty item name")
        if self.outcome not in OUTCOMES:
            raise InputError(f"outcome must be one of {OUTCOMES}, got {self.outcome!r}")
        if bool(self.success) != (self.outcome == "delivered"):
            raise InputError(
                f"success={self.success!r} contradicts outcome {self.outcome!r} "
                "(success means delivered)"
            )
        object.__setattr__(self, "success", bool(self.success))
        object.__setattr__(
            self, "exec_time_s", _check_time("exec_time_s", self.exec_time_s, optional=True)
        )
        object.__setattr__(
            self, "cycle_time_s", _check_time("cycle_time_s", self.cycle_time_s, optional=True)
        )
        for name in ("motion_time_s", "wall_time_s"):
            object.__setattr__(self, name, _check_time(name, getattr(self, name), optional=False))
        times = tuple(
            _check_time("perception_times_s[]", t, optional=False) for t in self.perception_times_s
        )
        object.__setattr__(self, "perception_times_s", times)
        object.__setattr__(self, "grasp", jsonable(dict(self.grasp)))
        object.__setattr__(self, "extra", jsonable(dict(self.extra)))
        command = self.grasp.get("command")
        if command is not None and len(command) != 6:
            raise InputError(f"grasp['command'] must be [X, Y, Z, rx, ry, rz], got {command!r}")

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON types; ``from_dict(r.to_dict()) == r``."""
        return jsonable(asdict(self))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> AttemptRecord:
        kwargs = _from_dict(cls, data)
        kwargs["perception_times_s"] = tuple(kwargs.get("perception_times_s", ()))
        return cls(**kwargs)


@dataclass(frozen=True, kw_only=True)
class BenchMeta:
    """What a benchmark run was: command, versions, settings, hardware and power.

    ``power_source`` is ``"measured: RAPL"``, ``"measured: nvidia-smi"`` (or both joined
    by ``+``) when :class:`lightgrasp.bench.hardware.PowerMeter` measured the span,
    else ``"declared"`` (the ``--power-watts`` value). ``config_hashes`` maps config file
    names to SHA-256 hex digests (:func:`lightgrasp.io.sha256_file`).
    """

    command: str
    perception: str
    seed: int
    levels: tuple[int, ...]
    trials: int
    started: str
    finished: str | None = None
    version: str = __version__
    hardware: dict[str, Any] = field(default_factory=dict)
    power_watts: float | None = None
    power_source: str = POWER_SOURCE_DECLARED
    config_hashes: dict[str, str] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "levels", tuple(int(v) for v in self.levels))
        if self.trials < 0:
            raise InputError(f"trials must be >= 0, got {self.trials}")
        if self.power_watts is not None:
            watts = float(self.power_watts)
            if not math.isfinite(watts) or watts <= 0.0:
                raise InputError(f"power_watts must be a positive number, got {watts!r}")
            object.__setattr__(self, "power_watts", watts)
        if self.power_source != POWER_SOURCE_DECLARED and not self.power_source.startswith(
            POWER_SOURCES_MEASURED_PREFIX
        ):
            raise InputError(
                f"power_source must be 'declared' or 'measured: ...', got {self.power_source!r}"
            )
        object.__setattr__(self, "hardware", jsonable(dict(self.hardware)))
        object.__setattr__(
            self, "config_hashes", {str(k): str(v) for k, v in self.config_hashes.items()}
        )
        object.__setattr__(self, "extra", jsonable(dict(self.extra)))

    def to_dict(self) -> dict[str, Any]:
        return jsonable(asdict(self))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> BenchMeta:
        kwargs = _from_dict(cls, data)
        kwargs["levels"] = tuple(kwargs.get("levels", ()))
        return cls(**kwargs)


# ----------------------------------------------------------------------------- summaries


def csr(time_s: float | None, watts: float | None) -> float | None:
    """Compute-to-speed ratio FPS / W with FPS = 1 / ``time_s``; None if unknown."""
    if time_s is None or watts is None or time_s <= 0.0 or watts <= 0.0:
        return None
    return 1.0 / (time_s * watts)


Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile: a two-sided 95 % interval


def wilson_interval(successes: int, attempts: int, z: float = Z95) -> tuple[float, float] | None:
    """Wilson score interval of a success rate (95 % by default); None without attempts.

    Unlike the normal approximation it stays inside [0, 1] and is not empty at 0/n or
    n/n: 24/25 -> (0.805, 0.993), 5/5 -> (0.566, 1.0).
    """
    if isinstance(attempts, bool) or isinstance(successes, bool):
        raise InputError("successes and attempts must be integers, not booleans")
    n, k = int(attempts), int(successes)
    if n < 0 or not 0 <= k <= n:
        raise InputError(f"need 0 <= successes <= attempts, got {k}/{n}")
    if not (math.isfinite(z) and z > 0):
        raise InputError(f"z must be a positive number, got {z!r}")
    if n == 0:
        return None
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4 * n * n)) / denom
    low = 0.0 if k == 0 else max(0.0, centre - half)  # exact ends, no rounding residue
    high = 1.0 if k == n else min(1.0, centre + half)
    return (low, high)


def time_stats(times: Sequence[float]) -> dict[str, Any]:
    """n, mean, median, p90 (linear interpolation), min, max; None values when empty."""
    if len(times) == 0:
        return {"n": 0, "mean": None, "median": None, "p90": None, "min": None, "max": None}
    arr = np.asarray(times, dtype=float)
    return {
        "n": int(arr.size),
        "mean": float(arr.mean()),
        "median": float(np.median(arr)),
        "p90": float(np.percentile(arr, 90)),
        "min": float(arr.min()),
        "max": float(arr.max()),
    }


def summarize_records(records: Sequence[AttemptRecord], watts: float | None) -> dict[str, Any]:
    """Figures for one group of attempts (an item, a level or everything).

    ``exec_time_s`` statistics use only attempts that generated a grasp pose, like the
    paper's tables. ``csr`` = 1 / (mean exec time x W); ``csr_frame`` uses the mean
    per-detection perception time instead; ``csr_cycle`` the mean ``cycle_time_s``
    (only when the records carry one).
    """
    attempts = len(records)
    successes = sum(r.success for r in records)
    exec_stats = time_stats([r.exec_time_s for r in records if r.exec_time_s is not None])
    frame_stats = time_stats([t for r in records for t in r.perception_times_s])
    cycle_stats = time_stats([r.cycle_time_s for r in records if r.cycle_time_s is not None])
    motion_stats = time_stats([r.motion_time_s for r in records])
    outcomes = Counter(r.outcome for r in records)
    reasons = Counter(
        f"{r.outcome}: {r.failure_reason}" if r.failure_reason else r.outcome
        for r in records
        if not r.success
    )

    def fps(stats: dict[str, Any]) -> float | None:
        return None if not stats["mean"] else 1.0 / stats["mean"]

    return {
        "attempts": attempts,
        "successes": successes,
        "success_rate": successes / attempts if attempts else None,
        "success_ci95": _ci_list(successes, attempts),
        "exec_time_s": exec_stats,
        "fps": fps(exec_stats),
        "power_w": watts,
        "csr": csr(exec_stats["mean"], watts),
        "perception_time_s": frame_stats,
        "fps_frame": fps(frame_stats),
        "csr_frame": csr(frame_stats["mean"], watts),
        "cycle_time_s": cycle_stats,
        "csr_cycle": csr(cycle_stats["mean"], watts),
        "motion_time_s": motion_stats,
        "wall_time_s_total": float(sum(r.wall_time_s for r in records)),
        "outcomes": dict(sorted(outcomes.items())),
        "failure_reasons": dict(reasons.most_common()),
    }


def _ci_list(successes: int, attempts: int) -> list[float] | None:
    ci = wilson_interval(successes, attempts)
    return None if ci is None else [ci[0], ci[1]]


def group_records(
    records: Iterable[AttemptRecord], levels: Iterable[int] = ()
) -> dict[int, dict[str, list[AttemptRecord]]]:
    """level -> item -> attempts sorted by trial. Items keep first-seen order; levels
    are sorted and include ``levels`` even when they have no attempts yet."""
    grouped: dict[int, dict[str, list[AttemptRecord]]] = {int(lv): {} for lv in levels}
    for record in records:
        grouped.setdefault(record.level, {}).setdefault(record.item, []).append(record)
    for items in grouped.values():
        for attempts in items.values():
            attempts.sort(key=lambda r: r.trial)
    return dict(sorted(grouped.items()))


def summarize(records: Iterable[AttemptRecord], meta: BenchMeta) -> dict[str, Any]:
    """Summaries per level and per item, plus the overall figures.

    Returns ``{"levels": {"1": {"items": {name: summary}, "summary": summary}},
    "summary": {"success_rate_per_level": {"1": rate}, "success_ci95_per_level": {"1":
    [low, high]}, "overall": summary}}`` where each
    summary is :func:`summarize_records`' dict (power from ``meta.power_watts``).
    """
    records = list(records)
    watts = meta.power_watts
    levels: dict[str, Any] = {}
    for level, items in group_records(records, meta.levels).items():
        level_records = [r for attempts in items.values() for r in attempts]
        levels[str(level)] = {
            "items": {name: summarize_records(att, watts) for name, att in items.items()},
            "summary": summarize_records(level_records, watts),
        }
    return {
        "levels": levels,
        "summary": {
            "success_rate_per_level": {
                key: value["summary"]["success_rate"] for key, value in levels.items()
            },
            "success_ci95_per_level": {
                key: value["summary"]["success_ci95"] for key, value in levels.items()
            },
            "overall": summarize_records(records, watts),
        },
    }
