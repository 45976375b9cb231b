"""Save the camera frames behind a benchmark attempt (``lightgrasp bench --save-frames``).

One folder per attempt, ``frames/level{L}_trial{T}_{item}/``:

    replay/  the near view (the frame the grasp was planned on) and, when it differs,
             the attempt's last captured frame, as replay files
             (:func:`~lightgrasp.hardware.replay.save_replay_frame`: ``near.json``,
             ``near_rgb.png``, ``near_depth.npy``, ``near_labels.png`` = the simulator's
             instance map; the folder plays back as a ``replay`` camera)
    near_camera.json  (intrinsics + cam2base_pose: the ``--camera`` file of ``detect``)
    near_mask.png  near_obstacles.png  (what the perceiver returned)
    attempt.json  (outcome, reason, detection box and confidence, grasp)

so a saved failure replays on its own:

    lightgrasp detect frames/level2_trial5_soap/replay/near_rgb.png \\
        --depth frames/level2_trial5_soap/replay/near_depth.npy \\
        --camera frames/level2_trial5_soap/near_camera.json --item soap
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.geometry import matrix_to_pose
from lightgrasp.hardware.protocols import Frame
from lightgrasp.hardware.replay import save_replay_frame
from lightgrasp.io import atomic_write_bytes, atomic_write_text
from lightgrasp.task.pick import AttemptResult

SAVE_FRAMES = ("none", "failed", "all")


def write_png(path: Path, image: np.ndarray) -> bool:
    """Write an RGB (H, W, 3) or bool (H, W) image as PNG, atomically; False if it cannot
    be encoded."""
    import cv2

    if image.dtype == bool:
        image = image.astype(np.uint8) * 255
    elif image.ndim == 3:
        image = cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
    ok, buf = cv2.imencode(".png", image)
    if ok:
        atomic_write_bytes(path, buf.tobytes())
    return bool(ok)


def _write_frame(
    folder: Path, prefix: str, frame: Frame, item: str, cam2base: np.ndarray | None
) -> None:
    gt = frame.ground_truth
    labels = names = None
    if gt is not None and int(gt.instance_ids.max(initial=0)) <= 255:
        labels, names = gt.instance_ids, gt.names
    save_replay_frame(folder / "replay", prefix, frame, labels=labels, names=names, item=item)
    if cam2base is not None:
        k = frame.intrinsics
        camera = {
            "intrinsics": {"fx": k.fx, "fy": k.fy, "cx": k.cx, "cy": k.cy},
            "cam2base_pose": [float(v) for v in matrix_to_pose(cam2base)],
        }
        atomic_write_text(folder / f"{prefix}_camera.json", json.dumps(camera, indent=2) + "\n")


def save_attempt_frames(folder: Path, res: AttemptResult, record: dict[str, Any]) -> list[str]:
    """Write the attempt's frames to ``folder``; returns the file names written."""
    folder.mkdir(parents=True, exist_ok=True)
    info: dict[str, Any] = {"item": res.item, **record}
    near = res.near
    if near is not None:
        _write_frame(folder, "near", near.frame, res.item, near.cam2base)
        obs = near.observation
        write_png(folder / "near_mask.png", obs.mask)
        write_png(folder / "near_obstacles.png", obs.obstacles)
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
