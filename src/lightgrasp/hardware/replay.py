"""A folder of recorded frames as a ``Camera``: offline runs, the dry run, tests.

One frame is a stem ``S`` (the folder's frames play in the sorted order of their
stems) with these files:

- ``S.json``: ``{"format": "lightgrasp-replay/1", "side": "left", "timestamp_s": t,
  "intrinsics": {fx, fy, cx, cy, width, height}, "cam2flange": 4x4 rows (OpenCV camera
  frame -> flange), "rgb": "S_rgb.png", "depth": "S_depth.npy"}`` and optionally
  ``"labels": "S_labels.png"`` with ``"names": {"1": "soup_can", ...}`` (an 8-bit
  instance map: pixel value k is the item ``names[k]``, 0 background; read by
  :class:`~lightgrasp.hardware.perceivers.MaskFilePerceiver`), ``"q"`` (the arm joints at
  capture, rad) and ``"base_pose"`` (``{x, y, yaw}`` in the world) so that a dry run
  can start where the recording started, ``"item"`` (the item the task was picking
  when the frame was captured), ``"cam2base"`` / ``"flange2base"`` (4x4 rows: the
  camera and the flange in the arm base frame, ``cam2base = flange2base @ cam2flange``
  from the arm's forward kinematics of ``q`` at capture; written by ``lightgrasp hw
  record``) and ``"extra"`` (a dict of recorder facts, e.g. ``arm_moved_rad``);
- ``S_rgb.png`` (8-bit colour), ``S_depth.npy`` (float32 (H, W) planar depth in
  metres, NaN invalid).

``capture(side)`` returns the next frame of that side; after the last one it repeats
the last (``loop=False``) or starts again (``loop=True``). ``select_item(name)`` (called
by ``pick`` / ``pack`` before each item) restarts the sequence with the frames recorded
for that item (or, when none are tagged with it, the untagged ones, else all).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.geometry import CameraIntrinsics, matrix_to_pose
from lightgrasp.hardware.protocols import BasePose, CameraUnavailableError, Frame, Side
from lightgrasp.io import atomic_write_bytes, atomic_write_text

FORMAT = "lightgrasp-replay/1"


@dataclass(frozen=True)
class ReplayRecord:
    """Metadata of one recorded frame (the images are read on capture)."""

    stem: str
    folder: Path
    side: Side
    timestamp_s: float
    intrinsics: CameraIntrinsics
    cam2flange: np.ndarray
    rgb_file: str
    depth_file: str
    labels_file: str | None = None
    names: dict[int, str] = field(default_factory=dict)
    q: tuple[float, ...] | None = None
    base_pose: BasePose | None = None
    item: str | None = None
    cam2base: np.ndarray | None = None


def _matrix_or_none(value: Any, what: str) -> np.ndarray | None:
    """A 4x4 matrix from JSON rows (None stays None; a wrong shape is a ValueError)."""
    if value is None:
        return None
    m = np.asarray(value, dtype=float)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise ValueError(f"{what} must be 4x4 finite rows, got shape {m.shape}")
    return m


def _record(path: Path) -> ReplayRecord:
    def bad(msg: str) -> CameraUnavailableError:
        return CameraUnavailableError(f"replay frame {path}: {msg}")

    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise bad(f"unreadable JSON ({exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise bad(f"not a {FORMAT} frame")
    try:
        k = meta["intrinsics"]
        intr = CameraIntrinsics(
            float(k["fx"]), float(k["fy"]), float(k["cx"]), float(k["cy"]),
            int(k["width"]), int(k["height"]),
        )  # fmt: skip
        cam2flange = np.asarray(meta["cam2flange"], dtype=float)
        if cam2flange.shape != (4, 4):
            raise bad(f"cam2flange must be 4x4, got {cam2flange.shape}")
        side = meta.get("side", "left")
        if side not in ("left", "right"):
            raise bad(f"side must be left or right, got {side!r}")
        names = {int(a): str(b) for a, b in (meta.get("names") or {}).items()}
        q = meta.get("q")
        bp = meta.get("base_pose")
        base_pose = (
            None if bp is None else BasePose(float(bp["x"]), float(bp["y"]), float(bp["yaw"]))
        )
        item = meta.get("item")
        return ReplayRecord(
            stem=path.stem,
            folder=path.parent,
            side=side,
            timestamp_s=float(meta.get("timestamp_s", 0.0)),
            intrinsics=intr,
            cam2flange=cam2flange,
            rgb_file=str(meta["rgb"]),
            depth_file=str(meta["depth"]),
            labels_file=meta.get("labels"),
            names=names,
            q=None if q is None else tuple(float(v) for v in q),
            base_pose=base_pose,
            item=None if item is None else str(item),
            cam2base=_matrix_or_none(meta.get("cam2base"), "cam2base"),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise bad(f"missing or bad field: {exc!r}") from None


def load_replay_records(folder: str | Path) -> list[ReplayRecord]:
    """Every frame of a replay folder in stem order (CameraUnavailableError: none)."""
    p = Path(folder)
    if not p.is_dir():
        raise CameraUnavailableError(f"replay folder not found: {p}")
    records = [_record(f) for f in sorted(p.glob("*.json"))]
    if not records:
        raise CameraUnavailableError(f"replay folder {p} holds no frames (*.json)")
    return records


def read_labels(record: ReplayRecord) -> np.ndarray | None:
    """The frame's instance map (H, W) int32, or None when it ships none."""
    if record.labels_file is None:
        return None
    import cv2

    path = record.folder / record.labels_file
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if img is None or img.ndim != 2:
        raise CameraUnavailableError(f"replay labels {path}: not a one-channel PNG")
    return img.astype(np.int32)


