"""classify_posture: the depth rule (incl. the paper's upright-egg failure case) and the
paper's centroid / enhanced-point rule, on ray-cast scenes."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from lightgrasp.errors import DepthError, InputError
from lightgrasp.perception import classify_posture, estimate_pose
from lightgrasp.perception.synthetic import (
    SHELF_TOP_Z,
    Box,
    Cylinder,
    Ellipsoid,
    shelf_scene,
)

Z0 = SHELF_TOP_Z
EGG_UP = Ellipsoid((0.55, 0.0, Z0 + 0.030), (0.0225, 0.0225, 0.030))  # 45 x 60 mm


def _classify(shape, *, method="depth", enhanced=20.0, **view):
    scene = shelf_scene([(1, shape)], target=shape.center, **view)
    mask = scene.labels == 1
    pose = estimate_pose(mask, enhanced_distance_px=enhanced)
    return classify_posture(
        mask, scene.depth, scene.intrinsics, scene.cam2base, method=method, pose2d=pose
    )


@pytest.mark.parametrize("distance", [0.30, 0.38, 0.45, 0.50])
@pytest.mark.parametrize("lateral", [0.0, 0.08])
def test_upright_egg_is_upright_with_the_depth_rule(distance, lateral):
    """The paper misread an upright egg-shaped toy as lying (section 3)."""
    res = _classify(EGG_UP, distance=distance, lateral=lateral)
    assert res.posture == "upright", res
    assert res.method == "depth" and res.threshold == 1.0
    assert 0.035 < res.vertical_m < 0.062
    assert res.vertical_m > res.horizontal_m


@pytest.mark.parametrize(
    "shape",
    [
        Ellipsoid((0.55, 0.0, Z0 + 0.0225), (0.0225, 0.030, 0.0225)),  # egg lying across
        Ellipsoid((0.55, 0.0, Z0 + 0.0225), (0.030, 0.0225, 0.0225)),  # egg lying, pointing
        Ellipsoid((0.55, 0.0, Z0 + 0.0225), (0.030, 0.0225, 0.0225), yaw_deg=45.0),
    ],
)
@pytest.mark.parametrize("distance", [0.30, 0.40, 0.50])
def test_lying_egg_is_lying_with_the_depth_rule(shape, distance):
    assert _classify(shape, distance=distance).posture == "lying"


@pytest.mark.parametrize(
    ("shape", "posture"),
    [
        (Cylinder((0.55, 0.0, Z0 + 0.061), 0.033, 0.122), "upright"),  # soup can
        (Cylinder((0.55, 0.0, Z0 + 0.033), 0.033, 0.122, axis=(0, 1, 0)), "lying"),
        (Cylinder((0.55, 0.0, Z0 + 0.033), 0.033, 0.122, axis=(1, 1, 0)), "lying"),
        (Box((0.55, 0.0, Z0 + 0.075), (0.058, 0.10, 0.15)), "upright"),
        (Box((0.55, 0.0, Z0 + 0.015), (0.06, 0.09, 0.03), yaw_deg=30.0), "lying"),  # soap
        (Box((0.55, 0.0, Z0 + 0.02), (0.19, 0.05, 0.04), yaw_deg=80.0), "lying"),  # toothpaste
    ],
)
@pytest.mark.parametrize("method", ["depth", "paper"])
def test_everyday_items(shape, posture, method):
    assert _classify(shape, method=method).posture == posture


def test_paper_rule_fails_on_the_egg_when_the_enhanced_point_is_near_the_centroid():
    """The paper's failure mechanism: for a small object the enhanced point lies close to
    the centroid, the vertical separation falls under the threshold -> "lying". The
    depth rule does not depend on it."""
    paper = _classify(EGG_UP, method="paper", enhanced=5.0)
    assert paper.posture == "lying" and paper.vertical_m < paper.threshold
    assert _classify(EGG_UP, method="depth", enhanced=5.0).posture == "upright"


def test_paper_rule_measures_the_centroid_enhanced_point_separation():
    can = Cylinder((0.55, 0.0, Z0 + 0.061), 0.033, 0.122)
    res = _classify(can, method="paper", enhanced=30.0, distance=0.38)
    assert res.method == "paper" and res.threshold == 0.015 and res.n_points == 2
    # 30 px at ~0.38 m with fy ~ 268 px: ~40 mm along the image, mostly vertical.
    assert 0.025 < res.vertical_m < 0.05 and res.horizontal_m < 0.01


def test_paper_rule_notes_an_enhanced_point_off_the_object():
    res = _classify(EGG_UP, method="paper", enhanced=60.0)
    assert any("outside the object" in n for n in res.notes)


def test_custom_threshold():
    can = Cylinder((0.55, 0.0, Z0 + 0.061), 0.033, 0.122)
    assert _classify(can).posture == "upright"
    scene = shelf_scene([(1, can)], target=can.center)
    res = classify_posture(
        scene.labels == 1, scene.depth, scene.intrinsics, scene.cam2base, threshold=5.0
    )
    assert res.posture == "lying" and res.threshold == 5.0


@pytest.fixture(scope="module")
def can_scene():
    can = Cylinder((0.55, 0.0, Z0 + 0.061), 0.033, 0.122)
    return shelf_scene([(1, can)], target=can.center)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"method": "mean"}, "method"),
        ({"threshold": 0.0}, "threshold"),
        ({"threshold": np.nan}, "threshold"),
    ],
)
def test_bad_arguments(can_scene, kwargs, match):
    s = can_scene
    with pytest.raises(InputError, match=match):
        classify_posture(s.labels == 1, s.depth, s.intrinsics, s.cam2base, **kwargs)


def test_shape_mismatches(can_scene):
    s = can_scene
    mask = s.labels == 1
    with pytest.raises(InputError, match="depth shape"):
        classify_posture(mask, s.depth[:-1], s.intrinsics, s.cam2base)
    with pytest.raises(InputError, match="mask shape"):
        classify_posture(mask[:, :-1], s.depth, s.intrinsics, s.cam2base)
    with pytest.raises(InputError, match="cam2base"):
        classify_posture(mask, s.depth, s.intrinsics, np.eye(3))


@pytest.mark.parametrize("method", ["depth", "paper"])
def test_missing_depth_raises_depth_error(can_scene, method):
    s = can_scene
    with pytest.raises(DepthError):
        classify_posture(
            s.labels == 1, np.full_like(s.depth, np.nan), s.intrinsics, s.cam2base, method=method
        )


def test_a_mask_bleeding_past_the_silhouette_does_not_make_a_bottle_lie():
    """A model mask one or two pixels wider than an upright bottle sees the background
    behind its sides; those points (metres behind) must not stretch its horizontal extent
    (seen in the simulator: an upright protein drink taken for lying)."""
    from lightgrasp.perception.points import edge_consistent, object_points

    bottle = Cylinder((0.55, 0.0, Z0 + 0.085), 0.03, 0.17)
    scene = shelf_scene([(1, bottle)], target=bottle.center, distance=0.5)
    true = scene.labels == 1
    wide = cv2.dilate(true.astype(np.uint8), np.ones((1, 5), np.uint8)).astype(bool)
    assert (wide & ~true).sum() > 50
    pose = estimate_pose(wide)
    x, y, w, h = pose.bbox
    kept = edge_consistent(pose.blob, scene.depth[y : y + h, x : x + w])
    bled = (wide & ~true)[y : y + h, x : x + w]
    # the background pixels go (some near the base stay: the board there continues the
    # bottle's depth within the tolerance)
    assert (kept & bled).sum() <= 0.2 * bled.sum()
    inner = cv2.erode(true.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    assert kept[inner[y : y + h, x : x + w]].all()  # the bottle's own pixels stay
    pts = object_points(pose, scene.depth, scene.intrinsics, scene.cam2base)
    assert np.ptp(pts.P_base[:, 0]) < 0.08  # not out to the shelf's back
    res = classify_posture(
        wide, scene.depth, scene.intrinsics, scene.cam2base, method="depth", pose2d=pose
    )
    assert res.posture == "upright", res
