"""estimate_pose: PCA angle / centroid against OpenCV drawings, conventions, bad masks."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from lightgrasp.errors import InputError, PerceptionError
from lightgrasp.perception import check_mask, estimate_pose
from lightgrasp.perception.pose2d import wrap_deg90

H, W = 376, 672


def _angle_err(a: float, b: float) -> float:
    return abs(wrap_deg90(a - b))


def _rect_mask(center, size, angle) -> np.ndarray:
    m = np.zeros((H, W), np.uint8)
    box = cv2.boxPoints((center, size, angle))
    cv2.fillPoly(m, [np.round(box).astype(np.int32)], 1)
    return m


def test_rotated_rectangles_angle_and_centroid():
    # Integer centres keep the rounded polygon point-symmetric (no rasterisation bias).
    rng = np.random.default_rng(20250917)
    for _ in range(150):
        ang = rng.uniform(-180.0, 180.0)
        w = rng.uniform(80.0, 250.0)
        h = max(w / rng.uniform(2.0, 6.0), 12.0)
        c = (int(rng.integers(150, 520)), int(rng.integers(130, 246)))
        pose = estimate_pose(_rect_mask(c, (w, h), ang))
        assert _angle_err(pose.angle_deg, ang) < 1.0, (ang, w, h, pose.angle_deg)
        assert np.hypot(pose.centroid[0] - c[0], pose.centroid[1] - c[1]) < 0.5
        assert -90.0 <= pose.angle_deg < 90.0
        rect = pose.min_area_rect
        assert _angle_err(rect.angle_deg, ang) < 1.5
        assert rect.size[0] >= rect.size[1]
        assert abs(rect.size[0] - w) < 3.0 and abs(rect.size[1] - h) < 3.0


def test_rotated_ellipses_angle_and_centroid():
    rng = np.random.default_rng(7)
    shift = 8  # sub-pixel centres and axes
    for _ in range(150):
        ang = rng.uniform(-180.0, 180.0)
        a = rng.uniform(20.0, 150.0)
        b = max(a / rng.uniform(1.5, 5.0), 6.0)
        c = (rng.uniform(200.0, 470.0), rng.uniform(150.0, 226.0))
        m = np.zeros((H, W), np.uint8)
        f = 1 << shift
        cv2.ellipse(
            m,
            (round(c[0] * f), round(c[1] * f)),
            (round(a * f), round(b * f)),
            ang,
            0,
            360,
            1,
            -1,
            cv2.LINE_8,
            shift,
        )
        pose = estimate_pose(m)
        assert _angle_err(pose.angle_deg, ang) < 1.0, (ang, a, b, pose.angle_deg)
        assert np.hypot(pose.centroid[0] - c[0], pose.centroid[1] - c[1]) < 0.5
        l1, l2 = pose.eigenvalues
        assert l1 == pytest.approx(a**2 / 4.0, rel=0.08)
        assert l2 == pytest.approx(b**2 / 4.0, rel=0.15, abs=2.5)


@pytest.mark.parametrize(
    ("drawn", "expected"),
    [(0.0, 0.0), (45.0, 45.0), (-45.0, -45.0), (90.0, -90.0), (135.0, -45.0), (180.0, 0.0)],
)
def test_angle_convention(drawn, expected):
    """Image frame, y down: +x is 0, the top-left -> bottom-right diagonal +45."""
    pose = estimate_pose(_rect_mask((300, 180), (160, 40), drawn))
    assert _angle_err(pose.angle_deg, expected) < 0.5
    assert _angle_err(pose.min_area_rect.angle_deg, expected) < 0.5
    v1 = pose.primary_axis
    assert np.degrees(np.arctan2(v1[1], v1[0])) == pytest.approx(pose.angle_deg, abs=1e-9)
    assert np.dot(v1, pose.secondary_axis) == pytest.approx(0.0, abs=1e-12)


def test_diagonal_is_plus_45():
    m = np.zeros((H, W), np.uint8)
    cv2.line(m, (100, 50), (300, 250), 1, 15)  # top-left to bottom-right
    assert estimate_pose(m).angle_deg == pytest.approx(45.0, abs=0.5)


def test_enhanced_point_on_primary_axis():
    m = _rect_mask((300, 180), (160, 40), 30.0)
    for d in (0.0, 20.0, 55.5):
        pose = estimate_pose(m, enhanced_distance_px=d)
        delta = np.subtract(pose.enhanced_point, pose.centroid)
        assert np.linalg.norm(delta) == pytest.approx(d)
        if d:
            assert np.allclose(delta / d, pose.primary_axis)


def test_contour_and_blob_in_full_image_coordinates():
    m = _rect_mask((400, 200), (120, 50), 20.0).astype(bool)
    pose = estimate_pose(m)
    assert np.array_equal(pose.blob_mask(), m)
    x, y, w, h = pose.bbox
    assert pose.contour[:, 0].min() == x and pose.contour[:, 1].min() == y
    assert pose.contour[:, 0].max() == x + w - 1 and pose.contour[:, 1].max() == y + h - 1
    assert pose.n_blobs == 1 and pose.notes == ()


def test_hole_is_filled_for_pca():
    """drawContours(FILLED) fills holes (a roll of tape): PCA sees the disc."""
    m = np.zeros((H, W), np.uint8)
    cv2.circle(m, (300, 180), 60, 1, -1)
    cv2.circle(m, (300, 180), 40, 0, -1)
    pose = estimate_pose(m)
    assert pose.area_px > pose.blob_area_px
    assert pose.area_px == pytest.approx(np.pi * 60**2, rel=0.03)
    assert pose.centroid == pytest.approx((300.0, 180.0), abs=0.2)
    assert pose.ambiguous


def test_empty_mask_raises_perception_error():
    with pytest.raises(PerceptionError, match="empty"):
        estimate_pose(np.zeros((H, W), bool))


def test_several_blobs_keep_the_largest_and_say_so():
    m = _rect_mask((200, 150), (150, 40), 10.0)
    m |= _rect_mask((500, 250), (60, 30), -40.0)
    cv2.circle(m, (600, 60), 5, 1, -1)
    pose = estimate_pose(m)
    assert pose.n_blobs == 3
    assert pose.centroid == pytest.approx((200.0, 150.0), abs=0.5)
    assert _angle_err(pose.angle_deg, 10.0) < 1.0
    assert any("3 blobs" in n and "largest" in n for n in pose.notes)


@pytest.mark.parametrize(
    "dtype_values",
    [
        (bool, (False, True)),
        (np.uint8, (0, 255)),
        (np.uint8, (0, 1)),
        (np.int64, (0, 1)),
        (np.uint16, (0, 7)),
        (np.float32, (0.0, 1.0)),
        (np.float64, (0.0, 1.0)),
    ],
)
def test_accepted_binary_encodings_give_the_same_pose(dtype_values):
    dtype, (off, on) = dtype_values
    ref = _rect_mask((300, 180), (140, 50), 25.0)
    m = np.where(ref > 0, on, off).astype(dtype)
    pose = estimate_pose(m)
    ref_pose = estimate_pose(ref)
    assert pose.centroid == ref_pose.centroid and pose.angle_deg == ref_pose.angle_deg
    assert check_mask(m).dtype == np.uint8


def _label_map():
    m = np.zeros((20, 20), np.int32)
    m[2:5, 2:5], m[10:15, 10:15] = 1, 2
    return m


@pytest.mark.parametrize(
    ("mask", "match"),
    [
        (np.zeros((10, 10, 3), np.uint8), "2-D"),
        (np.zeros((0, 10), np.uint8), "empty"),
        (_label_map(), "several non-zero values"),
        (np.full((10, 10), -1, np.int8), "negative"),
        (np.full((10, 10), 0.5), "soft"),
        (np.array([[0.0, np.nan], [1.0, 0.0]]), "NaN"),
        (np.zeros((4, 4), complex), "not supported"),
        (np.array([["a", "b"]]), "not supported"),
    ],
)
def test_bad_masks_raise_input_error(mask, match):
    with pytest.raises(InputError, match=match):
        estimate_pose(mask)


@pytest.mark.parametrize("d", [-1.0, np.nan, np.inf])
def test_bad_enhanced_distance(d):
    with pytest.raises(InputError, match="enhanced_distance_px"):
        estimate_pose(_rect_mask((300, 180), (140, 50), 0.0), enhanced_distance_px=d)


def test_single_pixel_and_line_masks_are_defined():
    m = np.zeros((50, 50), np.uint8)
    m[10, 20] = 1
    pose = estimate_pose(m)
    assert pose.centroid == (20.0, 10.0) and pose.eigenvalues == (0.0, 0.0)
    assert pose.ambiguous and np.isfinite(pose.angle_deg)
    m[:] = 0
    m[5, 5:40] = 1
    assert estimate_pose(m).angle_deg == 0.0
    m[:] = 0
    m[5:40, 7] = 1
    assert estimate_pose(m).angle_deg == -90.0
