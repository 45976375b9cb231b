"""Which ONNX file each pipeline needs, and where the model directory is.

Files by role, as ``lightgrasp train`` names them (models/README.md):
``yolo11n_grocery_det.onnx`` (YOLO11n detect over the item classes),
``yolo11n_grocery_seg.onnx`` (YOLO11n-seg, one class "object": FastSAM's role) and
``yolo11n_grocery_seg_items.onnx`` (YOLO11n-seg over the item classes: one-stage).
Directory: ``$LIGHTGRASP_MODELS``, else the repository's ``models/``.
"""

from __future__ import annotations

import os
from pathlib import Path

from lightgrasp.errors import InputError
from lightgrasp.perception.models.session import require_file

PIPELINES = ("two-stage-crop", "two-stage-full", "one-stage", "detector+fallback")
DEFAULT_PIPELINE = "two-stage-crop"
MODEL_FILES = {
    "detector": "yolo11n_grocery_det.onnx",
    "segmenter": "yolo11n_grocery_seg.onnx",
    "one-stage": "yolo11n_grocery_seg_items.onnx",
}
ROLES = {
    "two-stage-crop": ("detector", "segmenter"),
    "two-stage-full": ("detector", "segmenter"),
    "one-stage": ("one-stage",),
    "detector+fallback": ("detector",),
}


def default_models_dir() -> Path:
    env = os.environ.get("LIGHTGRASP_MODELS")
    return Path(env) if env else Path(__file__).resolve().parents[4] / "models"


def check_pipeline(name: str) -> str:
    if name not in PIPELINES:
        raise InputError(f"unknown pipeline {name!r}: expected one of {', '.join(PIPELINES)}")
    return name


def model_paths(pipeline: str, models_dir: str | Path | None = None) -> dict[str, Path]:
    """The model file of each role the pipeline needs."""
    d = Path(models_dir) if models_dir is not None else default_models_dir()
    return {role: d / MODEL_FILES[role] for role in ROLES[check_pipeline(pipeline)]}


def require_models(pipeline: str, models_dir: str | Path | None = None) -> dict[str, Path]:
    """:func:`model_paths`, raising :class:`ModelNotInstalledError` for a missing one."""
    paths = model_paths(pipeline, models_dir)
    for role, p in paths.items():
        require_file(p, f"{role} ({pipeline} pipeline)")
    return paths
