"""YOLO boxes and polygons from masks, the visibility rule, the training helpers."""

import cv2
import numpy as np
import pytest

from lightgrasp.data.labels import (
    ObjectLabel,
    detection_line,
    iou,
    keep_label,
    mask_box,
    mask_polygon,
    parse_label_file,
    rasterize_polygon,
    segmentation_line,
)
from lightgrasp.data.training import TrainOptions, letterbox_shape, resolve_data_yaml
from lightgrasp.errors import InputError


def _ellipse(h: int, w: int, cx: float, cy: float, a: float, b: float, angle: float) -> np.ndarray:
    import cv2

    m = np.zeros((h, w), np.uint8)
    cv2.ellipse(m, (int(cx), int(cy)), (int(a), int(b)), angle, 0, 360, 1, -1)
    return m.astype(bool)


def test_box_of_a_rectangle_is_exact() -> None:
    m = np.zeros((100, 200), bool)
    m[10:30, 50:90] = True
    cx, cy, w, h = mask_box(m)
    assert (cx, cy, w, h) == pytest.approx((70 / 200, 20 / 100, 40 / 200, 20 / 100))


@pytest.mark.parametrize("seed", range(20))
def test_polygons_rasterise_back_to_the_mask(seed: int) -> None:
    rng = np.random.default_rng(seed)
    h, w = 376, 672
    m = _ellipse(
        h,
        w,
        rng.uniform(50, 620),
        rng.uniform(40, 330),
        rng.uniform(4, 60),
        rng.uniform(4, 60),
        rng.uniform(0, 180),
    )
    poly = mask_polygon(m, 1.0)
    assert poly is not None and poly.shape[1] == 2 and len(poly) >= 3
    assert ((poly >= 0) & (poly <= 1)).all()
    assert iou(rasterize_polygon(poly, h, w), m) > 0.8


def test_polygon_keeps_every_component() -> None:
    m = np.zeros((50, 50), bool)
    m[5:10, 5:10] = True
    m[20:45, 20:45] = True
    back = rasterize_polygon(mask_polygon(m, 1.0), 50, 50)
    assert back[7, 7] and back[30, 30]
    assert iou(back, m) > 0.95


def _ring(h: int, w: int, c: tuple[int, int], r_out: int, r_in: int) -> np.ndarray:
    m = np.zeros((h, w), np.uint8)
    cv2.circle(m, c, r_out, 1, -1)
    cv2.circle(m, c, r_in, 0, -1)
    return m.astype(bool)


def test_polygon_keeps_holes() -> None:
    """A ring's hole stays empty under cv2.fillPoly (the even-odd rule Ultralytics' loader
    uses); the largest outer contour alone would fill it (IoU ~0.86 here)."""
    m = _ring(120, 160, (80, 60), 50, 25)
    back = rasterize_polygon(mask_polygon(m, 1.0), 120, 160)
    assert not back[60, 80]
    assert iou(back, m) > 0.98


def test_polygon_holds_nested_parts_and_holes() -> None:
    m = _ring(200, 200, (100, 100), 90, 60) | _ring(200, 200, (100, 100), 40, 15)
    m[5:12, 5:30] = True  # a split-off part
    back = rasterize_polygon(mask_polygon(m, 0.0), 200, 200)
    assert back[100, 170] and not back[100, 150] and back[100, 130] and not back[100, 100]
    assert back[8, 20]
    assert iou(back, m) > 0.98


@pytest.mark.parametrize("seed", range(30))
def test_polygon_round_trip_of_seeded_masks(seed: int) -> None:
    """Random unions and differences of ellipses (parts, holes, notches): fillPoly of the
    one polygon gives the mask back."""
    rng = np.random.default_rng(seed)
    h, w = 120, 160
    m = np.zeros((h, w), bool)
    for k in range(int(rng.integers(2, 6))):
        e = _ellipse(
            h, w, rng.uniform(20, 140), rng.uniform(20, 100), rng.uniform(6, 40),
            rng.uniform(6, 40), rng.uniform(0, 180),
        )  # fmt: skip
        m = m & ~e if k and rng.random() < 0.4 else m | e
    if m.sum() < 50:
        m[40:60, 40:80] = True
    poly = mask_polygon(m, 0.0)
    assert poly is not None
    assert iou(rasterize_polygon(poly, h, w), m) >= 0.97


def test_degenerate_masks_give_no_polygon() -> None:
    m = np.zeros((20, 20), bool)
    assert mask_polygon(m) is None
    m[5, 5] = True
    assert mask_polygon(m) is None
    with pytest.raises(InputError):
        mask_box(np.zeros((4, 4), bool))
    with pytest.raises(InputError):
        mask_box(np.zeros((4, 4, 3), bool))


@pytest.mark.parametrize(
    "pixels, full, keep",
    [
        (40, 40, True),
        (39, 39, False),
        (300, 1000, True),
        (299, 1000, False),
        (500, 0, False),
        (120, 100, True),
    ],
)
def test_visibility_rule(pixels: int, full: int, keep: bool) -> None:
    assert keep_label(pixels, full, min_pixels=40, min_fraction=0.3) is keep


def test_label_lines_round_trip() -> None:
    poly = np.array([[0.1, 0.2], [0.3, 0.2], [0.3, 0.4]])
    lab = ObjectLabel(3, "egg_toy", 1, (0.2, 0.3, 0.2, 0.2), poly, 100, 1.0)
    ((c, box),) = parse_label_file(detection_line(lab) + "\n")
    assert c == 3 and box == pytest.approx([0.2, 0.3, 0.2, 0.2])
    ((c, vals),) = parse_label_file(segmentation_line(lab, class_id=0))
    assert c == 0 and vals.reshape(-1, 2) == pytest.approx(poly)
    with pytest.raises(InputError):
        ObjectLabel(0, "x", 1, (0, 0, 0, 0), np.zeros((2, 2)), 1, 1.0)
    with pytest.raises(InputError):
        parse_label_file("a b c")


