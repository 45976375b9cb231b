"""Where the task gets an item's mask: the ``Perceiver`` protocol and its adapters.

A perceiver turns one camera frame and the name of the wanted item into an
:class:`ItemObservation` (the item's binary mask, the masks of the other items as
obstacles, a confidence). Everything after the mask is the shared pipeline
(``lightgrasp.perception``). The oracle reads the simulator's instance render; the
model perceiver (detector + segmenter, ONNX) is added by the perception models.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from lightgrasp.errors import PerceptionError
from lightgrasp.hardware.protocols import Frame


class ItemNotFoundError(PerceptionError):
    """The wanted item is not in the frame (or below the confidence threshold)."""


@dataclass(frozen=True)
class ItemObservation:
    name: str
    mask: np.ndarray  # (H, W) bool
    obstacles: np.ndarray  # (H, W) bool: every other object seen
    confidence: float
    box_xyxy: tuple[float, float, float, float]
    timings_s: dict[str, float] = field(default_factory=dict)
    passes: tuple[str, ...] = ()  # the detector passes paid for (PerceptionResult.passes)


class Perceiver(Protocol):
    name: str

    def observe(
        self,
        frame: Frame,
        item: str,
        *,
        min_confidence: float | None = None,
        expected_box: tuple[float, float, float, float] | None = None,
    ) -> ItemObservation:
        """The item in the frame. ``min_confidence``: a detection threshold for this call
        when it differs from the configured one (the task's coarse far view); perceivers
        without confidences ignore it. ``expected_box``: the xyxy box where the item
        should be (the near view, projected from the far estimate): a model perceiver
        detects in a crop around it; others ignore it."""
        ...


def box_of(mask: np.ndarray) -> tuple[float, float, float, float]:
    ys, xs = np.nonzero(mask)
    return (float(xs.min()), float(ys.min()), float(xs.max() + 1), float(ys.max() + 1))


class OraclePerceiver:
    """Ground-truth masks from the simulator's segmentation render (``--perception oracle``)."""

    name = "oracle"

    def __init__(self, *, min_pixels: int = 150) -> None:
        self.min_pixels = int(min_pixels)

    def observe(
        self,
        frame: Frame,
        item: str,
        *,
        min_confidence: float | None = None,
        expected_box: tuple[float, float, float, float] | None = None,
    ) -> ItemObservation:
        gt = frame.ground_truth
        if gt is None:
            raise PerceptionError("oracle perception needs simulator ground truth in the frame")
        ids = [k for k, v in gt.names.items() if v == item]
        mask = np.isin(gt.instance_ids, ids) if ids else np.zeros(gt.instance_ids.shape, bool)
        n = int(mask.sum())
        if n < self.min_pixels:
            raise ItemNotFoundError(f"{item} not detected ({n} mask pixels < {self.min_pixels})")
        obstacles = (gt.instance_ids > 0) & ~mask
        return ItemObservation(item, mask, obstacles, 1.0, box_of(mask))
