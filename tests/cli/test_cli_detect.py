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
    _exit2(["perf", "--models", str(tmp_path), "--precision", "int8"],
           "yolo11n_grocery_det_int8.onnx", capsys)  # fmt: skip
    # by default the task config's precision (auto) needs the FP32 file at least
    _exit2(["perf", "--models", str(tmp_path)], "yolo11n_grocery_det.onnx", capsys)


def _sample_frames() -> dict[str, np.ndarray]:
    """The sample frame as perf's cache holds one frame."""
    import cv2

    from lightgrasp.geometry import pose_to_matrix

    cam = json.loads(Path(CAMERA).read_text())
    k = cam["intrinsics"]
    rgb = cv2.cvtColor(cv2.imread(IMAGE), cv2.COLOR_BGR2RGB)
    mask = cv2.imread(str(SAMPLES / "shelf_can_mask.png"), cv2.IMREAD_GRAYSCALE) > 0
    return {
        "rgb": rgb[None],
        "depth": np.load(DEPTH)[None],
        "cam2base": pose_to_matrix(cam["cam2base_pose"])[None],
        "K": np.array([[k["fx"], k["fy"], k["cx"], k["cy"], k["width"], k["height"]]]),
        "item": np.array(["soup_can"]),
        "gt": mask.astype(np.int32)[None],
        "gt_target": np.array([1]),
    }


def test_perf_near_view_detects_in_the_crop_of_the_far_estimate(
    models, tmp_path, monkeypatch, capsys
) -> None:
    """The sample frame twice, as a far view and the near view after it (the base did not
    move): the near runs are given the far estimate's box and detect in a crop with a
    dynamic-shape detector (then the whole frame: the random-weight models find nothing
    there), on the whole frame with a static one."""
    dynamic = tmp_path / "models"
    shutil.copytree(models, dynamic)
    shutil.copy(FIX / "tiny_detector_dynamic.onnx", dynamic / MODEL_FILES["detector"])
    one = _sample_frames()
    frames = {k: np.concatenate([v, v]) for k, v in one.items()}
    frames["arm2world"] = np.stack([np.eye(4), np.eye(4)])
    frames["far_index"] = np.array([-1, 0])
    monkeypatch.setattr(perf, "load_frames", lambda seed, cache=None: frames)
    args = ["perf", "--precision", "fp32", "--frames", "4", "--warmup", "0", "--json"]

    def near_passes(*extra: str) -> list[str]:
        assert main([*args, *extra]) == 0
        r = json.loads(capsys.readouterr().out)
        assert [run["view"] for run in r["runs"]] == ["far", "near", "far", "near"]
        assert r["counts"]["far_estimate_from_ground_truth"] == (0 if "--no-crop" in extra else 1)
        return [run["passes"] for run in r["runs"] if run["view"] == "near"]

    assert near_passes("--models", str(dynamic)) == ["crop+full", "crop+full"]
    assert near_passes("--models", str(models)) == ["full", "full"]  # static: whole frame
    assert near_passes("--models", str(dynamic), "--no-crop") == ["full+zoom", "full+zoom"]


def test_perf_measures_every_stage(models, monkeypatch, capsys) -> None:
    """On the sample frame (stood in for the rendered ones): every stage timed, the
    ground-truth fallback used since the random models find nothing."""
    frames = _sample_frames()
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
    assert r["models"]["detector"]["precision"] == "fp32"
    # the machine's share of the spread, and issue 17's targets (upper bounds)
    assert set(r["machine_noise"]) == {"steal_pct", "load_1min", "repeat_p90_over_median"}
    assert r["machine_noise"]["repeat_p90_over_median"] >= 1.0  # one frame, run 3 times
    assert set(r["targets"]) == {
        "total_median_ms", "total_p90_over_median", "non_network_median_ms", "peak_rss_mb"
    }  # fmt: skip
    assert r["targets"]["total_median_ms"][0] == 60.0
    # which detector passes each run paid for: these frames have no far view before them
    assert [run["view"] for run in r["runs"]] == ["far"] * 3
    assert sum(g["runs"] for g in r["passes"].values()) == 3
    assert set(r["passes"]) <= {"full", "full+zoom"} and r["views"]["far"]["runs"] == 3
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


@pytest.fixture()
def paper_models(models, tmp_path) -> Path:
    """The tiny models with a dynamic detector (the paper runs it at 384x640) and the tiny
    segmenter as the paper's whole-frame one."""
    d = tmp_path / "paper-models"
    shutil.copytree(models, d)
    shutil.copy(FIX / "tiny_detector_dynamic.onnx", d / MODEL_FILES["detector"])
    shutil.copy(FIX / "tiny_segmenter.onnx", d / MODEL_FILES["paper-segmenter"])
    return d


def test_perf_compare_times_both_on_the_same_frames(paper_models, monkeypatch, capsys) -> None:
    """--compare paper,two-stage-crop: both pipelines timed in one run, interleaved, on
    the same frames; the paper's detector ran at 384x640 on the whole frame (no crop,
    no zoom), ours at its own size; the ratio is of the medians."""
    one = _sample_frames()
    frames = {k: np.concatenate([v, v]) for k, v in one.items()}
    frames["arm2world"] = np.stack([np.eye(4), np.eye(4)])
    frames["far_index"] = np.array([-1, 0])
    monkeypatch.setattr(perf, "load_frames", lambda seed, cache=None: frames)
    argv = ["perf", "--models", str(paper_models), "--precision", "fp32", "--frames", "4",
            "--warmup", "0", "--threads", "1", "--compare", "paper,two-stage-crop"]  # fmt: skip
    assert main([*argv, "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    paper, ours = r["pipelines"]
    assert (paper["pipeline"], ours["pipeline"]) == ("paper", "two-stage-crop")
    assert paper["models"]["detector"]["input_hw"] == [384, 640]
    assert ours["models"]["detector"]["input_hw"] == [192, 320]
    assert {run["passes"] for run in paper["runs"]} == {"full"}  # never a crop or a zoom
    assert "crop+full" in {run["passes"] for run in ours["runs"]}  # ours: the near crop
    assert [run["frame"] for run in paper["runs"]] == [run["frame"] for run in ours["runs"]]
    q = r["ratios"]["paper / two-stage-crop"]
    assert q["total_median"] == pytest.approx(
        paper["total"]["median_ms"] / ours["total"]["median_ms"], abs=0.01
    )
    assert main(argv) == 0
    assert "paper / two-stage-crop: total median" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("value", "match"),
    [("paper", "two or more"), ("paper,paper", "distinct"), ("paper,nope", "unknown pipeline")],
)
def test_perf_compare_bad_names_exit_2(value, match, models, capsys) -> None:
    _exit2(["perf", "--models", str(models), "--compare", value], match, capsys)
