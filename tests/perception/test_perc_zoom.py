"""The detector's zoom pass (far views) and the model-file candidates of each pipeline."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.perception.detections import Detections
from lightgrasp.perception.models import YoloDetector
from lightgrasp.perception.models.files import MODEL_FILES, model_paths
from lightgrasp.perception.pipeline import PerceptionPipeline, PipelineConfig
from lightgrasp.perception.stages import DepthFallback

FIX = Path(__file__).resolve().parents[1] / "fixtures"
NAMES = ("water_bottle", "soup_can")


class _StubDetector:
    """Finds ``finds`` (or nothing) whatever the image; counts its forward passes."""

    def __init__(self, finds: str | None, size: tuple[int, int]) -> None:
        self.finds, self.input_size, self.calls = finds, size, 0
        self.class_names = NAMES

    def preprocess(self, rgb: np.ndarray, region: object = None) -> tuple[None, None]:
        return None, None

    def infer(self, blob: object) -> None:
        self.calls += 1

    def postprocess(self, out: object, lb: object, shape: tuple[int, int]) -> Detections:
        if self.finds is None:
            return Detections.empty(NAMES)
        k = NAMES.index(self.finds)
        return Detections(
            np.array([[100, 100, 140, 200]], np.float32), np.array([0.9]), np.array([k]),
            None, NAMES,
        )  # fmt: skip


def _pipe(native: str | None, zoom: str | None) -> PerceptionPipeline:
    return PerceptionPipeline(
        "detector+fallback",
        masks=DepthFallback(),
        models={"detector": _StubDetector(native, (192, 320))},
        detector_zoom=None if zoom == "-" else _StubDetector(zoom, (384, 672)),
    )


RGB = np.full((376, 672, 3), 120, np.uint8)


def test_zoom_pass_runs_only_when_the_item_is_missed() -> None:
    p = _pipe("water_bottle", "water_bottle")
    r = p.run(RGB, "water_bottle")
    assert r.target == 0 and not r.zoomed
    assert p.detector.calls == 1 and p.detector_zoom.calls == 0

    p = _pipe(None, "water_bottle")
    r = p.run(RGB, "water_bottle")
    assert r.target == 0 and r.zoomed and p.detector_zoom.calls == 1

    p = _pipe(None, "soup_can")  # the zoom pass sees something else: still not found
    r = p.run(RGB, "water_bottle")
    assert r.target is None and not r.zoomed and r.method == "none"

    p = _pipe(None, "-")  # no zoom detector: one pass
    assert p.run(RGB, "water_bottle").target is None and p.detector.calls == 1


def test_from_config_opens_the_zoom_pass_only_for_a_dynamic_detector(tmp_path: Path) -> None:
    static, dynamic = tmp_path / "static", tmp_path / "dynamic"
    for d, det in ((static, "tiny_detector.onnx"), (dynamic, "tiny_detector_dynamic.onnx")):
        d.mkdir()
        shutil.copy(FIX / det, d / MODEL_FILES["detector"])
    cfg = dict(pipeline="detector+fallback", threads=1)
    assert (
        PerceptionPipeline.from_config(PipelineConfig(models_dir=static, **cfg)).detector_zoom
        is None
    )
    p = PerceptionPipeline.from_config(PipelineConfig(models_dir=dynamic, **cfg))
    assert p.detector.input_size == (192, 320)  # the metadata imgsz
    assert p.detector_zoom is not None and p.detector_zoom.input_size == (384, 672)
    off = PerceptionPipeline.from_config(PipelineConfig(models_dir=dynamic, zoom_size=None, **cfg))
    assert off.detector_zoom is None
    out = YoloDetector(dynamic / MODEL_FILES["detector"], input_size=(384, 672), confidence=0.0,
                       threads=1)(RGB)  # fmt: skip
    assert len(out) > 0 and np.all(out.xyxy[:, 2] <= 672)


def test_crop_pipeline_prefers_the_crop_segmenter(tmp_path: Path) -> None:
    seg, crop = tmp_path / MODEL_FILES["segmenter"], tmp_path / MODEL_FILES["crop-segmenter"]
    assert model_paths("two-stage-crop", tmp_path)["segmenter"] == crop  # neither: preferred
    seg.write_bytes(b"x")
    assert model_paths("two-stage-crop", tmp_path)["segmenter"] == seg
    assert model_paths("two-stage-full", tmp_path)["segmenter"] == seg
    crop.write_bytes(b"x")
    assert model_paths("two-stage-crop", tmp_path)["segmenter"] == crop
    assert model_paths("two-stage-full", tmp_path)["segmenter"] == seg
    seg.unlink()
    assert model_paths("two-stage-full", tmp_path)["segmenter"] == crop
    with pytest.raises(Exception, match="unknown pipeline"):
        model_paths("three-stage", tmp_path)


def test_always_mode_merges_both_passes() -> None:
    p = PerceptionPipeline(
        "detector+fallback",
        masks=DepthFallback(),
        models={"detector": _StubDetector("water_bottle", (192, 320))},
        detector_zoom=_StubDetector("soup_can", (384, 672)),
        zoom_mode="always",
    )
    r = p.run(RGB, "soup_can")
    assert p.detector.calls == 1 and p.detector_zoom.calls == 1
    assert sorted(r.detections.names) == ["soup_can", "water_bottle"]
    assert r.detections.names[r.target] == "soup_can"
    # the same box from both passes is one detection after the merge
    same = p.merge_scales(*(_StubDetector("soup_can", (1, 1)).postprocess(0, 0, (0, 0)),) * 2)
    assert len(same) == 1
    with pytest.raises(Exception, match="zoom_mode"):
        PipelineConfig(zoom_mode="sometimes")


def test_detections_concat_keeps_names_and_masks() -> None:
    a = Detections(np.array([[0, 0, 5, 5]], np.float32), np.array([0.9]), np.array([0]),
                   np.ones((1, 4, 4), bool), NAMES)  # fmt: skip
    both = Detections.concat([a, a])
    assert len(both) == 2 and both.masks is not None and both.masks.shape == (2, 4, 4)
    no_masks = Detections.concat([a, Detections.empty(NAMES)])
    assert len(no_masks) == 1 and no_masks.masks is None
    with pytest.raises(Exception, match="class names"):
        Detections.concat([a, Detections.empty(("other",))])
