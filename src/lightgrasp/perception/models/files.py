"""Which ONNX file fills each model role of a pipeline, and where the model directory is.

The roles and their candidate files come from the registry (:mod:`lightgrasp.pipelines`):
a role takes the first of its files that exists in the directory, so any YOLOv8 /
YOLO11 segmentation ONNX copied under one of these names works, e.g. a FastSAM-s export.
Files by role, as ``lightgrasp train`` names them (models/README.md):
``yolo11n_grocery_det.onnx`` (YOLO11n detect over the item classes),
``yolo11n_grocery_seg_crops.onnx`` (YOLO11n-seg, one class "object", trained on the
box-prompt crops the ``two-stage-crop`` pipeline feeds it: FastSAM's role, ours),
``yolo11n_grocery_seg.onnx`` (the same, trained on whole frames: the paper's
segment-everything way) and ``yolo11n_grocery_seg_items.onnx`` (YOLO11n-seg over the item
classes: one-stage). Directory: ``$LIGHTGRASP_MODELS``, else the repository's ``models/``.
"""

from __future__ import annotations

import os
from pathlib import Path

from lightgrasp.errors import ModelNotInstalledError
from lightgrasp.perception.models.session import require_file
from lightgrasp.pipelines import (
    AUTO_PRECISION,
    DEFAULT_PIPELINE,
    MODEL_FILES,
    PIPELINES,
    check_pipeline,
    model_file_name,
)

__all__ = [
    "DEFAULT_PIPELINE",
    "MODEL_FILES",
    "PIPELINES",
    "check_pipeline",
    "default_models_dir",
    "model_paths",
    "require_models",
]


def default_models_dir() -> Path:
    env = os.environ.get("LIGHTGRASP_MODELS")
    return Path(env) if env else Path(__file__).resolve().parents[4] / "models"


def model_paths(
    pipeline: str, models_dir: str | Path | None = None, *, precision: str = "fp32"
) -> dict[str, Path]:
    """The model file of each role the pipeline needs (the preferred name when none of
    its candidates exists)."""
    d = Path(models_dir) if models_dir is not None else default_models_dir()
    out = {}
    for role in check_pipeline(pipeline).roles:
        names = [model_file_name(n, precision) for n in role.files]
        found = [d / n for n in names if (d / n).is_file()]
        out[role.role] = found[0] if found else d / names[0]
    return out


def require_models(
    pipeline: str,
    models_dir: str | Path | None = None,
    *,
    precision: str = "fp32",
    threads: int = 2,
) -> dict[str, Path]:
    """:func:`model_paths`, raising :class:`ModelNotInstalledError` for a missing one.
    ``precision="auto"``: per role, the FP32 file or, where one exists beside it, its
    INT8 file when that runs faster here with ``threads`` threads (measured once:
    :mod:`~lightgrasp.perception.models.autoprecision`)."""
    if precision == AUTO_PRECISION:
        return _faster_models(pipeline, models_dir, threads)
    paths = model_paths(pipeline, models_dir, precision=precision)
    for role, p in paths.items():
        if precision != "fp32" and not p.is_file():
            raise ModelNotInstalledError(
                f"{role} ({pipeline} pipeline): no {precision} model {p}; make it with "
                f"`lightgrasp quantize --data DATASET --model {_quantize_key(p.name, precision)}` "
                "(docs/perception.md, INT8), or use --precision fp32"
            )
        require_file(p, f"{role} ({pipeline} pipeline)")
    return paths


def _faster_models(pipeline: str, models_dir: str | Path | None, threads: int) -> dict[str, Path]:
    from lightgrasp.perception.models.autoprecision import faster_file

    out = {}
    for role, p in require_models(pipeline, models_dir, precision="fp32").items():
        q = p.with_name(model_file_name(p.name, "int8"))
        out[role] = faster_file(p, q, threads=threads) if q.is_file() else p
    return out


def _quantize_key(name: str, precision: str) -> str:
    """The ``lightgrasp quantize --model`` value that writes file ``name``."""
    for key, fp32 in MODEL_FILES.items():
        if model_file_name(fp32, precision) == name:
            return key
    return name
