"""Letterbox, NMS and the decoding of YOLO outputs on synthetic tensors (no model)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lightgrasp.perception.detections import box_iou
from lightgrasp.perception.models.decode import (
    check_pred_shape,
    decode_masks,
    decode_predictions,
    expected_anchors,
    nms,
)
from lightgrasp.perception.models.letterbox import letterbox, letterbox_params, to_blob
from lightgrasp.perception.models.session import ModelFormatError


@settings(max_examples=60, deadline=None)
@given(
    h=st.integers(20, 800),
    w=st.integers(20, 800),
    H=st.sampled_from([192, 320, 384, 640]),
    W=st.sampled_from([320, 640, 672]),
    ox=st.integers(0, 300),
    oy=st.integers(0, 300),
    seed=st.integers(0, 1000),
)
def test_letterbox_round_trip(h, w, H, W, ox, oy, seed) -> None:
    lb = letterbox_params((h, w), (H, W), (ox, oy))
    nh, nw = lb.resized
    assert nh <= H and nw <= W and (nh == H or nw == W)
    left, top = lb.pad
    assert 0 <= left <= W - nw and 0 <= top <= H - nh
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 1, (8, 2)) * (w, h) + (ox, oy)
    boxes = np.hstack([xy, xy + rng.uniform(0, 50, (8, 2))])
    np.testing.assert_allclose(lb.to_image(lb.to_model(boxes)), boxes, atol=1e-9)
    # The source image's corners land on the resized area's corners.
    corners = lb.to_model(np.array([[ox, oy, ox + w, oy + h]]))[0]
    np.testing.assert_allclose(corners[:2], (left, top))
    np.testing.assert_allclose(corners[2:], (left + nw, top + nh))  # the resized area
    r = min(H / h, W / w)
    assert abs(lb.scale[0] - r) <= 0.5 / w + 1e-12 and abs(lb.scale[1] - r) <= 0.5 / h + 1e-12


def test_letterbox_camera_frame_is_padded_not_resized() -> None:
    img = np.random.default_rng(0).integers(0, 255, (376, 672, 3), dtype=np.uint8)
    out, lb = letterbox(img, (384, 672))
    assert lb.scale == (1.0, 1.0) and lb.pad == (0, 4) and out.shape == (384, 672, 3)
    np.testing.assert_array_equal(out[4:380], img)
    assert np.all(out[:4] == 114) and np.all(out[380:] == 114)
    crop, lbc = letterbox(img, (192, 320), region=(100, 50, 300, 250))
    assert lbc.origin == (100, 50) and crop.shape == (192, 320, 3)
    blob = to_blob(out)
    assert blob.shape == (1, 3, 384, 672) and blob.dtype == np.float32
    np.testing.assert_allclose(blob[0, :, 10, 20], img[6, 20] / 255.0, atol=1e-6)


def _reference_nms(boxes, scores, thr, cls):
    order = list(np.argsort(-scores, kind="stable"))
    keep = []
    for i in order:
        if all(cls[i] != cls[j] or box_iou(boxes[i], boxes[j])[0, 0] <= thr for j in keep):
            keep.append(i)
    return keep


@pytest.mark.parametrize("seed", range(5))
def test_nms_matches_reference(seed: int) -> None:
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 100, (60, 2))
    boxes = np.hstack([xy, xy + rng.uniform(5, 40, (60, 2))])
    scores = rng.random(60)
    cls = rng.integers(0, 3, 60)
    got = nms(boxes, scores, 0.45, cls)
    assert list(got) == _reference_nms(boxes, scores, 0.45, cls)
    agnostic = nms(boxes, scores, 0.45)
    assert list(agnostic) == _reference_nms(boxes, scores, 0.45, np.zeros(60, int))
    assert len(nms(boxes, scores, 0.45, cls, max_det=3)) == 3
    assert nms(np.zeros((0, 4)), np.zeros(0), 0.5).shape == (0,)


@pytest.mark.parametrize("seed", range(20))
def test_nms_matrix_and_greedy_loop_agree_on_dense_overlaps(seed: int) -> None:
    """Long suppression chains (boxes sliding along a line), ties in score, and the
    loop the matrix path hands over to above NMS_MATRIX_MAX boxes."""
    from lightgrasp.perception.models import decode

    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 200))
    x = np.cumsum(rng.uniform(0, 6, n))
    boxes = np.stack([x, np.zeros(n), x + 20, rng.uniform(10, 30, n)], axis=1)
    scores = np.round(rng.random(n), 1)  # many ties
    cls = rng.integers(0, 2, n)
    thr = float(rng.uniform(0.1, 0.8))
    got = nms(boxes, scores, thr, cls)
    assert list(got) == _reference_nms(boxes, scores, thr, cls)
    order = np.argsort(-scores, kind="stable")
    shifted = boxes + cls[:, None] * 2.0 * (np.abs(boxes).max() + 1.0)
    np.testing.assert_array_equal(decode._greedy_nms(shifted, order, thr, None), got)
    np.testing.assert_array_equal(nms(boxes, scores, thr, cls, max_det=2), got[:2])


def _synthetic(nc: int, nm: int, A: int, dets: list[tuple], seed: int = 0) -> np.ndarray:
    """(1, 4 + nc + nm, A) low-score noise with the given (anchor, cx, cy, w, h, cls, score)."""
    rng = np.random.default_rng(seed)
    p = np.zeros((4 + nc + nm, A), np.float32)
    p[:4] = rng.uniform(10, 50, (4, A))
    p[4 : 4 + nc] = rng.uniform(0, 0.3, (nc, A))
    p[4 + nc :] = rng.normal(0, 1, (nm, A))
    for a, cx, cy, w, h, c, s in dets:
        p[:4, a] = cx, cy, w, h
        p[4 + c, a] = s
    return p[None]


def test_decode_known_boxes_class_wise_nms() -> None:
    dets = [
        (10, 100, 80, 40, 60, 2, 0.95),  # kept
        (11, 102, 81, 40, 60, 2, 0.90),  # duplicate of the first, same class: suppressed
        (12, 101, 80, 40, 60, 0, 0.85),  # same place, other class: kept
        (13, 300, 200, 20, 20, 1, 0.75),  # kept
        (14, 500, 100, 20, 20, 1, 0.65),  # below the threshold
    ]
    pred = _synthetic(3, 0, 200, dets)
    raw = decode_predictions(pred, nc=3, confidence=0.7, iou=0.7)
    assert len(raw) == 3 and raw.coeffs is None
    np.testing.assert_allclose(raw.confidence, [0.95, 0.85, 0.75], atol=1e-6)
    np.testing.assert_array_equal(raw.class_id, [2, 0, 1])
    np.testing.assert_allclose(raw.xyxy[0], [80, 50, 120, 110])
    np.testing.assert_allclose(raw.xyxy[2], [290, 190, 310, 210])
    agn = decode_predictions(pred, nc=3, confidence=0.7, iou=0.7, agnostic=True)
    assert len(agn) == 2
    with pytest.raises(ModelFormatError, match="expected a YOLO output"):
        decode_predictions(pred, nc=4, confidence=0.7, iou=0.7)


def test_decode_masks_on_synthetic_protos() -> None:
    """One prototype is +1 on a rectangle of the 4x-downsampled input grid, -1 elsewhere:
    the decoded mask is that rectangle in image pixels, cropped to the box."""
    H, W = 192, 320
    img_shape = (376, 672)
    lb = letterbox_params(img_shape, (H, W))
    protos = -np.ones((32, H // 4, W // 4), np.float32)
    # The object: image rectangle x 200..330, y 100..260 -> model -> proto cells.
    obj = np.array([[200, 100, 330, 260]], float)
    m = lb.to_model(obj)[0] / 4.0
    protos[0, int(round(m[1])) : int(round(m[3])), int(round(m[0])) : int(round(m[2]))] = 1.0
    coeffs = np.zeros((2, 32), np.float32)
    coeffs[:, 0] = 1.0
    boxes = np.array([[180, 90, 360, 280], [180, 90, 260, 180]], float)  # 2nd crops it
    masks = decode_masks(coeffs, protos[None], boxes, lb, (H, W), img_shape)
    assert masks.shape == (2, *img_shape) and masks.dtype == bool
    ys, xs = np.nonzero(masks[0])
    cell = 4.0 / lb.scale[0]  # one proto cell in image pixels (~8.4)
    for got, want in ((xs.min(), 200), (xs.max() + 1, 330), (ys.min(), 100), (ys.max() + 1, 260)):
        assert abs(got - want) <= cell
    ys, xs = np.nonzero(masks[1])
    assert xs.max() < 260 and ys.max() < 180 and xs.min() >= 200 - cell
    assert not masks[:, :, :180].any()
    empty = decode_masks(np.zeros((0, 32)), protos, np.zeros((0, 4)), lb, (H, W), img_shape)
    assert empty.shape == (0, *img_shape)


def test_check_pred_shape_messages() -> None:
    assert expected_anchors((384, 672)) == 5292
    assert check_pred_shape((1, 20, 5292), nc=16, nm=0, input_size=(384, 672), what="d") == 16
    assert check_pred_shape((1, 37, None), nc=None, nm=32, input_size=None, what="s") == 1
    with pytest.raises(ModelFormatError, match=r"\(1, 20, 5292\), got \(1, 300, 6\)"):
        check_pred_shape((1, 300, 6), nc=16, nm=0, input_size=(384, 672), what="detection")
    with pytest.raises(ModelFormatError, match="anchors for a"):
        check_pred_shape((1, 20, 8400), nc=16, nm=0, input_size=(384, 672), what="detection")
    with pytest.raises(ModelFormatError, match="got \\(1, 3\\)"):
        check_pred_shape((1, 3), nc=None, nm=0, input_size=None, what="detection")
