"""The perception pipeline: RGB (+ depth) and an item name -> the item's mask, timed.

- ``two-stage-crop`` (default, ours): detector -> the item's best box -> class-agnostic
  segmenter on a crop around it (``crop_margin``; at least the segmenter's input size /
  ``crop_max_zoom`` image pixels) -> FastSAM's box-prompt choice among the crop's masks;
- ``two-stage-full`` (the paper's): detector -> segment everything -> FastSAM's choice;
- ``one-stage``: one YOLO11-seg over the item classes: detection and mask in one pass;
- ``detector+fallback``: detector -> depth discontinuity (else GrabCut) inside the box.

Every chosen mask is checked against its box (:func:`validate_mask`). Model files: see
:mod:`lightgrasp.perception.models.files`.

    pipe = PerceptionPipeline.from_config(PipelineConfig())
    res = pipe.run(rgb, "soup_can", depth=depth)  # res.mask, res.obstacles, res.timings_s
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.perception.detections import Detections
from lightgrasp.perception.models.files import (
    DEFAULT_PIPELINE,
    PIPELINES,
    ROLES,
    check_pipeline,
    require_models,
)
from lightgrasp.perception.models.letterbox import check_image
from lightgrasp.perception.models.prompt import (
    MaskCheck,
    MaskLimits,
    MaskRejectedError,
    box_obstacles,
    choose_prompted,
    crop_region,
    validate_mask,
)
from lightgrasp.perception.segment_fallback import FALLBACKS, fallback_segment

__all__ = [
    "DEFAULT_PIPELINE",
    "PIPELINES",
    "PerceptionPipeline",
    "PerceptionResult",
    "PipelineConfig",
]
ZOOM_MODES = ("on-miss", "always")
STAGES = ("preprocess", "detector", "postprocess", "segmenter", "prompt", "fallback")


@dataclass(frozen=True)
class PipelineConfig:
    pipeline: str = DEFAULT_PIPELINE
    models_dir: Path | None = None
    detector_confidence: float = 0.7
    # the detectors decode down to this (<= detector_confidence) so that a caller can ask
    # run(..., confidence=c) for a lower threshold, e.g. the task's coarse far view
    decode_confidence: float | None = None
    segmenter_confidence: float = 0.6
    iou: float = 0.7
    crop_margin: float = 0.25
    crop_max_zoom: float = 2.0  # small items: crops down to input/2 px, upscaled 2x (val-tuned)
    # A second detector pass at this (H, W) (far views: items a few pixels wide at
    # 192x320). Needs a dynamic-shape ONNX (`lightgrasp train` exports one); None or a
    # static model: no second pass. zoom_mode "on-miss": only when the item is not found
    # at the model's own size; "always": both passes every frame, merged by class-wise NMS
    # (the two-scale detector: more accurate, slower).
    zoom_size: tuple[int, int] | None = (384, 672)
    zoom_mode: str = "on-miss"
    fallback: str = "auto"
    threads: int = 2
    limits: MaskLimits = field(default_factory=MaskLimits)
    min_depth: float = 0.1
    max_depth: float = 20.0

    def __post_init__(self) -> None:
        check_pipeline(self.pipeline)
        if self.zoom_mode not in ZOOM_MODES:
            raise InputError(f"zoom_mode must be one of {ZOOM_MODES}, got {self.zoom_mode!r}")
        if self.fallback not in FALLBACKS:
            raise InputError(f"fallback must be one of {FALLBACKS}, got {self.fallback!r}")


@dataclass(frozen=True, eq=False)
class PerceptionResult:
    """What one pipeline run saw. ``target`` indexes ``detections``; ``mask`` is None when
    the item was not detected or its mask was rejected (``rejected`` says why)."""

    item: str | None
    detections: Detections
    target: int | None
    mask: np.ndarray | None
    obstacles: np.ndarray
    method: str
    timings_s: dict[str, float]
    segments: Detections | None = None
    segment_index: int | None = None
    region: tuple[int, int, int, int] | None = None
    check: MaskCheck | None = None
    rejected: str | None = None
    zoomed: bool = False  # the detections come from the zoom pass

    @property
    def box(self) -> tuple[float, float, float, float] | None:
        if self.target is None:
            return None
        x1, y1, x2, y2 = (float(v) for v in self.detections.xyxy[self.target])
        return x1, y1, x2, y2

    @property
    def confidence(self) -> float:
        return 0.0 if self.target is None else float(self.detections.confidence[self.target])


class _Clock:
    def __init__(self) -> None:
        self.t: dict[str, float] = {}
        self._t0 = time.perf_counter()
        self._last = self._t0

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.t[stage] = self.t.get(stage, 0.0) + now - self._last
        self._last = now

    def done(self) -> dict[str, float]:
        out = {k: self.t[k] for k in STAGES if k in self.t}
        out["total"] = time.perf_counter() - self._t0
        return out


def _union(masks: np.ndarray | None, shape: tuple[int, int]) -> np.ndarray:
    """All masks together (the caller removes the target's own pixels)."""
    if masks is None or len(masks) == 0:
        return np.zeros(shape, bool)
    return np.asarray(masks.any(axis=0))


class PerceptionPipeline:
    """Runs one of :data:`PIPELINES` on a frame; build with :meth:`from_config`."""

    def __init__(
        self,
        pipeline: str,
        *,
        detector: Any = None,
        segmenter: Any = None,
        one_stage: Any = None,
        detector_zoom: Any = None,
        zoom_mode: str = "on-miss",
        crop_margin: float = 0.25,
        crop_max_zoom: float = 2.0,
        fallback: str = "auto",
        limits: MaskLimits | None = None,
        min_depth: float = 0.1,
        max_depth: float = 20.0,
        segment_only: bool = False,
    ) -> None:
        """``segment_only``: no detector, only :meth:`segment` with given boxes (e.g. to
        score a segmenter against true boxes)."""
        self.pipeline = check_pipeline(pipeline)
        need = {"detector": detector, "segmenter": segmenter, "one-stage": one_stage}
        for role in ROLES[pipeline]:
            if need[role] is None and not (segment_only and role == "detector"):
                raise InputError(f"the {pipeline} pipeline needs a {role} model")
        self.detector, self.segmenter, self.one_stage = detector, segmenter, one_stage
        self.detector_zoom = detector_zoom
        if zoom_mode not in ZOOM_MODES:
            raise InputError(f"zoom_mode must be one of {ZOOM_MODES}, got {zoom_mode!r}")
        self.zoom_mode = zoom_mode
        self.iou = 0.7
        self.confidence: float | None = None  # detections below are dropped (None: keep all)
        self.crop_margin = float(crop_margin)
        if not crop_max_zoom > 0:
            raise InputError(f"crop_max_zoom must be > 0, got {crop_max_zoom}")
        self.crop_max_zoom = float(crop_max_zoom)
        self.fallback = fallback
        self.limits = limits or MaskLimits()
        self.min_depth, self.max_depth = float(min_depth), float(max_depth)

    @classmethod
    def from_config(cls, cfg: PipelineConfig | None = None) -> PerceptionPipeline:
        """Open the models of ``cfg.pipeline`` (onnxruntime, ``cfg.threads`` threads)."""
        from lightgrasp.perception.models.yolo import YoloDetector, YoloSegmenter

        c = cfg or PipelineConfig()
        paths = require_models(c.pipeline, c.models_dir)
        kw: dict[str, Any] = {"iou": c.iou, "threads": c.threads}
        det_conf = min(c.detector_confidence, c.decode_confidence or c.detector_confidence)
        models: dict[str, Any] = {}
        if "detector" in paths:
            det = YoloDetector(paths["detector"], confidence=det_conf, **kw)
            models["detector"] = det
            if c.zoom_size is not None and det.info.input_shape[2] is None:
                if tuple(c.zoom_size) != tuple(det.input_size):
                    models["detector_zoom"] = YoloDetector(
                        paths["detector"],
                        confidence=det_conf,
                        input_size=tuple(c.zoom_size),
                        **kw,
                    )
        if "segmenter" in paths:
            models["segmenter"] = YoloSegmenter(
                paths["segmenter"], confidence=c.segmenter_confidence, agnostic=True, **kw
            )
        if "one-stage" in paths:
            models["one_stage"] = YoloSegmenter(paths["one-stage"], confidence=det_conf, **kw)
        pipe = cls(
            c.pipeline,
            zoom_mode=c.zoom_mode,
            crop_margin=c.crop_margin,
            crop_max_zoom=c.crop_max_zoom,
            fallback=c.fallback,
            limits=c.limits,
            min_depth=c.min_depth,
            max_depth=c.max_depth,
            **models,
        )
        pipe.iou = c.iou
        pipe.confidence = c.detector_confidence
        return pipe

    @property
    def class_names(self) -> tuple[str, ...]:
        model = self.one_stage if self.pipeline == "one-stage" else self.detector
        return tuple(model.class_names)

    def _forward(self, model: Any, rgb: np.ndarray, clk: _Clock, stage: str, region: Any = None):
        blob, lb = model.preprocess(rgb, region)
        clk.lap("preprocess")
        out = model.infer(blob)
        clk.lap(stage)
        dets = model.postprocess(out, lb, rgb.shape[:2])
        clk.lap("postprocess")
        return dets

    def _check_inputs(self, rgb: np.ndarray, depth: np.ndarray | None) -> np.ndarray:
        img = check_image(rgb)
        if depth is not None and np.shape(depth) != img.shape[:2]:
            raise InputError(
                f"depth shape {np.shape(depth)} does not match the image {img.shape[:2]}"
            )
        return img

    def run(
        self,
        rgb: np.ndarray,
        item: str | None = None,
        *,
        depth: np.ndarray | None = None,
        confidence: float | None = None,
    ) -> PerceptionResult:
        """Detect (and, for ``item``, segment) in an RGB uint8 frame. ``confidence``: the
        detection threshold of this call (default the configured one; the detectors only
        return what they decoded, see ``PipelineConfig.decode_confidence``)."""
        if self.detector is None and self.one_stage is None:
            raise InputError("this pipeline was built without a detector: use segment()")
        clk = _Clock()
        img = self._check_inputs(rgb, depth)
        if item is not None and item not in self.class_names:
            raise InputError(
                f"item {item!r} is not one of the model's classes: {', '.join(self.class_names)}"
            )
        one = self.pipeline == "one-stage"
        conf = self.confidence if confidence is None else float(confidence)

        def forward(model: Any) -> Detections:
            d = self._forward(model, img, clk, "detector")
            return d if conf is None else d.with_confidence(conf)

        dets = forward(self.one_stage if one else self.detector)
        target = None if item is None else dets.best(item)
        zoomed = False
        zoom = self.detector_zoom is not None and not one
        if zoom and self.zoom_mode == "always":
            dets = self.merge_scales(dets, forward(self.detector_zoom))
            target = None if item is None else dets.best(item)
            clk.lap("postprocess")
        elif zoom and target is None and item is not None:
            zdets = forward(self.detector_zoom)
            ztarget = zdets.best(item)
            if ztarget is not None:
                dets, target, zoomed = zdets, ztarget, True
        if target is None:
            return PerceptionResult(
                item, dets, None, None, np.zeros(img.shape[:2], bool), "none", clk.done()
            )
        res = self._segment(img, item, dets, target, depth, clk)
        return replace(res, zoomed=True) if zoomed else res

    def merge_scales(self, a: Detections, b: Detections) -> Detections:
        """The detections of two passes as one set: class-wise NMS at the model's IoU."""
        from lightgrasp.perception.models.decode import nms

        both = Detections.concat([a, b])
        keep = nms(both.xyxy, both.confidence, self.iou, both.class_id)
        return both[np.sort(np.asarray(keep, dtype=np.int64))]

    def segment(
        self, rgb: np.ndarray, box: Any, *, depth: np.ndarray | None = None
    ) -> PerceptionResult:
        """Segment the object in a given xyxy ``box`` (no detector pass), e.g. a user's box.
        Not for the one-stage pipeline, whose masks come with its detections."""
        if self.pipeline == "one-stage":
            raise InputError("the one-stage pipeline has no separate segmenter to prompt")
        clk = _Clock()
        img = self._check_inputs(rgb, depth)
        dets = Detections(
            np.asarray(box, np.float32).reshape(1, 4), np.ones(1), np.zeros(1, int), None, ("box",)
        )
        return self._segment(img, None, dets, 0, depth, clk)

    def _segment(
        self,
        img: np.ndarray,
        item: str | None,
        dets: Detections,
        target: int,
        depth: np.ndarray | None,
        clk: _Clock,
    ) -> PerceptionResult:
        shape = img.shape[:2]
        box = dets.xyxy[target]
        segs, k, region, method = None, None, None, ""
        try:
            if self.pipeline == "one-stage":
                method, mask = "one-stage", dets.masks[target]  # type: ignore[index]
                obstacles = _union(dets.masks, shape)
            elif self.pipeline == "detector+fallback":
                mask, method = fallback_segment(
                    img, box, depth=depth, method=self.fallback,
                    min_depth=self.min_depth, max_depth=self.max_depth,
                )  # fmt: skip
                clk.lap("fallback")
                obstacles = box_obstacles(dets, target, shape, depth=depth)
            else:
                crop = self.pipeline == "two-stage-crop"
                if crop:
                    h, w = self.segmenter.input_size
                    z = self.crop_max_zoom
                    region = crop_region(
                        box, shape, margin=self.crop_margin, min_size=(int(h / z), int(w / z))
                    )
                method = "crop" if crop else "full"
                segs = self._forward(self.segmenter, img, clk, "segmenter", region)
                k = choose_prompted(segs, box)
                mask = segs.masks[k]  # type: ignore[index]
                # the segments, and the other detections no segment covers (outside a crop)
                obstacles = _union(segs.masks, shape) | box_obstacles(
                    dets, target, shape, segment_boxes=segs.xyxy, depth=depth
                )
            check = validate_mask(mask, box, self.limits)
            clk.lap("prompt")
        except MaskRejectedError as exc:
            clk.lap("prompt")
            return PerceptionResult(
                item, dets, target, None, np.zeros(shape, bool), method, clk.done(),
                segments=segs, segment_index=k, region=region, rejected=exc.reason,
            )  # fmt: skip
        return PerceptionResult(
            item, dets, target, mask, obstacles & ~mask, method, clk.done(),
            segments=segs, segment_index=k, region=region, check=check,
        )  # fmt: skip
