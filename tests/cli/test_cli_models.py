"""``lightgrasp models flops`` on the tiny fixtures: per stage and per frame, the zoom
pass of a dynamic detector, the PROJECTED label, and bad input exiting 2 with one line."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from lightgrasp.cli.main import main
from lightgrasp.perception.models.files import MODEL_FILES
from lightgrasp.perception.models.flops import model_flops

pytest.importorskip("onnx")

FIX = Path(__file__).resolve().parents[1] / "fixtures"


@pytest.fixture(scope="module")
def models(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("models")
    shutil.copy(FIX / "tiny_detector_dynamic.onnx", d / MODEL_FILES["detector"])
    shutil.copy(FIX / "tiny_segmenter.onnx", d / MODEL_FILES["crop-segmenter"])
    return d


def test_flops_per_stage_and_per_frame(models: Path, capsys: pytest.CaptureFixture) -> None:
    argv = ["models", "flops", "--pipeline", "two-stage-crop", "--models", str(models), "--json"]
    assert main(argv) == 0
    (report,) = json.loads(capsys.readouterr().out)
    stages = {s["stage"]: s for s in report["stages"]}
    assert list(stages) == ["detector", "detector zoom", "segmenter"]
    assert stages["detector zoom"]["input_hw"] == [384, 672]
    assert not stages["detector zoom"]["every_frame"]
    det = model_flops(models / MODEL_FILES["detector"]).gflops
    seg = model_flops(models / MODEL_FILES["crop-segmenter"]).gflops
    assert report["frame"]["gflops"] == pytest.approx(det + seg)
    zoom = stages["detector zoom"]["gflops"]
    assert report["frame_with_zoom"]["gflops"] == pytest.approx(det + seg + zoom)
    ms = report["frame"]["projected_orin_nano_ms"]
    assert ms["TensorRT FP16"] == pytest.approx(4.91 * (det + seg) / 6.5)
    assert report["projection"].startswith("PROJECTED, not measured")
    assert "docs.ultralytics.com/guides/nvidia-jetson" in report["projection"]


def test_table_says_projected(models: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["models", "flops", "--models", str(models)]) == 0  # pipelines with files
    out = capsys.readouterr().out
    assert "two-stage-crop" in out and "PROJECTED" in out and "one-stage" not in out


def test_one_file_at_a_size(capsys: pytest.CaptureFixture) -> None:
    f = str(FIX / "tiny_detector_dynamic.onnx")
    assert main(["models", "flops", "--file", f, "--size", "384x672", "--json"]) == 0
    (row,) = json.loads(capsys.readouterr().out)
    assert row["input_hw"] == [384, 672] and row["gflops"] > 0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--file", str(FIX / "tiny_detector.onnx"), "--size", "64x64"], "fixed input"),
        (["--file", str(FIX / "tiny_detector.onnx"), "--size", "64"], "HxW"),
        (["--size", "64x64"], "goes with --file"),
        (["--pipeline", "one-stage"], MODEL_FILES["one-stage"]),
    ],
)
def test_bad_input_exits_2_with_one_line(
    models: Path, capsys: pytest.CaptureFixture, argv: list[str], message: str
) -> None:
    assert main(["models", "flops", "--models", str(models), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_bare_models_prints_help(capsys: pytest.CaptureFixture) -> None:
    assert main(["models"]) == 2
    assert "flops" in capsys.readouterr().out


def test_flops_of_the_paper_pipeline_at_its_fixed_640(
    models: Path, capsys: pytest.CaptureFixture
) -> None:
    """The paper's detector is counted at 384x640 (its registry size, not the file's own
    192x320) and never with a zoom pass."""
    shutil.copy(FIX / "tiny_segmenter.onnx", models / MODEL_FILES["paper-segmenter"])
    argv = ["models", "flops", "--pipeline", "paper", "--models", str(models), "--json"]
    assert main(argv) == 0
    (report,) = json.loads(capsys.readouterr().out)
    stages = {s["stage"]: s for s in report["stages"]}
    assert list(stages) == ["detector", "segmenter"]
    assert stages["detector"]["input_hw"] == [384, 640]
    det = model_flops(models / MODEL_FILES["detector"], (384, 640)).gflops
    assert stages["detector"]["gflops"] == pytest.approx(det)
    assert det > 3.5 * model_flops(models / MODEL_FILES["detector"]).gflops  # 4x the pixels
    assert report["frame_with_zoom"] is None
