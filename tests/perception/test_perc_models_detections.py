"""The Detections type and the box / mask helpers, against brute-force references."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.errors import InputError
from lightgrasp.perception.detections import (
    Detections,
    box_iou,
    box_mask,
    box_prompt_scores,
    clip_boxes,
    mask_iou,
    mask_to_box,
)

NAMES = ("can", "box", "bottle")


def _dets(n: int = 4, masks: bool = False) -> Detections:
    rng = np.random.default_rng(n)
    xy = rng.uniform(0, 50, (n, 2))
    wh = rng.uniform(1, 30, (n, 2))
    m = rng.random((n, 20, 30)) > 0.5 if masks else None
    return Detections(np.hstack([xy, xy + wh]), rng.random(n), rng.integers(0, 3, n), m, NAMES)


def test_post_init_normalises_dtypes() -> None:
    d = Detections([[0, 0, 2, 3]], [0.5], [1], None, NAMES)
    assert d.xyxy.dtype == np.float32 and d.xyxy.shape == (1, 4)
    assert d.confidence.dtype == np.float32 and d.class_id.dtype == np.int64
    assert d.names == ["box"] and len(d) == 1


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"xyxy": [[0, 0, 1, 1]], "confidence": [0.1, 0.2], "class_id": [0]}, "confidence"),
        ({"xyxy": [[2, 0, 1, 1]], "confidence": [0.1], "class_id": [0]}, "x2 >= x1"),
        ({"xyxy": [[0, 0, np.nan, 1]], "confidence": [0.1], "class_id": [0]}, "finite"),
        ({"xyxy": [[0, 0, 1, 1]], "confidence": [0.1], "class_id": [5]}, "out of range"),
        ({"xyxy": [[0, 0, 1, 1]], "confidence": [0.1], "class_id": [0.5]}, "integers"),
        (
            {
                "xyxy": [[0, 0, 1, 1]],
                "confidence": [0.1],
                "class_id": [0],
                "masks": np.zeros((2, 4, 4), bool),
            },
            "masks must be",
        ),
        (
            {
                "xyxy": [[0, 0, 1, 1]],
                "confidence": [0.1],
                "class_id": [0],
                "masks": np.zeros((1, 4, 4)),
            },
            "bool",
        ),
    ],
)
def test_post_init_rejects(kwargs: dict, message: str) -> None:
    with pytest.raises(InputError, match=message):
        Detections(class_names=NAMES, **kwargs)


def test_indexing_and_filters() -> None:
    d = _dets(6, masks=True)
    sub = d[d.confidence > 0.5]
    assert len(sub) == int((d.confidence > 0.5).sum())
    assert sub.masks is not None and sub.masks.shape[0] == len(sub)
    assert len(d[2]) == 1 and np.array_equal(d[2].xyxy[0], d.xyxy[2])
    assert len(d[1:3]) == 2
    assert np.all(np.diff(d.sorted().confidence) <= 0)
    assert np.all(d.with_confidence(0.3).confidence >= 0.3)
    for name in NAMES:
        k = d.best(name)
        sel = d.of_class(name)
        assert (k is None) == (len(sel) == 0)
        if k is not None:
            assert d.confidence[k] == sel.confidence.max()
    with pytest.raises(InputError, match="not one of"):
        d.best("banana")
    with pytest.raises(InputError, match="boolean index"):
        d[np.array([True])]
    e = Detections.empty(NAMES, (20, 30))
    assert len(e) == 0 and e.best() is None and e.masks.shape == (0, 20, 30)


def test_box_iou_matches_pixel_count() -> None:
    rng = np.random.default_rng(0)
    a = rng.integers(0, 30, (5, 2))
    b = rng.integers(0, 30, (6, 2))
    A = np.hstack([a, a + rng.integers(1, 15, (5, 2))]).astype(float)
    B = np.hstack([b, b + rng.integers(1, 15, (6, 2))]).astype(float)
    ref = mask_iou(
        np.stack([box_mask(x, (50, 50)) for x in A]), np.stack([box_mask(x, (50, 50)) for x in B])
    )
    np.testing.assert_allclose(box_iou(A, B), ref, atol=1e-9)
    assert box_iou(A[:1], A[:1])[0, 0] == pytest.approx(1.0)


def test_mask_to_box_and_clip() -> None:
    m = np.zeros((2, 10, 12), bool)
    m[0, 3:6, 4:9] = True
    np.testing.assert_array_equal(mask_to_box(m), [[4, 3, 9, 6], [0, 0, 0, 0]])
    np.testing.assert_array_equal(clip_boxes([[-3, 2, 40, 9]], (8, 20)), [[0, 2, 20, 8]])
    assert box_mask((4, 3, 9, 6), (10, 12)).sum() == 15


@pytest.mark.parametrize("seed", range(5))
def test_mask_to_box_and_counts_match_a_per_mask_reference(seed: int) -> None:
    from lightgrasp.perception.detections import mask_pixel_counts

    rng = np.random.default_rng(seed)
    m = rng.random((6, 37, 53)) > rng.uniform(0.9, 1.0, (6, 1, 1))
    m[0] = False
    m[1, 36, 52] = True
    want = []
    for mk in m:
        ys, xs = np.nonzero(mk)
        want.append([xs.min(), ys.min(), xs.max() + 1, ys.max() + 1] if len(xs) else [0] * 4)
    np.testing.assert_array_equal(mask_to_box(m), want)
    np.testing.assert_array_equal(mask_pixel_counts(m), m.reshape(6, -1).sum(axis=1))
    assert mask_to_box(np.zeros((0, 4, 4), bool)).shape == (0, 4)


def test_box_prompt_scores_formula() -> None:
    m = np.zeros((3, 20, 20), bool)
    m[0, 5:15, 5:15] = True  # exactly the box
    m[1, 0:20, 0:20] = True  # the whole image
    m[2, 5:10, 5:10] = True  # a quarter of it
    s = box_prompt_scores(m, (5, 5, 15, 15))
    np.testing.assert_allclose(s, [1.0, 100 / 400, 25 / 100])
