"""ROS-free conversions for the node: poses, images and status as plain values.

Kept apart from :mod:`lightgrasp.ros.node` so that they are testable without rclpy.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.geometry import check_transform


def quaternion_xyzw(R: np.ndarray) -> tuple[float, float, float, float]:
    """Unit quaternion (x, y, z, w), w >= 0, of a rotation matrix (Shepperd's method)."""
    m = np.asarray(R, dtype=float)
    if m.shape != (3, 3):
        raise InputError(f"rotation must be 3x3, got {m.shape}")
    tr = float(np.trace(m))
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = (
            (m[2, 1] - m[1, 2]) / s,
            (m[0, 2] - m[2, 0]) / s,
            (m[1, 0] - m[0, 1]) / s,
            0.25 * s,
        )
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k])
        v = [0.0, 0.0, 0.0]
        v[i] = 0.25 * s
        v[j] = (m[j, i] + m[i, j]) / s
        v[k] = (m[k, i] + m[i, k]) / s
        q = (v[0], v[1], v[2], (m[k, j] - m[j, k]) / s)
    n = math.sqrt(sum(c * c for c in q))
    x, y, z, w = (c / n for c in q)
    return (x, y, z, w) if w >= 0 else (-x, -y, -z, -w)


def pose_fields(tcp2base: np.ndarray) -> dict[str, tuple[float, ...]]:
    """``{"position": (x, y, z), "orientation": (x, y, z, w)}`` of a 4x4 pose."""
    T = check_transform(tcp2base, name="tcp2base")
    return {
        "position": tuple(float(v) for v in T[:3, 3]),
        "orientation": quaternion_xyzw(T[:3, :3]),
    }


def image_fields(rgb: np.ndarray) -> dict[str, Any]:
    """sensor_msgs/Image fields of an (H, W, 3) uint8 RGB image (encoding rgb8)."""
    img = np.ascontiguousarray(rgb)
    if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] != 3:
        raise InputError(f"image must be uint8 (H, W, 3), got {img.dtype} {img.shape}")
    h, w, _ = img.shape
    return {"height": h, "width": w, "encoding": "rgb8", "is_bigendian": 0, "step": 3 * w,
            "data": img.tobytes()}  # fmt: skip


def status_json(**fields: Any) -> str:
    """The status topic's payload: one compact JSON object."""
    return json.dumps(fields, separators=(",", ":"), default=str)
