"""The mask stages of a pipeline: the item's detection -> its mask and the obstacles.

A :class:`MaskStage` turns the detections of one frame and the index of the target into
a :class:`MaskProposal`; the pipeline then checks the mask against the box
(``validate_mask``). The stages:

- :class:`CropPrompt`: a box-prompted segmenter on a crop around the box (``margin``;
  at least the segmenter's input size / ``max_zoom`` image pixels), FastSAM's choice;
- :class:`FullFramePrompt`: a whole-frame segmenter (segment everything), FastSAM's choice;
- :class:`OneStageMasks`: the masks that came with a one-stage model's detections;
- :class:`DepthFallback`: depth discontinuity, else GrabCut, inside the box (no model).

Each stage's thresholds and sizes come through its constructor; a stage laps the
:class:`StageClock` for the model passes it runs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.perception.detections import Detections
from lightgrasp.perception.models.prompt import (
    MaskRejectedError,
    box_obstacles,
    choose_prompted,
    crop_region,
)
from lightgrasp.perception.models.protocols import Detector, Region, Segmenter
from lightgrasp.perception.segment_fallback import FALLBACKS, fallback_segment

STAGES = ("preprocess", "detector", "postprocess", "segmenter", "prompt", "fallback")


class StageClock:
    """Seconds per stage: :meth:`lap` books the time since the previous lap."""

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


def forward(
    model: Detector, image: np.ndarray, clk: StageClock, stage: str, region: Region | None = None
) -> Detections:
    """One timed pass: preprocess, ``stage`` (the network), postprocess."""
    blob, lb = model.preprocess(image, region)
    clk.lap("preprocess")
    out = model.infer(blob)
    clk.lap(stage)
    dets = model.postprocess(out, lb, (int(image.shape[0]), int(image.shape[1])))
    clk.lap("postprocess")
    return dets


def union(masks: np.ndarray | None, shape: tuple[int, int]) -> np.ndarray:
    """All masks together (the caller removes the target's own pixels)."""
    if masks is None or len(masks) == 0:
        return np.zeros(shape, bool)
    return np.asarray(masks.any(axis=0))


@dataclass(frozen=True, eq=False)
class MaskProposal:
    """A stage's mask for the target (None with ``rejected`` saying why), the obstacles
    (H, W) bool (the target's pixels not yet removed) and what the stage saw."""

    method: str
    mask: np.ndarray | None
    obstacles: np.ndarray | None
    segments: Detections | None = None
    segment_index: int | None = None
    region: Region | None = None
    rejected: str | None = None


class MaskStage(Protocol):
    """Detections + target -> :class:`MaskProposal`. ``promptable``: it can segment a box
    that no detector gave (``PerceptionPipeline.segment``)."""

    @property
    def promptable(self) -> bool: ...

    def propose(
        self,
        image: np.ndarray,
        dets: Detections,
        target: int,
        depth: np.ndarray | None,
        clk: StageClock,
    ) -> MaskProposal: ...


def _prompted(
    segmenter: Segmenter,
    image: np.ndarray,
    dets: Detections,
    target: int,
    depth: np.ndarray | None,
    clk: StageClock,
    region: Region | None,
    method: str,
) -> MaskProposal:
    """Segment (the region of) the image, keep FastSAM's choice for the target's box."""
    shape = (int(image.shape[0]), int(image.shape[1]))
    box = dets.xyxy[target]
    segs = forward(segmenter, image, clk, "segmenter", region)
    try:
        k = choose_prompted(segs, box)
    except MaskRejectedError as exc:
        return MaskProposal(method, None, None, segs, None, region, exc.reason)
    if segs.masks is None:
        raise InputError("the segmenter returned detections without masks")
    # the segments, and the other detections no segment covers (outside a crop)
    obstacles = union(segs.masks, shape) | box_obstacles(
        dets, target, shape, segment_boxes=segs.xyxy, depth=depth
    )
    return MaskProposal(method, segs.masks[k], obstacles, segs, k, region)


class CropPrompt:
    """The box-prompted segmenter on a crop around the box (``two-stage-crop``)."""

    promptable = True

    def __init__(self, segmenter: Segmenter, *, margin: float = 0.25, max_zoom: float = 2.0):
        if not margin >= 0:
            raise InputError(f"crop_margin must be >= 0, got {margin}")
        if not max_zoom > 0:
            raise InputError(f"crop_max_zoom must be > 0, got {max_zoom}")
        self.segmenter = segmenter
        self.margin, self.max_zoom = float(margin), float(max_zoom)

    def propose(
        self,
        image: np.ndarray,
        dets: Detections,
        target: int,
        depth: np.ndarray | None,
        clk: StageClock,
    ) -> MaskProposal:
        h, w = self.segmenter.input_size
        z = self.max_zoom
        region = crop_region(
            dets.xyxy[target],
            (int(image.shape[0]), int(image.shape[1])),
            margin=self.margin,
            min_size=(int(h / z), int(w / z)),
        )
        return _prompted(self.segmenter, image, dets, target, depth, clk, region, "crop")


class FullFramePrompt:
    """The whole-frame segmenter, then FastSAM's box-prompt choice (``two-stage-full``)."""

    promptable = True

    def __init__(self, segmenter: Segmenter) -> None:
        self.segmenter = segmenter

    def propose(
        self,
        image: np.ndarray,
        dets: Detections,
        target: int,
        depth: np.ndarray | None,
        clk: StageClock,
    ) -> MaskProposal:
        return _prompted(self.segmenter, image, dets, target, depth, clk, None, "full")


class OneStageMasks:
    """The target's own mask from a one-stage model; the other detections' masks are the
    obstacles. Nothing to prompt: the masks come with the detections."""

    promptable = False

    def propose(
        self,
        image: np.ndarray,
        dets: Detections,
        target: int,
        depth: np.ndarray | None,
        clk: StageClock,
    ) -> MaskProposal:
        if dets.masks is None:
            raise InputError("the one-stage model returned detections without masks")
        shape = (int(image.shape[0]), int(image.shape[1]))
        return MaskProposal("one-stage", dets.masks[target], union(dets.masks, shape))


class DepthFallback:
    """Weight-free: depth discontinuity (else GrabCut) inside the box
    (``detector+fallback``); the other detections' boxes are the obstacles."""

    promptable = True

    def __init__(
        self, method: str = "auto", *, min_depth: float = 0.1, max_depth: float = 20.0
    ) -> None:
        if method not in FALLBACKS:
            raise InputError(f"fallback must be one of {FALLBACKS}, got {method!r}")
        self.method = method
        self.min_depth, self.max_depth = float(min_depth), float(max_depth)

    def propose(
        self,
        image: np.ndarray,
        dets: Detections,
        target: int,
        depth: np.ndarray | None,
        clk: StageClock,
    ) -> MaskProposal:
        box = dets.xyxy[target]
        try:
            mask, method = fallback_segment(
                image, box, depth=depth, method=self.method,
                min_depth=self.min_depth, max_depth=self.max_depth,
            )  # fmt: skip
        except MaskRejectedError as exc:  # no method chose a mask: none named
            return MaskProposal("", None, None, rejected=exc.reason)
        clk.lap("fallback")
        shape = (int(image.shape[0]), int(image.shape[1]))
        return MaskProposal(method, mask, box_obstacles(dets, target, shape, depth=depth))
