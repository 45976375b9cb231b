"""The benchmark's result model: one record per grasp attempt, run metadata, summaries.

Definitions follow the paper (Mansakul et al. 2025, section 2.5):
- success: the item was detected, grasped and delivered to the delivery area
  (``outcome == "delivered"``);
- execution time: from image capture until the grasp pose is generated (robot motion
  excluded); ``None`` when no grasp pose was generated (the paper's "-");
- CSR = FPS / W with FPS = 1 / mean execution time. The paper's 0.0130 is
  1 / (4.52 s x 17 W): its "frame" is the whole capture -> grasp-pose cycle.

Records and metadata are frozen pydantic dataclasses (each field declared once, checked
on construction, :class:`~lightgrasp.errors.InputError` naming the field otherwise) and
convert to plain JSON types (``to_dict``/``from_dict``).
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from datetime import UTC, datetime
from typing import Annotated, Any, Literal, TypeVar

import numpy as np
from pydantic import BeforeValidator, ConfigDict, Field
from pydantic import dataclasses as pyd

from lightgrasp import __version__
from lightgrasp.config.types import FieldError, typed_errors
from lightgrasp.errors import InputError

Outcome = Literal[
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
]
OUTCOMES: tuple[str, ...] = typing.get_args(Outcome)

POWER_SOURCES_MEASURED_PREFIX = "measured: "
POWER_SOURCE_DECLARED = "declared"
_T = TypeVar("_T")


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


def _scalar(v: Any) -> Any:
    """numpy scalars -> Python ones (the strict types below then check the kind)."""
    return v.item() if isinstance(v, np.generic) else v


def _seconds(v: Any) -> float:
    v = _scalar(v)
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ValueError(f"must be a number of seconds, got {v!r}")
    if not math.isfinite(v) or v < 0.0:
        raise ValueError(f"must be finite and >= 0 s, got {v!r}")
    return float(v)


def _json_dict(v: Any) -> dict[str, Any]:
    if not isinstance(v, Mapping):
        raise ValueError(f"expected a mapping, got {type(v).__name__}")
    return typing.cast(dict[str, Any], jsonable(v))


Int = Annotated[int, BeforeValidator(_scalar), Field(strict=True)]
Seconds = Annotated[float, BeforeValidator(_seconds)]
JsonDict = Annotated[dict[str, Any], BeforeValidator(_json_dict)]


@typing.dataclass_transform(kw_only_default=True, frozen_default=True)
def record_model(cls: type[_T]) -> type[_T]:
    """A frozen, keyword-only pydantic dataclass whose bad values raise InputError."""
    model = pyd.dataclass(frozen=True, kw_only=True, config=ConfigDict(extra="forbid"))(cls)
    return typing.cast(type[_T], typed_errors(model, InputError))


@record_model
class AttemptRecord:
    """One grasp attempt of one item in one trial of one level.

    ``grasp`` holds the commanded grasp, by convention ``{"command": [X, Y, Z, rx, ry,
    rz]}`` (metres, rotation vector in the arm base frame) plus widths such as
    ``planned_width_mm`` and ``gripper_width_mm``. ``cycle_time_s`` is an optional
    whole-cycle time (e.g. capture -> grasp pose including delays and the second
    detection) used for the paper's whole-cycle CSR variant.
    """

    level: Int = Field(ge=1)
    trial: Int = Field(ge=1)
    item: str = Field(min_length=1, strict=True)
    seed: Int
    success: Annotated[bool, BeforeValidator(_scalar), Field(strict=True)]
    outcome: Outcome
    failure_reason: str = ""
    exec_time_s: Seconds | None = Field(None, description="capture -> grasp pose")
    perception_times_s: tuple[Seconds, ...] = ()
    motion_time_s: Seconds = 0.0
    wall_time_s: Seconds = 0.0
    strategy: str = ""
    posture: str = ""
    grasp: JsonDict = Field(default_factory=dict)
    camera_side: str = "left"
    annotated_image: str | None = None
    cycle_time_s: Seconds | None = None
    extra: JsonDict = Field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.success != (self.outcome == "delivered"):
            raise FieldError(
                "success",
                f"success={self.success!r} contradicts outcome {self.outcome!r} "
                "(success means delivered)",
            )
        command = self.grasp.get("command")
        if command is not None and len(command) != 6:
            raise FieldError(
                "grasp", f"grasp['command'] must be [X, Y, Z, rx, ry, rz], got {command!r}"
            )

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON types; ``from_dict(r.to_dict()) == r``."""
        return typing.cast(dict[str, Any], jsonable(dataclasses.asdict(self)))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> AttemptRecord:
        return cls(**_mapping(cls, data))


def _power_source(v: Any) -> Any:
    if v != POWER_SOURCE_DECLARED and not str(v).startswith(POWER_SOURCES_MEASURED_PREFIX):
        raise ValueError(f"must be 'declared' or 'measured: ...', got {v!r}")
    return v


@record_model
class BenchMeta:
    """What a benchmark run was: command, versions, settings, hardware and power.

    ``power_source`` is ``"measured: RAPL"``, ``"measured: nvidia-smi"`` (or both joined
    by ``+``) when :class:`lightgrasp.bench.hardware.PowerMeter` measured the span,
    else ``"declared"`` (the ``--power-watts`` value). ``config_hashes`` maps config file
    names to SHA-256 hex digests (:func:`lightgrasp.io.sha256_file`).
    """

    command: str
    perception: str
    seed: Int
    levels: tuple[Int, ...]
    trials: Int = Field(ge=0)
    started: str
    finished: str | None = None
    version: str = __version__
    hardware: JsonDict = Field(default_factory=dict)
    power_watts: Annotated[float, BeforeValidator(_scalar)] | None = Field(
        None, gt=0.0, allow_inf_nan=False
    )
    power_source: Annotated[str, BeforeValidator(_power_source)] = POWER_SOURCE_DECLARED
    config_hashes: dict[str, str] = Field(default_factory=dict)
    extra: JsonDict = Field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return typing.cast(dict[str, Any], jsonable(dataclasses.asdict(self)))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> BenchMeta:
        return cls(**_mapping(cls, data))


def _mapping(cls: type, data: Any) -> dict[str, Any]:
    if not isinstance(data, Mapping):
        raise InputError(f"{cls.__name__} expects a mapping, got {type(data).__name__}")
    return {str(k): v for k, v in data.items()}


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
