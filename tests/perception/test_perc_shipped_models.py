"""The shipped models (models/*.onnx) on the simulator sample frames (samples/sim_*,
made by samples/make_sim_sample.py from `lightgrasp perf`'s frames, scene seed 0 - not a
training frame: dataset frame seeds start at 1e9). These check the trained weights, not
only the code: a worse model would fail them."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from lightgrasp.perception.models.files import default_models_dir, model_paths
from lightgrasp.perception.pipeline import PerceptionPipeline, PipelineConfig

SAMPLES = Path(__file__).resolve().parents[2] / "samples"
MODELS = default_models_dir()


def _frame(view: str, item: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rgb = cv2.cvtColor(cv2.imread(str(SAMPLES / f"sim_{view}_rgb.png")), cv2.COLOR_BGR2RGB)
    depth = np.load(SAMPLES / f"sim_{view}_depth.npy")
    gt = cv2.imread(str(SAMPLES / f"sim_{view}_{item}_mask.png"), cv2.IMREAD_GRAYSCALE) > 0
    return rgb, depth, gt


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.count_nonzero(a & b) / max(np.count_nonzero(a | b), 1))


@pytest.mark.parametrize("precision", ["fp32", "int8"])
def test_the_default_pipeline_models_are_shipped(precision: str) -> None:
    for role, path in model_paths("two-stage-crop", MODELS, precision=precision).items():
        assert path.is_file(), f"{role}: {path} missing (see models/README.md)"
        assert path.with_suffix(".md").is_file(), f"{role}: {path.name} has no model card"
    segmenter = model_paths("two-stage-crop", MODELS, precision=precision)["segmenter"]
    assert segmenter.name.endswith("_crops.onnx" if precision == "fp32" else "_crops_int8.onnx")


@pytest.fixture(scope="module", params=["fp32", "int8"])
def pipe(request: pytest.FixtureRequest) -> PerceptionPipeline:
    """The default pipeline on the FP32 files and on their INT8 versions (same checks)."""
    return PerceptionPipeline.from_config(PipelineConfig(threads=1, precision=request.param))


def test_near_view_item_is_found_and_segmented(pipe: PerceptionPipeline) -> None:
    rgb, depth, gt = _frame("near", "sparkling_can")
    res = pipe.run(rgb, "sparkling_can", depth=depth)
    assert res.target is not None and res.confidence >= 0.7 and not res.zoomed
    assert res.mask is not None, res.rejected
    assert _iou(res.mask, gt) >= 0.85


def test_far_view_item_is_found_by_the_zoom_pass(pipe: PerceptionPipeline) -> None:
    rgb, depth, gt = _frame("far", "water_bottle")
    assert pipe.detector_zoom is not None  # the shipped detector has a dynamic input
    res = pipe.run(rgb, "water_bottle", depth=depth)
    assert res.target is not None, "not detected at either scale"
    assert res.mask is not None, res.rejected
    assert _iou(res.mask, gt) >= 0.7
