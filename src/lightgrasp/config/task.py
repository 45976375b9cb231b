"""The task configuration (``configs/task.yaml``) as frozen dataclasses."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lightgrasp.config.loader import ConfigReader, load_yaml

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "task.yaml"


@dataclass(frozen=True)
class TaskPerceptionConfig:
    camera_side: str
    detector_confidence: float
    segmenter_confidence: float
    posture_method: str
    min_mask_pixels: int
    pipeline: str = "two-stage-crop"  # one of lightgrasp.perception.pipeline.PIPELINES
    far_detector_confidence: float = 0.7  # the coarse far view (before the alignment)


PIPELINE_CHOICES = ("two-stage-crop", "two-stage-full", "one-stage", "detector+fallback")


@dataclass(frozen=True)
class AlignmentConfig:
    designed_x_m: float
    designed_y_m: float
    place_x_m: float
    near_view_distance_m: float
    max_alignment_error_m: float


@dataclass(frozen=True)
class MotionConfig:
    pregrasp_distance_m: float
    lift_height_m: float
    place_clearance_m: float
    carry_clearance_m: float
    return_clearance_m: float
    grip_force_n: float
    grip_force_per_kg_n: float
    settle_s: float
    # Named constants of the motion sequence (the defaults are the values it always used).
    recover_lift_m: float = 0.05  # after a failure: rise this much first
    recover_back_m: float = 0.10  # ... then back off this much (horizontally)
    carry_pull_in_m: float = 0.05  # the carry pose pulled this much towards the base
    carry_envelope_margin_m: float = 0.05  # ... but kept this far inside the envelope
    place_above_fraction: float = 0.6  # above-slot height, x pregrasp_distance_m
    return_rise_m: float = 0.02  # a front grasp's back-off also rises this much
    reposition_step_m: float = 0.15  # sideways step of a detection retry
    min_depth_pixels: int = 20  # fewer valid depth pixels in the mask: a depth fault


@dataclass(frozen=True)
class RetryConfig:
    detection_attempts: int
    value_retries: int
    far_retry_approach_m: float = 0.0  # far-view retries also move this much closer


@dataclass(frozen=True)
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
    top = ConfigReader(data, source=source)
    p = top.section("perception")
    perception = TaskPerceptionConfig(
        camera_side=p.string("camera_side", "left", choices=("left", "right")),
        detector_confidence=p.number("detector_confidence", 0.7, lo=0.0, hi=1.0),
        segmenter_confidence=p.number("segmenter_confidence", 0.6, lo=0.0, hi=1.0),
        posture_method=p.string("posture_method", "depth", choices=("depth", "paper")),
        min_mask_pixels=p.integer("min_mask_pixels", 150, lo=1),
        pipeline=p.string("pipeline", "two-stage-crop", choices=PIPELINE_CHOICES),
        far_detector_confidence=p.number("far_detector_confidence", 0.7, lo=0.0, hi=1.0),
    )
    p.done()
    a = top.section("alignment")
    alignment = AlignmentConfig(
        designed_x_m=a.number("designed_x_m", lo=0.0, hi=2.0),
        designed_y_m=a.number("designed_y_m", 0.0, lo=-1.0, hi=1.0),
        place_x_m=a.number("place_x_m", 0.60, lo=0.0, hi=2.0),
        near_view_distance_m=a.number("near_view_distance_m", lo=0.1, hi=2.0),
        max_alignment_error_m=a.number("max_alignment_error_m", 0.05, lo=0.001, hi=1.0),
    )
    a.done()
    m = top.section("motion")
    motion = MotionConfig(
        pregrasp_distance_m=m.number("pregrasp_distance_m", lo=0.0, hi=0.5),
        lift_height_m=m.number("lift_height_m", lo=0.0, hi=0.3),
        place_clearance_m=m.number("place_clearance_m", lo=0.0, hi=0.1),
        carry_clearance_m=m.number("carry_clearance_m", 0.08, lo=0.0, hi=0.5),
        return_clearance_m=m.number("return_clearance_m", 0.30, lo=0.0, hi=1.0),
        grip_force_n=m.number("grip_force_n", 20.0, lo=0.0, hi=2000.0),
        grip_force_per_kg_n=m.number("grip_force_per_kg_n", 0.0, lo=0.0, hi=2000.0),
        settle_s=m.number("settle_s", 0.3, lo=0.0, hi=10.0),
        recover_lift_m=m.number("recover_lift_m", 0.05, lo=0.0, hi=0.5),
        recover_back_m=m.number("recover_back_m", 0.10, lo=0.0, hi=0.5),
        carry_pull_in_m=m.number("carry_pull_in_m", 0.05, lo=0.0, hi=0.5),
        carry_envelope_margin_m=m.number("carry_envelope_margin_m", 0.05, lo=0.0, hi=0.5),
        place_above_fraction=m.number("place_above_fraction", 0.6, lo=0.0, hi=5.0),
        return_rise_m=m.number("return_rise_m", 0.02, lo=0.0, hi=0.5),
        reposition_step_m=m.number("reposition_step_m", 0.15, lo=0.0, hi=1.0),
        min_depth_pixels=m.integer("min_depth_pixels", 20, lo=1),
    )
    m.done()
    r = top.section("retries")
    retries = RetryConfig(
        detection_attempts=r.integer("detection_attempts", 2, lo=1, hi=10),
        value_retries=r.integer("value_retries", 1, lo=0, hi=10),
        far_retry_approach_m=r.number("far_retry_approach_m", 0.0, lo=0.0, hi=1.0),
    )
    r.done()
    top.done()
    return TaskConfig(perception, alignment, motion, retries)
