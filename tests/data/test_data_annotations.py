"""Annotation formats: COCO (CVAT / Label Studio flavours), YOLO layouts, Label Studio
tasks, COCO RLE; each tool's quirks and bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.data.annotations.coco import from_coco, to_coco
from lightgrasp.data.annotations.labelstudio import from_tasks, labeling_config, to_tasks
from lightgrasp.data.annotations.model import (
    AnnotatedImage,
    Annotation,
    AnnotationSet,
    mask_box,
    strip_upload_name,
)
from lightgrasp.data.annotations.rle import (
    counts_to_mask,
    decode_rle,
    decode_string,
    encode_rle,
    encode_string,
    mask_to_counts,
)
from lightgrasp.data.annotations.yolo import read_yolo, write_yolo
from lightgrasp.data.labels import iou
from lightgrasp.errors import InputError

W, H = 96, 64
CLASSES = ("soup_can", "cereal", "tape")


def _blob(cx: int, cy: int, rx: int, ry: int) -> np.ndarray:
    yy, xx = np.mgrid[:H, :W]
    return ((xx - cx) / rx) ** 2 + ((yy - cy) / ry) ** 2 <= 1.0


def _set() -> AnnotationSet:
    a = _blob(30, 30, 12, 18)
    b = np.zeros((H, W), bool)
    b[10:40, 60:90] = True
    img1 = AnnotatedImage("rec_000000_left_rgb.png", W, H, (
        Annotation("soup_can", mask_box(a), a, 0.91),
        Annotation("tape", mask_box(b), b),
        Annotation("cereal", (5.0, 45.0, 25.5, 60.0)),  # a box alone
    ))  # fmt: skip
    img2 = AnnotatedImage("rec_000001_left_rgb.png", W, H, ())
    return AnnotationSet((img1, img2), CLASSES)


def _same(a: AnnotationSet, b: AnnotationSet, *, mask_iou: float, box_px: float) -> None:
    """Same images, same objects by class name, boxes within box_px, masks above IoU."""
    assert [i.file_name for i in a.images] == [i.file_name for i in b.images]
    for ia, ib in zip(a.images, b.images, strict=True):
        assert sorted(x.name for x in ia.annotations) == sorted(x.name for x in ib.annotations)
        for x in ia.annotations:
            y = next(o for o in ib.annotations if o.name == x.name)
            assert np.allclose(x.box, y.box, atol=box_px), (x.name, x.box, y.box)
            if x.mask is not None:
                assert y.mask is not None and iou(x.mask, y.mask) >= mask_iou, x.name


# ------------------------------------------------------------------ RLE


def test_rle_counts_are_column_major_starting_with_zeros() -> None:
    m = np.array([[0, 1], [1, 1]], bool)  # column-major: 0, 1, 1, 1
    assert mask_to_counts(m) == [1, 3]
    assert mask_to_counts(~m) == [0, 1, 3]  # first pixel set: an empty run of 0s first
    assert (counts_to_mask([1, 3], 2, 2) == m).all()


def test_rle_round_trips_both_encodings() -> None:
    rng = np.random.default_rng(3)
    for _ in range(100):
        h, w = rng.integers(1, 40, 2)
        m = rng.random((h, w)) < rng.random()
        assert (decode_rle(encode_rle(m, compressed=True)) == m).all()
        assert (decode_rle(encode_rle(m, compressed=False)) == m).all()
    counts = [5, 300, 2, 70000, 1, 0, 12]
    assert decode_string(encode_string(counts)) == counts  # large and falling counts


@pytest.mark.parametrize(
    ("rle", "match"),
    [
        ({"size": [2, 2], "counts": [1, 2]}, "sum to 3"),
        ({"counts": [4]}, "needs 'size'"),
        ({"size": [2, 2], "counts": "0\x01"}, "bad character"),
    ],
)
def test_rle_bad_input(rle: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        decode_rle(rle)


# ------------------------------------------------------------------ COCO


def test_cvat_coco_ids_from_one_bbox_xywh_polygons_and_boxes() -> None:
    doc = to_coco(_set(), tool="cvat")
    assert [c["id"] for c in doc["categories"]] == [1, 2, 3]
    assert [i["id"] for i in doc["images"]] == [1, 2]
    assert doc["images"][0]["file_name"] == "rec_000000_left_rgb.png"
    box_only = next(a for a in doc["annotations"] if a["category_id"] == 2)
    assert box_only["bbox"] == [5.0, 45.0, 20.5, 15.0] and box_only["segmentation"] == []
    tape = next(a for a in doc["annotations"] if a["category_id"] == 3)
    assert tape["bbox"] == [60.0, 10.0, 30.0, 30.0] and tape["iscrowd"] == 0
    assert isinstance(tape["segmentation"][0], list) and tape["attributes"] == {"occluded": False}
    _same(_set(), from_coco(json.loads(json.dumps(doc))), mask_iou=0.97, box_px=0.01)


def test_cvat_coco_rle_masks_are_exact() -> None:
    doc = to_coco(_set(), tool="cvat", masks="rle")
    seg = doc["annotations"][0]["segmentation"]
    assert doc["annotations"][0]["iscrowd"] == 1 and isinstance(seg["counts"], list)
    assert seg["size"] == [H, W]
    _same(_set(), from_coco(doc), mask_iou=1.0, box_px=0.0)


def test_labelstudio_coco_ids_from_zero_and_upload_names() -> None:
    doc = to_coco(_set(), tool="labelstudio")
    assert [c["id"] for c in doc["categories"]] == [0, 1, 2]
    assert doc["images"][0]["file_name"] == "images/rec_000000_left_rgb.png"
    for im in doc["images"]:  # what Label Studio's export writes for uploaded files
        im["file_name"] = "images/1a2b3c4d-" + im["file_name"].split("/")[-1]
    _same(_set(), from_coco(doc), mask_iou=0.97, box_px=0.01)


def test_coco_classes_are_matched_by_name_not_by_id() -> None:
    doc = to_coco(_set(), tool="cvat")
    remap = {1: 17, 2: 5, 3: 9}
    for c in doc["categories"]:
        c["id"] = remap[c["id"]]
    for a in doc["annotations"]:
        a["category_id"] = remap[a["category_id"]]
    got = from_coco(doc)
    assert set(got.classes) == set(CLASSES)
    _same(_set(), got, mask_iou=0.97, box_px=0.01)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda d: d.pop("categories"), "'categories' must be a list"),
        (lambda d: d["annotations"][0].update(category_id=99), "unknown or missing"),
        (lambda d: d["annotations"][0].update(bbox=[1, 2]), r"bbox must be \[x, y, w, h\]"),
        (lambda d: d["annotations"][0].update(image_id=42), "unknown image ids"),
        (
            lambda d: d["annotations"][0].update(segmentation={"size": [2, 2], "counts": [4]}),
            "RLE mask is",
        ),  # fmt: skip
    ],
)
def test_coco_bad_input(edit, match: str) -> None:
    doc = to_coco(_set(), tool="cvat")
    edit(doc)
    with pytest.raises(InputError, match=match):
        from_coco(doc)


def test_upload_names_are_stripped() -> None:
    assert strip_upload_name("/data/upload/3/1a2b3c4d-rec_1_rgb.png") == "rec_1_rgb.png"
    assert strip_upload_name("/data/local-files/?d=rec/rec_1_rgb.png") == "rec_1_rgb.png"
    assert strip_upload_name("images\\rec_1_rgb.png") == "rec_1_rgb.png"


# ------------------------------------------------------------------ YOLO


def _sizes(aset: AnnotationSet) -> dict[str, tuple[str, int, int]]:
    return {Path(i.file_name).stem: (i.file_name, i.width, i.height) for i in aset.images}


def test_yolo_labelstudio_layout_round_trip(tmp_path: Path) -> None:
    write_yolo(_set(), tmp_path, tool="labelstudio")
    assert (tmp_path / "classes.txt").read_text().split() == list(CLASSES)
    assert json.loads((tmp_path / "notes.json").read_text())["categories"][2]["name"] == "tape"
    lines = (tmp_path / "labels" / "rec_000000_left_rgb.txt").read_text().splitlines()
    box = next(s for s in lines if s.startswith("1 ")).split()
    assert np.allclose(
        [float(v) for v in box[1:]], [15.25 / W, 52.5 / H, 20.5 / W, 15 / H], atol=1e-6
    )
    _same(_set(), read_yolo(tmp_path, _sizes(_set())), mask_iou=0.95, box_px=1.01)


def test_yolo_cvat_segmentation_layout(tmp_path: Path) -> None:
    import yaml

    write_yolo(_set(), tmp_path, tool="cvat")
    doc = yaml.safe_load((tmp_path / "data.yaml").read_text())
    assert doc["names"] == dict(enumerate(CLASSES)) and doc["train"] == "images/train"
    assert (tmp_path / "train.txt").read_text().splitlines()[
        0
    ] == "images/train/rec_000000_left_rgb.png"
    back = read_yolo(tmp_path, _sizes(_set()))
    cereal = next(a for a in back.images[0].annotations if a.name == "cereal")
    assert cereal.mask is not None  # the format has polygons only: the box's rectangle
    _same(_set(), back, mask_iou=0.95, box_px=1.01)


def test_yolo_cvat_yolo11_boxes(tmp_path: Path) -> None:
    (tmp_path / "obj.names").write_text("soup_can\ncereal\n")
    (tmp_path / "obj.data").write_text("classes = 2\nnames = obj.names\ntrain = train.txt\n")
    (tmp_path / "obj_train_data").mkdir()
    (tmp_path / "obj_train_data" / "f_rgb.txt").write_text("1 0.5 0.25 0.25 0.5\n")
    got = read_yolo(tmp_path, {"f_rgb": ("f_rgb.png", 200, 100)})
    (a,) = got.images[0].annotations
    assert a.name == "cereal" and a.box == pytest.approx((75, 0, 125, 50)) and a.mask is None


@pytest.mark.parametrize(
    ("line", "match"),
    [
        ("7 0.5 0.5 0.1 0.1", "class 7 is not"),
        ("0 0.5 0.5 0.1", "neither a box"),
        ("x 0.5 0.5 0.1 0.1", "not 'class values"),
    ],  # fmt: skip
)
def test_yolo_bad_lines(tmp_path: Path, line: str, match: str) -> None:
    (tmp_path / "classes.txt").write_text("a\nb\n")
    (tmp_path / "labels").mkdir()
    (tmp_path / "labels" / "f.txt").write_text(line + "\n")
    with pytest.raises(InputError, match=match):
        read_yolo(tmp_path, {"f": ("f.png", 10, 10)})
    with pytest.raises(InputError, match="not in the recording"):
        read_yolo(tmp_path, {})
    with pytest.raises(InputError, match="not a YOLO export"):
        read_yolo(tmp_path / "labels", {})


# ------------------------------------------------------------------ Label Studio


def test_labelstudio_tasks_use_percent_coordinates() -> None:
    box = Annotation("cereal", (67.2, 37.6, 134.4, 75.2), None, 0.8)
    img = AnnotatedImage("f_rgb.png", 672, 376, (box,))
    (task,) = to_tasks(AnnotationSet((img,), CLASSES), image_prefix="/data/local-files/?d=r/")
    assert task["data"]["image"] == "/data/local-files/?d=r/f_rgb.png"
    (region,) = task["predictions"][0]["result"]
    assert region["type"] == "rectanglelabels" and region["from_name"] == "box"
    assert (region["original_width"], region["original_height"]) == (672, 376)
    v = region["value"]
    assert (v["x"], v["y"], v["width"], v["height"]) == pytest.approx((10, 10, 10, 10))
    assert v["rectanglelabels"] == ["cereal"] and region["score"] == 0.8
    xml = labeling_config(CLASSES)
    assert '<RectangleLabels name="box" toName="image">' in xml and 'value="tape"' in xml


def _annotated(tasks: list[dict]) -> list[dict]:
    """The tasks as Label Studio exports them after a person accepted the predictions."""
    for t in tasks:
        t["annotations"] = [{"result": t["predictions"][0]["result"], "was_cancelled": False}]
    return tasks


def test_labelstudio_round_trip_polygons_and_boxes() -> None:
    sizes = {i.file_name: (i.width, i.height) for i in _set().images}
    got, skipped = from_tasks(_annotated(to_tasks(_set())), sizes)
    assert skipped == []
    _same(_set(), got, mask_iou=0.95, box_px=0.01)
    poly = to_tasks(_set())[0]["predictions"][0]["result"][0]
    assert poly["type"] == "polygonlabels" and all(
        0 <= p <= 100 for xy in poly["value"]["points"] for p in xy
    )


def test_labelstudio_takes_the_last_kept_annotation_and_skips_unannotated() -> None:
    sizes = {i.file_name: (i.width, i.height) for i in _set().images}
    tasks = _annotated(to_tasks(_set()))
    tasks[0]["annotations"].append({"result": [], "was_cancelled": True})
    tasks[1].pop("annotations")
    got, skipped = from_tasks(tasks, sizes)
    assert len(got.images[0].annotations) == 3 and skipped == ["rec_000001_left_rgb.png"]
    got, skipped = from_tasks(tasks, sizes, use_predictions=True)
    assert len(got.images) == 2 and skipped == []


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda r: r["value"].update(rotation=30), "rotated rectangle"),
        (lambda r: r.update(type="brushlabels"), "brush masks"),
        (lambda r: r["value"].pop("x"), "bad value"),
    ],
)
def test_labelstudio_bad_regions(edit, match: str) -> None:
    img = AnnotatedImage("f.png", 10, 10, (Annotation("tape", (1, 1, 5, 5)),))
    tasks = _annotated(to_tasks(AnnotationSet((img,), CLASSES)))
    edit(tasks[0]["annotations"][0]["result"][0])
    with pytest.raises(InputError, match=match):
        from_tasks(tasks, {"f.png": (10, 10)})
    with pytest.raises(InputError, match="list of tasks"):
        from_tasks({"tasks": []}, {})


def test_annotation_values_are_checked() -> None:
    with pytest.raises(InputError, match="box must be"):
        Annotation("a", (5, 5, 5, 9))
    with pytest.raises(InputError, match="not in the class list"):
        AnnotationSet((AnnotatedImage("f.png", 4, 4, (Annotation("zz", (0, 0, 1, 1)),)),), ("a",))
    with pytest.raises(InputError, match="mask is"):
        AnnotatedImage("f.png", 4, 4, (Annotation("a", (0, 0, 1, 1), np.ones((3, 3), bool)),))
