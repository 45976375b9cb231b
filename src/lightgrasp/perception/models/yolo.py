"""Adapters for YOLOv8 / YOLO11 ONNX exports (onnxruntime): a detector and a segmenter.

Each call splits into three stages so a pipeline can time them: ``preprocess`` (letterbox
+ blob), ``infer`` (the forward pass) and ``postprocess`` (decode, NMS, un-letterbox,
masks). Images are RGB uint8 (H, W, 3); results are :class:`Detections` in the pixels of
the image passed in.

    det = YoloDetector("models/yolo11n_grocery_det.onnx")  # confidence 0.7
    dets = det(rgb)
    seg = YoloSegmenter("models/yolo11n_grocery_seg.onnx")  # confidence 0.6
    segs = seg(rgb, region=(x1, y1, x2, y2))            # masks of a crop, full-image pixels

Any Ultralytics detect / segment export with the standard layout works (FastSAM-s is a
YOLOv8s-seg with one class).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.perception.detections import Detections
from lightgrasp.perception.models.decode import (
    RawDetections,
    check_pred_shape,
    decode_masks,
    decode_predictions,
)
from lightgrasp.perception.models.letterbox import Letterbox, letterbox, to_blob
from lightgrasp.perception.models.session import ModelFormatError, ModelInfo, open_session


def _check_threshold(name: str, value: float) -> float:
    v = float(value)
    if not 0.0 <= v <= 1.0:
        raise InputError(f"{name} must be in [0, 1], got {value!r}")
    return v


class _YoloModel:
    task = ""
    role = "model"

    def __init__(
        self,
        path: str | Path,
        *,
        confidence: float,
        iou: float = 0.7,
        max_det: int = 100,
        agnostic: bool = False,
        threads: int = 2,
        class_names: Sequence[str] | None = None,
        input_size: tuple[int, int] | None = None,
        providers: Sequence[str] | None = None,
    ) -> None:
        self.confidence = _check_threshold("confidence", confidence)
        self.iou = _check_threshold("iou", iou)
        if int(max_det) < 1:
            raise InputError(f"max_det must be >= 1, got {max_det}")
        self.max_det = int(max_det)
        self.agnostic = bool(agnostic)
        self.path = Path(path)
        self.session: Any
        self.session, self.info = open_session(
            path,
            role=self.role,
            threads=threads,
            class_names=class_names,
            input_size=input_size,
            providers=providers,
        )
        self.nc = self._check_layout(self.info)
        if not self.info.class_names:
            self.info = replace(self.info, class_names=tuple(str(i) for i in range(self.nc)))
        elif len(self.info.class_names) != self.nc:
            raise ModelFormatError(
                f"{self.info.path}: {len(self.info.class_names)} class names for {self.nc} "
                "classes in the output"
            )

    def _check_layout(self, info: ModelInfo) -> int:
        raise NotImplementedError

    @property
    def class_names(self) -> tuple[str, ...]:
        return self.info.class_names

    @property
    def input_size(self) -> tuple[int, int]:
        return self.info.input_size

    @property
    def resizable(self) -> bool:
        """The ONNX input has dynamic height and width (``lightgrasp train``'s exports)."""
        return self.info.input_shape[2] is None and self.info.input_shape[3] is None

    def at_input_size(self, size: tuple[int, int]) -> _YoloModel:
        """This model fed at ``size`` (H, W), multiples of 32, sharing its session (a
        dynamic-shape model only; :class:`InputError` otherwise)."""
        hw = (int(size[0]), int(size[1]))
        if hw == tuple(self.info.input_size):
            return self
        if not self.resizable or min(hw) < 32 or hw[0] % 32 or hw[1] % 32:
            raise InputError(
                f"{self.info.path.name}: cannot feed {hw} (dynamic-shape model and "
                "multiples of 32 only)"
            )
        other = copy.copy(self)
        other.info = replace(self.info, input_size=hw)
        return other

    def preprocess(
        self, image: np.ndarray, region: tuple[int, int, int, int] | None = None
    ) -> tuple[np.ndarray, Letterbox]:
        """(1, 3, H, W) float32 blob and its letterbox for ``image`` (or a crop of it)."""
        lb_img, lb = letterbox(image, self.info.input_size, region=region)
        return to_blob(lb_img), lb

    def infer(self, blob: np.ndarray) -> list[np.ndarray]:
        return list(self.session.run(None, {self.info.input_name: blob}))

    def _raw(self, pred: np.ndarray, nm: int) -> RawDetections:
        return decode_predictions(
            pred,
            nc=self.nc,
            nm=nm,
            confidence=self.confidence,
            iou=self.iou,
            max_det=self.max_det,
            agnostic=self.agnostic,
        )

    def __call__(
        self, image: np.ndarray, region: tuple[int, int, int, int] | None = None
    ) -> Detections:
        blob, lb = self.preprocess(image, region)
        return self.postprocess(self.infer(blob), lb, image.shape[:2])

    def postprocess(
        self, outputs: list[np.ndarray], lb: Letterbox, image_shape: tuple[int, int]
    ) -> Detections:
        raise NotImplementedError


#: The one class name of a class-agnostic detector.
OBJECT_CLASS = "object"


class YoloDetector(_YoloModel):
    """YOLO11 / YOLOv8 detection ONNX: one output (1, 4 + nc, A).

    ``class_agnostic``: every detection is an :data:`OBJECT_CLASS` (class id 0, one
    class name) and NMS runs across classes, so a many-class model stands in for a
    one-class "object" detector (and a one-class model only gets that name)."""

    task = "detect"
    role = "detector"

    def __init__(
        self,
        path: str | Path,
        *,
        confidence: float = 0.7,
        class_agnostic: bool = False,
        **kwargs: Any,
    ) -> None:
        if class_agnostic:
            kwargs["agnostic"] = True
        super().__init__(path, confidence=confidence, **kwargs)
        self.class_agnostic = bool(class_agnostic)

    @property
    def class_names(self) -> tuple[str, ...]:
        return (OBJECT_CLASS,) if self.class_agnostic else self.info.class_names

    def _check_layout(self, info: ModelInfo) -> int:
        shapes = info.output_shapes
        if len(shapes) != 1:
            hint = (
                " (this looks like a segmentation model: use it as the segmenter or the "
                "one-stage model)"
                if len(shapes) == 2
                else ""
            )
            raise ModelFormatError(
                f"detector model {info.path}: expected a YOLO detection output "
                f"(1, 4+nc, anchors), got {len(shapes)} outputs "
                f"{[tuple(s) for s in shapes]}{hint}"
            )
        nc = len(info.class_names) or None
        try:
            return check_pred_shape(
                shapes[0], nc=nc, nm=0, input_size=info.input_size, what="detection"
            )
        except ModelFormatError as exc:
            raise ModelFormatError(f"detector model {info.path}: {exc}") from None

    def postprocess(
        self, outputs: list[np.ndarray], lb: Letterbox, image_shape: tuple[int, int]
    ) -> Detections:
        if len(outputs) != 1:
            raise ModelFormatError(f"detector returned {len(outputs)} outputs, expected 1")
        raw = self._raw(outputs[0], nm=0)
        ids = np.zeros_like(raw.class_id) if self.class_agnostic else raw.class_id
        return Detections(
            lb.to_image(raw.xyxy, clip=True), raw.confidence, ids, None, self.class_names
        )


class YoloSegmenter(_YoloModel):
    """YOLO11-seg / YOLOv8-seg (FastSAM) ONNX: output0 (1, 4 + nc + nm, A) and the
    prototypes (1, nm, mh, mw). Masks are (N, H, W) bool in full-image pixels."""

    task = "segment"
    role = "segmenter"

    def __init__(self, path: str | Path, *, confidence: float = 0.6, **kwargs: Any) -> None:
        super().__init__(path, confidence=confidence, **kwargs)

    def _split(self, items: Sequence[Any], ndim: Any) -> tuple[int, int]:
        """Indices (pred, protos) among the two outputs, by rank."""
        ranks = [ndim(x) for x in items]
        if sorted(ranks) != [3, 4]:
            raise ModelFormatError(
                "expected a YOLO segmentation model: output0 (1, 4+nc+32, anchors) and "
                f"protos (1, 32, mh, mw), got outputs of rank {ranks}"
            )
        return ranks.index(3), ranks.index(4)

    def _check_layout(self, info: ModelInfo) -> int:
        shapes = info.output_shapes
        where = f"segmenter model {info.path}"
        if len(shapes) != 2:
            raise ModelFormatError(
                f"{where}: expected a YOLO segmentation model with 2 outputs, output0 "
                f"(1, 4+nc+32, anchors) and protos (1, 32, mh, mw), got {len(shapes)}: "
                f"{[tuple(s) for s in shapes]}"
            )
        try:
            ip, iq = self._split(shapes, len)
        except ModelFormatError as exc:
            raise ModelFormatError(f"{where}: {exc}") from None
        self._order = (ip, iq)
        protos = shapes[iq]
        self.nm = protos[1] if protos[1] is not None else 32
        H, W = info.input_size
        for dim, size in ((protos[2], H), (protos[3], W)):
            if dim is not None and size % dim:
                raise ModelFormatError(f"{where}: prototypes {protos} do not tile the input")
        nc = len(info.class_names) or None
        try:
            return check_pred_shape(
                shapes[ip], nc=nc, nm=self.nm, input_size=info.input_size, what="segmentation"
            )
        except ModelFormatError as exc:
            raise ModelFormatError(f"{where}: {exc}") from None

    def postprocess(
        self, outputs: list[np.ndarray], lb: Letterbox, image_shape: tuple[int, int]
    ) -> Detections:
        if len(outputs) != 2:
            raise ModelFormatError(f"segmenter returned {len(outputs)} outputs, expected 2")
        ip, iq = self._order
        pred, protos = outputs[ip], outputs[iq]
        if protos.ndim != 4 or protos.shape[1] != self.nm:
            raise ModelFormatError(
                f"expected protos (1, {self.nm}, mh, mw), got {tuple(protos.shape)}"
            )
        raw = self._raw(pred, nm=self.nm)
        boxes = lb.to_image(raw.xyxy, clip=True)
        coeffs = raw.coeffs if raw.coeffs is not None else np.zeros((0, self.nm), np.float32)
        masks = decode_masks(coeffs, protos, boxes, lb, self.input_size, image_shape)
        keep = masks.any(axis=(1, 2))  # as Ultralytics: drop detections with empty masks
        if keep.all():  # the usual case: no copy of the (K, H, W) masks
            return Detections(boxes, raw.confidence, raw.class_id, masks, self.class_names)
        return Detections(
            boxes[keep], raw.confidence[keep], raw.class_id[keep], masks[keep], self.class_names
        )
