"""The perception pipeline registry: name -> :class:`PipelineSpec` (model roles and their
files, the builder, a one-line description).

Pure data, standard library only, at the bottom of the layers (beside ``errors``): the
config check (``config/task.py``), the CLI choices (``--pipeline``), the model-file lookup
(``perception/models/files.py``) and the docs table (:func:`markdown_table`) read it
without importing perception. The builder is named by import path (``"module:function"``)
and imported only when a pipeline is built (``PerceptionPipeline.from_config``), as
detectron2's lazy configs name their ``_target_``.

    spec = check_pipeline("two-stage-crop")      # InputError for an unknown name
    [r.role for r in spec.roles]                  # ['detector', 'segmenter']

Add a pipeline: see "How to add a pipeline" in docs/DESIGN.md.
"""

from __future__ import annotations

from dataclasses import dataclass

from lightgrasp.errors import InputError

__all__ = [
    "DEFAULT_PIPELINE",
    "MODEL_FILES",
    "OBJECTS_PIPELINE",
    "PAPER_INPUT_HW",
    "PIPELINES",
    "PRECISIONS",
    "PRECISION_MODES",
    "AUTO_PRECISION",
    "ModelRole",
    "PipelineSpec",
    "check_pipeline",
    "check_precision",
    "check_precision_mode",
    "markdown_table",
    "model_file_name",
    "register_pipeline",
]

#: The ONNX files ``lightgrasp train`` writes (models/README.md), by what they hold.
MODEL_FILES = {
    "detector": "yolo11n_grocery_det.onnx",
    "segmenter": "yolo11n_grocery_seg.onnx",
    "crop-segmenter": "yolo11n_grocery_seg_crops.onnx",
    "one-stage": "yolo11n_grocery_seg_items.onnx",
    # one class, "object": any product on the board (class-agnostic picking by position)
    "object-detector": "yolo11n_grocery_det_objects.onnx",
    # the crop segmenter trained on procedural products too (segments what it never saw)
    "object-segmenter": "yolo11n_grocery_seg_objects.onnx",
    # the paper's segmenter size: a YOLOv8s-seg (FastSAM-s's architecture) on whole frames
    "paper-segmenter": "yolov8s_grocery_seg_paper.onnx",
}

#: Numeric precision -> suffix before ``.onnx`` of every model file of a pipeline
#: (``int8``: onnxruntime static quantization, ``lightgrasp quantize``; docs/perception.md).
PRECISIONS = {"fp32": "", "int8": "_int8"}
#: What a config may ask for: a precision, or ``auto`` (each model's faster file on this
#: machine, measured once: :mod:`lightgrasp.perception.models.autoprecision`).
AUTO_PRECISION = "auto"
PRECISION_MODES = (*PRECISIONS, AUTO_PRECISION)

ROLE_NAMES = ("detector", "segmenter", "one-stage")

PAPER_INPUT_HW = (384, 640)
"""The paper's input size: the 672x376 frame at 640 on its long side, letterboxed as
Ultralytics' own inference does (stride-32 padding rather than the 640x640 square: the
cheaper of the two, so the comparison does not inflate the paper's cost)."""


@dataclass(frozen=True)
class ModelRole:
    """One model a pipeline opens: its role (the key its builder reads) and the file
    names that may fill it, in order of preference (the first that exists is taken)."""

    role: str
    files: tuple[str, ...]
    description: str
    input_hw: tuple[int, int] | None = None  # the size the builder runs it at (None: its own)

    def __post_init__(self) -> None:
        if self.role not in ROLE_NAMES:
            raise InputError(f"model role must be one of {ROLE_NAMES}, got {self.role!r}")
        if not self.files or not all(f.endswith(".onnx") for f in self.files):
            raise InputError(f"role {self.role}: files must be .onnx names, got {self.files}")


@dataclass(frozen=True)
class PipelineSpec:
    """A pipeline: ``builder`` ("module:function") takes ``(paths by role,
    PipelineConfig)`` and returns a ``PerceptionPipeline``. ``promptable``: it can
    segment a given box (``segment``, ``evaluate --prompt gt``)."""

    name: str
    description: str
    roles: tuple[ModelRole, ...]
    builder: str
    promptable: bool = True

    def __post_init__(self) -> None:
        if not self.name or any(c.isspace() or c == "," for c in self.name):
            raise InputError(f"pipeline name must be a word without commas, got {self.name!r}")
        module, _, attr = self.builder.partition(":")
        if not module or not attr:
            raise InputError(f"pipeline {self.name}: builder must be 'module:function'")
        names = [r.role for r in self.roles]
        if len(set(names)) != len(names):
            raise InputError(f"pipeline {self.name}: a role appears twice in {names}")

    @property
    def role_names(self) -> tuple[str, ...]:
        return tuple(r.role for r in self.roles)


_DETECTOR = ModelRole(
    "detector", (MODEL_FILES["detector"],), "YOLO11n detect over the item classes"
)
_BUILDERS = "lightgrasp.perception.builders"

