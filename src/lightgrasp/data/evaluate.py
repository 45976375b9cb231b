"""Quality of the runtime perception (ONNX) on a rendered split: masks against the exact
instance masks (``DIR/instances``: holes and occlusion included, unlike YOLO polygons),
and the detector's box mAP (:func:`evaluate_boxes`, one and two scales).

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
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.data.labels import iou
from lightgrasp.errors import InputError
from lightgrasp.pipelines import PIPELINES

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
        "per_family": per_family(samples),
    }


def per_family(samples: list[MaskSample]) -> dict[str, dict[str, float]]:
    """Mask IoU per product family (:func:`~lightgrasp.config.random_items.family_of`:
    ``bottle_03`` -> bottle, a catalogue item -> its family): median, p10, count."""
    from lightgrasp.config.random_items import family_of

    fams: dict[str, list[float]] = {}
    for s in samples:
        fams.setdefault(family_of(s.item), []).append(s.iou)
    return {
        k: {
            "items": len(x),
            "iou_median": float(np.median(x)),
            "iou_p10": float(np.percentile(x, 10)),
        }
        for k, x in sorted(fams.items())
    }


def evaluate_masks(
    pipeline: Any,
    data: Path,
    split: str = "test",
    prompt: str = "gt",
    *,
    limit: int | None = None,
    on_frame: Callable[[int, int], None] | None = None,
    stems: Sequence[str] | None = None,
) -> tuple[dict[str, Any], list[MaskSample]]:
    """Score every labelled item of ``split`` (or of the frames ``stems``); returns
    (summary, samples)."""
    spec = PIPELINES.get(getattr(pipeline, "pipeline", ""))
    if prompt == "gt" and spec is not None and not spec.promptable:
        raise InputError(f"the {spec.name} pipeline has no prompt: use --prompt detector")
    stems = list(stems) if stems is not None else frame_stems(data, split, limit)
    samples: list[MaskSample] = []
    for i, stem in enumerate(stems):
        rgb, inst, meta = load_frame(data, split, stem)
        samples += score_frame(pipeline, rgb, inst, meta, prompt, stem)
        if on_frame is not None:
            on_frame(i + 1, len(stems))
    summary = summarise(samples)
    summary.update({"split": split, "prompt": prompt, "frames": len(stems)})
    return summary, samples


# ----------------------------------------------------------------- detection mAP

IOU_THRESHOLDS = np.linspace(0.5, 0.95, 10)


def average_precision(recall: np.ndarray, precision: np.ndarray) -> float:
    """Area under the precision envelope, 101-point interpolation, trapezoids, as
    Ultralytics computes it (so a perfect detector scores 0.995, as there)."""
    r = np.concatenate(([0.0], recall, [1.0]))
    p = np.concatenate(([1.0], precision, [0.0]))
    p = np.flip(np.maximum.accumulate(np.flip(p)))
    x = np.linspace(0, 1, 101)
    return float(np.trapezoid(np.interp(x, r, p), x))


def match_detections(
    pred_xyxy: np.ndarray, pred_cls: np.ndarray, gt_xyxy: np.ndarray, gt_cls: np.ndarray
) -> np.ndarray:
    """(N, 10) bool: prediction i is a true positive at each IoU threshold (greedy by
    IoU, one ground truth per prediction, classes must agree), as Ultralytics matches."""
    from lightgrasp.perception.detections import box_iou

    tp = np.zeros((len(pred_xyxy), len(IOU_THRESHOLDS)), bool)
    if len(pred_xyxy) == 0 or len(gt_xyxy) == 0:
        return tp
    iou_m = box_iou(gt_xyxy, pred_xyxy) * (gt_cls[:, None] == pred_cls[None, :])
    for k, t in enumerate(IOU_THRESHOLDS):
        g, p = np.nonzero(iou_m >= t)
        if not len(g):
            continue
        order = np.argsort(-iou_m[g, p], kind="stable")
        g, p = g[order], p[order]
        _, first_p = np.unique(p, return_index=True)
        g, p = g[first_p], p[first_p]
        order = np.argsort(-iou_m[g, p], kind="stable")
        g, p = g[order], p[order]
        _, first_g = np.unique(g, return_index=True)
        tp[p[first_g], k] = True
    return tp


def detection_map(
    tp: np.ndarray, conf: np.ndarray, pred_cls: np.ndarray, gt_cls: np.ndarray, nc: int
) -> dict[str, Any]:
    """mAP50 and mAP50-95 over the classes present in the ground truth."""
    order = np.argsort(-conf, kind="stable")
    tp, conf, pred_cls = tp[order], conf[order], pred_cls[order]
    aps = np.zeros((nc, len(IOU_THRESHOLDS)))
    present = []
    for c in range(nc):
        n_gt = int(np.sum(gt_cls == c))
        if n_gt == 0:
            continue
        present.append(c)
        sel = pred_cls == c
        if not sel.any():
            continue
        tpc = np.cumsum(tp[sel], axis=0)
        fpc = np.cumsum(~tp[sel], axis=0)
        recall = tpc / n_gt
        precision = tpc / (tpc + fpc)
        for k in range(len(IOU_THRESHOLDS)):
            aps[c, k] = average_precision(recall[:, k], precision[:, k])
    if not present:
        return {"map50": 0.0, "map50_95": 0.0, "classes": 0}
    a = aps[present]
    return {
        "map50": float(a[:, 0].mean()),
        "map50_95": float(a.mean()),
        "classes": len(present),
        "per_class_map50": {int(c): float(aps[c, 0]) for c in present},
    }


def gt_boxes(inst: np.ndarray, meta: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """True tight boxes (xyxy) and class ids of the labelled items of a frame."""
    boxes, cls = [], []
    for j, lab in enumerate(meta.get("labels", []), 1):
        m = inst == j
        if m.any():
            boxes.append(_tight_box(m))
            cls.append(int(lab["class"]))
    return np.array(boxes, float).reshape(-1, 4), np.array(cls, np.int64)


def evaluate_boxes(
    detector_path: Path,
    data: Path,
    split: str = "test",
    *,
    zoom_size: tuple[int, int] = (384, 672),
    iou: float = 0.7,
    threads: int = 2,
    limit: int | None = None,
    on_frame: Callable[[int, int], None] | None = None,
    stems: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Box mAP50 / mAP50-95 of the runtime detector (onnxruntime, confidence 0.001 as
    for any mAP) at its own input size, at ``zoom_size`` (a dynamic model only) and
    both passes merged by class-wise NMS (the two-scale detector); ``stems``: only
    these frames of the split."""
    from lightgrasp.perception.detections import Detections
    from lightgrasp.perception.models.decode import nms

    passes = _detector_passes(detector_path, zoom_size, iou, threads)
    native = passes["native"]
    agnostic = len(native.class_names) == 1  # a one-class detector: every label is "object"
    acc: dict[str, list[tuple[np.ndarray, np.ndarray, np.ndarray]]] = {k: [] for k in passes}
    if "zoom" in passes:
        acc["two-scale"] = []
    gts: list[np.ndarray] = []
    stems = list(stems) if stems is not None else frame_stems(data, split, limit)
    for i, stem in enumerate(stems):
        rgb, inst, meta = load_frame(data, split, stem)
        gb, gc = gt_boxes(inst, meta)
        if agnostic:
            gc = np.zeros_like(gc)
        gts.append(gc)
        outs = {k: m(rgb) for k, m in passes.items()}
        if "zoom" in outs:
            both = Detections.concat([outs["native"], outs["zoom"]])
            keep = nms(both.xyxy, both.confidence, iou, both.class_id, 300)
            outs["two-scale"] = both[np.asarray(keep, np.int64)]
        for k, d in outs.items():
            acc[k].append((match_detections(d.xyxy, d.class_id, gb, gc), d.confidence, d.class_id))
        if on_frame is not None:
            on_frame(i + 1, len(stems))
    g = np.concatenate(gts) if gts else np.zeros(0, np.int64)
    out: dict[str, Any] = {
        "split": split,
        "frames": len(stems),
        "labels": int(len(g)),
        "input_size": list(native.input_size),
    }
    if "zoom" in passes:
        out["zoom_size"] = list(zoom_size)
    for k, v in acc.items():
        out[k] = _pass_map(v, g, native.class_names)
    return out


