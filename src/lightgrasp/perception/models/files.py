"""Which ONNX file each pipeline needs, and where the model directory is.

Files by role, as ``lightgrasp train`` names them (models/README.md):
``yolo11n_grocery_det.onnx`` (YOLO11n detect over the item classes),
``yolo11n_grocery_seg_crops.onnx`` (YOLO11n-seg, one class "object", trained on the
box-prompt crops the ``two-stage-crop`` pipeline feeds it: FastSAM's role, ours),
``yolo11n_grocery_seg.onnx`` (the same, trained on whole frames: the paper's
segment-everything way) and ``yolo11n_grocery_seg_items.onnx`` (YOLO11n-seg over the item
classes: one-stage). A pipeline takes the first file of its role that exists
(:data:`CANDIDATES`), so any YOLOv8 / YOLO11 segmentation ONNX copied under one of these
names works, e.g. a FastSAM-s export.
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
    "crop-segmenter": "yolo11n_grocery_seg_crops.onnx",
    "one-stage": "yolo11n_grocery_seg_items.onnx",
}
CANDIDATES = {
    # (pipeline, role) -> files in order of preference
    ("two-stage-crop", "segmenter"): (MODEL_FILES["crop-segmenter"], MODEL_FILES["segmenter"]),
    ("two-stage-full", "segmenter"): (MODEL_FILES["segmenter"], MODEL_FILES["crop-segmenter"]),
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
    out = {}
    for role in ROLES[check_pipeline(pipeline)]:
        names = CANDIDATES.get((pipeline, role), (MODEL_FILES[role],))
        found = [d / n for n in names if (d / n).is_file()]
        out[role] = found[0] if found else d / names[0]
    return out


def require_models(pipeline: str, models_dir: str | Path | None = None) -> dict[str, Path]:
    """:func:`model_paths`, raising :class:`ModelNotInstalledError` for a missing one."""
    paths = model_paths(pipeline, models_dir)
    for role, p in paths.items():
        require_file(p, f"{role} ({pipeline} pipeline)")
    return paths