#: Every pipeline, by name; ``--pipeline`` and ``perception.pipeline`` choose one.
PIPELINES: dict[str, PipelineSpec] = {
    s.name: s
    for s in (
        PipelineSpec(
            "two-stage-crop",
            "detector -> box-prompted segmenter on a crop around the box (ours)",
            (
                _DETECTOR,
                ModelRole(
                    "segmenter",
                    (MODEL_FILES["crop-segmenter"], MODEL_FILES["segmenter"]),
                    "class-agnostic YOLO11n-seg trained on box-prompt crops",
                ),
            ),
            f"{_BUILDERS}:two_stage_crop",
        ),
        PipelineSpec(
            "two-stage-crop-objects",
            "object detector (one class, any product) -> the class-agnostic crop segmenter: "
            "picking by position (--target leftmost)",
            (
                ModelRole(
                    "detector",
                    (MODEL_FILES["object-detector"],),
                    "YOLO11n detect, one class `object` (class-agnostic NMS)",
                ),
                ModelRole(
                    "segmenter",
                    (
                        MODEL_FILES["object-segmenter"],
                        MODEL_FILES["crop-segmenter"],
                        MODEL_FILES["segmenter"],
                    ),
                    "YOLO11n-seg on box-prompt crops of catalogue and procedural products",
                ),
            ),
            "lightgrasp.perception.agnostic:two_stage_crop_objects",
        ),
        PipelineSpec(
            "two-stage-full",
            "detector -> segment the whole frame -> FastSAM's box-prompt choice (the paper's)",
            (
                _DETECTOR,
                ModelRole(
                    "segmenter",
                    (MODEL_FILES["segmenter"], MODEL_FILES["crop-segmenter"]),
                    "class-agnostic YOLO11n-seg trained on whole frames (FastSAM's role)",
                ),
            ),
            f"{_BUILDERS}:two_stage_full",
        ),
        PipelineSpec(
            "one-stage",
            "one YOLO11n-seg over the item classes: detection and mask in one pass",
            (
                ModelRole(
                    "one-stage",
                    (MODEL_FILES["one-stage"],),
                    "YOLO11n-seg over the item classes",
                ),
            ),
            f"{_BUILDERS}:one_stage",
            promptable=False,
        ),
        PipelineSpec(
            "paper",
            "the paper's sizes: YOLO11n at 640 -> a FastSAM-s-sized segmenter at 640 on the "
            "whole frame -> FastSAM's box-prompt choice; no crops, no zoom pass",
            (
                ModelRole(
                    "detector",
                    (MODEL_FILES["detector"],),
                    "YOLO11n detect over the item classes, run at 640",
                    PAPER_INPUT_HW,
                ),
                ModelRole(
                    "segmenter",
                    (MODEL_FILES["paper-segmenter"],),
                    "class-agnostic YOLOv8s-seg (FastSAM-s's architecture) on whole frames, "
                    "exported at 384x640",
                ),
            ),
            f"{_BUILDERS}:paper",
        ),
        PipelineSpec(
            "detector+fallback",
            "detector -> depth discontinuity (else GrabCut) inside the box, no segmenter",
            (_DETECTOR,),
            f"{_BUILDERS}:detector_fallback",
        ),
    )
}
DEFAULT_PIPELINE = "two-stage-crop"
#: The pipeline positional targets use with model perception unless told otherwise.
OBJECTS_PIPELINE = "two-stage-crop-objects"


def check_pipeline(name: str) -> PipelineSpec:
    """The spec of pipeline ``name``; :class:`InputError` naming the choices otherwise."""
    spec = PIPELINES.get(name) if isinstance(name, str) else None
    if spec is None:
        raise InputError(f"unknown pipeline {name!r}: expected one of {', '.join(PIPELINES)}")
    return spec


def check_precision(precision: str) -> str:
    if precision not in PRECISIONS:
        raise InputError(
            f"unknown precision {precision!r}: expected one of {', '.join(PRECISIONS)}"
        )
    return precision


def check_precision_mode(precision: str) -> str:
    """A precision or ``auto``; :class:`InputError` naming the choices otherwise."""
    if precision not in PRECISION_MODES:
        raise InputError(
            f"unknown precision {precision!r}: expected one of {', '.join(PRECISION_MODES)}"
        )
    return precision


def model_file_name(name: str, precision: str = "fp32") -> str:
    """``name`` (``*.onnx``) as stored for ``precision``."""
    suffix = PRECISIONS[check_precision(precision)]
    return name[: -len(".onnx")] + suffix + ".onnx" if suffix else name


def register_pipeline(spec: PipelineSpec) -> PipelineSpec:
    """Add ``spec`` to :data:`PIPELINES` (a pipeline defined outside this module, e.g. a
    plugin or a test); a name already registered is an :class:`InputError`."""
    if spec.name in PIPELINES:
        raise InputError(f"pipeline {spec.name!r} is already registered")
    PIPELINES[spec.name] = spec
    return spec


def markdown_table() -> str:
    """The pipelines as the Markdown table docs/perception.md shows (a test compares)."""
    rows = ["| pipeline | what | models (role: files, first found) |", "| --- | --- | --- |"]
    for s in PIPELINES.values():
        models = "; ".join(f"{r.role}: " + " or ".join(f"`{f}`" for f in r.files) for r in s.roles)
        default = " (default)" if s.name == DEFAULT_PIPELINE else ""
        rows.append(f"| `{s.name}`{default} | {s.description} | {models} |")
    return "\n".join(rows)
