"""The perception pipeline: RGB (+ depth) and an item name -> the item's mask, timed.

A pipeline is a first pass (a detector, with an optional zoom pass, or a one-stage model)
and a mask stage (:mod:`lightgrasp.perception.stages`); which models and stages a
pipeline name stands for is in the registry, :mod:`lightgrasp.pipelines` (the builders
are in :mod:`lightgrasp.perception.builders`). Every chosen mask is checked against its
box (:func:`validate_mask`). Model files: see :mod:`lightgrasp.perception.models.files`.

    pipe = PerceptionPipeline.from_config(PipelineConfig())
    res = pipe.run(rgb, "soup_can", depth=depth)  # res.mask, res.obstacles, res.timings_s
    res = pipe.run(rgb, "soup_can", depth=depth, expected_box=box)  # the near view

With ``expected_box`` (where the far view says the item is, see
:mod:`lightgrasp.perception.near_crop`) the detector runs once on a crop around it and
never zooms. With ``search_box`` (the far view: where the grasp board's space projects,
see :mod:`lightgrasp.perception.far_crop`) it runs once on that region at the zoom
pass's scale. Without either (or when the box misses the image, or the crop finds
nothing) on the whole frame, zooming on a miss. ``res.passes`` names the detector passes
a run paid for.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import cast

import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.perception.detections import Detections
from lightgrasp.perception.far_crop import plan_board_crop
from lightgrasp.perception.models.files import require_models
from lightgrasp.perception.models.letterbox import check_image
from lightgrasp.perception.models.prompt import (
    MaskCheck,
    MaskLimits,
    MaskRejectedError,
    validate_mask,
)
from lightgrasp.perception.models.protocols import Detector, Region, Resizable
from lightgrasp.perception.near_crop import NEAR_CROP_MARGIN, NearCrop, cut_by_region, plan_crop
from lightgrasp.perception.segment_fallback import FALLBACKS
from lightgrasp.perception.stages import STAGES, MaskStage, StageClock, forward
from lightgrasp.pipelines import (
    DEFAULT_PIPELINE,
    PIPELINES,
    PipelineSpec,
    check_pipeline,
    check_precision_mode,
)

__all__ = [
    "DEFAULT_PIPELINE",
    "PIPELINES",
    "STAGES",
    "PerceptionPipeline",
    "PerceptionResult",
    "PipelineBuilder",
    "PipelineConfig",
    "load_builder",
]
ZOOM_MODES = ("on-miss", "always")


@dataclass(frozen=True)
class PipelineConfig:
    pipeline: str = DEFAULT_PIPELINE
    models_dir: Path | None = None
    precision: str = "fp32"  # lightgrasp.pipelines.PRECISION_MODES: fp32, int8 or auto
    detector_confidence: float = 0.7
    # the detectors decode down to this (<= detector_confidence) so that a caller can ask
    # run(..., confidence=c) for a lower threshold, e.g. the task's coarse far view
    decode_confidence: float | None = None
    segmenter_confidence: float = 0.6
    # the class-agnostic segmenter's own threshold (two-stage-crop-objects); None: as above
    object_segmenter_confidence: float | None = None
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
    # run(..., expected_box=b): detect in b grown by this x its larger side on each side
    near_crop_margin: float = NEAR_CROP_MARGIN
    fallback: str = "auto"
    threads: int = 2
    limits: MaskLimits = field(default_factory=MaskLimits)
    min_depth: float = 0.1
    max_depth: float = 20.0

    def __post_init__(self) -> None:
        check_pipeline(self.pipeline)
        check_precision_mode(self.precision)
        if self.zoom_mode not in ZOOM_MODES:
            raise InputError(f"zoom_mode must be one of {ZOOM_MODES}, got {self.zoom_mode!r}")
        if self.fallback not in FALLBACKS:
            raise InputError(f"fallback must be one of {FALLBACKS}, got {self.fallback!r}")
        if not self.crop_max_zoom > 0 or not self.crop_margin >= 0:
            raise InputError(
                f"crop_max_zoom must be > 0 and crop_margin >= 0, got {self.crop_max_zoom}, "
                f"{self.crop_margin}"
            )
        if not self.near_crop_margin >= 0:
            raise InputError(f"near_crop_margin must be >= 0, got {self.near_crop_margin}")


@dataclass(frozen=True, eq=False)
class PerceptionResult:
    """What one pipeline run saw. ``target`` indexes ``detections``; ``mask`` is None when
    the item was not detected or its mask was rejected (``rejected`` says why).
    ``passes``: the detector passes paid for, in order: ``"full"`` (the whole frame at
    the model's size), ``"zoom"`` (the whole frame at the zoom size), ``"crop"`` (the
    ``detect_region`` around an expected box), ``"board"`` (the ``detect_region`` of a
    search box at the zoom pass's scale); ``()`` for :meth:`~PerceptionPipeline.segment`."""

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
    passes: tuple[str, ...] = ()
    detect_region: Region | None = None

    @property
    def box(self) -> tuple[float, float, float, float] | None:
        if self.target is None:
            return None
        x1, y1, x2, y2 = (float(v) for v in self.detections.xyxy[self.target])
        return x1, y1, x2, y2

    @property
    def confidence(self) -> float:
        return 0.0 if self.target is None else float(self.detections.confidence[self.target])


#: ``builder(model paths by role, config) -> PerceptionPipeline`` (see PipelineSpec).
PipelineBuilder = Callable[[Mapping[str, Path], PipelineConfig], "PerceptionPipeline"]


def load_builder(spec: PipelineSpec) -> PipelineBuilder:
    """Import the builder a spec names (``"module:function"``)."""
    module, _, attr = spec.builder.partition(":")
    try:
        fn = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise InputError(
            f"pipeline {spec.name}: builder {spec.builder!r} cannot be imported: {exc}"
        ) from exc
    if not callable(fn):
        raise InputError(f"pipeline {spec.name}: builder {spec.builder!r} is not callable")
    return cast(PipelineBuilder, fn)


def _check_unit(name: str, value: float) -> float:
    if not 0.0 <= float(value) <= 1.0:
        raise InputError(f"{name} must be in [0, 1], got {value!r}")
    return float(value)


class PerceptionPipeline:
    """A first pass and a mask stage; build one with :meth:`from_config`.

    ``models``: what the pipeline opened, by role (``detector``, ``segmenter``,
    ``one-stage``); ``detect_role``: the role whose detections start every :meth:`run`
    (None: no first pass, only :meth:`segment` with given boxes, e.g. to score a
    segmenter against true boxes). ``confidence``: detections below it are dropped (None:
    keep what the model decoded); ``iou``: the NMS threshold when two passes are merged.
    """

    def __init__(
        self,
        name: str,
        *,
        masks: MaskStage,
        models: Mapping[str, Detector],
        detect_role: str | None = "detector",
        detector_zoom: Detector | None = None,
        zoom_mode: str = "on-miss",
        iou: float = 0.7,
        confidence: float | None = None,
        limits: MaskLimits | None = None,
        near_crop_margin: float = NEAR_CROP_MARGIN,
        crops: bool = True,
    ) -> None:
        if not isinstance(name, str) or not name:
            raise InputError(f"a pipeline needs a name, got {name!r}")
        if detect_role is not None and detect_role not in models:
            raise InputError(f"the {name} pipeline needs a {detect_role} model")
        if zoom_mode not in ZOOM_MODES:
            raise InputError(f"zoom_mode must be one of {ZOOM_MODES}, got {zoom_mode!r}")
        self.pipeline = name
        self.masks = masks
        self.models: dict[str, Detector] = dict(models)
        self.first_pass = None if detect_role is None else self.models[detect_role]
        self.detector_zoom = detector_zoom
        self.zoom_mode = zoom_mode
        self.iou = _check_unit("iou", iou)
        self.confidence = None if confidence is None else _check_unit("confidence", confidence)
        self.limits = limits or MaskLimits()
        if not near_crop_margin >= 0:
            raise InputError(f"near_crop_margin must be >= 0, got {near_crop_margin}")
        self.near_crop_margin = float(near_crop_margin)
        self.crops = bool(crops)

    @classmethod
    def from_config(cls, cfg: PipelineConfig | None = None) -> PerceptionPipeline:
        """Open the models of ``cfg.pipeline`` (its registered builder, onnxruntime with
        ``cfg.threads`` threads); :class:`ModelNotInstalledError` for a missing file."""
        c = cfg or PipelineConfig()
        spec = check_pipeline(c.pipeline)
        paths = require_models(c.pipeline, c.models_dir, precision=c.precision, threads=c.threads)
        pipe = load_builder(spec)(paths, c)
        if not isinstance(pipe, cls):
            raise InputError(
                f"pipeline {spec.name}: builder {spec.builder} returned "
                f"{type(pipe).__name__}, not a PerceptionPipeline"
            )
        return pipe

    @property
    def detector(self) -> Detector | None:
        return self.models.get("detector")

    @property
    def segmenter(self) -> Detector | None:
        return self.models.get("segmenter")

    @property
    def one_stage(self) -> Detector | None:
        return self.models.get("one-stage")

    @property
    def promptable(self) -> bool:
        """:meth:`segment` works: the mask stage can take a box no detector gave."""
        return bool(self.masks.promptable)

    @property
    def class_names(self) -> tuple[str, ...]:
        return () if self.first_pass is None else tuple(self.first_pass.class_names)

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
        expected_box: Sequence[float] | np.ndarray | None = None,
        search_box: Sequence[float] | np.ndarray | None = None,
    ) -> PerceptionResult:
        """Detect (and, for ``item``, segment) in an RGB uint8 frame. ``confidence``: the
        detection threshold of this call (default the configured one; the detectors only
        return what they decoded, see ``PipelineConfig.decode_confidence``).
        ``expected_box``: the xyxy box where ``item`` should be (the near view, from the
        far estimate): one pass on a crop around it; the whole frame once more only when
        the item is not found there or touches the crop's edge. ``search_box`` (used
        when there is no usable ``expected_box``): the xyxy box the items' space
        projects to (the far view: the grasp board, :mod:`~lightgrasp.perception.far_crop`):
        one pass on it at the zoom pass's scale; the whole frame (and the zoom pass on a
        miss) only when ``item`` is not found there or touches the crop's edge, or, with
        no ``item``, nothing is found at all. A pipeline built with ``crops=False`` (the
        paper's configuration) ignores both boxes: the whole frame, every view."""
        first = self.first_pass
        if first is None:
            raise InputError("this pipeline was built without a detector: use segment()")
        clk = StageClock()
        img = self._check_inputs(rgb, depth)
        if item is not None and item not in self.class_names:
            raise InputError(
                f"item {item!r} is not one of the model's classes: {', '.join(self.class_names)}"
            )
        conf = self.confidence if confidence is None else float(confidence)
        crop = None
        if not self.crops:
            expected_box = search_box = None
        if expected_box is not None and item is not None:
            resizable = isinstance(first, Resizable) and first.resizable
            crop = plan_crop(
                expected_box, img.shape[:2], first.input_size,
                margin=self.near_crop_margin, resizable=resizable,
            )  # fmt: skip
        zoomed = False
        if crop is None and search_box is not None:
            crop = self._board_crop(search_box, img.shape[:2])
            if crop is not None:
                dets, target, passes, zoomed = self._detect_board(img, item, crop, conf, clk)
        elif crop is not None and item is not None:
            dets, target, passes = self._detect_in(img, item, crop, conf, clk)
        if crop is None:
            dets, target, passes, zoomed = self._detect_full(img, item, conf, clk)
        region = None if crop is None else crop.region
        seen = {"zoomed": zoomed, "passes": passes, "detect_region": region}
        if target is None:
            return PerceptionResult(
                item, dets, None, None, np.zeros(img.shape[:2], bool), "none", clk.done(),
                **seen,  # type: ignore[arg-type]
            )  # fmt: skip
        res = self._segment(img, item, dets, target, depth, clk)
        return replace(res, **seen)  # type: ignore[arg-type]

    def _pass(
        self,
        model: Detector,
        img: np.ndarray,
        conf: float | None,
        clk: StageClock,
        region: Region | None = None,
    ) -> Detections:
        d = forward(model, img, clk, "detector", region)
        return d if conf is None else d.with_confidence(conf)

    def _detect_full(
        self, img: np.ndarray, item: str | None, conf: float | None, clk: StageClock
    ) -> tuple[Detections, int | None, tuple[str, ...], bool]:
        """The whole frame at the model's size; the zoom pass on a miss (or always).
        The last value: the detections are the zoom pass's alone."""
        assert self.first_pass is not None
        dets = self._pass(self.first_pass, img, conf, clk)
        target = None if item is None else dets.best(item)
        zoom = self.detector_zoom
        if zoom is not None and self.zoom_mode == "always":
            dets = self.merge_scales(dets, self._pass(zoom, img, conf, clk))
            clk.lap("postprocess")
            return dets, None if item is None else dets.best(item), ("full", "zoom"), False
        if zoom is not None and target is None and item is not None:
            zdets = self._pass(zoom, img, conf, clk)
            ztarget = zdets.best(item)
            if ztarget is not None:
                return zdets, ztarget, ("full", "zoom"), True
            return dets, None, ("full", "zoom"), False
        return dets, target, ("full",), False

    def _detect_in(
        self, img: np.ndarray, item: str, crop: NearCrop, conf: float | None, clk: StageClock
    ) -> tuple[Detections, int | None, tuple[str, ...]]:
        """One pass on the crop (at its input size); the whole frame (no zoom) when the
        item is not found there or its box touches an inner side of the crop (cut short)."""
        first = self.first_pass
        assert first is not None
        shape = (int(img.shape[0]), int(img.shape[1]))
        region = crop.region
        model = first
        if tuple(crop.input_hw) != tuple(first.input_size) and isinstance(first, Resizable):
            model = first.at_input_size(crop.input_hw)
        dets = self._pass(model, img, conf, clk, region)
        target = dets.best(item)
        if region == (0, 0, shape[1], shape[0]):  # the crop is the whole frame
            return dets, target, ("full",)
        if target is not None and not cut_by_region(dets.xyxy[target], region, shape):
            return dets, target, ("crop",)
        dets = self._pass(first, img, conf, clk)
        return dets, dets.best(item), ("crop", "full")

    def _board_crop(
        self, search_box: Sequence[float] | np.ndarray, shape: tuple[int, ...]
    ) -> NearCrop | None:
        first, zoom = self.first_pass, self.detector_zoom
        assert first is not None
        resizable = isinstance(first, Resizable) and first.resizable
        return plan_board_crop(
            search_box, (int(shape[0]), int(shape[1])), first.input_size,
            zoom_hw=None if zoom is None else zoom.input_size, resizable=resizable,
        )  # fmt: skip

    def _detect_board(
        self, img: np.ndarray, item: str | None, crop: NearCrop, conf: float | None,
        clk: StageClock,
    ) -> tuple[Detections, int | None, tuple[str, ...], bool]:  # fmt: skip
        """One pass on the search box's crop (at the zoom pass's scale); the whole frame
        (+ zoom on a miss) when ``item`` is not found there or its box is cut by the
        crop (nothing at all found, without an ``item``)."""
        first = self.first_pass
        assert first is not None
        shape = (int(img.shape[0]), int(img.shape[1]))
        model = first
        if tuple(crop.input_hw) != tuple(first.input_size) and isinstance(first, Resizable):
            model = first.at_input_size(crop.input_hw)
        dets = self._pass(model, img, conf, clk, crop.region)
        if item is None:
            if len(dets):
                return dets, None, ("board",), False
        else:
            target = dets.best(item)
            if target is not None and not cut_by_region(dets.xyxy[target], crop.region, shape):
                return dets, target, ("board",), False
        dets, target, passes, zoomed = self._detect_full(img, item, conf, clk)
        return dets, target, ("board", *passes), zoomed

    def merge_scales(self, a: Detections, b: Detections) -> Detections:
        """The detections of two passes as one set: class-wise NMS at the model's IoU."""
        from lightgrasp.perception.models.decode import nms

        both = Detections.concat([a, b])
        keep = nms(both.xyxy, both.confidence, self.iou, both.class_id)
        return both[np.sort(np.asarray(keep, dtype=np.int64))]

    def segment(
        self, rgb: np.ndarray, box: Sequence[float] | np.ndarray, *, depth: np.ndarray | None = None
    ) -> PerceptionResult:
        """Segment the object in a given xyxy ``box`` (no detector pass), e.g. a user's box.
        Not for a pipeline whose masks come with its detections (``promptable`` False)."""
        if not self.promptable:
            raise InputError(f"the {self.pipeline} pipeline has no separate segmenter to prompt")
        clk = StageClock()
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
        clk: StageClock,
    ) -> PerceptionResult:
        shape = img.shape[:2]
        prop = self.masks.propose(img, dets, target, depth, clk)
        rejected, check = prop.rejected, None
        if prop.mask is not None and rejected is None:
            try:
                check = validate_mask(prop.mask, dets.xyxy[target], self.limits)
            except MaskRejectedError as exc:
                rejected = exc.reason
        clk.lap("prompt")
        segs, k, region = prop.segments, prop.segment_index, prop.region
        if prop.mask is None or rejected is not None:
            return PerceptionResult(
                item, dets, target, None, np.zeros(shape, bool), prop.method, clk.done(),
                segments=segs, segment_index=k, region=region,
                rejected=rejected or "the mask stage gave no mask",
            )  # fmt: skip
        obstacles = np.zeros(shape, bool) if prop.obstacles is None else prop.obstacles
        return PerceptionResult(
            item, dets, target, prop.mask, obstacles & ~prop.mask, prop.method, clk.done(),
            segments=segs, segment_index=k, region=region, check=check,
        )  # fmt: skip
