"""Mask-IoU scoring of a perception pipeline against exact instance masks."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from tests.data.test_data_crops import _scene, _write_dataset

from lightgrasp.data.evaluate import evaluate_masks, score_frame, summarise
from lightgrasp.errors import InputError


@dataclass
class _Res:
    mask: np.ndarray | None
    target: int | None = 0


class _Pipe:
    """Answers with the true mask shrunk by ``shrink`` rows; item ``item1`` is missed."""

    pipeline = "two-stage-crop"

    def __init__(self, inst: np.ndarray, shrink: int = 0) -> None:
        self.inst, self.shrink = inst, shrink
        self.boxes: list[tuple[float, ...]] = []

    def _mask(self, k: int) -> np.ndarray:
        m = self.inst == k
        ys = np.nonzero(m.any(axis=1))[0]
        m[ys[: self.shrink]] = False
        return m

    def segment(self, rgb: np.ndarray, box: tuple[float, ...]) -> _Res:
        self.boxes.append(tuple(box))
        x1, y1, x2, y2 = (int(v) for v in box)
        k = int(np.bincount(self.inst[y1:y2, x1:x2].ravel(), minlength=256)[1:255].argmax()) + 1
        return _Res(None if k == 3 else self._mask(k))

    def run(self, rgb: np.ndarray, item: str) -> _Res:
        k = int(item[-1]) + 1
        if item == "item1":
            return _Res(None, None)
        return _Res(self._mask(k))


META = {"labels": [{"name": f"item{k}", "class": k} for k in range(3)], "view": "near"}


def test_true_box_prompts_score_each_item() -> None:
    inst = _scene()
    pipe = _Pipe(inst, shrink=10)
    s = score_frame(pipe, np.zeros((*inst.shape, 3), np.uint8), inst, META, "gt", "f0")
    assert [x.item for x in s] == ["item0", "item1", "item2"]
    assert pipe.boxes[0] == (100.0, 150.0, 140.0, 250.0)  # the tight box, exclusive ends
    assert s[0].iou == pytest.approx(0.9) and s[1].iou == pytest.approx(0.8)
    assert s[2].outcome == "rejected" and s[2].iou == 0.0
    summary = summarise(s)
    assert summary["items"] == 3 and summary["rejected"] == 1
    assert summary["iou_median"] == pytest.approx(0.8)


def test_detector_prompts_count_misses() -> None:
    inst = _scene()
    s = score_frame(_Pipe(inst), np.zeros((*inst.shape, 3), np.uint8), inst, META, "detector")
    assert [(x.item, x.outcome) for x in s] == [
        ("item0", "ok"), ("item1", "missed"), ("item2", "ok"),
    ]  # fmt: skip
    assert s[0].iou == 1.0 and s[1].iou == 0.0


def test_evaluate_masks_on_a_dataset(tmp_path: Path) -> None:
    _write_dataset(tmp_path, n=2)
    summary, samples = evaluate_masks(_Pipe(_scene()), tmp_path, "test", "gt")
    assert summary["frames"] == 2 and summary["items"] == 6 and len(samples) == 6
    assert summary["at_least_0.9"] == pytest.approx(4 / 6)
    with pytest.raises(InputError, match="does not exist"):
        evaluate_masks(_Pipe(_scene()), tmp_path / "nope", "test", "gt")
    one = _Pipe(_scene())
    one.pipeline = "one-stage"
    with pytest.raises(InputError, match="no prompt"):
        evaluate_masks(one, tmp_path, "test", "gt")


def test_map_is_one_for_perfect_boxes_and_drops_with_misses() -> None:
    from lightgrasp.data.evaluate import detection_map, match_detections

    gt = np.array([[0, 0, 10, 10], [20, 20, 40, 40], [50, 0, 60, 30]], float)
    gc = np.array([0, 1, 1])
    tp = match_detections(gt, gc, gt, gc)
    assert tp.all()
    r = detection_map(tp, np.array([0.9, 0.8, 0.7]), gc, gc, nc=3)
    # 0.995, not 1: the envelope drops to 0 at recall 1 (Ultralytics' figure too)
    assert r["map50"] == pytest.approx(0.995) and r["map50_95"] == pytest.approx(0.995)
    assert r["classes"] == 2
    # a low-confidence false positive after the true ones does not lower AP
    pred = np.vstack([gt, [[100, 100, 120, 120]]])
    pc = np.array([0, 1, 1, 1])
    tp = match_detections(pred, pc, gt, gc)
    assert tp[:, 0].tolist() == [True, True, True, False]
    r = detection_map(tp, np.array([0.9, 0.8, 0.7, 0.1]), pc, gc, nc=3)
    assert r["map50"] == pytest.approx(0.995)
    # the wrong class never matches; a duplicate is a false positive
    tp = match_detections(gt[:1], np.array([1]), gt[:1], np.array([0]))
    assert not tp.any()
    dup = match_detections(np.vstack([gt[:1], gt[:1]]), np.array([0, 0]), gt[:1], np.array([0]))
    assert dup[:, 0].tolist() == [True, False]
    # one of class 1's two boxes missed: recall stops at 0.5 with precision 1; the
    # envelope is then interpolated linearly to (1, 0), so AP 0.75 (Ultralytics' rule)
    tp = match_detections(gt[:2], gc[:2], gt, gc)
    r = detection_map(tp, np.array([0.9, 0.8]), gc[:2], gc, nc=3)
    assert r["per_class_map50"][1] == pytest.approx(0.75, abs=0.01)
    assert r["per_class_map50"][0] == pytest.approx(0.995)
    # a box shifted to IoU ~0.68 counts at 0.5..0.65 only
    shifted = np.array([[0, 0, 10, 10]], float) + [2, 0, 2, 0]
    tp = match_detections(shifted, np.array([0]), gt[:1], np.array([0]))
    assert tp[0].tolist() == [True] * 4 + [False] * 6


def test_summary_per_family_groups_procedural_and_catalogue_names() -> None:
    from lightgrasp.data.evaluate import MaskSample

    samples = [
        MaskSample("f", "ring_01", "far", 0.5, "ok", 100),
        MaskSample("f", "ring_02", "near", 0.7, "ok", 100),
        MaskSample("f", "tape", "near", 0.9, "ok", 100),  # the catalogue's ring
        MaskSample("f", "bottle_01", "near", 0.0, "rejected", 100),
    ]
    fam = summarise(samples)["per_family"]
    assert fam["ring"]["items"] == 3 and fam["ring"]["iou_median"] == pytest.approx(0.7)
    assert fam["bottle"] == {"items": 1, "iou_median": 0.0, "iou_p10": 0.0}