def test_letterbox_shape_of_the_camera_frame() -> None:
    assert letterbox_shape(320) == (192, 320)
    assert letterbox_shape(640) == (384, 640)
    assert letterbox_shape(672) == (384, 672)


@pytest.mark.parametrize(
    "kw",
    [
        {"model": "cls"},
        {"imgsz": 300},
        {"epochs": 0},
        {"batch": 0},
        {"threads": 0},
        {"opset": 18},
        {"resume": True, "fresh": True},
        {"export_imgsz": (190, 320)},
        {"out": "models/x.pt"},
    ],
)
def test_bad_train_options(kw, tmp_path) -> None:
    from pathlib import Path

    args = {"data": tmp_path, "model": "det", "imgsz": 320, "epochs": 1, "out": Path("models/x")}
    args.update(kw)
    args["out"] = Path(args["out"])
    with pytest.raises(InputError):
        TrainOptions(**args)


def test_data_yaml_resolution(tmp_path) -> None:
    (tmp_path / "seg").mkdir()
    (tmp_path / "seg" / "data.yaml").write_text("nc: 1\n")
    assert resolve_data_yaml(tmp_path, "seg") == tmp_path / "seg" / "data.yaml"
    assert resolve_data_yaml(tmp_path / "seg" / "data.yaml", "det").name == "data.yaml"
    with pytest.raises(InputError):
        resolve_data_yaml(tmp_path, "det")
    # the paper's segmenter trains on the whole-frame label set
    assert resolve_data_yaml(tmp_path, "seg-paper") == tmp_path / "seg" / "data.yaml"


def test_architecture_of_each_model_kind() -> None:
    from lightgrasp.data.training import MODEL_YAMLS, architecture_name, label_set

    assert architecture_name("seg-paper") == "YOLOv8s"  # FastSAM-s's architecture
    assert MODEL_YAMLS["seg-paper"] == "yolov8s-seg.yaml"
    assert {architecture_name(k) for k in MODEL_YAMLS if k != "seg-paper"} == {"YOLO11n"}
    assert label_set("seg-paper") == "seg" and label_set("seg-crops") == "seg-crops"


def test_pretrained_arg_keeps_weights_of_a_new_run(tmp_path) -> None:
    """--weights must reach Ultralytics as pretrained=True: with False, 8.4 rebuilds the
    model from its YAML and trains from scratch (seen: epoch-1 losses of a fresh model)."""
    from pathlib import Path

    from lightgrasp.data.training import _pretrained_arg

    base = {"data": tmp_path, "model": "det", "imgsz": 320, "epochs": 1, "out": Path("models/x")}
    assert _pretrained_arg(TrainOptions(**base)) is False
    assert _pretrained_arg(TrainOptions(**base, weights=Path("w.pt"))) is True
    assert _pretrained_arg(TrainOptions(**base, init_weights=Path("i.pt"))) == "i.pt"


def test_run_name_separates_the_run_from_the_model_file(tmp_path) -> None:
    from pathlib import Path

    base = {"data": tmp_path, "model": "det", "imgsz": 320, "epochs": 1}
    o = TrainOptions(**base, out=Path("models/yolo11n_grocery_det"), run_name="det_stage2")
    assert o.name == "det_stage2" and o.stem.name == "yolo11n_grocery_det"
    assert o.run_dir.name == "det_stage2"
    assert TrainOptions(**base, out=Path("models/m")).name == "m"
    for bad in ("", "a/b", ".hidden"):
        with pytest.raises(InputError):
            TrainOptions(**base, out=Path("models/m"), run_name=bad)


def test_run_start_from_ultralytics_args(tmp_path) -> None:
    from lightgrasp.data.training import _run_start

    def args(text: str):
        (tmp_path / "args.yaml").write_text(text)
        return _run_start(tmp_path)

    assert args("model: w/last.pt\npretrained: true\nresume: false\n") == {
        "started_from": "w/last.pt"
    }
    assert args("model: yolo11n-seg.yaml\npretrained: i.pt\nresume: false\n") == {
        "seeded_from": "i.pt"
    }
    assert args("model: runs/x/weights/last.pt\npretrained: i.pt\nresume: runs/x/last.pt\n") == {
        "seeded_from": "i.pt"
    }
    assert args("model: yolo11n.yaml\npretrained: false\n") == {}
    (tmp_path / "args.yaml").unlink()
    assert _run_start(tmp_path) == {}


def test_ultralytics_loader_fills_the_polygon_as_labelled() -> None:
    """Ultralytics resamples a label polygon to 1000 points and fills it with cv2.fillPoly:
    the hole and the split-off part survive (runs where ultralytics imports: the train
    extra)."""
    pytest.importorskip("ultralytics")
    from ultralytics.data.utils import polygons2masks
    from ultralytics.utils.ops import resample_segments

    h, w = 160, 200
    m = _ring(h, w, (100, 80), 60, 28)
    m[5:20, 150:190] = True
    poly = mask_polygon(m, 1.0) * np.array([w, h])
    (seg,) = resample_segments([poly.astype(np.float32)], n=1000)
    back = polygons2masks((h, w), [seg.reshape(-1)], color=1, downsample_ratio=1)[0]
    assert not back[80, 100] and back[12, 170]
    assert iou(back.astype(bool), m) > 0.97
