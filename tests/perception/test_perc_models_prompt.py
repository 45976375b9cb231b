"""FastSAM's box-prompt choice, the mask check and the weight-free fallback segmenters."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.errors import InputError, PerceptionError
from lightgrasp.perception.detections import Detections, mask_iou
from lightgrasp.perception.models.prompt import (
    MaskLimits,
    MaskRejectedError,
    box_obstacles,
    choose_prompted,
    crop_region,
    validate_mask,
)
from lightgrasp.perception.segment_fallback import (
    depth_segment,
    fallback_segment,
    grabcut_segment,
)

SHAPE = (120, 160)


def _rect(x1, y1, x2, y2, shape=SHAPE) -> np.ndarray:
    m = np.zeros(shape, bool)
    m[y1:y2, x1:x2] = True
    return m


def _segs(*masks: np.ndarray) -> Detections:
    n = len(masks)
    return Detections(np.zeros((n, 4)), np.ones(n), np.zeros(n, int), np.stack(masks), ("object",))


def test_choose_prompted_picks_fastsam_best() -> None:
    box = (40, 30, 80, 90)
    target = _rect(42, 32, 78, 88)
    big = _rect(0, 0, 160, 120)  # covers the box but far too large
    neighbour = _rect(75, 30, 120, 90)
    part = _rect(40, 30, 60, 50)
    k = choose_prompted(_segs(big, neighbour, target, part), box)
    assert k == 2
    check = validate_mask(target, box)
    assert check.box_iou > 0.8 and 0.8 < check.fill <= 1.0 and check.area_px == 36 * 56
    with pytest.raises(MaskRejectedError, match="no object"):
        choose_prompted(Detections.empty(("object",), SHAPE), box)
    with pytest.raises(MaskRejectedError, match="overlaps"):
        choose_prompted(_segs(_rect(0, 0, 10, 10)), box)
    with pytest.raises(InputError, match="masks"):
        choose_prompted(Detections([[0, 0, 1, 1]], [1.0], [0]), box)


@pytest.mark.parametrize(
    ("mask", "reason"),
    [
        (_rect(40, 30, 45, 33), "pixels"),  # 15 px
        (_rect(40, 30, 60, 50), "box IoU"),  # a corner only
        (_rect(0, 0, 160, 120), "box IoU"),  # the whole frame
        (_rect(40, 30, 80, 90) & (np.indices(SHAPE).sum(0) % 9 == 0), "fills"),  # sparse
    ],
)
def test_validate_mask_rejects_poor_masks(mask: np.ndarray, reason: str) -> None:
    with pytest.raises(MaskRejectedError, match=reason) as exc:
        validate_mask(mask, (40, 30, 80, 90))
    assert isinstance(exc.value, PerceptionError) and reason.split()[0] in exc.value.reason


def test_validate_mask_area_ratio_and_limits() -> None:
    ring = _rect(30, 20, 90, 100)  # box IoU 0.5, but 2 x the box area
    with pytest.raises(MaskRejectedError, match="x the box area"):
        validate_mask(ring, (40, 30, 80, 90), MaskLimits(min_box_iou=0.3, max_area_ratio=1.5))
    with pytest.raises(InputError):
        MaskLimits(min_box_iou=1.5)


def test_crop_region() -> None:
    assert crop_region((40, 30, 80, 90), SHAPE, margin=0.25) == (16, 6, 104, 114)
    assert crop_region((0, 0, 160, 120), SHAPE) == (0, 0, 160, 120)
    with pytest.raises(InputError, match="empty"):
        crop_region((5, 5, 5, 9), SHAPE)
    # A small box grows to min_size about its centre, shifted inside at the borders.
    assert crop_region((70, 50, 80, 60), SHAPE, min_size=(60, 100)) == (25, 25, 125, 85)
    assert crop_region((2, 2, 12, 12), SHAPE, min_size=(60, 100)) == (0, 0, 100, 60)
    assert crop_region((2, 2, 12, 12), SHAPE, min_size=(500, 500)) == (0, 0, 160, 120)


def _scene() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A 0.6 m box in front of a wall at 1.0 m, a neighbour at 0.62 m touching it."""
    depth = np.full(SHAPE, 1.0, np.float32)
    yy, xx = np.indices(SHAPE)
    obj = (xx >= 50) & (xx < 90) & (yy >= 30) & (yy < 100)
    depth[obj] = 0.6 + 0.0005 * (xx[obj] - 50)  # a slightly slanted front face
    neighbour = (xx >= 90) & (xx < 120) & (yy >= 40) & (yy < 100)
    depth[neighbour] = 0.64
    depth[5:10, 5:10] = np.nan
    rgb = np.full((*SHAPE, 3), (60, 60, 200), np.uint8)
    rgb[obj] = (230, 200, 40)
    rgb[neighbour] = (40, 180, 40)
    return depth, rgb, obj


