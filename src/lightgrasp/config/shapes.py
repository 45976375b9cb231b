"""An item part as MuJoCo primitives: the value the simulator and the planner use.

:func:`expand_part` turns one catalogue part (already in metres, radians and half
sizes) into :class:`ShapePart` values; a ``ring`` becomes ``segments`` boxes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from lightgrasp.config.types import RGBA

if TYPE_CHECKING:
    from lightgrasp.config.items import LabelSpec


@dataclass(frozen=True)
class ShapePart:
    """One primitive of an item, in the item frame (metres, radians).

    ``size`` holds MuJoCo half-sizes: box (hx, hy, hz), cylinder (r, half_height),
    capsule (r, half_cylinder_length), ellipsoid (rx, ry, rz), sphere (r,).
    ``ring`` parts never appear here: they are expanded into boxes. A ``mesh`` part has
    no ``size`` (``()``): its geometry is the file in ``mesh`` (``lightgrasp.sim.meshes``
    loads it).
    """

    shape: str
    size: tuple[float, ...]
    pos: tuple[float, float, float]
    rpy: tuple[float, float, float]
    rgba: RGBA
    label: LabelSpec | None
    collide: bool
    friction: float | None
    mesh: MeshRef | None = None


@dataclass(frozen=True)
class MeshRef:
    """A mesh part's asset: an absolute file path (OBJ, STL or MuJoCo XML), the scale
    applied to its coordinates and how its collision geometry is made (``auto``: a
    CoACD convex decomposition when ``coacd`` is installed, else ``hulls``: one convex
    hull per connected piece of the mesh)."""

    path: str
    scale: float
    collision: str


def expand_part(
    shape: str,
    half: tuple[float, ...],
    pos: tuple[float, float, float],
    rpy: tuple[float, float, float],
    *,
    rgba: RGBA,
    label: LabelSpec | None,
    collide: bool,
    friction: float | None,
    segments: int = 16,
) -> list[ShapePart]:
    """The primitives of one part; ``half`` is half the YAML's full sizes (metres)."""
    if shape == "ring":
        return _ring(half, segments, pos, rpy, rgba, label, collide, friction)
    if shape == "cylinder":
        size: tuple[float, ...] = (half[0], half[1])
    elif shape == "capsule":
        size = (half[0], half[1] - half[0])
    else:
        size = half
    return [ShapePart(shape, size, pos, rpy, rgba, label, collide, friction)]


def _ring(
    half: tuple[float, ...],
    segments: int,
    pos: tuple[float, float, float],
    rpy: tuple[float, float, float],
    rgba: RGBA,
    label: LabelSpec | None,
    collide: bool,
    friction: float | None,
) -> list[ShapePart]:
    """A hollow ring (axis along the part z) as ``segments`` boxes around the axis."""
    r_out, r_in, half_w = half
    wall = r_out - r_in
    r_mid = 0.5 * (r_out + r_in)
    tangential = r_out * math.tan(math.pi / segments)  # half length: closes the outside
    R_part = _matrix_from_rpy(*rpy)
    parts = []
    for k in range(segments):
        phi = 2.0 * math.pi * k / segments
        local = (r_mid * math.cos(phi), r_mid * math.sin(phi), 0.0)
        c = [pos[i] + sum(R_part[i][j] * local[j] for j in range(3)) for i in range(3)]
        seg_rpy = _rpy_from_matrix(_matmul(R_part, _matrix_from_rpy(0.0, 0.0, phi)))
        box = (wall / 2.0, tangential, half_w)
        parts.append(
            ShapePart("box", box, (c[0], c[1], c[2]), seg_rpy, rgba, label, collide, friction)
        )
    return parts


# Tiny rotation helpers (the config layer sits below lightgrasp.geometry).
Mat3 = list[list[float]]


def _matmul(a: Mat3, b: Mat3) -> Mat3:
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def _matrix_from_rpy(roll: float, pitch: float, yaw: float) -> Mat3:
    """R = Rz(yaw) Ry(pitch) Rx(roll), as lightgrasp.geometry.matrix_from_rpy."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]]
    ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]]
    rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]]
    return _matmul(rz, _matmul(ry, rx))


def _rpy_from_matrix(R: Mat3) -> tuple[float, float, float]:
    pitch = math.asin(max(-1.0, min(1.0, -R[2][0])))
    if abs(math.cos(pitch)) < 1e-9:
        return (0.0, pitch, math.atan2(-R[0][1], R[1][1]))
    return (math.atan2(R[2][1], R[2][2]), pitch, math.atan2(R[1][0], R[0][0]))
