"""FLOPs per stage and per frame of a registered pipeline, from its ONNX files, with the
PROJECTED Jetson Orin Nano time of each (:mod:`~lightgrasp.perception.models.edge`).

Stages, as the pipeline runs them (docs/perception.md):

- ``detector`` at its own input (192x320 for the shipped one); with a dynamic-shape
  detector and a ``zoom_size``, ``detector zoom`` (the whole frame at 384x672, far views
  when the item is missed at 192x320, or always with ``zoom_mode: always``); the
  near view's crop pass is at most the detector's own input (smaller when the crop is);
- ``segmenter`` at its input (a 224x224 crop for ``two-stage-crop``, the whole frame at
  192x320 for ``two-stage-full``); ``one-stage`` at its input;
- a role the registry runs at a fixed size (``ModelRole.input_hw``: the ``paper``
  pipeline's 384x640) at that size, and never with a zoom pass.

Per frame: every stage but the zoom pass (one detector pass + the segmenter), and the
same with the zoom pass (a far view that missed the item at 192x320).

    report = pipeline_flops("two-stage-crop", precision="int8")
    report.frame.gflops, [s.name for s in report.stages]
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from lightgrasp.perception.models.edge import (
    ORIN_NANO_SUPER_YOLO11N,
    PROJECTED_FORMATS,
    project_ms,
)
from lightgrasp.perception.models.files import require_models
from lightgrasp.perception.models.flops import ModelFlops, default_input_size, model_flops
from lightgrasp.pipelines import check_pipeline

__all__ = ["PipelineFlops", "StageFlops", "pipeline_flops"]


@dataclass(frozen=True)
class StageFlops:
    """One network pass of a pipeline: its FLOPs and PROJECTED Orin Nano times."""

    name: str
    file: Path
    input_hw: tuple[int, int]
    flops: int
    projected_ms: dict[str, float]
    every_frame: bool  # False: the zoom pass (far views on a miss)

    @property
    def gflops(self) -> float:
        return self.flops / 1e9


@dataclass(frozen=True)
class FrameFlops:
    """The FLOPs of a set of stages run on one frame, with their PROJECTED times."""

    label: str
    flops: int
    projected_ms: dict[str, float]

    @property
    def gflops(self) -> float:
        return self.flops / 1e9


@dataclass(frozen=True)
class PipelineFlops:
    pipeline: str
    precision: str
    stages: tuple[StageFlops, ...]
    frame: FrameFlops  # one detector pass + the mask stage
    frame_with_zoom: FrameFlops | None  # the same plus the zoom pass (None: no zoom)
    reference: str  # the published figure the projection scales


def _stage(name: str, f: ModelFlops, every_frame: bool = True) -> StageFlops:
    return StageFlops(name, f.path, f.input_hw, f.flops, project_ms(f.flops), every_frame)


def _frame(label: str, stages: list[StageFlops]) -> FrameFlops:
    flops = sum(s.flops for s in stages)
    return FrameFlops(label, flops, project_ms(flops))


def pipeline_flops(
    pipeline: str,
    models_dir: str | Path | None = None,
    *,
    precision: str = "fp32",
    zoom_size: tuple[int, int] | None = (384, 672),
) -> PipelineFlops:
    """FLOPs of each network pass of ``pipeline`` with the model files it would open
    (``ModelNotInstalledError`` naming a missing one)."""
    paths = require_models(pipeline, models_dir, precision=precision)
    run_at = {r.role: r.input_hw for r in check_pipeline(pipeline).roles}
    stages: list[StageFlops] = []
    for role, path in paths.items():
        f = model_flops(path, run_at.get(role) or default_input_size(path))
        stages.append(_stage(role, f))
        zoom = zoom_size is not None and run_at.get(role) is None  # a fixed size never zooms
        if role == "detector" and zoom and f.dynamic:
            stages.append(_stage("detector zoom", model_flops(path, zoom_size), False))
    every = [s for s in stages if s.every_frame]
    frame = _frame("per frame", every)
    with_zoom = None
    if len(every) < len(stages):
        with_zoom = _frame("per frame with the zoom pass", stages)
    return PipelineFlops(pipeline, precision, tuple(stages), frame, with_zoom, _reference())


def _reference() -> str:
    r = ORIN_NANO_SUPER_YOLO11N
    times = ", ".join(f"{k} {r.times_ms[k]} ms" for k in PROJECTED_FORMATS)
    return (
        f"{r.model} {r.input_hw[0]}x{r.input_hw[1]} ({r.gflops} GFLOPs) on the {r.device}: "
        f"{times}; {r.source}"
    )