def _dets(*boxes: tuple[int, int, int, int]) -> Detections:
    n = len(boxes)
    return Detections(np.asarray(boxes, float), np.ones(n), np.arange(n), None, tuple("abcd")[:n])


def test_box_obstacles_adds_neighbours_no_segment_covers() -> None:
    # target 0; neighbour 1 outside the crop (no segment); 2 covered by a segment;
    # 3 a second detection of the target itself
    dets = _dets((40, 40, 70, 70), (100, 20, 130, 90), (10, 10, 30, 30), (41, 42, 69, 71))
    segs = np.array([[42, 42, 68, 68], [11, 11, 29, 29]], float)  # the segments' boxes
    out = box_obstacles(dets, 0, SHAPE, segment_boxes=segs)
    assert out[20:90:2, 100:130:2].all()  # the uncovered neighbour's box (every 2nd px)
    assert not out[10:30, 10:30].any()  # covered: its segment is already an obstacle
    assert not out[40:72, 40:70].any()  # the target's duplicate is no obstacle
    assert out.sum() == 15 * 35
    # depth: the wall behind the neighbour (1 m further) is dropped, no-depth pixels too
    depth = np.full(SHAPE, 2.0)
    depth[30:80, 105:125] = 0.8
    depth[20:25, 100:130] = np.nan
    out = box_obstacles(dets, 0, SHAPE, segment_boxes=segs, depth=depth)
    assert out[30:80:2, 106:125:2].all() and out.sum() == 25 * 10
    assert not box_obstacles(_dets((40, 40, 70, 70)), 0, SHAPE).any()
    # beyond reach (1.5 x the target's 10 px = 15 px from its box): not an obstacle
    assert not box_obstacles(_dets((10, 10, 20, 20), (70, 70, 80, 80)), 0, SHAPE).any()
    assert box_obstacles(_dets((10, 10, 20, 20), (30, 10, 40, 20)), 0, SHAPE).any()


def test_depth_segment_separates_touching_objects() -> None:
    depth, _, obj = _scene()
    box = (46, 26, 95, 104)  # a loose box that overlaps the neighbour
    mask = depth_segment(depth, box)
    assert mask_iou(mask, obj)[0, 0] > 0.95
    with pytest.raises(MaskRejectedError, match="no valid depth"):
        depth_segment(np.full(SHAPE, np.nan), box)
    with pytest.raises(InputError):
        depth_segment(depth, (10, 10, 11, 11))


def test_grabcut_segment_finds_the_object() -> None:
    _, rgb, obj = _scene()
    mask = grabcut_segment(rgb, (46, 26, 94, 104))
    assert mask_iou(mask, obj)[0, 0] > 0.85
    with pytest.raises(InputError, match="uint8"):
        grabcut_segment(rgb.astype(float), (46, 26, 94, 104))


def test_fallback_segment_auto() -> None:
    depth, rgb, obj = _scene()
    box = (46, 26, 94, 104)
    assert fallback_segment(rgb, box, depth=depth)[1] == "depth"
    assert fallback_segment(rgb, box)[1] == "grabcut"
    mask, how = fallback_segment(rgb, box, depth=np.full(SHAPE, np.nan))
    assert how == "grabcut" and mask_iou(mask, obj)[0, 0] > 0.85
    with pytest.raises(InputError, match="needs a depth"):
        fallback_segment(rgb, box, method="depth")
    with pytest.raises(InputError, match="one of"):
        fallback_segment(rgb, box, method="sam")
