"""The ray-cast test scenes are exact: points deprojected from their depth lie on the
shapes' surfaces, and the labels agree with the geometry."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.geometry import deproject_pixels, transform_points
from lightgrasp.perception import estimate_pose
from lightgrasp.perception.synthetic import (
    SHELF_TOP_Z,
    Box,
    Cylinder,
    Ellipsoid,
    shelf_camera,
    shelf_scene,
)


def _points(scene, label):
    v, u = np.nonzero(scene.labels == label)
    uv = np.stack([u, v], axis=1).astype(float)
    return transform_points(
        scene.cam2base, deproject_pixels(uv, scene.depth[v, u], scene.intrinsics)
    )


def test_camera_looks_along_x_pitched_down():
    c2b = shelf_camera((0.1, 0.0, 0.3), pitch_deg=25.0)
    z = c2b[:3, 2]
    assert np.allclose(z, [np.cos(np.radians(25)), 0, -np.sin(np.radians(25))])
    assert np.allclose(c2b[:3, 0], [0, -1, 0])  # image right = base -y
    assert np.linalg.det(c2b[:3, :3]) == pytest.approx(1.0)


def test_surfaces_are_exact():
    z0 = SHELF_TOP_Z
    box = Box((0.55, 0.10, z0 + 0.05), (0.06, 0.08, 0.10), yaw_deg=20.0)
    cyl = Cylinder((0.55, -0.05, z0 + 0.06), 0.03, 0.12)
    egg = Ellipsoid((0.50, 0.0, z0 + 0.03), (0.0225, 0.0225, 0.03))
    scene = shelf_scene([(1, box), (2, cyl), (3, egg)], target=(0.55, 0.0, z0 + 0.05))
    assert all((scene.labels == k).sum() > 200 for k in (1, 2, 3))
    P = _points(scene, 2)
    r = np.hypot(P[:, 0] - 0.55, P[:, 1] + 0.05)
    on_side = np.abs(r - 0.03) < 1e-6
    on_top = np.abs(P[:, 2] - (z0 + 0.12)) < 1e-6
    assert np.all(on_side | on_top)
    P = _points(scene, 3)
    q = (P - egg.center) / np.array(egg.radii)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-6)
    P = _points(scene, 1) - box.center
    a = np.radians(-20.0)
    P = P @ np.array([[np.cos(a), np.sin(a), 0], [-np.sin(a), np.cos(a), 0], [0, 0, 1]])
    assert np.all(np.max(np.abs(P) / (np.array(box.size) / 2), axis=1) > 1 - 1e-6)
    assert np.all(np.abs(P) <= np.array(box.size) / 2 + 1e-6)
    assert np.all(np.isfinite(scene.depth[scene.labels >= 0]))


def test_tube_has_a_hole():
    tape = Cylinder((0.55, 0.0, SHELF_TOP_Z + 0.025), 0.05, 0.05, inner_radius=0.038)
    scene = shelf_scene([(1, tape)], target=tape.center)
    P = _points(scene, 1)
    r = np.hypot(P[:, 0] - 0.55, P[:, 1])
    assert r.min() >= 0.038 - 1e-6 and r.max() <= 0.05 + 1e-6
    steep = shelf_scene([(1, tape)], target=tape.center, pitch_deg=70.0)
    pose = estimate_pose(steep.labels == 1)
    assert pose.area_px > pose.blob_area_px + 100  # seen from above the hole shows the shelf
    rgb = scene.rgb()
    assert rgb.shape == (*scene.labels.shape, 3) and rgb.dtype == np.uint8
