"""A front grasp opens to cover the detection box as well as the mask (a segmenter that
misses part of the object must not put the fingers on its edges), falls back to the
mask's opening where a neighbour is in the way, and leaves top grasps alone."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.config import load_robot_config
from lightgrasp.errors import InputError
from lightgrasp.perception import plan_grasp
from lightgrasp.perception.synthetic import SHELF_TOP_Z, Box, Cylinder, shelf_scene

GRIPPER = load_robot_config().gripper
CLEAR = 2 * GRIPPER.clearance_mm / 1000.0
STROKE = GRIPPER.stroke_mm[1] / 1000.0
Z0 = SHELF_TOP_Z
CARTON = Box((0.55, 0.0, Z0 + 0.075), (0.045, 0.065, 0.150))  # 65 mm across the view


def _bitten(mask: np.ndarray, frac: float) -> np.ndarray:
    """The mask with ``frac`` of its columns cut off on both sides (a partial mask)."""
    cols = np.nonzero(mask.any(axis=0))[0]
    cut = int(round(frac * (cols[-1] - cols[0] + 1)))
    out = mask.copy()
    out[:, : cols[0] + cut] = False
    out[:, cols[-1] - cut + 1 :] = False
    return out


def _box(mask: np.ndarray) -> tuple[float, float, float, float]:
    ys, xs = np.nonzero(mask)
    return float(xs.min()), float(ys.min()), float(xs.max() + 1), float(ys.max() + 1)


def _scene(objects):
    s = shelf_scene(objects, target=CARTON.center)
    others = s.labels >= 2
    return s, (others if others.any() else None)


def _plan(s, mask, obstacles, **kw):
    return plan_grasp(
        mask, s.depth, s.intrinsics, s.cam2base, gripper=GRIPPER, obstacles=obstacles, **kw
    )


def test_partial_mask_opens_to_the_detection_box():
    s, ob = _scene([(1, CARTON)])
    full = s.labels == 1
    part = _bitten(full, 0.15)
    narrow = _plan(s, part, ob)
    assert narrow.strategy == "centroid"
    assert narrow.object_width_m < 0.055  # the partial mask under-measures the carton
    assert narrow.opening_width_m == pytest.approx(narrow.object_width_m + CLEAR)
    assert narrow.opening_width_m < 0.065  # the fingers would land on the carton's edges
    wide = _plan(s, part, ob, box_xyxy=_box(full))
    assert wide.strategy == "centroid"
    assert wide.object_width_m == pytest.approx(narrow.object_width_m)  # measured: the mask
    assert 0.065 + CLEAR - 0.006 <= wide.opening_width_m <= STROKE
    assert any("detection box" in n for n in wide.notes)


def test_the_box_of_a_whole_mask_adds_a_few_mm_at_most():
    s, ob = _scene([(1, CARTON)])
    full = s.labels == 1
    a = _plan(s, full, ob)
    b = _plan(s, full, ob, box_xyxy=_box(full))
    # the box sees the side faces in perspective, measured at the centre's depth
    assert a.opening_width_m <= b.opening_width_m <= a.opening_width_m + 0.008
    assert np.allclose(a.tcp2base, b.tcp2base)
    tiny = _plan(s, full, ob, box_xyxy=(300.0, 100.0, 301.0, 101.0))  # narrower: ignored
    assert tiny.opening_width_m == pytest.approx(a.opening_width_m)


def test_the_opening_never_exceeds_the_stroke():
    s, ob = _scene([(1, CARTON)])
    part = _bitten(s.labels == 1, 0.15)
    h, w = part.shape
    g = _plan(s, part, ob, box_xyxy=(0.0, 0.0, float(w), float(h)))  # a box over everything
    assert g.opening_width_m <= STROKE + 1e-12


def test_a_neighbour_in_the_way_of_the_wide_opening_keeps_the_mask_opening():
    # 12 mm gap: the mask's 55 mm opening clears it, the box's 75 mm one would not
    neighbour = Cylinder((0.55, 0.0325 + 0.012 + 0.02, Z0 + 0.061), 0.02, 0.122)
    s, ob = _scene([(1, CARTON), (2, neighbour)])
    full = s.labels == 1
    part = _bitten(full, 0.08)
    free = _plan(s, part, ob)
    g = _plan(s, part, ob, box_xyxy=_box(full))
    assert g.strategy == free.strategy
    assert g.opening_width_m == pytest.approx(free.opening_width_m)
    assert not any("detection box" in n for n in g.notes)


def test_top_grasps_ignore_the_box():
    can = Cylinder((0.55, 0.0, Z0 + 0.033), 0.033, 0.122, axis=(0.0, 1.0, 0.0))  # lying
    s = shelf_scene([(1, can)], target=can.center)
    mask = s.labels == 1
    h, w = mask.shape
    a = plan_grasp(mask, s.depth, s.intrinsics, s.cam2base, gripper=GRIPPER)
    b = plan_grasp(
        mask, s.depth, s.intrinsics, s.cam2base, gripper=GRIPPER,
        box_xyxy=(0.0, 0.0, float(w), float(h)),
    )  # fmt: skip
    assert a.posture == b.posture == "lying" and b.from_above
    assert b.opening_width_m == pytest.approx(a.opening_width_m)


@pytest.mark.parametrize("box", [(1.0, 2.0, 3.0), (10.0, 0.0, 5.0, 9.0), (0, 0, np.nan, 4)])
def test_bad_box_is_an_input_error(box):
    s, ob = _scene([(1, CARTON)])
    with pytest.raises(InputError, match="box_xyxy"):
        _plan(s, s.labels == 1, ob, box_xyxy=box)
