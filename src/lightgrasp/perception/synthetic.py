"""Analytic ray-cast scenes: exact masks and planar depth of boxes, cylinders, tubes and
ellipsoids seen by a pinhole camera. For tests, samples and benchmarks of the
perception math (the simulator is a separate layer); pure numpy, no I/O.

    cam2base = shelf_camera((0.10, 0.0, 0.35))
    scene = render_scene([(1, Cylinder((0.5, 0, 0.06), 0.033, 0.12))], intr, cam2base)
    mask = scene.labels == 1
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lightgrasp.geometry import CameraIntrinsics, make_transform, rot_z

_INF = np.inf


def _vec(v: Sequence[float] | np.ndarray) -> np.ndarray:
    return np.asarray(v, dtype=float).reshape(3)


def _safe(d: np.ndarray) -> np.ndarray:
    return np.where(np.abs(d) < 1e-12, 1e-12, d)


def _first_root(a: np.ndarray, b: np.ndarray, c: np.ndarray, far: bool = False) -> np.ndarray:
    disc = b * b - 4.0 * a * c
    ok = (disc >= 0) & (np.abs(a) > 1e-15)
    sq = np.sqrt(np.where(ok, disc, 0.0))
    a2 = np.where(ok, 2.0 * a, 1.0)
    t = (-b + sq) / a2 if far else (-b - sq) / a2
    return np.where(ok & (t > 1e-9), t, _INF)


@dataclass(frozen=True)
class Box:
    """Box of full ``size`` (x, y, z) centred at ``center``, rotated by ``yaw_deg`` about z."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw_deg: float = 0.0

    def intersect(self, o: np.ndarray, d: np.ndarray) -> np.ndarray:
        R = rot_z(np.radians(self.yaw_deg))
        ol, dl = (o - _vec(self.center)) @ R, _safe(d @ R)
        h = _vec(self.size) / 2.0
        t1, t2 = (-h - ol) / dl, (h - ol) / dl
        tmin = np.minimum(t1, t2).max(axis=1)
        tmax = np.maximum(t1, t2).min(axis=1)
        return np.where((tmax >= tmin) & (tmin > 1e-9), tmin, _INF)


@dataclass(frozen=True)
class Ellipsoid:
    """Ellipsoid with semi-axes ``radii`` (x, y, z), rotated by ``yaw_deg`` about z then
    tilted by ``tilt_deg`` about the (yawed) y axis."""

    center: tuple[float, float, float]
    radii: tuple[float, float, float]
    yaw_deg: float = 0.0
    tilt_deg: float = 0.0

    def intersect(self, o: np.ndarray, d: np.ndarray) -> np.ndarray:
        ty = np.radians(self.tilt_deg)
        c, s = np.cos(ty), np.sin(ty)
        R = rot_z(np.radians(self.yaw_deg)) @ np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
        r = _vec(self.radii)
        ol, dl = ((o - _vec(self.center)) @ R) / r, (d @ R) / r
        a = np.einsum("ij,ij->i", dl, dl)
        b = 2.0 * dl @ ol
        cc = np.full_like(a, float(ol @ ol) - 1.0)
        return _first_root(a, b, cc)


@dataclass(frozen=True)
class Cylinder:
    """Finite cylinder (``inner_radius`` > 0 makes a tube, e.g. a roll of tape).

    ``axis`` is a direction (default vertical); ``length`` the full length along it.
    """

    center: tuple[float, float, float]
    radius: float
    length: float
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    inner_radius: float = 0.0

    def intersect(self, o: np.ndarray, d: np.ndarray) -> np.ndarray:
        u = _vec(self.axis) / np.linalg.norm(self.axis)
        op = o - _vec(self.center)
        ou, du = float(op @ u), d @ u
        o_perp, d_perp = op - ou * u, d - du[:, None] * u
        hl = self.length / 2.0

        def side(radius: float, far: bool) -> np.ndarray:
            a = np.einsum("ij,ij->i", d_perp, d_perp)
            b = 2.0 * d_perp @ o_perp
            c = np.full_like(a, float(o_perp @ o_perp) - radius**2)
            t = _first_root(a, b, c, far=far)
            with np.errstate(invalid="ignore"):
                return np.where(np.abs(ou + t * du) <= hl, t, _INF)

        best = side(self.radius, far=False)
        for cap in (-hl, hl):
            t = (cap - ou) / _safe(du)
            q = o_perp + t[:, None] * d_perp
            rr = np.einsum("ij,ij->i", q, q)
            ok = (t > 1e-9) & (rr <= self.radius**2) & (rr >= self.inner_radius**2)
            best = np.minimum(best, np.where(ok, t, _INF))
        if self.inner_radius > 0:
            best = np.minimum(best, side(self.inner_radius, far=True))
        return best


