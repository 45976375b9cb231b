"""``precision: auto``: each model's faster file, measured once per machine and files,
remembered in a cache; the pipeline and the task config take it."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from lightgrasp.errors import InputError
from lightgrasp.perception.models import autoprecision as ap
from lightgrasp.perception.models.files import MODEL_FILES, require_models
from lightgrasp.perception.pipeline import PerceptionPipeline, PipelineConfig

FIX = Path(__file__).resolve().parents[1] / "fixtures"


@pytest.fixture()
def pair(tmp_path: Path) -> tuple[Path, Path]:
    fp32, int8 = tmp_path / "m.onnx", tmp_path / "m_int8.onnx"
    shutil.copy(FIX / "tiny_detector.onnx", fp32)
    shutil.copy(FIX / "tiny_detector.onnx", int8)
    return fp32, int8


def _timed(monkeypatch: pytest.MonkeyPatch, fp32_ms: float, int8_ms: float) -> list[int]:
    calls: list[int] = []

    def fake(a: Path, b: Path, *, threads: int = 2) -> tuple[float, float]:
        calls.append(threads)
        return fp32_ms, int8_ms

    monkeypatch.setattr(ap, "time_pair", fake)
    return calls


@pytest.mark.parametrize(
    ("fp32_ms", "int8_ms", "want"),
    [(10.0, 7.0, "int8"), (10.0, 9.8, "fp32"), (10.0, 12.0, "fp32")],  # 2 % is a tie
)
def test_the_faster_file_wins_and_a_near_tie_keeps_fp32(
    pair, tmp_path, monkeypatch, fp32_ms, int8_ms, want
) -> None:
    _timed(monkeypatch, fp32_ms, int8_ms)
    cache = tmp_path / "c.json"
    assert ap.choose(*pair, cache=cache).precision == want
    assert ap.faster_file(*pair, cache=cache) == (pair[1] if want == "int8" else pair[0])


def test_measured_once_then_read_back_until_a_file_changes(pair, tmp_path, monkeypatch) -> None:
    calls = _timed(monkeypatch, 10.0, 5.0)
    cache = tmp_path / "c.json"
    first = ap.choose(*pair, threads=1, cache=cache)
    assert ap.choose(*pair, threads=1, cache=cache) == first and calls == [1]
    entry = next(iter(json.loads(cache.read_text()).values()))
    assert entry["precision"] == "int8" and entry["fp32_ms"] == 10.0 and entry["int8_ms"] == 5.0
    ap.choose(*pair, threads=2, cache=cache)  # other threads: another measurement
    assert calls == [1, 2]
    pair[1].write_bytes(pair[1].read_bytes() + b"\0")  # a re-quantized file
    ap.choose(*pair, threads=1, cache=cache)
    assert calls == [1, 2, 1] and len(json.loads(cache.read_text())) == 3


def test_a_malformed_cache_is_measured_over(pair, tmp_path, monkeypatch) -> None:
    calls = _timed(monkeypatch, 10.0, 5.0)
    cache = tmp_path / "c.json"
    for text in ("not json", "[1, 2]", json.dumps({"k": {"precision": "int8"}})):
        cache.write_text(text)
        assert ap.choose(*pair, cache=cache).precision == "int8"
    assert len(calls) == 3
    assert ap.cache_key(*pair, 2) in json.loads(cache.read_text())


def test_real_timing_of_two_files(pair, tmp_path) -> None:
    fp32_ms, int8_ms = ap.time_pair(*pair, threads=1)
    assert fp32_ms > 0 and int8_ms > 0
    c = ap.choose(*pair, threads=1, cache=tmp_path / "c.json")
    assert c.precision in ("fp32", "int8") and c.cpu == ap.cpu_name() != ""


def test_cache_file_follows_the_environment(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("LIGHTGRASP_PRECISION_CACHE", str(tmp_path / "x.json"))
    assert ap.cache_file() == tmp_path / "x.json"
    monkeypatch.delenv("LIGHTGRASP_PRECISION_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert ap.cache_file() == tmp_path / "lightgrasp" / "precision.json"


def test_auto_models_take_int8_where_faster_and_fp32_where_it_is_missing(
    tmp_path, monkeypatch
) -> None:
    _timed(monkeypatch, 10.0, 5.0)
    shutil.copy(FIX / "tiny_detector.onnx", tmp_path / MODEL_FILES["detector"])
    shutil.copy(FIX / "tiny_detector.onnx", tmp_path / "yolo11n_grocery_det_int8.onnx")
    shutil.copy(FIX / "tiny_segmenter.onnx", tmp_path / MODEL_FILES["crop-segmenter"])
    paths = require_models("two-stage-crop", tmp_path, precision="auto")
    assert paths["detector"].name == "yolo11n_grocery_det_int8.onnx"
    assert paths["segmenter"].name == MODEL_FILES["crop-segmenter"]  # no INT8 file: FP32
    pipe = PerceptionPipeline.from_config(
        PipelineConfig(models_dir=tmp_path, precision="auto", threads=1)
    )
    assert pipe.detector is not None and pipe.detector.info.path.name.endswith("_int8.onnx")
    _timed(monkeypatch, 10.0, 11.0)
    monkeypatch.setenv("LIGHTGRASP_PRECISION_CACHE", str(tmp_path / "other.json"))
    assert (
        require_models("two-stage-crop", tmp_path, precision="auto")["detector"].name
        == (MODEL_FILES["detector"])
    )


def test_unknown_precision_is_an_input_error() -> None:
    with pytest.raises(InputError, match="fp32, int8, auto"):
        PipelineConfig(precision="fp16")


def test_an_unwritable_cache_still_chooses(pair, tmp_path, monkeypatch) -> None:
    calls = _timed(monkeypatch, 10.0, 5.0)
    blocker = tmp_path / "not-a-dir"
    blocker.write_text("a file where the cache's folder should be")
    cache = blocker / "precision.json"
    assert ap.choose(*pair, cache=cache).precision == "int8"
    assert ap.choose(*pair, cache=cache).precision == "int8" and len(calls) == 2
