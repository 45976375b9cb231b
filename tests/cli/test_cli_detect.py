"""``lightgrasp detect`` and ``lightgrasp perf`` through the CLI entry point: bad inputs
exit 2 with one line, and the plumbing runs on the random-weight fixtures."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.cli import perf
from lightgrasp.cli.main import main
from lightgrasp.perception.models.files import MODEL_FILES

ROOT = Path(__file__).resolve().parents[2]
FIX = ROOT / "tests" / "fixtures"
SAMPLES = ROOT / "samples"
IMAGE = str(SAMPLES / "shelf_rgb.png")
DEPTH = str(SAMPLES / "shelf_depth.npy")
CAMERA = str(SAMPLES / "shelf_camera.json")


@pytest.fixture(scope="module")
def models(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("models")
    for role, stem in (
        ("detector", "tiny_detector"),
        ("segmenter", "tiny_segmenter"),
        ("one-stage", "tiny_segmenter_items"),
    ):
        shutil.copy(FIX / f"{stem}.onnx", d / MODEL_FILES[role])
    return d


def _exit2(argv: list[str], match: str, capsys: pytest.CaptureFixture[str]) -> None:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own errors
        code = int(exc.code or 0)
    assert code == 2
    err = capsys.readouterr().err
    assert match in err, err
    assert err.strip().count("\n") == 0 or "usage" in err


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["nope.png", "--item", "cereal"], "image file not found: nope.png"),
        ([IMAGE, "--item", "cereal", "--depth", "nope.npy"], "depth file not found"),
        ([IMAGE, "--item", "cereal", "--camera", CAMERA], "need --depth"),
        ([IMAGE, "--item", "cereal", "--pipeline", "three-stage"], "invalid choice"),
        ([IMAGE, "--item", "cereal", "--threads", "0"], "--threads must be"),
        ([IMAGE, "--item", "cereal", "--confidence", "1.5"], "--confidence must be"),
        ([IMAGE], "--item"),
    ],
)
def test_detect_bad_input_exits_2(extra, match, models, capsys) -> None:
    _exit2(["detect", *extra, "--models", str(models)], match, capsys)


def test_detect_missing_models_exit_2_naming_the_path(tmp_path, capsys) -> None:
    _exit2(
        ["detect", IMAGE, "--item", "cereal", "--models", str(tmp_path)],
        f"{tmp_path / 'yolo11n_grocery_det.onnx'}",
        capsys,
    )
    _exit2(
        ["detect", IMAGE, "--item", "cereal", "--models", str(tmp_path), "--pipeline", "one-stage"],
        "yolo11n_grocery_seg_items.onnx",
        capsys,
    )


def test_detect_unknown_item_and_wrong_model(models, tmp_path, capsys) -> None:
    _exit2(
        ["detect", IMAGE, "--item", "caviar", "--models", str(models)],
        "not one of the model's classes",
        capsys,
    )
    bad = tmp_path / "bad"
    bad.mkdir()
    shutil.copy(FIX / "wrong_layout.onnx", bad / "yolo11n_grocery_det.onnx")
    shutil.copy(FIX / "tiny_segmenter.onnx", bad / "yolo11n_grocery_seg.onnx")
    _exit2(
        ["detect", IMAGE, "--item", "cereal", "--models", str(bad)],
        "expected a YOLO detection output",
        capsys,
    )


def test_detect_not_found_writes_stages_and_json(models, tmp_path, capsys) -> None:
    code = main(
        [
            "detect",
            IMAGE,
            "--item",
            "cereal",
            "--models",
            str(models),
            "--json",
            "--stages",
            str(tmp_path / "st"),
            "--annotate",
            str(tmp_path / "a.png"),
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == (0 if out["target"] is not None and out.get("grasp") else 1)
    assert out["item"] == "cereal" and out["pipeline"] == "two-stage-crop"
    assert {"preprocess", "detector", "total"} <= set(out["timings_ms"])
    assert (tmp_path / "st" / "fig2_detections.png").is_file() and (tmp_path / "a.png").is_file()


def test_detect_full_path_with_forced_detection(models, tmp_path, capsys) -> None:
    """Threshold 0 and the depth fallback: a mask, pose and grasp attempt on the sample
    frame (the random detector's box means nothing), with all five stage images."""
    argv = [
        "detect",
        IMAGE,
        "--depth",
        DEPTH,
        "--camera",
        CAMERA,
        "--item",
        "water_bottle",
        "--models",
        str(models),
        "--pipeline",
        "detector+fallback",
        "--confidence",
        "0",
        "--json",
        "--stages",
        str(tmp_path),
    ]
    code = main(argv)
    out = json.loads(capsys.readouterr().out)
    assert out["target"] is not None and out["mask_method"] in ("depth", "grabcut")
    assert code in (0, 1) and "pose" in out
    assert ("grasp" in out) == (code == 0) and ("no_grasp" in out) == (code == 1)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [
        "fig2_detections.png",
        "fig3_mask.png",
        "fig4_contour.png",
        "fig5_pca.png",
        "fig6_grasp.png",
    ]


# ------------------------------------------------------------------------------ perf
@pytest.mark.parametrize(
    ("extra", "match"),
    [(["--frames", "0"], "--frames"), (["--pipeline", "x"], "invalid choice")],
)
def test_perf_bad_input_exits_2(extra, match, models, capsys) -> None:
    _exit2(["perf", "--models", str(models), *extra], match, capsys)


def test_perf_missing_models_exit_2(tmp_path, capsys) -> None:
    _exit2(
        ["perf", "--models", str(tmp_path), "--precision", "fp32"],
        "yolo11n_grocery_det.onnx",
        capsys,
    )
    # by default perf times the task config's precision (INT8): its file is named
    _exit2(["perf", "--models", str(tmp_path)], "yolo11n_grocery_det_int8.onnx", capsys)


def test_perf_measures_every_stage(models, monkeypatch, capsys) -> None:
    """On the sample frame (stood in for the rendered ones): every stage timed, the
    ground-truth fallback used since the random models find nothing."""
    import cv2

    from lightgrasp.geometry import pose_to_matrix

    cam = json.loads(Path(CAMERA).read_text())
    k = cam["intrinsics"]
    rgb = cv2.cvtColor(cv2.imread(IMAGE), cv2.COLOR_BGR2RGB)
    mask = cv2.imread(str(SAMPLES / "shelf_can_mask.png"), cv2.IMREAD_GRAYSCALE) > 0
    frames = {
        "rgb": rgb[None],
        "depth": np.load(DEPTH)[None],
        "cam2base": pose_to_matrix(cam["cam2base_pose"])[None],
        "K": np.array([[k["fx"], k["fy"], k["cx"], k["cy"], k["width"], k["height"]]]),
        "item": np.array(["soup_can"]),
        "gt": mask.astype(np.int32)[None],
        "gt_target": np.array([1]),
    }
    monkeypatch.setattr(perf, "load_frames", lambda seed, cache=None: frames)
    assert (
        main(
            [
                "perf",
                "--models",
                str(models),
                "--precision",
                "fp32",
                "--frames",
                "3",
                "--warmup",
                "0",
                "--threads",
                "1",
                "--json",
            ]
        )
        == 0
    )
    r = json.loads(capsys.readouterr().out)
    assert r["frames"] == 3 and r["distinct_frames"] == 1 and r["threads"] == 1
    for stage in (
        "preprocess",
        "detector",
        "segmenter",
        "postprocess",
        "contours + PCA",
        "depth + transforms",
        "grasp planning",
    ):
        assert r["stages"][stage]["median_ms"] > 0, stage
    assert r["total"]["median_ms"] >= r["non_network"]["median_ms"] > 0
    assert r["peak_rss_mb"] > 0 and r["machine"]["cpu_model"]
    assert r["models"]["detector"]["input_hw"] == [192, 320]
    assert (
        main(
            [
                "perf",
                "--models",
                str(models),
                "--precision",
                "fp32",
                "--frames",
                "1",
                "--warmup",
                "0",
            ]
        )
        == 0
    )
    assert "outside the networks" in capsys.readouterr().out
