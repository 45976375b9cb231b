"""The benchmark runner in simulation: files, physics verdicts, resume, the CLI."""

import json
import subprocess
import sys

import pytest

from lightgrasp.bench.runner import BenchOptions, run_benchmark, trial_seed
from lightgrasp.cli.main import main


def _run(
    tmp_path, configs, *, items=("soup_can", "cereal"), trials=1, resume=False, save_frames="none"
):
    rc, tc, wc, cat = configs
    opts = BenchOptions(
        levels=(1,),
        trials=trials,
        seed=3,
        perception="oracle",
        out_dir=tmp_path,
        items=items,
        resume=resume,
        show_progress=False,
        power_watts=15.0,
        save_frames=save_frames,
    )
    return run_benchmark(
        opts, robot_cfg=rc, task_cfg=tc, world_cfg=wc, catalogue=cat, argv=["bench"]
    )


def test_runner_writes_every_output_and_counts_successes(tmp_path, configs) -> None:
    data = _run(tmp_path, configs)
    for name in ("results.json", "results.md", "results.csv", "results.png"):
        assert (tmp_path / name).is_file(), name
    assert (tmp_path / "logs" / "level1_trial1.jsonl").is_file()
    items = data["levels"]["1"]["items"]
    assert set(items) == {"soup_can", "cereal"}
    for item in items.values():
        (rec,) = item["trials"]
        assert rec["success"] and rec["outcome"] == "delivered"
        assert rec["exec_time_s"] > 0 and rec["seed"] == trial_seed(3, 1, 1)
        assert (tmp_path / rec["annotated_image"]).is_file()
    s = data["levels"]["1"]["summary"]
    assert s["success_rate"] == 1.0
    meta = data["meta"]
    if meta["power_source"] == "declared":  # this machine exposes no power counter
        assert meta["power_watts"] == 15.0
    assert s["csr"] == pytest.approx(1.0 / (s["exec_time_s"]["mean"] * meta["power_watts"]))
    lines = (tmp_path / "logs" / "level1_trial1.jsonl").read_text().splitlines()
    assert any(json.loads(ln)["kind"] == "outcome" for ln in lines)


def test_save_frames_writes_a_replayable_near_view(tmp_path, configs) -> None:
    import cv2
    import numpy as np

    from lightgrasp.cli.pose import read_camera

    _run(tmp_path, configs, items=("soup_can",), save_frames="all")
    folder = tmp_path / "frames" / "level1_trial1_soup_can"
    info = json.loads((folder / "attempt.json").read_text())
    assert info["outcome"] == "delivered" and info["grasp"]["posture"] == "upright"
    rgb = cv2.imread(str(folder / "replay" / "near_rgb.png"))
    depth = np.load(folder / "replay" / "near_depth.npy")
    mask = cv2.imread(str(folder / "near_mask.png"), cv2.IMREAD_GRAYSCALE) > 0
    replay = json.loads((folder / "replay" / "near.json").read_text())  # a replay frame
    labels = cv2.imread(str(folder / "replay" / replay["labels"]), cv2.IMREAD_GRAYSCALE)
    ids = [int(k) for k, v in replay["names"].items() if v == "soup_can"]
    truth = np.isin(labels, ids)
    assert rgb.shape[:2] == depth.shape == mask.shape
    assert (mask == truth).all() and mask.sum() == info["near"]["mask_pixels"]  # oracle
    from lightgrasp.hardware.cameras import ReplayCamera

    replayed = ReplayCamera(folder / "replay").capture("left")  # the folder plays back as a camera
    assert np.allclose(replayed.depth, depth, equal_nan=True)
    args = type("A", (), {"camera": str(folder / "near_camera.json"), "intrinsics": None,
                          "camera_pose": None})()  # fmt: skip
    intr, cam2base = read_camera(args, depth.shape)
    assert intr.width == depth.shape[1] and cam2base.shape == (4, 4)
    # "failed" writes nothing for a delivered item
    _run(tmp_path / "f", configs, items=("soup_can",), save_frames="failed")
    assert not (tmp_path / "f" / "frames").exists()


def test_resume_skips_finished_trials_and_keeps_results(tmp_path, configs) -> None:
    first = _run(tmp_path, configs, items=("soup_can",))
    again = _run(tmp_path, configs, items=("soup_can",), resume=True)
    a = first["levels"]["1"]["items"]["soup_can"]["trials"][0]
    b = again["levels"]["1"]["items"]["soup_can"]["trials"][0]
    assert a == b  # not re-run: the same record, timings included


@pytest.mark.parametrize(
    "args, match",
    [
        (["--level", "4"], "--level must be"),
        (["--trials", "0"], "--trials must be"),
        (["--items", "caviar"], "unknown item"),
        (["--perception", "model"], "no perception model"),
        (["--power-watts", "-3"], "--power-watts must be"),
    ],
)
def test_bench_cli_bad_input_exits_2(args, match, tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.setenv("LIGHTGRASP_MODELS", str(tmp_path / "no-models"))
    assert main(["bench", "--out", str(tmp_path), *args]) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1


def test_bench_cli_unknown_flag_exits_2() -> None:
    r = subprocess.run(
        [sys.executable, "-m", "lightgrasp", "bench", "--nope"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 2 and "unrecognized arguments" in r.stderr


@pytest.mark.slow
def test_level1_benchmark_five_trials_is_perfect(tmp_path) -> None:
    """The issue's acceptance figure for Level 1 (oracle perception), seed 11."""
    assert (
        main(
            [
                "bench",
                "--level",
                "1",
                "--trials",
                "5",
                "--seed",
                "11",
                "--perception",
                "oracle",
                "--out",
                str(tmp_path),
                "--no-progress",
            ]
        )
        == 0
    )
    data = json.loads((tmp_path / "results.json").read_text())
    assert data["levels"]["1"]["summary"]["success_rate"] == 1.0