Shape = Box | Ellipsoid | Cylinder


@dataclass(frozen=True, eq=False)
class SyntheticScene:
    """Rendered scene: planar depth (m, NaN where nothing is hit) and labels (-1 none)."""

    depth: np.ndarray
    labels: np.ndarray
    intrinsics: CameraIntrinsics
    cam2base: np.ndarray

    def rgb(self, colours: dict[int, tuple[int, int, int]] | None = None) -> np.ndarray:
        """A shaded RGB uint8 image (Lambert shading from depth-gradient normals)."""
        h, w = self.labels.shape
        dz = np.nan_to_num(self.depth, nan=10.0)
        gy, gx = np.gradient(dz)
        k = self.intrinsics
        n = np.stack(
            [
                -gx * k.fx / np.maximum(dz, 1e-3),
                -gy * k.fy / np.maximum(dz, 1e-3),
                -np.ones_like(dz),
            ],
            axis=-1,
        )
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        shade = np.clip(0.35 + 0.65 * np.abs(n @ np.array([0.3, -0.5, -0.8]) / 1.0), 0, 1)
        img = np.full((h, w, 3), 200, dtype=float)
        palette = colours or {}
        for lab in np.unique(self.labels):
            rng = np.random.default_rng(int(lab) + 7)
            col = palette.get(int(lab), tuple(int(c) for c in rng.integers(40, 230, 3)))
            img[self.labels == lab] = col
        return np.clip(img * shade[..., None], 0, 255).astype(np.uint8)


def shelf_camera(
    position: Sequence[float] | np.ndarray, *, pitch_deg: float = 25.0, yaw_deg: float = 0.0
) -> np.ndarray:
    """cam2base of a camera at ``position`` looking along base +x (rotated by ``yaw_deg``
    about z) and pitched ``pitch_deg`` down: the eye-in-hand view with the tool level."""
    p = np.radians(pitch_deg)
    z = np.array([np.cos(p), 0.0, -np.sin(p)])
    x = np.array([0.0, -1.0, 0.0])
    R = rot_z(np.radians(yaw_deg)) @ np.column_stack([x, np.cross(z, x), z])
    return make_transform(R, _vec(position))


def render_scene(
    shapes: Sequence[tuple[int, Shape]], intrinsics: CameraIntrinsics, cam2base: np.ndarray
) -> SyntheticScene:
    """Ray-cast ``(label, shape)`` pairs (label >= 0; several shapes may share one)."""
    k = intrinsics
    v, u = np.mgrid[0 : k.height, 0 : k.width]
    d_cam = np.stack(
        [(u.ravel() - k.cx) / k.fx, (v.ravel() - k.cy) / k.fy, np.ones(u.size)], axis=1
    )
    d = d_cam @ cam2base[:3, :3].T  # t along d is the planar depth
    o = cam2base[:3, 3]
    best = np.full(u.size, _INF)
    labels = np.full(u.size, -1, dtype=np.int32)
    for lab, shape in shapes:
        t = shape.intersect(o, d)
        closer = t < best
        best[closer] = t[closer]
        labels[closer] = lab
    depth = np.where(np.isfinite(best), best, np.nan).reshape(k.height, k.width)
    return SyntheticScene(depth, labels.reshape(k.height, k.width), k, np.asarray(cam2base))


SHELF_TOP_Z = 0.10


def shelf_scene(
    objects: Sequence[tuple[int, Shape]],
    *,
    target: Sequence[float] = (0.55, 0.0, 0.13),
    distance: float = 0.38,
    pitch_deg: float = 25.0,
    lateral: float = 0.0,
    height_offset: float = 0.0,
    intrinsics: CameraIntrinsics | None = None,
) -> SyntheticScene:
    """Objects (labels >= 1) on a shelf board in front of a back wall (label 0), seen by
    the eye-in-hand camera placed ``distance`` from ``target`` along its pitched optical
    axis (then moved ``lateral`` along base y and ``height_offset`` along z)."""
    k = intrinsics or CameraIntrinsics.from_fovy(70.0, 672, 376)
    p = np.radians(pitch_deg)
    cam = _vec(target) - distance * np.array([np.cos(p), 0.0, -np.sin(p)])
    cam += np.array([0.0, lateral, height_offset])
    static: list[tuple[int, Shape]] = [
        (0, Box((0.60, 0.0, SHELF_TOP_Z - 0.01), (0.50, 1.5, 0.02))),
        (0, Box((0.86, 0.0, 0.35), (0.02, 1.5, 0.7))),
    ]
    return render_scene(static + list(objects), k, shelf_camera(cam, pitch_deg=pitch_deg))
