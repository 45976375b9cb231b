"""The builders the registry (:mod:`lightgrasp.pipelines`) names: model paths by role +
:class:`PipelineConfig` -> :class:`PerceptionPipeline`. Each opens its models with the
configured thresholds (constructor arguments, nothing set afterwards) and picks its
mask stage (:mod:`lightgrasp.perception.stages`).

    pipe = two_stage_crop(require_models("two-stage-crop"), PipelineConfig())
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from lightgrasp.errors import InputError
from lightgrasp.perception.models.protocols import Detector
from lightgrasp.perception.models.yolo import YoloDetector, YoloSegmenter
from lightgrasp.perception.pipeline import PerceptionPipeline, PipelineConfig
from lightgrasp.perception.stages import (
    CropPrompt,
    DepthFallback,
    FullFramePrompt,
    MaskStage,
    OneStageMasks,
)
from lightgrasp.pipelines import PAPER_INPUT_HW

__all__ = [
    "assemble",
    "decode_confidence",
    "detector_fallback",
    "model_path",
    "one_stage",
    "open_detector",
    "paper",
    "open_segmenter",
    "two_stage_crop",
    "two_stage_full",
]


def model_path(paths: Mapping[str, Path], role: str, cfg: PipelineConfig) -> Path:
    """The file of ``role``; :class:`InputError` when the pipeline's spec lacks it."""
    if role not in paths:
        raise InputError(
            f"the {cfg.pipeline} pipeline's builder needs a {role} model; its spec lists "
            f"{', '.join(paths) or 'none'}"
        )
    return paths[role]


def decode_confidence(cfg: PipelineConfig) -> float:
    """What the first pass decodes down to (a run may ask for less than the default)."""
    return min(cfg.detector_confidence, cfg.decode_confidence or cfg.detector_confidence)


def open_detector(path: Path, cfg: PipelineConfig) -> tuple[YoloDetector, YoloDetector | None]:
    """The detector and, for a dynamic-shape ONNX, its zoom pass at ``cfg.zoom_size``."""
    conf = decode_confidence(cfg)
    det = YoloDetector(path, confidence=conf, iou=cfg.iou, threads=cfg.threads)
    size = None if cfg.zoom_size is None else (int(cfg.zoom_size[0]), int(cfg.zoom_size[1]))
    if size is None or det.info.input_shape[2] is not None or size == tuple(det.input_size):
        return det, None
    zoom = YoloDetector(path, confidence=conf, iou=cfg.iou, threads=cfg.threads, input_size=size)
    return det, zoom


def open_segmenter(
    path: Path, cfg: PipelineConfig, *, confidence: float | None = None
) -> YoloSegmenter:
    """The class-agnostic segmenter at ``confidence`` (default ``cfg.segmenter_confidence``)."""
    conf = cfg.segmenter_confidence if confidence is None else confidence
    return YoloSegmenter(path, confidence=conf, agnostic=True, iou=cfg.iou, threads=cfg.threads)


def assemble(
    cfg: PipelineConfig,
    masks: MaskStage,
    models: Mapping[str, Detector],
    *,
    detector_zoom: Detector | None = None,
    detect_role: str | None = "detector",
    crops: bool = True,
) -> PerceptionPipeline:
    """The pipeline named ``cfg.pipeline`` with the configuration's zoom mode, NMS IoU,
    confidence and mask limits; ``crops=False``: every view on the whole frame."""
    return PerceptionPipeline(
        cfg.pipeline,
        masks=masks,
        models=models,
        detect_role=detect_role,
        detector_zoom=detector_zoom,
        zoom_mode=cfg.zoom_mode,
        iou=cfg.iou,
        confidence=cfg.detector_confidence,
        limits=cfg.limits,
        near_crop_margin=cfg.near_crop_margin,
        crops=crops,
    )


def two_stage_crop(paths: Mapping[str, Path], cfg: PipelineConfig) -> PerceptionPipeline:
    det, zoom = open_detector(model_path(paths, "detector", cfg), cfg)
    seg = open_segmenter(model_path(paths, "segmenter", cfg), cfg)
    crop = CropPrompt(seg, margin=cfg.crop_margin, max_zoom=cfg.crop_max_zoom)
    return assemble(cfg, crop, {"detector": det, "segmenter": seg}, detector_zoom=zoom)


def two_stage_full(paths: Mapping[str, Path], cfg: PipelineConfig) -> PerceptionPipeline:
    det, zoom = open_detector(model_path(paths, "detector", cfg), cfg)
    seg = open_segmenter(model_path(paths, "segmenter", cfg), cfg)
    full = FullFramePrompt(seg)
    return assemble(cfg, full, {"detector": det, "segmenter": seg}, detector_zoom=zoom)


def one_stage(paths: Mapping[str, Path], cfg: PipelineConfig) -> PerceptionPipeline:
    model = YoloSegmenter(
        model_path(paths, "one-stage", cfg),
        confidence=decode_confidence(cfg),
        iou=cfg.iou,
        threads=cfg.threads,
    )
    return assemble(cfg, OneStageMasks(), {"one-stage": model}, detect_role="one-stage")


def detector_fallback(paths: Mapping[str, Path], cfg: PipelineConfig) -> PerceptionPipeline:
    det, zoom = open_detector(model_path(paths, "detector", cfg), cfg)
    fallback = DepthFallback(cfg.fallback, min_depth=cfg.min_depth, max_depth=cfg.max_depth)
    return assemble(cfg, fallback, {"detector": det}, detector_zoom=zoom)


def paper(paths: Mapping[str, Path], cfg: PipelineConfig) -> PerceptionPipeline:
    """The paper's configuration: YOLO11n at 640 on the whole frame, a FastSAM-s-sized
    segmenter (YOLOv8s-seg) at 640 on the whole frame (segment everything), FastSAM's
    box-prompt choice. One detector pass per view: no zoom pass, no crops."""
    det = YoloDetector(
        model_path(paths, "detector", cfg), confidence=decode_confidence(cfg), iou=cfg.iou,
        threads=cfg.threads, input_size=PAPER_INPUT_HW,  # the paper's 640
    )  # fmt: skip
    seg = open_segmenter(model_path(paths, "segmenter", cfg), cfg)
    full = FullFramePrompt(seg)
    return assemble(cfg, full, {"detector": det, "segmenter": seg}, crops=False)
