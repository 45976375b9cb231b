"""ModelPerceiver on a simulated frame with the random-weight fixtures: only the plumbing
(shapes, timings, errors) can be checked; the detections mean nothing."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.errors import ModelNotInstalledError, PerceptionError
from lightgrasp.perception.models.files import MODEL_FILES
from lightgrasp.perception.models.prompt import MaskRejectedError
from lightgrasp.perception.pipeline import PerceptionPipeline, PipelineConfig
from lightgrasp.task import ItemNotFoundError, ItemObservation
from lightgrasp.task.model_perceiver import ModelPerceiver

FIX = Path(__file__).resolve().parents[1] / "fixtures"


@pytest.fixture(scope="module")
def models_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("models")
    files = {"detector": "tiny_detector", "segmenter": "tiny_segmenter"}
    files["one-stage"] = "tiny_segmenter_items"
    for role, stem in files.items():
        shutil.copy(FIX / f"{stem}.onnx", d / MODEL_FILES[role])
    return d


@pytest.fixture(scope="module")
def frame(configs):
    from lightgrasp.sim import SimWorld, make_scene
    from lightgrasp.task.site import site_from_world

    rc, _, wc, cat = configs
    scene = make_scene(1, 3, cat, wc)
    with SimWorld(
        rc, wc, cat, scene, q_init=site_from_world(wc).observe_q_array, settle_s=0.0
    ) as w:
        yield w.camera.capture("left"), scene.names()[0]


def test_from_task_config_missing_models(configs, tmp_path: Path) -> None:
    with pytest.raises(ModelNotInstalledError, match="yolo11n_grocery_det.onnx"):
        ModelPerceiver.from_task_config(configs[1], models_dir=tmp_path, precision="fp32")
    with pytest.raises(ModelNotInstalledError, match="lightgrasp quantize"):
        ModelPerceiver.from_task_config(configs[1], models_dir=tmp_path, precision="int8")


@pytest.mark.parametrize("pipeline", ["two-stage-crop", "one-stage"])
def test_observe_on_a_simulated_frame(configs, models_dir, frame, pipeline) -> None:
    f, item = frame
    perceiver = ModelPerceiver.from_task_config(
        configs[1], pipeline=pipeline, models_dir=models_dir, threads=1, precision="fp32"
    )
    assert perceiver.name == "model"
    try:
        obs = perceiver.observe(f, item)
    except ItemNotFoundError as exc:
        assert item in str(exc)
        assert perceiver.last is not None and perceiver.last.timings_s["total"] > 0
        return
    except MaskRejectedError as exc:
        assert exc.reason
        return
    assert isinstance(obs, ItemObservation) and obs.mask.shape == f.depth.shape


def test_observe_forced_detection_gives_observation_or_reason(models_dir, frame) -> None:
    f, _ = frame
    cfg = PipelineConfig(
        models_dir=models_dir, threads=1, detector_confidence=0.0, segmenter_confidence=0.0
    )
    perceiver = ModelPerceiver(PerceptionPipeline.from_config(cfg))
    item = perceiver.pipeline.run(f.rgb).detections.names[0]
    try:
        obs = perceiver.observe(f, item)
    except MaskRejectedError as exc:
        assert isinstance(exc, PerceptionError) and exc.reason
        return
    assert obs.name == item and obs.mask.dtype == bool and obs.mask.any()
    assert obs.obstacles.shape == obs.mask.shape and not (obs.obstacles & obs.mask).any()
    assert 0.0 <= obs.confidence <= 1.0 and len(obs.box_xyxy) == 4
    assert {"preprocess", "detector", "segmenter", "total"} <= set(obs.timings_s)
    assert np.isclose(
        sum(v for k, v in obs.timings_s.items() if k != "total"),
        obs.timings_s["total"],
        rtol=0.2,
        atol=2e-3,
    )
