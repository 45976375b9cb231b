"""Static INT8 quantization (onnxruntime) of the tiny YOLO fixtures, calibrated on a
synthetic split: calibration inputs as the adapters make them, the decode kept FP32,
metadata kept, the INT8 file loading in the pipeline through ``precision="int8"``."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from tests.data.test_data_crops import _write_dataset

from lightgrasp.data.quantize import calibration_blobs, decode_nodes, excluded_nodes
from lightgrasp.errors import InputError, ModelNotInstalledError
from lightgrasp.perception.models.files import MODEL_FILES, require_models
from lightgrasp.pipelines import model_file_name

onnx = pytest.importorskip("onnx")
pytest.importorskip("onnxruntime.quantization")

FIX = Path(__file__).resolve().parents[1] / "fixtures"


def test_int8_file_names_and_missing_file_names_the_command(tmp_path: Path) -> None:
    assert model_file_name("yolo11n_grocery_det.onnx", "int8") == "yolo11n_grocery_det_int8.onnx"
    shutil.copy(FIX / "tiny_detector.onnx", tmp_path / MODEL_FILES["detector"])
    with pytest.raises(ModelNotInstalledError, match="lightgrasp quantize .*--model detector"):
        require_models("detector+fallback", tmp_path, precision="int8")
    shutil.copy(FIX / "tiny_detector.onnx", tmp_path / "yolo11n_grocery_det_int8.onnx")
    with pytest.raises(ModelNotInstalledError, match="--model crop-segmenter"):
        require_models("two-stage-crop", tmp_path, precision="int8")


def test_decode_nodes_are_the_head_after_its_convolutions() -> None:
    m = onnx.load(str(FIX / "tiny_segmenter.onnx"))
    nodes = decode_nodes(m)
    producer = {o: n.name for n in m.graph.node for o in n.output}
    assert producer["output0"] in nodes  # the Concat of boxes, scores, coefficients
    by_name = {n.name: n for n in m.graph.node}
    assert all(n.startswith("/model.23/") for n in nodes)
    assert not any(by_name[n].op_type == "Conv" and "/dfl/" not in n for n in nodes)
    assert not any("/proto" in n or "/cv2." in n for n in nodes)
    ends = excluded_nodes(m, "decode+ends")
    assert set(nodes) < set(ends) and ends[len(nodes)] == "/model.0/conv/Conv"
    assert excluded_nodes(m, "none") == []
    with pytest.raises(InputError, match="exclude must be one of"):
        excluded_nodes(m, "head")


def test_calibration_inputs_are_letterboxed_frames_or_crops(tmp_path: Path) -> None:
    _write_dataset(tmp_path, n=2)
    frames = list(calibration_blobs("frames", tmp_path, "val", [(192, 320), (384, 672)], frames=2))
    assert [b.shape for b in frames] == [(1, 3, 192, 320), (1, 3, 384, 672)] * 2
    assert frames[0].dtype == np.float32 and 0.0 <= frames[0].min() <= frames[0].max() <= 1.0
    assert frames[0][0, :, 0, 0] == pytest.approx([114 / 255] * 3)  # the letterbox padding
    crops = list(calibration_blobs("crops", tmp_path, "val", [(224, 224)], frames=1))
    assert len(crops) == 3 and all(b.shape == (1, 3, 224, 224) for b in crops)  # 3 items
    assert len(list(calibration_blobs("crops", tmp_path, "train", [(224, 224)], frames=2,
                                      max_inputs=4))) == 4  # fmt: skip
    with pytest.raises(InputError, match="calibrate on one of"):
        next(calibration_blobs("frames", tmp_path, "test", [(192, 320)], frames=1))


def test_quantized_detector_is_int8_and_runs_in_the_pipeline(tmp_path: Path) -> None:
    from lightgrasp.data.quantize import quantize_model
    from lightgrasp.perception.models import YoloDetector

    data, models = tmp_path / "data", tmp_path / "models"
    _write_dataset(data, n=3)
    models.mkdir()
    shutil.copy(FIX / "tiny_detector.onnx", models / MODEL_FILES["detector"])
    r = quantize_model("detector", data=data, split="train", models_dir=models, frames=3)
    assert r.output == models / "yolo11n_grocery_det_int8.onnx" and r.calibration_inputs == 3
    q = onnx.load(str(r.output))
    ops = {n.op_type for n in q.graph.node}
    assert {"QuantizeLinear", "DequantizeLinear"} <= ops
    meta = {p.key: p.value for p in q.metadata_props}
    assert meta["precision"] == "int8" and "names" in meta and "imgsz" in meta
    fp32 = YoloDetector(models / MODEL_FILES["detector"], confidence=0.0)
    int8 = YoloDetector(r.output, confidence=0.0)
    assert int8.class_names == fp32.class_names
    blob, _ = fp32.preprocess(np.full((376, 672, 3), 90, np.uint8))
    a, b = fp32.infer(blob)[0], int8.infer(blob)[0]
    assert a.shape == b.shape
    assert np.abs(a[:, :4] - b[:, :4]).max() < 0.05 * np.abs(a[:, :4]).max()  # boxes in FP32
    int8_weights = [t for t in q.graph.initializer if t.data_type == onnx.TensorProto.INT8]
    assert len(int8_weights) >= 10 and r.output.stat().st_size < r.source.stat().st_size
    paths = require_models("detector+fallback", models, precision="int8")
    assert paths["detector"] == r.output
    with pytest.raises(InputError, match="unknown calibration method"):
        quantize_model("detector", data=data, models_dir=models, method="kl")


def test_cli_quantize_then_evaluate_int8(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from lightgrasp.cli.main import main

    data, models = tmp_path / "data", tmp_path / "models"
    _write_dataset(data, n=2)
    models.mkdir()
    shutil.copy(FIX / "tiny_detector.onnx", models / MODEL_FILES["detector"])
    args = ["--data", str(data), "--models", str(models), "--quiet", "--boxes"]
    assert main(["evaluate", *args, "--precision", "int8"]) == 2
    assert "lightgrasp quantize --data DATASET --model detector" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:  # never calibrate on the test split
        main(["quantize", "--data", str(data), "--split", "test", "--model", "detector"])
    assert exc.value.code == 2 and "invalid choice" in capsys.readouterr().err
    argv = ["quantize", "--data", str(data), "--models", str(models), "--model", "detector"]
    assert main([*argv, "--frames", "2"]) == 0
    assert "yolo11n_grocery_det_int8.onnx" in capsys.readouterr().out
    assert main(["evaluate", *args, "--precision", "int8", "--json"]) == 0
    out = capsys.readouterr().out
    assert '"model": "yolo11n_grocery_det_int8.onnx"' in out and '"precision": "int8"' in out


def test_bench_precision_overrides_the_task_config(tmp_path: Path, capsys) -> None:
    from lightgrasp.cli.main import main

    argv = ["bench", "--perception", "model", "--models", str(tmp_path), "--level", "1"]
    assert main([*argv, "--precision", "fp32"]) == 2
    assert "yolo11n_grocery_det.onnx;" in capsys.readouterr().err
    assert main([*argv, "--precision", "int8"]) == 2
    assert "no int8 model" in capsys.readouterr().err
