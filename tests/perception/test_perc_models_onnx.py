"""The ONNX adapters and the pipelines on the tiny random-weight fixtures (tests/fixtures,
made by make_fixtures.py): layouts, typed errors, shapes and timings. The weights are
random, so nothing meaningful is detected; thresholds of 0 force the decoding paths."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.errors import InputError, ModelNotInstalledError
from lightgrasp.perception.detections import Detections
from lightgrasp.perception.models import ModelFormatError, YoloDetector, YoloSegmenter
from lightgrasp.perception.models.files import MODEL_FILES, require_models
from lightgrasp.perception.models.session import sidecar_names
from lightgrasp.perception.pipeline import PIPELINES, PerceptionPipeline, PipelineConfig

FIX = Path(__file__).resolve().parents[1] / "fixtures"
DET, SEG, SEG16 = (
    FIX / "tiny_detector.onnx",
    FIX / "tiny_segmenter.onnx",
    FIX / "tiny_segmenter_items.onnx",
)
WRONG = FIX / "wrong_layout.onnx"
RGB = np.random.default_rng(0).integers(0, 255, (376, 672, 3), dtype=np.uint8)


@pytest.fixture(scope="module")
def models_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("models")
    for role, src in (
        ("detector", DET),
        ("object-detector", DET),  # the class-agnostic pipeline's stand-in
        ("segmenter", SEG),
        ("one-stage", SEG16),
        ("paper-segmenter", SEG),
    ):
        shutil.copy(src, d / MODEL_FILES[role])
    return d


@pytest.fixture(scope="module")
def paper_dir(models_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The paper's pipeline runs its detector at 384x640: a dynamic-shape one."""
    d = tmp_path_factory.mktemp("paper-models")
    shutil.copytree(models_dir, d, dirs_exist_ok=True)
    shutil.copy(DET.with_name("tiny_detector_dynamic.onnx"), d / MODEL_FILES["detector"])
    return d


def test_detector_reads_layout_and_names() -> None:
    det = YoloDetector(DET, threads=1)
    assert det.input_size == (192, 320) and det.nc == 16 and det.confidence == 0.7
    assert det.class_names[0] == "water_bottle" and len(det.class_names) == 16
    dets = det(RGB)
    assert isinstance(dets, Detections) and dets.masks is None
    assert np.all(dets.confidence >= 0.7)
    det0 = YoloDetector(DET, confidence=0.0, threads=1, max_det=20)
    d0 = det0(RGB)
    assert 0 < len(d0) <= 20
    assert np.all(d0.xyxy[:, [0, 2]] >= 0) and np.all(d0.xyxy[:, [0, 2]] <= 672)
    assert np.all(d0.xyxy[:, [1, 3]] >= 0) and np.all(d0.xyxy[:, [1, 3]] <= 376)


def test_segmenter_masks_full_frame_and_crop() -> None:
    seg = YoloSegmenter(SEG, confidence=0.0, threads=1, max_det=10)
    assert seg.confidence == 0.0 and seg.class_names == ("object",) and seg.nm == 32
    assert YoloSegmenter(SEG).confidence == 0.6
    full = seg(RGB)
    assert full.masks is not None and full.masks.shape == (len(full), 376, 672)
    region = (100, 50, 300, 250)
    crop = seg(RGB, region=region)
    assert crop.masks is not None and crop.masks.shape[1:] == (376, 672)
    assert np.all(crop.xyxy[:, :2] >= (100, 50)) and np.all(crop.xyxy[:, 2:] <= (300, 250))
    outside = crop.masks.copy()
    outside[:, 50:250, 100:300] = False
    assert not outside.any()


def test_wrong_models_raise_typed_errors(tmp_path: Path) -> None:
    with pytest.raises(ModelFormatError, match=r"expected a YOLO detection output .*got \(1, 3\)"):
        YoloDetector(WRONG)
    with pytest.raises(ModelFormatError, match="looks like a segmentation model"):
        YoloDetector(SEG)
    with pytest.raises(ModelFormatError, match="2 outputs"):
        YoloSegmenter(DET)
    with pytest.raises(ModelFormatError, match="class names"):
        YoloDetector(DET, class_names=["a", "b"])
    bad = tmp_path / "garbage.onnx"
    bad.write_bytes(b"not an onnx file")
    with pytest.raises(ModelFormatError, match="cannot be loaded"):
        YoloDetector(bad)
    with pytest.raises(ModelNotInstalledError, match="missing.onnx.*lightgrasp train"):
        YoloDetector(tmp_path / "missing.onnx")
    assert issubclass(ModelFormatError, InputError)


def test_class_names_metadata_then_sidecar(tmp_path: Path) -> None:
    p = tmp_path / "seg.onnx"
    shutil.copy(SEG, p)
    (tmp_path / "seg.json").write_text(json.dumps({"classes": ["thing"]}))
    assert YoloSegmenter(p).class_names == ("object",)  # the ONNX metadata wins
    assert sidecar_names(p) == ("thing",)
    (tmp_path / "seg.json").write_text(json.dumps({"names": {"1": "b", "0": "a"}}))
    assert sidecar_names(p) == ("a", "b")
    (tmp_path / "seg.json").write_text(json.dumps({"test": {}}))  # a card without names
    assert sidecar_names(p) is None
    (tmp_path / "seg.json").write_text(json.dumps({"names": 3}))
    with pytest.raises(ModelFormatError, match="names"):
        sidecar_names(p)
    (tmp_path / "seg.names").write_text("stuff\n\n")
    assert sidecar_names(p) == ("stuff",)
    assert YoloSegmenter(p, class_names=["mine"]).class_names == ("mine",)


