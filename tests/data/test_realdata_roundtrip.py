"""The real-data round trip on a small recorded set, through the CLI:

record (the simulated camera, 2 captures x 2 sides) -> pre-label (shipped models) ->
export (CVAT COCO 1.0) -> a person's corrections (here: the simulator's true masks,
written as CVAT writes them: RLE masks with iscrowd 1 and polygons) -> import (a dataset
folder, source "real") -> evaluate (per source) -> fine-tune on rendered + real frames
and evaluate again. The fine-tune step needs ultralytics (the ``train`` extra) and
skips without it.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.cli.main import main
from lightgrasp.data.annotations.model import mask_box, mask_polygons
from lightgrasp.data.annotations.rle import encode_rle
from lightgrasp.data.labels import iou
from lightgrasp.hardware.replay import load_replay_records, read_labels

REPO = Path(__file__).resolve().parents[2]
MIN_PIXELS = 150


def _truth(rec_dir: Path) -> dict[str, list[tuple[str, np.ndarray]]]:
    """RGB file -> [(item, true mask)] of each recorded frame (the simulator's labels)."""
    out = {}
    for r in load_replay_records(rec_dir):
        ids = read_labels(r)
        out[r.rgb_file] = [(r.names[k], ids == k) for k in sorted(r.names)
                           if np.count_nonzero(ids == k) >= MIN_PIXELS]  # fmt: skip
    return out


def _correct(doc: dict, truth: dict) -> dict:
    """What a person's corrected CVAT COCO 1.0 export looks like: the pre-labels
    replaced by the true objects (even ones as RLE masks, odd ones as polygons)."""
    cat = {c["name"]: c["id"] for c in doc["categories"]}
    anns = []
    for im in doc["images"]:
        for k, (name, m) in enumerate(truth[im["file_name"]]):
            x1, y1, x2, y2 = mask_box(m)
            if k % 2 == 0:
                seg, crowd = encode_rle(m, compressed=False), 1
            else:
                seg, crowd = [p.reshape(-1).tolist() for p in mask_polygons(m)], 0
            bbox = [x1, y1, x2 - x1, y2 - y1]  # COCO: x, y, w, h in pixels
            anns.append({"id": len(anns) + 1, "image_id": im["id"], "category_id": cat[name],
                         "segmentation": seg, "area": int(m.sum()), "bbox": bbox,
                         "iscrowd": crowd, "attributes": {"occluded": False}})  # fmt: skip
    return dict(doc, annotations=anns)


@pytest.fixture(scope="module")
def real(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp("realdata")
    rec, ds = tmp / "rec", tmp / "real"
    argv = ["hw", "record", "--sim", "--out", str(rec), "--frames", "2", "--every", "0",
            "--side", "both", "--seed", "3"]  # fmt: skip
    assert main(argv) == 0
    assert main(["dataset", "prelabel", str(rec)]) == 0
    assert main(["dataset", "export", str(rec), "--format", "coco", "--tool", "cvat"]) == 0
    exported = rec / "export" / "cvat-coco" / "annotations" / "instances_default.json"
    corrected = tmp / "instances_corrected.json"
    corrected.write_text(json.dumps(_correct(json.loads(exported.read_text()), _truth(rec))))
    assert main(["dataset", "import", str(rec), str(corrected), "--out", str(ds)]) == 0
    return {"tmp": tmp, "rec": rec, "ds": ds}


def test_recorded_frames_carry_the_camera_pose_and_prelabels(real: dict[str, Path]) -> None:
    recs = load_replay_records(real["rec"])
    assert len(recs) == 4 and {r.side for r in recs} == {"left", "right"}
    assert all(r.cam2base is not None and r.q is not None for r in recs)
    pre = json.loads((real["rec"] / "annotations" / "prelabels.json").read_text())
    assert len(pre["images"]) == 4 and pre["annotations"], "the shipped models found nothing"
    assert all("score" in a for a in pre["annotations"])


def test_imported_frames_form_a_dataset_with_the_true_masks(real: dict[str, Path]) -> None:
    from lightgrasp.config.items import load_item_catalogue

    ds, names = real["ds"], load_item_catalogue().names()
    truth = _truth(real["rec"])
    metas = sorted(ds.glob("meta/*/*.json"))
    assert len(metas) == 4 and {p.parent.name for p in metas} == {"train", "val", "test"}
    for p in metas:
        meta = json.loads(p.read_text())
        assert meta["source"] == "real" and meta["recording"]["cam2base"] is not None
        split, stem = meta["split"], p.stem
        inst = np.asarray(
            __import__("cv2").imread(str(ds / "instances" / split / f"{stem}.png"), 0)
        )
        objects = truth[meta["recording"]["file"]]
        assert sorted(lb["name"] for lb in meta["labels"]) == sorted(n for n, _ in objects)
        det = (ds / "det" / "labels" / split / f"{stem}.txt").read_text().splitlines()
        for j, lb in enumerate(meta["labels"], 1):
            true = next(m for n, m in objects if n == lb["name"])
            assert iou(inst == j, true) >= 0.9, lb["name"]  # occlusion order may trim a mask
            assert int(det[j - 1].split()[0]) == names.index(lb["name"])  # classes by name
        assert (ds / "depth" / split / f"{stem}.npy").is_file()
    for task in ("det", "seg", "seg-items", "seg-crops"):
        assert (ds / task / "data.yaml").is_file()


def test_evaluate_reports_the_real_source(real: dict[str, Path], capsys) -> None:
    capsys.readouterr()
    assert (
        main(["evaluate", "--data", str(real["ds"]), "--split", "train", "--json", "--quiet"]) == 0
    )
    out = json.loads(capsys.readouterr().out)["two-stage-crop"]
    assert set(out["per_source"]) == {"real"} and out["per_source"]["real"]["items"] == out["items"]


@pytest.mark.skipif(
    importlib.util.find_spec("ultralytics") is None,
    reason="fine-tuning needs ultralytics (the train extra); run this file with the training venv",
)
def test_fine_tune_on_rendered_and_real_then_evaluate_per_source(
    real: dict[str, Path], capsys
) -> None:
    tmp = real["tmp"]
    rendered = tmp / "rendered"
    argv = ["dataset", "--out", str(rendered), "--split", "all", "--num", "2", "--num-val", "1",
            "--num-test", "1", "--seed", "5", "--no-sheet", "--quiet"]  # fmt: skip
    assert main(argv) == 0
    models = tmp / "models"
    shutil.copytree(REPO / "models", models, ignore=shutil.ignore_patterns("checkpoints"))
    weights = REPO / "models" / "checkpoints" / "yolo11n_grocery_det2_last.pt"
    argv = ["train", "--data", str(rendered), "--data", str(real["ds"]), "--model", "det",
            "--imgsz", "64", "--epochs", "1", "--batch", "4", "--threads", "1",
            "--weights", str(weights), "--out", str(models / "ft_det"),
            "--project", str(tmp / "runs")]  # fmt: skip
    # its own process: torch segfaults when imported after MuJoCo rendered with EGL in
    # the same process (seen with the training venv's torch)
    env = dict(os.environ, PYTHONPATH=str(REPO / "src"))
    cmd = [sys.executable, "-m", "lightgrasp.cli.main", *argv]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    card = json.loads((models / "ft_det.json").read_text())
    assert set(card["per_source"]) == {"rendered", "real"}
    assert card["per_source"]["real"]["frames"] == 1  # the real test split
    shutil.copyfile(models / "ft_det.onnx", models / "yolo11n_grocery_det.onnx")
    capsys.readouterr()
    argv = ["evaluate", "--data", str(real["ds"]), "--split", "test", "--boxes", "--json",
            "--quiet", "--models", str(models), "--precision", "fp32"]  # fmt: skip
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["per_source"]) == {"real"} and 0.0 <= out["native"]["map50"] <= 1.0
