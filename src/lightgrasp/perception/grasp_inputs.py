"""Checked inputs of :func:`lightgrasp.perception.grasp.prepare_grasp_problem`: its
arguments, the object's posture and centre point, and the obstacle mask as points
(with depth) and pixels (without)."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from lightgrasp.errors import DepthError, InputError
from lightgrasp.geometry import CameraIntrinsics, deproject_pixels, transform_points
from lightgrasp.perception.grasp_geometry import column_medians
from lightgrasp.perception.points import (
    ObjectPoints,
    check_inputs,
    object_points,
    pixel_point,
    require_points,
)
from lightgrasp.perception.pose2d import ObjectPose2D, check_mask, mask_pixels
from lightgrasp.perception.posture import (
    POSTURES,
    PostureResult,
    classify_posture,
    posture_from_points,
)


def check_unit_horizontal(v: Sequence[float], name: str) -> np.ndarray:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) < 1e-9:
        raise InputError(f"{name} must be 3 finite numbers, not all zero, got {v!r}")
    a = a / np.linalg.norm(a)
    if abs(a[2]) > 1e-6:
        raise InputError(f"{name} must be horizontal (z = 0) in the base frame, got {v!r}")
    return a


def check_search_args(
    posture: str | None,
    approach_upright: Sequence[float],
    pregrasp_distance: float,
    search_step: float,
    min_depth: float,
    max_depth: float,
    points_without_pose: bool,
) -> np.ndarray:
    """Raise :class:`InputError` on a bad argument; the unit upright approach."""
    if posture is not None and posture not in POSTURES:
        raise InputError(f"posture must be None or one of {POSTURES}, got {posture!r}")
    approach = check_unit_horizontal(approach_upright, "approach_upright")
    for name, val in (("pregrasp_distance", pregrasp_distance), ("search_step", search_step)):
        if not np.isfinite(val) or val < 0 or (name == "search_step" and val <= 0):
            raise InputError(f"{name} must be finite and positive, got {val!r}")
    if not (0 <= min_depth < max_depth):
        raise InputError(f"need 0 <= min_depth < max_depth, got {min_depth}, {max_depth}")
    if points_without_pose:
        raise InputError("plan_grasp: points need the pose2d they were computed from")
    return approach


def object_inputs(
    pose2d: ObjectPose2D,
    depth: np.ndarray,
    intrinsics: CameraIntrinsics,
    cam2base: np.ndarray,
    points: ObjectPoints | None,
    max_points: int,
    depth_range: tuple[float, float],
) -> tuple[np.ndarray, np.ndarray, ObjectPoints]:
    """Checked (depth, cam2base) and the object's points: ``points`` when given, else
    computed; raises :class:`DepthError` when there are too few. The depth is returned
    in its own dtype: its users here read a few pixels and convert those to float."""
    d, c2b = check_inputs(pose2d, depth, intrinsics, cam2base, as_float=False)
    kw = {"min_depth": depth_range[0], "max_depth": depth_range[1]}
    pts = points
    if pts is None:
        d64 = d.astype(float, copy=False)
        pts = object_points(pose2d, d64, intrinsics, c2b, max_points=max_points, **kw)
    require_points(pts)
    return d, c2b, pts


def classify(
    mask: np.ndarray,
    depth: np.ndarray,
    intrinsics: CameraIntrinsics,
    cam2base: np.ndarray,
    pts: ObjectPoints,
    pose2d: ObjectPose2D,
    major: np.ndarray,
    method: str,
    depth_range: tuple[float, float],
) -> PostureResult:
    """The object's posture: from its points (``method == "depth"``) or the classifier."""
    if method == "depth":
        return posture_from_points(pts, major=major)
    return classify_posture(
        mask,
        depth,
        intrinsics,
        cam2base,
        method=method,
        pose2d=pose2d,
        min_depth=depth_range[0],
        max_depth=depth_range[1],
    )


def centre_point(
    depth: np.ndarray,
    pose2d: ObjectPose2D,
    intrinsics: CameraIntrinsics,
    cam2base: np.ndarray,
    pts: ObjectPoints,
    depth_range: tuple[float, float],
    notes: list[str],
) -> np.ndarray:
    """The base-frame point at the mask's centroid; the points' median (and a note in
    ``notes``) where the centroid has no valid depth."""
    lo, hi = depth_range
    try:
        return pixel_point(
            depth, *pose2d.centroid, intrinsics, cam2base, min_depth=lo, max_depth=hi
        )
    except DepthError:
        notes.append("no valid depth at the centroid: using the points' median")
        return column_medians(pts.P_base)


def obstacle_data(
    obstacles: np.ndarray | None,
    depth: np.ndarray,
    intrinsics: CameraIntrinsics,
    cam2base: np.ndarray,
    min_depth: float,
    max_depth: float,
    max_points: int = 2000,
) -> tuple[np.ndarray, np.ndarray]:
    """Obstacle points with depth (M, 3 base) and pixels without depth (K, 2)."""
    if obstacles is None:
        return np.zeros((0, 3)), np.zeros((0, 2), int)
    ob = check_mask(obstacles, name="obstacles")
    if ob.shape != depth.shape:
        raise InputError(f"obstacles shape {ob.shape} does not match depth shape {depth.shape}")
    bx, by, bw, bh = cv2.boundingRect(ob)
    vv, uu = mask_pixels(ob[by : by + bh, bx : bx + bw])
    vv, uu = vv + by, uu + bx
    z = depth[vv, uu].astype(float, copy=False)  # as the float64 frame's values
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(z) & (z >= min_depth) & (z <= max_depth)
    no_depth = np.stack([uu[~ok], vv[~ok]], axis=1)
    uu, vv, z = uu[ok], vv[ok], z[ok]
    if z.size > max_points:
        step = int(np.ceil(z.size / max_points))
        uu, vv, z = uu[::step], vv[::step], z[::step]
    P_cam = deproject_pixels(np.stack([uu, vv], axis=1), z, intrinsics)
    return transform_points(cam2base, P_cam) if z.size else np.zeros((0, 3)), no_depth


def box_width_at(
    box_xyxy: Sequence[float],
    P_c: np.ndarray,
    base2cam: np.ndarray,
    intrinsics: CameraIntrinsics,
) -> float:
    """The width (m) of the image box ``box_xyxy`` at the depth of the object's centre
    point ``P_c`` (base frame): pixels x depth / fx. :class:`InputError` on a box that is
    not 4 finite numbers with x2 >= x1."""
    b = np.asarray(box_xyxy, dtype=float)
    if b.shape != (4,) or not np.all(np.isfinite(b)) or b[2] < b[0]:
        raise InputError(f"box_xyxy must be 4 finite numbers x1, y1, x2, y2, got {box_xyxy!r}")
    z = float(transform_points(base2cam, np.asarray(P_c, float))[2])
    return max(float(b[2] - b[0]) * z / intrinsics.fx, 0.0)
