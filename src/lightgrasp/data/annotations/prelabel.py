"""Pre-labels: the shipped detector + crop segmenter (onnxruntime) on recorded frames.

Every detection at or above ``confidence`` becomes an :class:`Annotation` with the
detector's box and score; the segmenter, prompted with that box (the runtime's
two-stage-crop path), gives its mask; a mask the runtime's check rejects leaves the
box alone (the person draws the mask). The models were trained on rendered frames
only: on real images expect misses and loose masks, which is what the correction step
is for.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.data.annotations.model import AnnotatedImage, Annotation, AnnotationSet


def _read_rgb(path: Path) -> np.ndarray:
    import cv2

    from lightgrasp.errors import InputError

    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise InputError(f"cannot read the image {path}")
    return np.ascontiguousarray(bgr[:, :, ::-1])


def frame_annotations(pipeline: Any, rgb: np.ndarray, confidence: float) -> list[Annotation]:
    """The pipeline's detections of one frame, each with its prompted mask (or none)."""
    dets = pipeline.run(rgb, confidence=confidence).detections
    out = []
    for i in np.argsort(-dets.confidence, kind="stable"):
        box = tuple(float(v) for v in dets.xyxy[i])
        if box[2] - box[0] < 1 or box[3] - box[1] < 1:
            continue
        seg = pipeline.segment(rgb, box)
        mask = seg.mask if seg.mask is not None and seg.mask.any() else None
        name = dets.class_names[int(dets.class_id[i])]
        out.append(Annotation(name, box, mask, float(dets.confidence[i])))  # type: ignore[arg-type]
    return out


def prelabel(
    folder: Path,
    pipeline: Any,
    *,
    confidence: float = 0.5,
    on_frame: Callable[[int, int], None] | None = None,
) -> AnnotationSet:
    """Pre-label every frame of the recording ``folder`` (its ``*_rgb.png`` images)."""
    from lightgrasp.data.annotations.files import recording_frames

    frames = recording_frames(folder)
    images = []
    for k, name in enumerate(sorted(frames)):
        rgb = _read_rgb(folder / name)
        h, w = rgb.shape[:2]
        images.append(
            AnnotatedImage(name, w, h, tuple(frame_annotations(pipeline, rgb, confidence)))
        )
        if on_frame is not None:
            on_frame(k + 1, len(frames))
    return AnnotationSet(tuple(images), tuple(pipeline.class_names))
