"""``--target`` and ``--clear-shelf`` on the command line: bad combinations exit 2 with one
line before anything runs; ``pick --target leftmost`` runs the dry run by position."""

from __future__ import annotations

from pathlib import Path

import pytest

from lightgrasp.cli.main import main

CASES = [
    (["bench", "--clear-shelf", "--target", "soup_can"], "--target must be one of leftmost"),
    (["bench", "--clear-shelf", "--target", "middle"], "not the item name 'middle'"),
    (["bench", "--target", "leftmost"], "add --clear-shelf"),
    (["bench", "--target", "caviar"], "unknown target 'caviar'"),
    (["bench", "--target", "soup_can", "--items", "soup_can"], "either --target NAME or --items"),
    (["bench", "--target", "soup_can", "--level", "all"], "exactly one --level"),
    (["bench", "--clear-shelf", "--items", "soup_can"], "drop --items"),
    (["bench", "--clear-shelf", "--faults", "all"], "does not combine with --faults"),
    (["bench", "--pipeline", "two-stage-crop-objects"], "has one class, 'object'"),
    (["bench", "--clear-shelf", "--pipeline", "one-stage"], "not promptable"),
    (["pick", "--item", "leftmost", "--dry-run"], "a position is --target leftmost"),
    (["pick", "--target", "caviar", "--dry-run"], "unknown target 'caviar'"),
]


@pytest.mark.parametrize(("argv", "message"), CASES)
def test_bad_target_input_exits_2_with_one_line(argv, message, tmp_path: Path, capsys) -> None:
    out = ["--out", str(tmp_path / "out")] if argv[0] == "bench" else []
    assert main([*argv, *out]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err


def test_clear_shelf_with_a_missing_object_detector_names_it(tmp_path: Path, capsys) -> None:
    argv = ["bench", "--clear-shelf", "--perception", "model", "--models", str(tmp_path),
            "--precision", "fp32", "--out", str(tmp_path / "out")]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "one-class object detector yolo11n_grocery_det_objects.onnx" in err
    assert "--perception oracle" in err


def test_dry_run_pick_by_position(capsys) -> None:
    code = main(["pick", "--target", "leftmost", "--dry-run", "--perception", "mask_files"])
    out = capsys.readouterr().out
    assert code == 0, out[-2000:]
    assert "plan: target: the leftmost object on the grasp board (left = world +y" in out
    assert out.index("-- detect_far") < out.index("-- approach") < out.index("-- done")
    assert "leftmost: delivered" in out
