"""``lightgrasp hw record``: camera frames with depth and the camera pose, as replay folders.

Recording reads, it never commands: per frame it reads the arm's joints, grabs the
frame, reads the joints again, and writes the frame in the replay format
(:mod:`lightgrasp.hardware.replay`) with ``q`` (the second reading), ``flange2base``
(the forward kinematics of ``q``) and ``cam2base = flange2base @ cam2flange``. When the
two readings differ by more than ``moving_tol_rad`` the arm was moving during the grab
(someone jogged it, freedrive): the frame is kept, ``extra.arm_moved_rad`` says by how
much, and the CLI warns, because its pose is then uncertain.

The devices are any ``Camera`` (ZED / RealSense drivers, the simulator's camera, a
replay folder) and anything with ``joint_positions()`` (a :class:`ReceiveOnlyUR` on the
real robot: ur_rtde's receive interface only, so no control script is uploaded and the
controller's TCP is not touched; the simulator's arm; :class:`ReplayJoints`, which is
not ``live``: read after the grab only).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from lightgrasp.config.hardware import URConfig
from lightgrasp.errors import InputError
from lightgrasp.hardware.protocols import BasePose, Camera, HardwareError, Side
from lightgrasp.kinematics import ArmModel, forward

MOVING_TOL_RAD = 1e-3
"""Joint change between the readings before and after a grab that marks a moving arm."""


class JointReader(Protocol):
    def joint_positions(self) -> np.ndarray:
        """Actual joints q (6,), radians."""
        ...


@dataclass(frozen=True)
class RecordOptions:
    """How many frames, how often, which sides, the stem prefix."""

    frames: int = 10
    every_s: float = 1.0
    sides: tuple[Side, ...] = ("left",)
    prefix: str = "rec"
    moving_tol_rad: float = MOVING_TOL_RAD

    def __post_init__(self) -> None:
        if isinstance(self.frames, bool) or not 1 <= int(self.frames) <= 100_000:
            raise InputError(f"--frames must be in [1, 100000], got {self.frames}")
        if not (np.isfinite(self.every_s) and 0.0 <= self.every_s <= 3600.0):
            raise InputError(f"--every must be in [0, 3600] seconds, got {self.every_s}")
        if not self.sides or any(s not in ("left", "right") for s in self.sides):
            raise InputError(f"sides must be left and/or right, got {self.sides}")
        if not self.prefix.isidentifier():
            raise InputError(f"the stem prefix must be a plain word, got {self.prefix!r}")


@dataclass(frozen=True)
class RecordedFrame:
    """One written frame: its replay JSON and how far the arm moved during the grab."""

    path: Path
    side: Side
    arm_moved_rad: float

    @property
    def moving(self) -> bool:
        return self.arm_moved_rad > MOVING_TOL_RAD


def _joints(reader: JointReader) -> np.ndarray:
    q = np.asarray(reader.joint_positions(), dtype=float)
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise HardwareError(f"the arm's joints are not 6 finite numbers: {q!r}")
    return q


def next_index(out: Path, prefix: str) -> int:
    """The first frame number after the ones ``out`` already holds (0 when none)."""
    taken = []
    for p in out.glob(f"{prefix}_*.json"):
        tail = p.stem[len(prefix) + 1 :].split("_", 1)[0]
        if tail.isdigit():
            taken.append(int(tail))
    return max(taken) + 1 if taken else 0


def record_frames(
    camera: Camera,
    joints: JointReader,
    arm_model: ArmModel,
    out: Path,
    opts: RecordOptions,
    *,
    base: Callable[[], BasePose] | None = None,
    labels: bool = True,
    sleep: Callable[[float], None] = time.sleep,
    on_frame: Callable[[RecordedFrame], None] | None = None,
) -> list[RecordedFrame]:
    """Record ``opts.frames`` captures (each of every side in ``opts.sides``) into
    ``out``, ``opts.every_s`` apart; frames already there are kept (numbering goes on).
    ``labels``: also save the simulator's instance map when a frame carries one."""
    from lightgrasp.hardware.replay import save_replay_frame

    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the recording folder {out}: {exc}") from None
    for side in opts.sides:
        if not camera.available(side):
            raise HardwareError(f"the {side} camera is not available")
    start = next_index(out, opts.prefix)
    written: list[RecordedFrame] = []
    for k in range(opts.frames):
        if k:
            sleep(opts.every_s)
        for side in opts.sides:
            live = getattr(joints, "live", True)
            q0 = _joints(joints) if live else None
            frame = camera.capture(side)
            q = _joints(joints)
            moved = 0.0 if q0 is None else float(np.max(np.abs(q - q0)))
            gt = frame.ground_truth if labels else None
            path = save_replay_frame(
                out,
                f"{opts.prefix}_{start + k:06d}_{side}",
                frame,
                labels=None if gt is None else gt.instance_ids,
                names=None if gt is None else gt.names,
                q=q,
                base_pose=None if base is None else base(),
                flange2base=forward(q, arm_model),
                extra={"arm_moved_rad": round(moved, 6), "recorded_by": "lightgrasp hw record"},
            )
            rec = RecordedFrame(path, side, moved)
            written.append(rec)
            if on_frame is not None:
                on_frame(rec)
    return written


class ReplayJoints:
    """The joints recorded with the frame a replay camera gave last (before the first
    capture: the first frame's), to re-record a replay folder. Not ``live``: the
    recorder reads it after each grab only (a replay's joints change between frames
    without the arm moving during one)."""

    live = False

    def __init__(self, camera: Any) -> None:
        self._camera = camera
        if all(r.q is None for r in camera.records):
            raise InputError(f"replay folder {camera.folder}: no frame records the joints (q)")

    def joint_positions(self) -> np.ndarray:
        captured = self._camera.captured
        rec = captured[-1] if captured else self._camera.records[0]
        if rec.q is None:
            raise HardwareError(f"replay frame {rec.stem} records no joints (q)")
        return np.asarray(rec.q, dtype=float)


class ReceiveOnlyUR:
    """The UR's actual joints through ur_rtde's receive interface only (as ``hw check``:
    no control script, no TCP change; the arm cannot be moved through it)."""

    def __init__(self, receive: Any) -> None:
        self._r = receive

    @classmethod
    def connect(cls, cfg: URConfig) -> ReceiveOnlyUR:
        try:
            import rtde_receive  # type: ignore[import-not-found]
        except ImportError as exc:
            raise HardwareError(f"ur: ur_rtde is not installed ({exc}); install 'robot'") from None
        try:
            return cls(rtde_receive.RTDEReceiveInterface(cfg.host, cfg.frequency_hz))
        except RuntimeError as exc:
            raise HardwareError(f"ur: {cfg.host}: {str(exc).strip()}") from None

    def joint_positions(self) -> np.ndarray:
        try:
            return np.asarray(self._r.getActualQ(), dtype=float)
        except RuntimeError as exc:
            raise HardwareError(f"ur: reading q failed: {exc}") from None

    def close(self) -> None:
        try:
            self._r.disconnect()
        except (RuntimeError, AttributeError):
            pass


def parse_sides(text: str) -> tuple[Side, ...]:
    """``left`` / ``right`` / ``both`` -> the sides to record."""
    table: dict[str, Sequence[Side]] = {
        "left": ("left",),
        "right": ("right",),
        "both": ("left", "right"),
    }
    if text not in table:
        raise InputError(f"--side must be left, right or both, got {text!r}")
    return tuple(table[text])
