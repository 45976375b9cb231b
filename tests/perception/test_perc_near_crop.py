"""The near view's crop around the far estimate: projection, the crop's size and
clipping at the image border, and the pipeline's one pass (full frame on a miss)."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.errors import InputError
from lightgrasp.geometry import CameraIntrinsics, deproject_pixels, make_transform, rot_z
from lightgrasp.perception.detections import Detections
from lightgrasp.perception.near_crop import (
    MIN_ITEM_PX,
    STRIDE,
    cut_by_region,
    plan_crop,
    project_box,
)
from lightgrasp.perception.pipeline import PerceptionPipeline
from lightgrasp.perception.stages import DepthFallback

K = CameraIntrinsics(fx=300.0, fy=300.0, cx=336.0, cy=188.0, width=672, height=376)
SHAPE = (376, 672)
INPUT = (192, 320)


def test_projected_box_is_the_points_pixel_box_through_any_camera_pose() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        cam2base = make_transform(rot_z(rng.uniform(-3, 3)), rng.uniform(-1, 1, 3))
        uv = rng.uniform([100, 80], [500, 300], (50, 2))
        P_base = (cam2base[:3, :3] @ deproject_pixels(uv, rng.uniform(0.5, 2.0, 50), K).T).T
        P_base += cam2base[:3, 3]
        box = project_box(P_base, cam2base, K)
        assert box is not None
        lo, hi = np.floor(uv.min(axis=0)), np.floor(uv.max(axis=0)) + 1
        assert np.allclose(box, [lo[0], lo[1], hi[0], hi[1]])


def test_projected_box_clips_at_the_border_and_misses_behind_or_outside() -> None:
    eye = np.eye(4)
    # a row of points from inside the image to far left of it: clipped at x = 0
    uv = np.array([[-200.0, 100.0], [50.0, 120.0]])
    box = project_box(deproject_pixels(uv, np.ones(2), K), eye, K)
    assert box == (0.0, 100.0, 51.0, 121.0)
    behind = np.array([[0.0, 0.0, -1.0], [0.1, 0.0, 0.01]])
    assert project_box(behind, eye, K) is None
    outside = deproject_pixels(np.array([[900.0, 100.0], [950.0, 150.0]]), np.ones(2), K)
    assert project_box(outside, eye, K) is None
    with pytest.raises(InputError, match=r"\(N, 3\)"):
        project_box(np.zeros((3, 2)), eye, K)


def test_crop_keeps_the_full_frame_scale_and_shrinks_the_input() -> None:
    box = (300.0, 160.0, 370.0, 212.0)  # a 70 x 52 soap in the near view
    crop = plan_crop(box, SHAPE, INPUT, margin=1.5, resizable=True)
    assert crop is not None
    full_scale = min(INPUT[0] / SHAPE[0], INPUT[1] / SHAPE[1])
    assert crop.scale == pytest.approx(full_scale)
    h_in, w_in = crop.input_hw
    assert h_in % STRIDE == 0 and w_in % STRIDE == 0 and h_in * w_in < INPUT[0] * INPUT[1]
    x1, y1, x2, y2 = crop.region
    # the box and 1.5 x its larger side (105 px) around it, where the image allows
    assert x1 <= 300 - 105 and x2 >= 370 + 105 and y1 <= 160 - 105 + 1 and y2 >= 212 + 105 - 1
    # the input covers the region at that scale (no further downscaling)
    assert (x2 - x1) * crop.scale <= w_in + 1e-6 and (y2 - y1) * crop.scale <= h_in + 1e-6
    # a static model: the model's own input, the crop grows to fill it
    fixed = plan_crop(box, SHAPE, INPUT, margin=1.5, resizable=False)
    assert fixed is not None and fixed.input_hw == INPUT


def test_crop_enlarges_a_small_item_up_to_one_to_one() -> None:
    crop = plan_crop((330.0, 180.0, 340.0, 195.0), SHAPE, INPUT, resizable=True)
    assert crop is not None
    assert crop.scale == pytest.approx(min(1.0, MIN_ITEM_PX / 15.0))
    tiny = plan_crop((330.0, 180.0, 332.0, 182.0), SHAPE, INPUT, resizable=True)
    assert tiny is not None and tiny.scale == 1.0


@pytest.mark.parametrize(
    "box",
    [(0.0, 0.0, 40.0, 60.0), (640.0, 330.0, 672.0, 376.0), (-30.0, 100.0, 20.0, 150.0)],
)
def test_crop_at_the_border_is_shifted_inside_not_shrunk(box) -> None:
    inner = plan_crop((300.0, 150.0, 300.0 + box[2] - box[0], 150.0 + box[3] - box[1]),
                      SHAPE, INPUT, resizable=True)  # fmt: skip
    crop = plan_crop(box, SHAPE, INPUT, resizable=True)
    assert crop is not None and inner is not None
    x1, y1, x2, y2 = crop.region
    assert 0 <= x1 < x2 <= SHAPE[1] and 0 <= y1 < y2 <= SHAPE[0]
    assert x1 <= max(box[0], 0) and x2 >= box[2] and y1 <= box[1] and y2 >= box[3]
    ix1, iy1, ix2, iy2 = inner.region
    assert (x2 - x1, y2 - y1) == (ix2 - ix1, iy2 - iy1)  # same size, moved inwards


def test_no_crop_for_a_box_outside_the_image_and_bad_margins() -> None:
    assert plan_crop((700.0, 10.0, 720.0, 40.0), SHAPE, INPUT) is None
    assert plan_crop((-50.0, 10.0, -10.0, 40.0), SHAPE, INPUT) is None
    with pytest.raises(InputError, match="margin"):
        plan_crop((10.0, 10.0, 40.0, 40.0), SHAPE, INPUT, margin=-1.0)


def test_cut_by_region_only_at_inner_sides() -> None:
    region = (100, 0, 400, 300)  # touches the image's top border only
    assert not cut_by_region((150, 0, 200, 100), region, SHAPE)  # at the image's own top
    assert cut_by_region((100.5, 50, 200, 100), region, SHAPE)  # at the crop's left side
    assert cut_by_region((150, 50, 200, 299.5), region, SHAPE)  # at the crop's bottom
    assert not cut_by_region((150, 50, 200, 100), region, SHAPE)


# ------------------------------------------------------------------ the pipeline
NAMES = ("water_bottle", "soup_can")


class _Detector:
    """Finds ``box`` (full-image pixels) when it lies inside the region it is fed (or the
    whole frame); records the region and input size of every pass. Dynamic-shape."""

    resizable = True

    def __init__(self, box: tuple[float, float, float, float] | None) -> None:
        self.box, self.input_size, self.calls = box, (192, 320), []
        self.class_names = NAMES

    def at_input_size(self, size: tuple[int, int]) -> _Detector:
        other = _Detector(self.box)
        other.input_size, other.calls = size, self.calls
        return other

    def preprocess(self, rgb: np.ndarray, region: object = None) -> tuple[object, object]:
        self.calls.append((region, self.input_size))
        return region, None

    def infer(self, blob: object) -> object:
        return blob

    def postprocess(self, region: object, lb: object, shape: tuple[int, int]) -> Detections:
        b = self.box
        x1, y1, x2, y2 = region if region is not None else (0, 0, shape[1], shape[0])
        if b is None or not (b[0] >= x1 and b[2] <= x2 and b[1] >= y1 and b[3] <= y2):
            return Detections.empty(NAMES)
        return Detections(np.array([b], np.float32), np.array([0.9]), np.array([0]), None, NAMES)


class _Zoom(_Detector):
    def __init__(self) -> None:
        super().__init__((300.0, 150.0, 340.0, 230.0))
        self.input_size = (384, 672)


def _pipe(box: tuple[float, float, float, float] | None) -> PerceptionPipeline:
    return PerceptionPipeline(
        "detector+fallback",
        masks=DepthFallback(),
        models={"detector": _Detector(box)},
        detector_zoom=_Zoom(),
    )


RGB = np.full((376, 672, 3), 120, np.uint8)
ITEM = (300.0, 150.0, 340.0, 230.0)


def test_pipeline_detects_once_in_the_crop_and_never_zooms() -> None:
    p = _pipe(ITEM)
    r = p.run(RGB, "water_bottle", expected_box=(305.0, 155.0, 345.0, 235.0))
    assert r.target == 0 and r.passes == ("crop",) and not r.zoomed
    assert len(p.detector.calls) == 1 and not p.detector_zoom.calls
    region, size = p.detector.calls[0]
    assert region == r.detect_region and size[1] < 320  # a smaller input than the full pass


def test_pipeline_falls_back_to_the_full_frame_when_the_crop_misses() -> None:
    p = _pipe(ITEM)
    r = p.run(RGB, "water_bottle", expected_box=(40.0, 20.0, 60.0, 50.0))  # wrong place
    assert r.target == 0 and r.passes == ("crop", "full")
    assert [c[0] for c in p.detector.calls] == [r.detect_region, None]
    assert not p.detector_zoom.calls  # near views never zoom
    p = _pipe(None)  # not there at all: two passes, no zoom, not found
    r = p.run(RGB, "water_bottle", expected_box=ITEM)
    assert r.target is None and r.passes == ("crop", "full") and not p.detector_zoom.calls


def test_pipeline_without_a_usable_hint_is_todays() -> None:
    for hint in (None, (700.0, 10.0, 720.0, 40.0)):  # none, or outside the image
        p = _pipe(None)
        r = p.run(RGB, "water_bottle", expected_box=hint)
        assert r.passes == ("full", "zoom") and r.zoomed and r.detect_region is None
        assert [c[0] for c in p.detector.calls] == [None]
    p = _pipe(ITEM)
    r = p.run(RGB, "water_bottle")
    assert r.passes == ("full",) and not p.detector_zoom.calls
