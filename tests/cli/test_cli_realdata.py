"""``hw record``, ``dataset prelabel / export / import``, ``train --data A --data B``:
one line and exit 2 on bad input; record + export + import on the replay fixture."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from lightgrasp.cli.main import main

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "replay"


@pytest.fixture
def rec(tmp_path: Path) -> Path:
    """A recording of 2 frames re-recorded from the replay fixture."""
    out = tmp_path / "rec"
    argv = ["hw", "record", "--replay", str(FIXTURE), "--out", str(out), "--frames", "2",
            "--every", "0"]  # fmt: skip
    assert main(argv) == 0
    return out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["hw", "record", "--replay", str(FIXTURE), "--out", "{tmp}/r", "--frames", "0"],
            "--frames",
        ),
        (["hw", "record", "--replay", str(FIXTURE), "--out", "{tmp}/r", "--side", "up"], "--side"),
        (["hw", "record", "--replay", str(FIXTURE), "--out", "{file}"], "not a folder"),
        (["hw", "record", "--replay", "{tmp}/nope", "--out", "{tmp}/r"], "not found"),
        (["dataset", "prelabel", "{tmp}/nope"], "not a recording folder"),
        (["dataset", "prelabel", "{tmp}", "--confidence", "2"], "--confidence"),
        (["dataset", "export", "{tmp}/nope", "--format", "coco"], "not a recording folder"),
        (["dataset", "export", "{empty}", "--format", "coco"], "holds no frames"),
        (["dataset", "import", "{rec}", "{tmp}/nope.json"], "does not exist"),
        (["dataset", "import", "{rec}", "{file}"], "not readable JSON"),
        (["dataset", "import", "{rec}", "{json}"], "neither COCO"),
        (
            [
                "train",
                "--data",
                "{tmp}",
                "--data",
                "{tmp}/nope",
                "--model",
                "det",
                "--out",
                "{tmp}/m",
            ],
            "does not exist",
        ),  # fmt: skip
    ],
)
def test_bad_input_exits_2(argv, message, rec: Path, tmp_path: Path, capsys) -> None:
    f = tmp_path / "a_file"
    f.write_text("x")
    j = tmp_path / "other.json"
    j.write_text(json.dumps({"hello": 1}))
    (tmp_path / "empty").mkdir()
    subs = {"{tmp}": str(tmp_path), "{file}": str(f), "{rec}": str(rec), "{json}": str(j),
            "{empty}": str(tmp_path / "empty")}  # fmt: skip
    for k, v in subs.items():
        argv = [a.replace(k, v) for a in argv]
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err


def test_argparse_choices_exit_2(rec: Path) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["dataset", "export", str(rec), "--format", "voc"])
    assert exc.value.code == 2


def _export_with_box(rec: Path, name: str) -> Path:
    """A CVAT COCO export of the recording with one hand-drawn box of class ``name``."""
    assert main(["dataset", "export", str(rec), "--format", "coco", "--tool", "cvat"]) == 0
    path = rec / "export" / "cvat-coco" / "annotations" / "instances_default.json"
    doc = json.loads(path.read_text())
    doc["categories"].append({"id": 99, "name": "mystery_jar", "supercategory": ""})
    cat = next(c["id"] for c in doc["categories"] if c["name"] == name)
    doc["annotations"] = [{"id": 1, "image_id": 1, "category_id": cat, "bbox": [100, 80, 40, 60],
                           "segmentation": [], "area": 2400, "iscrowd": 0}]  # fmt: skip
    path.write_text(json.dumps(doc))
    return path


def test_export_without_prelabels_then_import_a_box(rec: Path, tmp_path: Path, capsys) -> None:
    path = _export_with_box(rec, "soup_can")
    assert "no annotations/prelabels.json" in capsys.readouterr().out
    assert sorted(p.name for p in (rec / "export" / "cvat-coco" / "images").iterdir()) == [
        "rec_000000_left_rgb.png", "rec_000001_left_rgb.png"]  # fmt: skip
    ds = tmp_path / "ds"
    assert (
        main(["dataset", "import", str(rec), str(path), "--out", str(ds), "--split", "train"]) == 0
    )
    metas = sorted((ds / "meta" / "train").glob("*.json"))
    assert [p.stem for p in metas] == ["train_5000000", "train_5000001"]
    meta = json.loads(metas[0].read_text())
    assert meta["labels"] == [{"name": "soup_can", "class": meta["labels"][0]["class"],
                               "pixels": 0, "mask": False, "visible_fraction": 0.0}]  # fmt: skip
    line = (ds / "det" / "labels" / "train" / "train_5000000.txt").read_text().split()
    assert [float(v) for v in line[1:]] == pytest.approx(
        [120 / 672, 110 / 376, 40 / 672, 60 / 376], abs=1e-6
    )
    assert (ds / "seg" / "labels" / "train" / "train_5000000.txt").read_text() == ""
    # importing again rewrites the same frames
    assert main(["dataset", "import", str(rec), str(path), "--out", str(ds)]) == 0
    assert len(list((ds / "meta").rglob("*.json"))) == 2


def test_unknown_classes_are_refused_or_skipped(rec: Path, tmp_path: Path, capsys) -> None:
    path = _export_with_box(rec, "mystery_jar")
    capsys.readouterr()
    assert main(["dataset", "import", str(rec), str(path), "--out", str(tmp_path / "ds")]) == 2
    assert "mystery_jar" in capsys.readouterr().err
    argv = [
        "dataset",
        "import",
        str(rec),
        str(path),
        "--out",
        str(tmp_path / "ds"),
        "--skip-unknown",
    ]
    assert main(argv) == 0


def test_train_with_two_datasets_needs_the_same_classes(tmp_path: Path, capsys) -> None:
    for name, names in (("a", "  0: x\n  1: y\n"), ("b", "  0: y\n  1: x\n")):
        (tmp_path / name / "det" / "images" / "train").mkdir(parents=True)
        (tmp_path / name / "det" / "data.yaml").write_text(f"train: images/train\nnames:\n{names}")
    argv = ["train", "--data", str(tmp_path / "a"), "--data", str(tmp_path / "b"), "--model", "det",
            "--out", str(tmp_path / "m"), "--project", str(tmp_path / "runs")]  # fmt: skip
    assert main(argv) == 2
    assert "classes differ" in capsys.readouterr().err
    shutil.copy(tmp_path / "a" / "det" / "data.yaml", tmp_path / "b" / "det" / "data.yaml")
    assert main(argv) == 2  # same classes, but no val split anywhere
    assert "has a val split" in capsys.readouterr().err
