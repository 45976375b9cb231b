"""The task configuration (``configs/task.yaml``) as frozen pydantic models."""

from __future__ import annotations

import typing
from pathlib import Path
from typing import Any, Literal

from pydantic import AfterValidator, Field, WithJsonSchema

from lightgrasp.config.loader import load_yaml, validate
from lightgrasp.config.types import Int, Num, Str, config_model
from lightgrasp.pipelines import (
    DEFAULT_PIPELINE,
    PIPELINES,
    PRECISION_MODES,
    check_pipeline,
    check_precision_mode,
)

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "task.yaml"


def _registered(name: str) -> str:
    check_pipeline(name)  # InputError (a ValueError) naming the choices
    return name


# Checked against the registry when a config is read, so a registered pipeline is valid.
Pipeline = typing.Annotated[
    Str, AfterValidator(_registered), WithJsonSchema({"type": "string", "enum": list(PIPELINES)})
]
Confidence = typing.Annotated[Num, Field(ge=0.0, le=1.0)]
Precision = typing.Annotated[
    Str,
    AfterValidator(check_precision_mode),
    WithJsonSchema({"type": "string", "enum": list(PRECISION_MODES)}),
]


@config_model
class TaskPerceptionConfig:
    camera_side: Literal["left", "right"] = Field(
        "left", description="primary sensor; the other one is the fallback"
    )
    detector_confidence: Confidence = Field(0.7, description="near-view detector threshold")
    segmenter_confidence: Confidence = Field(0.6, description="segmenter threshold")
    object_segmenter_confidence: Confidence = Field(
        0.15,
        description="threshold of the class-agnostic segmenter (two-stage-crop-objects); "
        "chosen on the objects set's in-family val split (docs/dataset.md)",
    )
    posture_method: Literal["depth", "paper"] = Field("depth", description="upright / lying")
    min_mask_pixels: Int = Field(150, ge=1, description="smaller masks count as not detected")
    pipeline: Pipeline = Field(DEFAULT_PIPELINE, description="perception pipeline")
    precision: Precision = Field(
        "fp32",
        description="model files: fp32, int8 (`lightgrasp quantize`) or auto (each "
        "model's faster file on this machine, measured once and cached)",
    )
    far_detector_confidence: Confidence = Field(
        0.7, description="threshold of the coarse far view (before the alignment)"
    )
    far_search_height_m: Num = Field(
        0.40,
        ge=0.0,
        le=2.0,
        description="far view: detect where the grasp board's space up to this height "
        "above its top projects (one pass at the zoom scale); 0: the whole frame",
    )


@config_model
class AlignmentConfig:
    designed_x_m: Num = Field(ge=0.0, le=2.0, description="item in front of the arm base")
    designed_y_m: Num = Field(0.0, ge=-1.0, le=1.0, description="item beside the arm base")
    place_x_m: Num = Field(0.60, ge=0.0, le=2.0, description="delivery slot in front")
    near_view_distance_m: Num = Field(ge=0.1, le=2.0, description="camera -> item, near view")
    max_alignment_error_m: Num = Field(
        0.05, ge=0.001, le=1.0, description="far vs near disagreeing more: re-detect"
    )


@config_model
class MotionConfig:
    pregrasp_distance_m: Num = Field(ge=0.0, le=0.5, description="back-off along the approach")
    lift_height_m: Num = Field(ge=0.0, le=0.3, description="lift off the board")
    place_clearance_m: Num = Field(ge=0.0, le=0.1, description="release above the table top")
    carry_clearance_m: Num = Field(0.08, ge=0.0, le=0.5, description="item above the table")
    return_clearance_m: Num = Field(0.30, ge=0.0, le=1.0, description="rise before returning")
    grip_force_n: Num = Field(20.0, ge=0.0, le=2000.0, description="the least grip force")
    grip_force_per_kg_n: Num = Field(
        0.0, ge=0.0, le=2000.0, description="force = max(grip_force_n, this x item mass)"
    )
    settle_s: Num = Field(0.3, ge=0.0, le=10.0)
    recover_lift_m: Num = Field(0.05, ge=0.0, le=0.5, description="after a failure: rise first")
    recover_back_m: Num = Field(0.10, ge=0.0, le=0.5, description="... then back off horizontally")
    carry_pull_in_m: Num = Field(
        0.05, ge=0.0, le=0.5, description="the carry pose pulled this much towards the base"
    )
    carry_envelope_margin_m: Num = Field(
        0.05, ge=0.0, le=0.5, description="... but kept this far inside the envelope"
    )
    place_above_fraction: Num = Field(
        0.6, ge=0.0, le=5.0, description="above-slot height, x pregrasp_distance_m"
    )
    return_rise_m: Num = Field(
        0.0,
        ge=0.0,
        le=0.5,
        description="a front grasp's back-off also rises this much (0: straight back, "
        "a rise would lift a handle or lip over a finger)",
    )
    reposition_step_m: Num = Field(0.15, ge=0.0, le=1.0, description="sideways detection retry")
    min_depth_pixels: Int = Field(
        20, ge=1, description="fewer valid depth pixels in the mask: a depth fault"
    )


@config_model
class RetryConfig:
    detection_attempts: Int = Field(2, ge=1, le=10, description="re-position and retry")
    value_retries: Int = Field(1, ge=0, le=10, description="automated retries, then critical")
    far_retry_approach_m: Num = Field(
        0.0, ge=0.0, le=1.0, description="far-view retries also move this much closer"
    )


@config_model
class TaskConfig:
    perception: TaskPerceptionConfig
    alignment: AlignmentConfig
    motion: MotionConfig
    retries: RetryConfig


def default_task_config_path() -> Path:
    return _DEFAULT


def load_task_config(path: str | Path | None = None) -> TaskConfig:
    """Load and validate a task YAML (default: the shipped ``configs/task.yaml``)."""
    p = Path(path) if path is not None else _DEFAULT
    return task_config_from_dict(load_yaml(p), source=str(p))


def task_config_from_dict(data: dict[str, Any], *, source: str = "task config") -> TaskConfig:
    return validate(TaskConfig, data, source=source)
