"""What a pipeline needs of a model: the three timed stages of one forward pass.

:class:`~lightgrasp.perception.models.yolo.YoloDetector` and
:class:`~lightgrasp.perception.models.yolo.YoloSegmenter` satisfy both protocols
structurally; any other model enters through an adapter with these members (a test
stub too). Thresholds (confidence, IoU) belong to the adapter's constructor.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from lightgrasp.perception.detections import Detections
from lightgrasp.perception.models.letterbox import Letterbox

Region = tuple[int, int, int, int]  # integer (x1, y1, x2, y2) crop of the image


class Detector(Protocol):
    """Boxes over named classes; ``postprocess`` gives :class:`Detections` in the pixels
    of the image passed to ``preprocess`` (masks None for a detector, set for a
    one-stage model)."""

    @property
    def class_names(self) -> tuple[str, ...]: ...

    @property
    def input_size(self) -> tuple[int, int]:
        """(H, W) the model is fed."""
        ...

    def preprocess(
        self, image: np.ndarray, region: Region | None = None
    ) -> tuple[np.ndarray, Letterbox]: ...

    def infer(self, blob: np.ndarray) -> list[np.ndarray]: ...

    def postprocess(
        self, outputs: list[np.ndarray], lb: Letterbox, image_shape: tuple[int, int]
    ) -> Detections: ...


class Segmenter(Detector, Protocol):
    """A (class-agnostic) instance segmenter: as :class:`Detector`, and ``postprocess``
    always returns ``masks`` (N, H, W) in full-image pixels, also for a ``region``."""


@runtime_checkable
class Resizable(Protocol):
    """A model that can be fed at other input sizes (a dynamic-shape ONNX): the near
    view's crop pass uses a smaller input (``lightgrasp.perception.near_crop``)."""

    @property
    def resizable(self) -> bool: ...

    def at_input_size(self, size: tuple[int, int]) -> Detector: ...