def _detector_passes(
    detector_path: Path, zoom_size: tuple[int, int], iou: float, threads: int
) -> dict[str, Any]:
    """The native-size detector and, for a dynamic model, the zoom-size one (conf 0.001)."""
    from lightgrasp.perception.models.yolo import YoloDetector

    native = YoloDetector(detector_path, confidence=0.001, max_det=300, iou=iou, threads=threads)
    passes: dict[str, Any] = {"native": native}
    if native.info.input_shape[2] is None and tuple(zoom_size) != tuple(native.input_size):
        passes["zoom"] = YoloDetector(
            detector_path, confidence=0.001, max_det=300, iou=iou, threads=threads,
            input_size=tuple(zoom_size),
        )  # fmt: skip
    return passes


def _pass_map(
    v: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
    g: np.ndarray,
    class_names: Sequence[str],
) -> dict[str, Any]:
    """mAP of one pass from its per-frame (true positives, confidences, classes)."""
    tp = np.concatenate([a[0] for a in v]) if v else np.zeros((0, 10), bool)
    conf = np.concatenate([a[1] for a in v]) if v else np.zeros(0)
    cls = np.concatenate([a[2] for a in v]) if v else np.zeros(0, np.int64)
    r = detection_map(tp, conf, cls, g, len(class_names))
    r["per_class_map50"] = {
        class_names[c]: round(x, 4) for c, x in r.get("per_class_map50", {}).items()
    }
    return r
