"""Mask quality of the runtime perception (ONNX) on a rendered split, against the exact
instance masks (``DIR/instances``: holes and occlusion included, unlike YOLO polygons).

Two ways to prompt, per labelled item of every frame:

- ``gt``: the segmenter alone, prompted with the item's true tight box (what the issue's
  "segmenter mask IoU" measures; not for the one-stage pipeline, which has no prompt);
- ``detector``: the whole path as the task runs it, ``pipeline.run(rgb, item)``: the
  detector's best box of the item's class, then its mask. Scored against the true mask
  of that class's instance that overlaps the predicted mask most; a miss (no detection
  above the threshold) and a rejected mask count as IoU 0 and are also counted apart.

The figures: median / mean / p10 IoU, the fraction of items at IoU >= 0.9, misses and
rejections, and per class medians.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.data.labels import iou
from lightgrasp.errors import InputError

PROMPTS = ("gt", "detector")


@dataclass(frozen=True)
class MaskSample:
    frame: str
    item: str
    view: str
    iou: float
    outcome: str  # "ok", "missed", "rejected"
    pixels: int


def _tight_box(mask: np.ndarray) -> tuple[float, float, float, float]:
    ys, xs = np.nonzero(mask)
    return float(xs.min()), float(ys.min()), float(xs.max() + 1), float(ys.max() + 1)


def load_frame(data: Path, split: str, stem: str) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """RGB uint8 image, instance map and meta of one frame."""
    import cv2

    bgr = cv2.imread(str(data / "images" / split / f"{stem}.png"), cv2.IMREAD_COLOR)
    inst = cv2.imread(str(data / "instances" / split / f"{stem}.png"), cv2.IMREAD_UNCHANGED)
    if bgr is None or inst is None:
        raise InputError(f"{data}: frame {split}/{stem} is incomplete (image or instance map)")
    meta = json.loads((data / "meta" / split / f"{stem}.json").read_text(encoding="utf-8"))
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), inst, meta


def frame_stems(data: Path, split: str, limit: int | None = None) -> list[str]:
    folder = data / "images" / split
    if not folder.is_dir():
        raise InputError(f"{folder} does not exist (render the split with `lightgrasp dataset`)")
    stems = sorted(p.stem for p in folder.glob(f"{split}_*.png"))
    if not stems:
        raise InputError(f"{folder} holds no frames")
    return stems[:limit] if limit else stems


def score_frame(
    pipeline: Any,
    rgb: np.ndarray,
    inst: np.ndarray,
    meta: dict[str, Any],
    prompt: str,
    stem: str = "",
) -> list[MaskSample]:
    """One :class:`MaskSample` per labelled item of the frame."""
    if prompt not in PROMPTS:
        raise InputError(f"prompt must be one of {PROMPTS}, got {prompt!r}")
    labels = meta.get("labels", [])
    view = str(meta.get("view", ""))
    truth = [inst == j for j in range(1, len(labels) + 1)]
    out: list[MaskSample] = []
    done: set[str] = set()
    for lab, gt in zip(labels, truth, strict=True):
        name = str(lab["name"])
        n = int(np.count_nonzero(gt))
        if n == 0:
            continue
        if prompt == "gt":
            res = pipeline.segment(rgb, _tight_box(gt))
            if res.mask is None:
                out.append(MaskSample(stem, name, view, 0.0, "rejected", n))
            else:
                out.append(MaskSample(stem, name, view, iou(res.mask, gt), "ok", n))
            continue
        if name in done:  # the detector path returns one mask per class and frame
            continue
        done.add(name)
        res = pipeline.run(rgb, name)
        same = [g for g, lb in zip(truth, labels, strict=True) if lb["name"] == name]
        if res.target is None:
            out += [MaskSample(stem, name, view, 0.0, "missed", int(g.sum())) for g in same]
        elif res.mask is None:
            out += [MaskSample(stem, name, view, 0.0, "rejected", int(g.sum())) for g in same]
        else:
            best = max(same, key=lambda g: iou(res.mask, g))
            out.append(MaskSample(stem, name, view, iou(res.mask, best), "ok", int(best.sum())))
    return out


def summarise(samples: list[MaskSample]) -> dict[str, Any]:
    if not samples:
        return {"items": 0}
    v = np.array([s.iou for s in samples])
    per: dict[str, list[float]] = {}
    for s in samples:
        per.setdefault(s.item, []).append(s.iou)
    views: dict[str, list[float]] = {}
    for s in samples:
        views.setdefault(s.view or "?", []).append(s.iou)
    return {
        "items": len(samples),
        "iou_median": float(np.median(v)),
        "iou_mean": float(v.mean()),
        "iou_p10": float(np.percentile(v, 10)),
        "at_least_0.9": float(np.mean(v >= 0.9)),
        "missed": sum(s.outcome == "missed" for s in samples),
        "rejected": sum(s.outcome == "rejected" for s in samples),
        "per_view_median": {k: float(np.median(x)) for k, x in sorted(views.items())},
        "per_item_median": {k: float(np.median(x)) for k, x in sorted(per.items())},
    }


def evaluate_masks(
    pipeline: Any,
    data: Path,
    split: str = "test",
    prompt: str = "gt",
    *,
    limit: int | None = None,
    on_frame: Callable[[int, int], None] | None = None,
) -> tuple[dict[str, Any], list[MaskSample]]:
    """Score every labelled item of ``split``; returns (summary, samples)."""
    if prompt == "gt" and getattr(pipeline, "pipeline", "") == "one-stage":
        raise InputError("the one-stage pipeline has no prompt: use --prompt detector")
    stems = frame_stems(data, split, limit)
    samples: list[MaskSample] = []
    for i, stem in enumerate(stems):
        rgb, inst, meta = load_frame(data, split, stem)
        samples += score_frame(pipeline, rgb, inst, meta, prompt, stem)
        if on_frame is not None:
            on_frame(i + 1, len(stems))
    summary = summarise(samples)
    summary.update({"split": split, "prompt": prompt, "frames": len(stems)})
    return summary, samples