def test_require_models_names_the_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ModelNotInstalledError, match=str(tmp_path / "yolo11n_grocery_det.onnx")):
        require_models("two-stage-crop", tmp_path)
    with pytest.raises(InputError, match="unknown pipeline"):
        require_models("three-stage", tmp_path)


@pytest.mark.parametrize("pipeline", PIPELINES)
def test_pipelines_run_with_random_weights(
    models_dir: Path, paper_dir: Path, pipeline: str
) -> None:
    d = paper_dir if pipeline == "paper" else models_dir
    cfg = PipelineConfig(pipeline=pipeline, models_dir=d, threads=1)
    pipe = PerceptionPipeline.from_config(cfg)
    depth = np.full(RGB.shape[:2], 0.8, np.float32)
    item = "water_bottle" if "water_bottle" in pipe.class_names else pipe.class_names[0]
    res = pipe.run(RGB, item, depth=depth)
    assert res.timings_s["total"] > 0 and "detector" in res.timings_s
    if res.target is None:
        assert res.mask is None and res.method == "none"
    assert res.obstacles.shape == RGB.shape[:2]
    with pytest.raises(InputError, match="not one of the model's classes"):
        pipe.run(RGB, "banana")
    with pytest.raises(InputError, match="depth shape"):
        pipe.run(RGB, item, depth=np.zeros((10, 10)))


@pytest.mark.parametrize("pipeline", ["two-stage-crop", "two-stage-full", "detector+fallback"])
def test_pipelines_segment_a_forced_detection(models_dir: Path, pipeline: str) -> None:
    """Thresholds 0: the random detector always 'finds' the item, so the segmentation,
    prompt and check run; the mask is either accepted (and valid) or rejected with a reason."""
    cfg = PipelineConfig(
        pipeline=pipeline,
        models_dir=models_dir,
        threads=1,
        detector_confidence=0.0,
        segmenter_confidence=0.0,
    )
    pipe = PerceptionPipeline.from_config(cfg)
    depth = np.full(RGB.shape[:2], 0.8, np.float32)
    everything = pipe.run(RGB, depth=depth)  # no item: detection only
    assert everything.target is None and len(everything.detections) > 0
    item = everything.detections.names[0]
    res = pipe.run(RGB, item, depth=depth)
    assert res.target is not None and res.detections.names[res.target] == item
    assert (res.mask is None) == (res.rejected is not None)
    if res.mask is not None:
        assert res.mask.shape == RGB.shape[:2] and res.check is not None
        assert not (res.mask & res.obstacles).any()
    if pipeline == "two-stage-crop":
        assert res.region is not None and "segmenter" in res.timings_s
    seg = pipe.segment(RGB, (200, 100, 300, 250), depth=depth)
    assert seg.target == 0 and seg.timings_s["total"] > 0


def test_importing_perception_does_not_import_torch() -> None:
    code = (
        "import sys\n"
        "import lightgrasp.perception, lightgrasp.perception.pipeline\n"
        "import lightgrasp.perception.models, lightgrasp.task.model_perceiver\n"
        "import lightgrasp.cli.detect, lightgrasp.cli.perf\n"
        "from lightgrasp.perception.models import YoloDetector\n"
        f"YoloDetector({str(DET)!r})\n"
        "bad = [m for m in ('torch', 'ultralytics', 'torchvision') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


def test_decoding_matches_ultralytics() -> None:
    """Ultralytics' own predict (retina masks) with the same tiny models on the sample
    frame, saved by make_fixtures.py: boxes, scores, classes and masks agree."""
    import cv2

    ref = np.load(FIX / "ultralytics_reference.npz")
    rgb = cv2.cvtColor(
        cv2.imread(str(FIX.parent.parent / "samples" / "shelf_rgb.png")), cv2.COLOR_BGR2RGB
    )
    for stem, cls in (("tiny_detector", YoloDetector), ("tiny_segmenter", YoloSegmenter)):
        dets = cls(FIX / f"{stem}.onnx", confidence=0.0005, iou=0.7, max_det=15, threads=1)(rgb)
        assert len(dets) == len(ref[f"{stem}_xyxy"]) > 0
        np.testing.assert_allclose(dets.xyxy, ref[f"{stem}_xyxy"], atol=0.05)
        np.testing.assert_allclose(dets.confidence, ref[f"{stem}_conf"], rtol=1e-4)
        np.testing.assert_array_equal(dets.class_id, ref[f"{stem}_cls"])
        if dets.masks is not None:
            masks = np.unpackbits(ref[f"{stem}_masks"], axis=-1)[..., : rgb.shape[1]] > 0
            assert masks.shape == dets.masks.shape
            inter = (masks & dets.masks).sum((1, 2))
            union = (masks | dets.masks).sum((1, 2))
            assert np.all(inter / union > 0.995)


def test_paper_pipeline_runs_the_whole_frame_at_640_whatever_the_hints(paper_dir: Path) -> None:
    """The paper's configuration: its detector at 384x640 and one whole-frame pass per
    view; the near view's expected box and the far view's search box are ignored."""
    pipe = PerceptionPipeline.from_config(
        PipelineConfig(pipeline="paper", models_dir=paper_dir, threads=1)
    )
    assert pipe.detector is not None and tuple(pipe.detector.input_size) == (384, 640)
    assert pipe.detector_zoom is None and not pipe.crops
    depth = np.full(RGB.shape[:2], 0.8, np.float32)
    box = (100.0, 100.0, 160.0, 200.0)
    for hint in ({"expected_box": box}, {"search_box": box}, {}):
        res = pipe.run(RGB, pipe.class_names[0], depth=depth, **hint)
        assert res.passes == ("full",) and res.detect_region is None
