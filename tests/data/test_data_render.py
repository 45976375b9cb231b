"""A tiny 2-frame dataset: YOLO label format, masks vs polygons, determinism, resume,
data.yaml, contact sheet, merge."""

from __future__ import annotations

import json
import shutil

import cv2
import numpy as np
import pytest
import yaml

from lightgrasp.config.items import load_item_catalogue
from lightgrasp.data.generate import GenerateOptions, generate, merge
from lightgrasp.data.labels import iou, parse_label_file, rasterize_polygon
from lightgrasp.data.layout import TASKS, image_path, label_path
from lightgrasp.data.seeds import Shard
from lightgrasp.errors import InputError

NAMES = load_item_catalogue().names()
SEED = 3


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny")
    generate(GenerateOptions(out=out, split="train", num=2, seed=SEED), show_progress=False)
    return out


def _filled_largest(mask: np.ndarray) -> np.ndarray:
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    out = np.zeros(mask.shape, np.uint8)
    cv2.drawContours(out, [max(contours, key=cv2.contourArea)], -1, 1, cv2.FILLED)
    return out.astype(bool)


def test_files_of_every_label_set(tiny) -> None:
    for i in range(2):
        assert image_path(tiny, "train", i, "png").is_file()
        for task in TASKS:
            assert label_path(tiny, task, "train", i).is_file()
            link = tiny / task / "images" / "train" / f"train_{i:07d}.png"
            assert link.is_symlink() and link.resolve() == image_path(tiny, "train", i, "png")


def test_yolo_labels_match_the_instance_masks(tiny) -> None:
    n_labels = 0
    for i in range(2):
        stem = f"train_{i:07d}"
        inst = cv2.imread(str(tiny / "instances" / "train" / f"{stem}.png"), cv2.IMREAD_UNCHANGED)
        h, w = inst.shape
        det = parse_label_file(label_path(tiny, "det", "train", i).read_text())
        seg = parse_label_file(label_path(tiny, "seg", "train", i).read_text())
        segi = parse_label_file(label_path(tiny, "seg-items", "train", i).read_text())
        assert len(det) == len(seg) == len(segi) > 0
        for j, ((c, box), (c0, poly0), (ci, poly)) in enumerate(
            zip(det, seg, segi, strict=True), 1
        ):
            assert 0 <= c < len(NAMES) and c == ci and c0 == 0
            assert len(box) == 4 and ((box >= 0) & (box <= 1)).all()
            assert np.array_equal(poly0, poly)
            assert len(poly) % 2 == 0 and len(poly) >= 6 and ((poly >= 0) & (poly <= 1)).all()
            mask = inst == j
            ys, xs = np.nonzero(mask)
            cx, cy, bw, bh = box
            assert (cx - bw / 2) * w == pytest.approx(xs.min(), abs=0.01)
            assert (cy + bh / 2) * h == pytest.approx(ys.max() + 1, abs=0.01)
            back = rasterize_polygon(poly.reshape(-1, 2), h, w)
            assert iou(back, _filled_largest(mask)) > 0.8
            if _filled_largest(mask).sum() == mask.sum():  # one component, no hole
                assert iou(back, mask) > 0.8
            n_labels += 1
    assert n_labels >= 3


def test_same_seed_gives_the_same_image_bytes(tiny) -> None:
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.data.config import load_dataset_config
    from lightgrasp.data.layout import _encode
    from lightgrasp.data.render import FrameRenderer

    with FrameRenderer(
        load_dataset_config(),
        robot_cfg=load_robot_config(),
        world_cfg=load_world_config(),
        task_cfg=load_task_config(),
        catalogue=load_item_catalogue(),
    ) as r:
        sample = r.render("train", 1, SEED)
        first = _encode(sample.rgb, "png", 95)
        other = _encode(r.render("train", 0, SEED).rgb, "png", 95)
        again = _encode(r.render("train", 1, SEED).rgb, "png", 95)
        val = r.render("val", 1, SEED)  # same index, other split: another scene
    assert first == again  # whatever was rendered in between
    assert first == image_path(tiny, "train", 1, "png").read_bytes()  # another renderer
    assert other == image_path(tiny, "train", 0, "png").read_bytes()
    assert other != first
    assert val.meta["frame_seed"] != sample.meta["frame_seed"]
    assert _encode(val.rgb, "png", 95) != first


def test_rerun_skips_finished_frames_and_refuses_another_seed(tiny) -> None:
    stats = generate(
        GenerateOptions(out=tiny, split="train", num=2, seed=SEED), show_progress=False
    )
    assert stats["frames_rendered"] == 0 and stats["frames_skipped"] == 2
    with pytest.raises(InputError, match="seed"):
        generate(
            GenerateOptions(out=tiny, split="train", num=2, seed=SEED + 1), show_progress=False
        )


