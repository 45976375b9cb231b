"""Save the camera frames behind a benchmark attempt (``lightgrasp bench --save-frames``).

One folder per attempt, ``frames/level{L}_trial{T}_{item}/``, holds the near view (the
frame the grasp was planned on) and, when it differs, the attempt's last captured frame:

    near_rgb.png  near_depth.npy  near_camera.json  near_mask.png  near_obstacles.png
    near_truth.png  (the simulator's ground-truth mask of the item)
    attempt.json  (outcome, reason, detection box and confidence, grasp)

``*_camera.json`` is the ``--camera`` file of ``lightgrasp detect`` / ``pose``, so a
saved failure replays on its own:

    lightgrasp detect frames/level2_trial5_soap/near_rgb.png \\
        --depth frames/level2_trial5_soap/near_depth.npy \\
        --camera frames/level2_trial5_soap/near_camera.json --item soap
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.geometry import matrix_to_pose
from lightgrasp.hardware.protocols import Frame
from lightgrasp.io import atomic_write_bytes, atomic_write_text
from lightgrasp.task.pick import AttemptResult

SAVE_FRAMES = ("none", "failed", "all")


def _png(path: Path, image: np.ndarray) -> None:
    import cv2

    if image.dtype == bool:
        image = image.astype(np.uint8) * 255
    elif image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
    ok, buf = cv2.imencode(".png", image)
    if ok:
        atomic_write_bytes(path, buf.tobytes())


def _npy(path: Path, array: np.ndarray) -> None:
    buf = io.BytesIO()
    np.save(buf, np.asarray(array, dtype=np.float32))
    atomic_write_bytes(path, buf.getvalue())


def _write_frame(
    folder: Path, prefix: str, frame: Frame, item: str, cam2base: np.ndarray | None
) -> None:
    _png(folder / f"{prefix}_rgb.png", frame.rgb)
    _npy(folder / f"{prefix}_depth.npy", frame.depth)
    k = frame.intrinsics
    camera: dict[str, Any] = {
        "intrinsics": {"fx": k.fx, "fy": k.fy, "cx": k.cx, "cy": k.cy},
        "side": frame.side,
    }
    if cam2base is not None:
        camera["cam2base_pose"] = [float(v) for v in matrix_to_pose(cam2base)]
    atomic_write_text(folder / f"{prefix}_camera.json", json.dumps(camera, indent=2) + "\n")
    gt = frame.ground_truth
    if gt is not None:
        ids = [i for i, name in gt.names.items() if name == item]
        _png(folder / f"{prefix}_truth.png", np.isin(gt.instance_ids, ids))


def save_attempt_frames(folder: Path, res: AttemptResult, record: dict[str, Any]) -> list[str]:
    """Write the attempt's frames to ``folder``; returns the file names written."""
    folder.mkdir(parents=True, exist_ok=True)
    info: dict[str, Any] = {"item": res.item, **record}
    near = res.near
    if near is not None:
        _write_frame(folder, "near", near.frame, res.item, near.cam2base)
        obs = near.observation
        _png(folder / "near_mask.png", obs.mask)
        _png(folder / "near_obstacles.png", obs.obstacles)
        info["near"] = {
            "confidence": float(obs.confidence),
            "box_xyxy": [float(v) for v in obs.box_xyxy],
            "mask_pixels": int(obs.mask.sum()),
            "P_base": [float(v) for v in near.P_base],
        }
    last = res.last_frame
    if last is not None and (near is None or last is not near.frame):
        _write_frame(folder, "last", last, res.item, res.last_cam2base)
    if res.grasp is not None:
        g = res.grasp
        info["grasp"] = {
            "strategy": g.strategy,
            "posture": g.posture,
            "command": [float(v) for v in g.command],
            "object_width_m": float(g.object_width_m),
            "opening_width_m": float(g.opening_width_m),
        }
    atomic_write_text(folder / "attempt.json", json.dumps(info, indent=2) + "\n")
    return sorted(p.name for p in folder.iterdir() if not p.name.startswith("."))
