"""Box prompts for a class-agnostic segmenter, as FastSAM does, and the check of the mask.

FastSAM (Ultralytics 8.4 ``fastsam/predict.py``) segments everything, then keeps the
one mask maximising ``|mask & box| / (|box| + |mask| - |mask & box|)``: it returns some
mask whenever any exists, however poor. :func:`validate_mask` therefore checks the
chosen mask against the box and raises :class:`MaskRejectedError` with a reason.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lightgrasp.errors import InputError, PerceptionError
from lightgrasp.perception.detections import (
    Detections,
    box_area,
    box_intersection,
    box_iou,
    box_pixels,
    box_prompt_scores,
    mask_to_box,
)


class MaskRejectedError(PerceptionError):
    """The segmenter gave no acceptable mask for the prompt box; ``reason`` says why."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True)
class MaskLimits:
    """Acceptance limits of a prompted mask against its prompt box."""

    min_box_iou: float = 0.5  # IoU of the mask's tight box with the prompt box
    min_fill: float = 0.15  # |mask & box| / |box|
    max_area_ratio: float = 1.5  # |mask| / |box|
    min_pixels: int = 20

    def __post_init__(self) -> None:
        if not (0.0 <= self.min_box_iou <= 1.0 and 0.0 <= self.min_fill <= 1.0):
            raise InputError("min_box_iou and min_fill must be in [0, 1]")
        if not self.max_area_ratio > 0 or self.min_pixels < 0:
            raise InputError("max_area_ratio must be > 0 and min_pixels >= 0")


@dataclass(frozen=True)
class MaskCheck:
    """How a mask compares with its prompt box."""

    box_iou: float
    fill: float  # |mask & box| / |box|
    area_ratio: float  # |mask| / |box|
    area_px: int
    score: float  # FastSAM's prompt score


def mask_check(mask: np.ndarray, box: Sequence[float]) -> MaskCheck:
    m = np.asarray(mask, dtype=bool)
    if m.ndim != 2:
        raise InputError(f"mask must be (H, W), got shape {m.shape}")
    x1, y1, x2, y2 = box_pixels(box, m.shape)
    n_box = max((x2 - x1) * (y2 - y1), 1)
    inside = int(np.count_nonzero(m[y1:y2, x1:x2]))
    area = int(np.count_nonzero(m))
    union = n_box + area - inside
    iou = float(box_iou(mask_to_box(m), np.asarray(box, float))[0, 0]) if area else 0.0
    return MaskCheck(
        box_iou=iou,
        fill=inside / n_box,
        area_ratio=area / n_box,
        area_px=area,
        score=inside / union if union else 0.0,
    )


def validate_mask(
    mask: np.ndarray, box: Sequence[float], limits: MaskLimits | None = None
) -> MaskCheck:
    """The mask's :class:`MaskCheck`, or :class:`MaskRejectedError` when it fails a limit."""
    lim = limits or MaskLimits()
    c = mask_check(mask, box)
    if c.area_px < lim.min_pixels:
        raise MaskRejectedError(f"mask has {c.area_px} pixels (< {lim.min_pixels})")
    if c.box_iou < lim.min_box_iou:
        raise MaskRejectedError(
            f"mask does not match the box: box IoU {c.box_iou:.2f} < {lim.min_box_iou}"
        )
    if c.fill < lim.min_fill:
        raise MaskRejectedError(f"mask fills {c.fill:.0%} of the box (< {lim.min_fill:.0%})")
    if c.area_ratio > lim.max_area_ratio:
        raise MaskRejectedError(
            f"mask is {c.area_ratio:.2f} x the box area (> {lim.max_area_ratio})"
        )
    return c


def choose_prompted(segments: Detections, box: Sequence[float]) -> int:
    """Index of FastSAM's choice among ``segments.masks`` for the prompt ``box``."""
    if segments.masks is None:
        raise InputError("choose_prompted needs Detections with masks")
    if len(segments) == 0:
        raise MaskRejectedError("the segmenter found no object above its confidence threshold")
    scores = box_prompt_scores(segments.masks, box)
    k = int(np.argmax(scores))
    if scores[k] <= 0.0:
        raise MaskRejectedError("no segment overlaps the prompt box")
    return k


def crop_region(
    box: Sequence[float],
    image_shape: tuple[int, int],
    *,
    margin: float = 0.25,
    min_margin_px: int = 24,
    min_size: tuple[int, int] = (0, 0),
) -> tuple[int, int, int, int]:
    """Integer crop ``(x1, y1, x2, y2)`` around a box: ``margin`` x its size on each side
    (at least ``min_margin_px``), grown about its centre to at least ``min_size`` (h, w)
    where the image allows (shifted inwards at the borders), clipped to the image."""
    if not margin >= 0 or min_margin_px < 0:
        raise InputError(f"margin must be >= 0, got {margin}, {min_margin_px}")
    b = np.asarray(box, dtype=float).reshape(4)
    if float(box_area(b)[0]) <= 0:
        raise InputError(f"prompt box {tuple(b)} is empty")
    w, h = b[2] - b[0], b[3] - b[1]
    mx, my = max(margin * w, min_margin_px), max(margin * h, min_margin_px)
    x1, y1, x2, y2 = b[0] - mx, b[1] - my, b[2] + mx, b[3] + my
    H, W = image_shape
    x1, x2 = _at_least(x1, x2, min(float(min_size[1]), W), W)
    y1, y2 = _at_least(y1, y2, min(float(min_size[0]), H), H)
    return box_pixels((x1, y1, x2, y2), image_shape)


