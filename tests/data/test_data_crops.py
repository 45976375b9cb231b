"""The seg-crops label set: crops as the runtime cuts them, polygons of what is inside."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from lightgrasp.data.crops import CropOptions, frame_crops, make_crops
from lightgrasp.data.labels import parse_label_file, rasterize_polygon
from lightgrasp.errors import InputError
from lightgrasp.perception.models.prompt import crop_region


def _scene() -> np.ndarray:
    inst = np.zeros((376, 672), np.uint8)
    inst[150:250, 100:140] = 1  # a bottle
    inst[200:250, 160:220] = 2  # a box beside it
    inst[300:340, 600:640] = 3  # far away to the right
    inst[100:120, 400:420] = 255  # a distractor: never labelled
    return inst


def _write_dataset(root: Path, n: int = 2) -> None:
    inst = _scene()
    rgb = np.zeros((376, 672, 3), np.uint8)
    rgb[inst > 0] = (40, 200, 40)
    for split in ("train", "val", "test"):
        for d in ("images", "instances", "meta"):
            (root / d / split).mkdir(parents=True, exist_ok=True)
        for i in range(n):
            stem = f"{split}_{i:07d}"
            cv2.imwrite(str(root / "images" / split / f"{stem}.png"), rgb)
            cv2.imwrite(str(root / "instances" / split / f"{stem}.png"), inst)
            labels = [{"name": f"item{k}", "class": k} for k in range(3)]
            (root / "meta" / split / f"{stem}.json").write_text(json.dumps({"labels": labels}))


def test_frame_crops_follow_the_runtime_region_and_label_what_is_inside() -> None:
    inst = _scene()
    opts = CropOptions(data=Path("."), per_frame=3, box_jitter=0.0)
    crops = frame_crops(inst, 3, opts, np.random.default_rng(0))
    assert sorted(c["prompt"] for c in crops) == [1, 2, 3]
    for c in crops:
        x1, y1, x2, y2 = c["region"]
        ys, xs = np.nonzero(inst == c["prompt"])
        box = (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1)
        assert (x1, y1, x2, y2) == crop_region(box, inst.shape, margin=0.25, min_size=(256, 256))
        assert x1 <= box[0] and y1 <= box[1] and x2 >= box[2] and y2 >= box[3]
        sub = inst[y1:y2, x1:x2]
        present = {k for k in (1, 2, 3) if np.count_nonzero(sub == k) >= 40}
        assert len(c["lines"]) == len(present)  # the distractor (255) is never labelled
        masks = [
            rasterize_polygon(v.reshape(-1, 2), y2 - y1, x2 - x1)
            for cls, v in parse_label_file("\n".join(c["lines"]))
        ]
        assert all(cls == 0 for cls, _ in parse_label_file("\n".join(c["lines"])))
        target = sub == c["prompt"]
        best = max(np.count_nonzero(m & target) / np.count_nonzero(m | target) for m in masks)
        assert best > 0.9


def test_make_crops_writes_the_label_set_deterministically(tmp_path: Path) -> None:
    _write_dataset(tmp_path)
    out = make_crops(CropOptions(data=tmp_path, per_frame=2), show_progress=False)
    assert out["counts"]["train"]["crops"] == 4 and out["counts"]["train"]["written"] == 4
    root = tmp_path / "seg-crops"
    assert "nc: 1" in (root / "data.yaml").read_text()
    imgs = sorted((root / "images" / "val").glob("*.png"))
    assert [p.name for p in imgs][:2] == ["val_0000000_0.png", "val_0000000_1.png"]
    first = {p.name: p.read_bytes() for p in imgs}
    again = make_crops(CropOptions(data=tmp_path, per_frame=2), show_progress=False)
    assert again["counts"]["val"]["kept"] == 4 and again["counts"]["val"]["written"] == 0
    for p in imgs:
        p.unlink()
    make_crops(CropOptions(data=tmp_path, per_frame=2), show_progress=False)
    assert {
        p.name: p.read_bytes() for p in sorted((root / "images" / "val").glob("*.png"))
    } == first
    index = json.loads((root / "crops.json").read_text())
    assert set(index["crops"]) == {"train", "val", "test"}


def test_crop_options_and_missing_dataset_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="per_frame"):
        CropOptions(data=tmp_path, per_frame=0)
    with pytest.raises(InputError, match="split"):
        CropOptions(data=tmp_path, splits=("dev",))
    with pytest.raises(InputError, match="render the dataset first"):
        make_crops(CropOptions(data=tmp_path), show_progress=False)


def test_cli_crops_exit_2_on_bad_input(tmp_path: Path) -> None:
    from lightgrasp.cli.main import main

    assert main(["dataset", "crops", str(tmp_path)]) == 2
    _write_dataset(tmp_path, n=1)
    assert main(["dataset", "crops", str(tmp_path), "--size", "big"]) == 2
    assert main(["dataset", "crops", str(tmp_path), "--quiet"]) == 0
    assert (tmp_path / "seg-crops" / "labels" / "test" / "test_0000000_0.txt").is_file()