class ReplayCamera:
    """``Camera`` protocol over a replay folder (see the module docstring)."""

    def __init__(self, folder: str | Path, *, loop: bool = False) -> None:
        self.folder = Path(folder)
        self.records = load_replay_records(self.folder)
        self.loop = bool(loop)
        self._cursor = {"left": 0, "right": 0}
        self._playing = self.records
        self.captured: list[ReplayRecord] = []
        self._by_key: dict[tuple[str, float], ReplayRecord] = {}

    def select_item(self, item: str | None) -> None:
        """Restart with the frames recorded for ``item`` (None: every frame)."""
        tagged = [r for r in self.records if item is not None and r.item == item]
        untagged = [r for r in self.records if r.item is None]
        self._playing = tagged or untagged or self.records
        self._cursor = {"left": 0, "right": 0}

    def _side_records(self, side: str) -> list[ReplayRecord]:
        if side not in ("left", "right"):
            raise CameraUnavailableError(f"camera side must be 'left' or 'right', got {side!r}")
        return [r for r in self._playing if r.side == side]

    def available(self, side: Side) -> bool:
        return bool(self._side_records(side))

    def capture(self, side: Side = "left") -> Frame:
        from lightgrasp.hardware.cameras import make_frame

        recs = self._side_records(side)
        if not recs:
            raise CameraUnavailableError(f"replay folder {self.folder} has no {side} frames")
        k = self._cursor[side]
        rec = recs[k % len(recs)] if self.loop else recs[min(k, len(recs) - 1)]
        self._cursor[side] = k + 1
        rgb, depth = self._read(rec)
        frame = make_frame(rgb, depth, rec.intrinsics, rec.cam2flange, rec.side, rec.timestamp_s)
        self.captured.append(rec)
        self._by_key[(rec.side, rec.timestamp_s)] = rec
        return frame

    def record_for(self, frame: Frame) -> ReplayRecord:
        """The record a captured ``frame`` came from."""
        rec = self._by_key.get((frame.side, frame.timestamp_s))
        if rec is None:
            raise CameraUnavailableError("this frame was not captured from this replay camera")
        return rec

    def initial_state(self) -> tuple[np.ndarray | None, BasePose | None]:
        """Joints and base pose recorded with the first frame (None where not recorded)."""
        first = self.records[0]
        return (None if first.q is None else np.asarray(first.q, float)), first.base_pose

    def close(self) -> None:
        pass

    def describe(self) -> dict[str, Any]:
        sides = sorted({r.side for r in self.records})
        return {"folder": str(self.folder), "frames": len(self.records), "sides": sides}

    @staticmethod
    def _read(rec: ReplayRecord) -> tuple[np.ndarray, np.ndarray]:
        import cv2

        rgb_path, depth_path = rec.folder / rec.rgb_file, rec.folder / rec.depth_file
        bgr = cv2.imread(str(rgb_path), cv2.IMREAD_COLOR)
        if bgr is None:
            raise CameraUnavailableError(f"replay image unreadable: {rgb_path}")
        try:
            depth = np.load(depth_path, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise CameraUnavailableError(f"replay depth unreadable: {depth_path} ({exc})") from None
        if depth.ndim != 2:
            raise CameraUnavailableError(f"replay depth {depth_path} must be (H, W)")
        return np.ascontiguousarray(bgr[:, :, ::-1]), depth.astype(np.float32)


def save_replay_frame(
    folder: str | Path,
    stem: str,
    frame: Frame,
    *,
    labels: np.ndarray | None = None,
    names: dict[int, str] | None = None,
    q: np.ndarray | None = None,
    base_pose: BasePose | None = None,
    item: str | None = None,
    note: str = "",
    flange2base: np.ndarray | None = None,
    extra: dict[str, Any] | None = None,
) -> Path:
    """Write ``frame`` as replay files ``stem.json``, ``stem_rgb.png``, ``stem_depth.npy``
    (and ``stem_labels.png`` with ``labels``); returns the JSON path. With
    ``flange2base`` (the arm's FK at capture) the JSON also carries ``flange2base`` and
    ``cam2base = flange2base @ frame.cam2flange``."""
    if not stem or "/" in stem or stem.startswith("."):
        raise InputError(f"replay stem must be a plain file name, got {stem!r}")
    out = Path(folder)
    _write_frame_images(out, stem, frame)
    meta = _frame_meta(stem, frame)
    if labels is not None:
        _write_labels(out, stem, labels, frame.depth.shape)
        meta["labels"] = f"{stem}_labels.png"
        meta["names"] = {str(a): b for a, b in sorted((names or {}).items())}
    if q is not None:
        meta["q"] = [round(float(v), 9) for v in np.asarray(q, float)]
    if base_pose is not None:
        meta["base_pose"] = {"x": base_pose.x, "y": base_pose.y, "yaw": base_pose.yaw}
    if item is not None:
        meta["item"] = item
    if note:
        meta["note"] = note
    if flange2base is not None:
        meta.update(_pose_meta(np.asarray(flange2base, float), frame.cam2flange))
    if extra:
        meta["extra"] = dict(extra)
    return atomic_write_text(out / f"{stem}.json", json.dumps(meta, indent=1) + "\n")


def _rows(m: np.ndarray) -> list[list[float]]:
    return [[round(float(v), 12) for v in row] for row in m]


def _pose_meta(flange2base: np.ndarray, cam2flange: np.ndarray) -> dict[str, Any]:
    """``flange2base`` and ``cam2base`` rows (and the camera's UR pose in the base)."""
    if flange2base.shape != (4, 4) or not np.all(np.isfinite(flange2base)):
        raise InputError(f"flange2base must be a finite 4x4 matrix, got {flange2base.shape}")
    cam2base = flange2base @ cam2flange
    return {
        "flange2base": _rows(flange2base),
        "cam2base": _rows(cam2base),
        "cam2base_pose": [round(float(v), 9) for v in matrix_to_pose(cam2base)],
    }


def _write_frame_images(out: Path, stem: str, frame: Frame) -> None:
    """``stem_rgb.png`` (BGR on disk, as OpenCV writes) and ``stem_depth.npy`` (float32)."""
    import io

    import cv2

    ok, png = cv2.imencode(".png", np.ascontiguousarray(frame.rgb[:, :, ::-1]))
    if not ok:
        raise InputError("cannot encode the RGB image as PNG")
    atomic_write_bytes(out / f"{stem}_rgb.png", png.tobytes())
    buf = io.BytesIO()
    np.save(buf, frame.depth.astype(np.float32), allow_pickle=False)
    atomic_write_bytes(out / f"{stem}_depth.npy", buf.getvalue())


def _frame_meta(stem: str, frame: Frame) -> dict[str, Any]:
    """The replay JSON's frame part: side, time, intrinsics, camera mount, file names."""
    k = frame.intrinsics
    return {
        "format": FORMAT,
        "side": frame.side,
        "timestamp_s": round(float(frame.timestamp_s), 6),
        "intrinsics": {
            "fx": k.fx,
            "fy": k.fy,
            "cx": k.cx,
            "cy": k.cy,
            "width": k.width,
            "height": k.height,
        },  # fmt: skip
        "cam2flange": [[round(float(v), 12) for v in row] for row in frame.cam2flange],
        "cam2flange_pose": [round(float(v), 9) for v in matrix_to_pose(frame.cam2flange)],
        "rgb": f"{stem}_rgb.png",
        "depth": f"{stem}_depth.npy",
    }


def _write_labels(out: Path, stem: str, labels: np.ndarray, shape: tuple[int, ...]) -> None:
    """``stem_labels.png``: the (H, W) instance ids, checked against the depth's shape."""
    import cv2

    lab = np.asarray(labels)
    if lab.shape != shape or lab.min() < 0 or lab.max() > 255:
        raise InputError("labels must be (H, W) instance ids in 0..255")
    ok, lpng = cv2.imencode(".png", lab.astype(np.uint8))
    if not ok:
        raise InputError("cannot encode the labels as PNG")
    atomic_write_bytes(out / f"{stem}_labels.png", lpng.tobytes())