def test_data_yaml_contents(tiny) -> None:
    det = yaml.safe_load((tiny / "det" / "data.yaml").read_text())
    seg = yaml.safe_load((tiny / "seg" / "data.yaml").read_text())
    segi = yaml.safe_load((tiny / "seg-items" / "data.yaml").read_text())
    assert det["nc"] == 16 and [det["names"][k] for k in range(16)] == list(NAMES)
    assert seg["nc"] == 1 and seg["names"] == {0: "object"}
    assert segi["names"] == det["names"]
    for d in (det, seg, segi):
        assert "path" not in d  # the yaml's folder is the root: the tree can move
        assert d["train"] == "images/train" and d["val"]


def test_contact_sheet(tiny) -> None:
    from lightgrasp.data.sheet import contact_sheet

    sheet = contact_sheet(tiny, "train", NAMES, columns=2, rows=2, thumb_width=200)
    assert sheet.shape == (112, 400, 3) and sheet.dtype == np.uint8
    with pytest.raises(InputError):
        contact_sheet(tiny, "test", NAMES)


def test_merge_copies_and_detects_clashes(tiny, tmp_path) -> None:
    dest = tmp_path / "merged"
    counts = merge(dest, [tiny], NAMES)
    assert counts["train"] == 2 and counts["files_copied"] > 0
    assert merge(dest, [tiny], NAMES)["files_copied"] == 0  # identical files: skipped
    assert (dest / "det" / "images" / "train" / "train_0000000.png").is_symlink()
    other = tmp_path / "other"
    shutil.copytree(tiny, other, symlinks=True)
    label_path(other, "det", "train", 0).write_text("0 0.5 0.5 0.1 0.1\n")
    with pytest.raises(InputError, match="different content"):
        merge(dest, [other], NAMES)
    with pytest.raises(InputError, match="not a lightgrasp dataset"):
        merge(dest, [tmp_path], NAMES)


def test_shard_renders_only_its_slice(tmp_path) -> None:
    opts = GenerateOptions(out=tmp_path, split="test", num=3, seed=SEED, shard=Shard(3, 3))
    stats = generate(opts, show_progress=False)
    assert stats["frames_rendered"] == 1
    assert sorted(p.name for p in (tmp_path / "meta" / "test").iterdir()) == ["test_0000002.json"]


def test_local_workers_render_the_serial_frames(tiny, tmp_path) -> None:
    """--workers 2 goes through the bench executor; the files are the serial run's."""
    stats = generate(
        GenerateOptions(out=tmp_path, split="train", num=2, seed=SEED, workers=2),
        show_progress=False,
    )
    assert stats["frames_rendered"] == 2 and stats["executor"] == "2 local workers"
    for sub in ("images/train", "det/labels/train", "seg/labels/train", "instances/train"):
        mine = sorted(p.name for p in (tmp_path / sub).iterdir() if p.is_file())
        assert mine == sorted(p.name for p in (tiny / sub).iterdir() if p.is_file()), sub
        for name in mine:
            assert (tmp_path / sub / name).read_bytes() == (tiny / sub / name).read_bytes()


def test_random_items_give_a_new_catalogue_every_block(tmp_path) -> None:
    """--random-items: frames of one block share a procedural catalogue, the next block
    has another; every label is also in det-objects as class 0; the catalogue seeds are
    far from the benchmark's --random-items seeds."""
    from lightgrasp.config.random_items import family_of
    from lightgrasp.data.generate import CATALOGUE_SEED_OFFSET

    out = tmp_path / "objects"
    fams = ("box", "bottle", "can_jar")
    opts = GenerateOptions(
        out=out, split="train", num=3, seed=SEED, random_items=8, random_block=2, families=fams
    )
    generate(opts, show_progress=False)
    metas = [
        json.loads((out / "meta" / "train" / f"train_{i:07d}.json").read_text()) for i in range(3)
    ]
    seeds = [m["catalogue_seed"] for m in metas]
    assert seeds[0] == seeds[1] != seeds[2]
    assert min(seeds) >= CATALOGUE_SEED_OFFSET
    names = {lb["name"] for m in metas for lb in m["labels"]}
    assert names and {family_of(n) for n in names} <= set(fams)
    for i in range(3):
        det = parse_label_file(label_path(out, "det-objects", "train", i).read_text())
        seg = parse_label_file(label_path(out, "seg", "train", i).read_text())
        assert len(det) == len(seg) == len(metas[i]["labels"])
        assert {c for c, _ in det} <= {0}
    assert "nc: 1" in (out / "det-objects" / "data.yaml").read_text()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"random_items": 8, "items_config": "configs/items.yaml"}, "exclude each other"),
        ({"families": ("box",)}, "needs --random-items"),
        ({"random_items": 8, "families": ("sock",)}, "unknown item families"),
        ({"random_items": -1}, "random_items must be"),
        ({"random_items": 8, "random_block": 0}, "random_block must be"),
    ],
)
def test_bad_random_item_options(tmp_path, kwargs, match) -> None:
    with pytest.raises(InputError, match=match):
        GenerateOptions(out=tmp_path, split="train", num=1, **kwargs)