def _at_least(lo: float, hi: float, size: float, limit: float) -> tuple[float, float]:
    """Grow [lo, hi) about its centre to ``size``, then shift it inside [0, limit)."""
    if hi - lo < size:
        c = 0.5 * (lo + hi)
        lo, hi = c - size / 2, c + size / 2
        shift = max(0.0, -lo) - max(0.0, hi - limit)
        lo, hi = lo + shift, hi + shift
    return lo, hi


def box_obstacles(
    dets: Detections,
    target: int,
    shape: tuple[int, int],
    *,
    segment_boxes: np.ndarray | None = None,
    depth: np.ndarray | None = None,
    same_object_iou: float = 0.5,
    depth_extent_m: float = 0.15,
    reach: float = 1.5,
) -> np.ndarray:
    """The other detections as obstacles where no segment covers them: (H, W) bool.

    A crop segmenter sees only the region around the target, so a neighbour outside
    the crop (an upright bottle beside a lying soap, where the wrist camera comes down)
    would be missing from the obstacles. Each detection other than ``target`` whose box
    is not explained by a segment (one of ``segment_boxes``, xyxy, with IoU >
    ``same_object_iou``) and is not the target itself (box IoU >
    ``same_object_iou``, or lying within the target's box) contributes its box. With
    ``depth``, a box keeps only its pixels with depth at most ``depth_extent_m`` behind
    its nearest surface (5th percentile), dropping the wall behind the object. Only
    boxes within ``reach`` x the target box's larger side of it count (where the
    fingers and the wrist camera can come; farther ones would only cost time).
    """
    out = np.zeros(shape, bool)
    xyxy = np.asarray(dets.xyxy, dtype=float)
    if len(xyxy) < 2:
        return out
    boxes = np.delete(xyxy, target, axis=0)
    seg = np.zeros((0, 4)) if segment_boxes is None else np.asarray(segment_boxes, float)
    keep = _unexplained_near(boxes, xyxy[target], seg, same_object_iou, reach)
    for b in boxes[keep]:
        _mark_box(out, box_pixels(b, shape), depth, depth_extent_m)
    return out


def _unexplained_near(
    boxes: np.ndarray, t: np.ndarray, seg: np.ndarray, same_object_iou: float, reach: float
) -> np.ndarray:
    """(N,) bool: the boxes that are neither the target ``t`` (IoU, or inside it), nor
    covered by a segment box, nor farther than ``reach`` x the target's larger side."""
    # one IoU call: column 0 the target, the rest the segments
    iou = box_iou(boxes, np.vstack([t[None], seg.reshape(-1, 4)]))
    inside = box_intersection(boxes, t)[:, 0] / np.maximum(box_area(boxes), 1e-9)
    r = reach * max(t[2] - t[0], t[3] - t[1])
    far = (
        (boxes[:, 0] > t[2] + r)
        | (boxes[:, 2] < t[0] - r)
        | (boxes[:, 1] > t[3] + r)
        | (boxes[:, 3] < t[1] - r)
    )
    covered = (iou[:, 1:] > same_object_iou).any(axis=1)  # a segment: already an obstacle
    keep: np.ndarray = ~((iou[:, 0] > same_object_iou) | (inside > 0.9) | far | covered)
    return keep


def _mark_box(
    out: np.ndarray,
    pixels: tuple[int, int, int, int],
    depth: np.ndarray | None,
    extent_m: float,
) -> None:
    """Set every other pixel of the box ``pixels`` (x1, y1, x2, y2) in ``out`` (in place);
    with ``depth`` only those at most ``extent_m`` behind the box's nearest surface (5th
    percentile)."""
    x1, y1, x2, y2 = pixels
    if x2 <= x1 or y2 <= y1:
        return
    # every other pixel in each direction: a box is a coarse stand-in for the
    # object, and a quarter of its points keeps the planner's checks cheap
    if depth is None:
        out[y1:y2:2, x1:x2:2] = True
        return
    z = depth[y1:y2:2, x1:x2:2]
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(z) & (z > 0)
    vals = z[ok][:: max(1, int(ok.sum()) // 2000)]  # the 5th percentile of <= ~4000
    if not vals.size:
        return
    k = int(0.05 * (vals.size - 1))
    near = float(np.partition(vals, k)[k])
    with np.errstate(invalid="ignore"):
        out[y1:y2:2, x1:x2:2] |= ok & (z <= near + extent_m)
