"""Pinhole camera in the OpenCV convention (x right, y down, z forward, metres).

Depth images hold planar z-depth in metres; NaN, 0, negative and out-of-range values
are invalid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lightgrasp.errors import DepthError, InputError


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics in pixels; ``width`` x ``height`` is the image size."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def __post_init__(self) -> None:
        for name in ("fx", "fy", "cx", "cy"):
            v = getattr(self, name)
            if not np.isfinite(v):
                raise InputError(f"intrinsics {name} must be finite, got {v!r}")
        if self.fx <= 0 or self.fy <= 0:
            raise InputError(f"intrinsics fx, fy must be > 0, got {self.fx}, {self.fy}")
        if int(self.width) <= 0 or int(self.height) <= 0:
            raise InputError(f"image size must be positive, got {self.width}x{self.height}")

    @classmethod
    def from_fovy(cls, fovy_deg: float, width: int, height: int) -> CameraIntrinsics:
        """Square pixels, principal point at the image centre (MuJoCo's camera model)."""
        if not 0.0 < fovy_deg < 180.0:
            raise InputError(f"fovy must be in (0, 180) degrees, got {fovy_deg}")
        fy = (height / 2.0) / np.tan(np.radians(fovy_deg) / 2.0)
        return cls(fx=fy, fy=fy, cx=width / 2.0, cy=height / 2.0, width=width, height=height)

    @property
    def matrix(self) -> np.ndarray:
        """3x3 camera matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


def deproject(u: float, v: float, depth: float, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Pixel (u, v) with planar depth (m) -> point in the camera frame, P_cam (3,)."""
    if not (np.isfinite(depth) and depth > 0):
        raise DepthError(f"depth must be a positive finite number, got {depth!r}")
    k = intrinsics
    return np.array([(u - k.cx) * depth / k.fx, (v - k.cy) * depth / k.fy, float(depth)])


def deproject_pixels(uv: np.ndarray, depth: np.ndarray, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Vectorised :func:`deproject`: uv (N, 2) and depth (N,) -> P_cam (N, 3).

    Invalid depths are not checked here; filter them first.
    """
    uv = np.asarray(uv, dtype=float).reshape(-1, 2)
    z = np.asarray(depth, dtype=float).reshape(-1)
    k = intrinsics
    return np.stack([(uv[:, 0] - k.cx) * z / k.fx, (uv[:, 1] - k.cy) * z / k.fy, z], axis=1)


def project(P_cam: np.ndarray, intrinsics: CameraIntrinsics) -> np.ndarray:
    """Points in the camera frame (N, 3) or (3,) -> pixels (N, 2) or (2,)."""
    P = np.asarray(P_cam, dtype=float)
    single = P.ndim == 1
    P2 = P.reshape(1, 3) if single else P
    if P2.ndim != 2 or P2.shape[1] != 3:
        raise InputError(f"points must have shape (N, 3) or (3,), got {P.shape}")
    if np.any(P2[:, 2] <= 0):
        raise InputError("cannot project points at or behind the camera (z <= 0)")
    k = intrinsics
    uv = np.stack([k.fx * P2[:, 0] / P2[:, 2] + k.cx, k.fy * P2[:, 1] / P2[:, 2] + k.cy], 1)
    return uv[0] if single else uv


def valid_depth_mask(
    depth: np.ndarray, *, min_depth: float = 0.1, max_depth: float = 20.0
) -> np.ndarray:
    """Boolean mask of valid depth values (finite and within [min_depth, max_depth])."""
    d = np.asarray(depth, dtype=float)
    with np.errstate(invalid="ignore"):
        return np.isfinite(d) & (d >= min_depth) & (d <= max_depth)


def read_depth(
    depth: np.ndarray,
    u: float,
    v: float,
    *,
    window: int = 5,
    min_depth: float = 0.1,
    max_depth: float = 20.0,
) -> float:
    """Robust depth at pixel (u, v): median of valid values in a ``window`` x ``window``.

    Raises :class:`DepthError` when the window holds no valid value or the pixel is
    outside the image.
    """
    d = np.asarray(depth)
    if d.ndim != 2:
        raise InputError(f"depth must be a 2-D array (H, W), got shape {d.shape}")
    if window < 1 or window % 2 == 0:
        raise InputError(f"window must be a positive odd number, got {window}")
    if not (np.isfinite(u) and np.isfinite(v)):
        raise InputError(f"pixel must be finite, got ({u}, {v})")
    h, w = d.shape
    ui, vi = int(round(u)), int(round(v))
    if not (0 <= ui < w and 0 <= vi < h):
        raise DepthError(f"pixel ({u:.1f}, {v:.1f}) is outside the {w}x{h} depth image")
    r = window // 2
    patch = d[max(vi - r, 0) : vi + r + 1, max(ui - r, 0) : ui + r + 1].astype(float)
    good = patch[valid_depth_mask(patch, min_depth=min_depth, max_depth=max_depth)]
    if good.size == 0:
        raise DepthError(
            f"no valid depth in the {window}x{window} window at pixel ({ui}, {vi}) "
            f"(valid range {min_depth}-{max_depth} m)"
        )
    return float(np.median(good))
