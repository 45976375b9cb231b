"""Pure numpy geometry of catalogue items: rotated extents, bounding boxes, volumes.

Used by the scene generator (no simulator needed) and by the MJCF builder.
"""

from __future__ import annotations

import math

import numpy as np

from lightgrasp.config.items import ItemSpec, ShapePart
from lightgrasp.geometry import matrix_from_rpy
from lightgrasp.sim.meshes import load_mesh


def part_rotation(part: ShapePart) -> np.ndarray:
    """The part's rotation in the item frame (3, 3)."""
    return matrix_from_rpy(*part.rpy)


def part_half_extent(part: ShapePart, R: np.ndarray) -> np.ndarray:
    """Exact half extents (3,) along the reference axes of a primitive rotated by ``R``
    (a mesh is not centred on its origin: :func:`part_points` gives its points)."""
    s = part.size
    if part.shape == "box":
        return np.abs(R) @ np.asarray(s)
    if part.shape == "sphere":
        return np.full(3, s[0])
    if part.shape == "ellipsoid":
        return np.sqrt((R**2) @ (np.asarray(s) ** 2))
    axis = np.abs(R[:, 2])
    r, half = s[0], s[1]
    if part.shape == "cylinder":
        return r * np.sqrt(np.clip(1.0 - axis**2, 0.0, 1.0)) + half * axis
    if part.shape == "capsule":
        return r + half * axis
    raise ValueError(f"unknown shape {part.shape!r}")


def item_bounds(
    item: ItemSpec, R_item: np.ndarray | None = None, *, collision_only: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounds (lo, hi) of the item rotated by ``R_item`` about its origin."""
    R0 = np.eye(3) if R_item is None else np.asarray(R_item, dtype=float)
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for part in item.parts:
        if collision_only and not part.collide:
            continue
        if part.mesh is not None:
            P = part_points(part, collision_only=collision_only) @ R0.T
            lo, hi = np.minimum(lo, P.min(0)), np.maximum(hi, P.max(0))
            continue
        R = R0 @ part_rotation(part)
        c = R0 @ np.asarray(part.pos)
        e = part_half_extent(part, R)
        lo = np.minimum(lo, c - e)
        hi = np.maximum(hi, c + e)
    return lo, hi


def part_points(part: ShapePart, *, collision_only: bool = False) -> np.ndarray:
    """A mesh part's vertices (its convex pieces' with ``collision_only``) in the item
    frame (N, 3)."""
    if part.mesh is None:
        raise ValueError(f"part_points needs a mesh part, got {part.shape!r}")
    mesh = load_mesh(part.mesh)
    P = np.concatenate(mesh.hulls) if collision_only else mesh.vertices
    return P @ part_rotation(part).T + np.asarray(part.pos)


def part_volume(part: ShapePart) -> float:
    """Volume in m^3 (overlaps between parts are not subtracted)."""
    if part.mesh is not None:
        return load_mesh(part.mesh).volume
    s = part.size
    if part.shape == "box":
        return 8.0 * s[0] * s[1] * s[2]
    if part.shape == "sphere":
        return 4.0 / 3.0 * math.pi * s[0] ** 3
    if part.shape == "ellipsoid":
        return 4.0 / 3.0 * math.pi * s[0] * s[1] * s[2]
    if part.shape == "cylinder":
        return math.pi * s[0] ** 2 * 2.0 * s[1]
    if part.shape == "capsule":
        return math.pi * s[0] ** 2 * 2.0 * s[1] + 4.0 / 3.0 * math.pi * s[0] ** 3
    raise ValueError(f"unknown shape {part.shape!r}")


def part_masses(item: ItemSpec) -> list[float]:
    """The item's mass spread over its colliding parts by volume (0 for visual parts)."""
    vols = [part_volume(p) if p.collide else 0.0 for p in item.parts]
    total = sum(vols)
    return [item.mass_kg * v / total for v in vols]


def width_through(item: ItemSpec, point: np.ndarray, axis: int) -> float:
    """Extent (m) of the item's colliding parts along ``axis`` (0 x, 1 y, 2 z) on the
    line through ``point`` (item frame): what a gripper closing there must span.

    Parts (a mesh: its convex pieces) are treated by their bounding boxes, so the value
    is an upper bound for round parts; 0 when the line misses the item (a hollow centre).
    """
    p = np.asarray(point, dtype=float)
    lo, hi = np.inf, -np.inf
    others = [k for k in range(3) if k != axis]
    for c, e in _collision_boxes(item):
        if all(abs(p[k] - c[k]) <= e[k] for k in others):
            lo = min(lo, c[axis] - e[axis])
            hi = max(hi, c[axis] + e[axis])
    return 0.0 if hi < lo else float(hi - lo)


def _collision_boxes(item: ItemSpec) -> list[tuple[np.ndarray, np.ndarray]]:
    """(centre, half extents) of the item-frame bounding box of every colliding
    primitive and of every convex piece of a mesh."""
    boxes = []
    for part in item.collision_parts:
        if part.mesh is None:
            boxes.append((np.asarray(part.pos), part_half_extent(part, part_rotation(part))))
            continue
        R, t = part_rotation(part), np.asarray(part.pos)
        for hull in load_mesh(part.mesh).hulls:
            P = hull @ R.T + t
            boxes.append((0.5 * (P.min(0) + P.max(0)), 0.5 * (P.max(0) - P.min(0))))
    return boxes


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """Rotation matrix -> unit quaternion (w, x, y, z), w >= 0 (MuJoCo's order)."""
    R = np.asarray(R, dtype=float)
    t = np.trace(R)
    if t > 0.0:
        s = 2.0 * math.sqrt(t + 1.0)
        q = np.array(
            [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
        )
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + R[i, i] - R[j, j] - R[k, k], 1e-300))
        q = np.empty(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q /= np.linalg.norm(q)
    return q if q[0] >= 0.0 else -q


def matrix_from_quat(q: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) -> rotation matrix."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
