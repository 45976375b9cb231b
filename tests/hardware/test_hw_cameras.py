"""Cameras: the replay camera on the recorded fixture frames (and a save / load round
trip), RealSense with no device, the ZED adapter without the SDK and over a stand-in
``pyzed.sl`` module (a fake with the SDK's names, not the SDK), the XYZ -> depth rule."""

from __future__ import annotations

import json
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.config.robot import load_robot_config
from lightgrasp.geometry import CameraIntrinsics
from lightgrasp.hardware.cameras import (
    RealSenseCamera,
    ReplayCamera,
    ZedCamera,
    make_frame,
    planar_depth_from_xyz,
    save_replay_frame,
)
from lightgrasp.hardware.protocols import Camera, CameraUnavailableError
from lightgrasp.hardware.replay import read_labels
from lightgrasp.kinematics import tool2camera

REPLAY = Path(__file__).resolve().parents[1] / "fixtures" / "replay"
ROBOT = load_robot_config()


def test_replay_fixture_frames() -> None:
    cam = ReplayCamera(REPLAY)
    assert isinstance(cam, Camera)
    assert cam.available("left") and not cam.available("right")
    assert [r.item for r in cam.records] == ["soup_can"] * 2 + ["water_bottle"] * 2
    cam.select_item("soup_can")
    far, near = cam.capture("left"), cam.capture("left")
    for f in (far, near):
        assert f.rgb.shape == (376, 672, 3) and f.rgb.dtype == np.uint8
        assert f.depth.shape == (376, 672) and f.depth.dtype == np.float32
        valid = np.isfinite(f.depth)
        assert 0.3 < valid.mean() <= 1.0 and np.all(f.depth[valid] > 0)
        assert f.intrinsics.width == 672 and f.side == "left"
        np.testing.assert_allclose(f.cam2flange, tool2camera(ROBOT, "left"), atol=1e-9)
    assert far.timestamp_s < near.timestamp_s
    assert cam.capture("left").timestamp_s == near.timestamp_s  # the last one repeats
    rec = cam.record_for(near)
    labels = read_labels(rec)
    assert labels is not None and labels.shape == (376, 672)
    assert rec.item == "soup_can" and "soup_can" in rec.names.values()
    q, base = cam.initial_state()
    assert q is not None and q.shape == (6,) and base is not None
    with pytest.raises(CameraUnavailableError, match="no right frames"):
        cam.capture("right")


def test_replay_plays_the_frames_of_the_selected_item() -> None:
    cam = ReplayCamera(REPLAY)
    all_ts = [cam.capture("left").timestamp_s for _ in range(5)]
    assert all_ts[:4] == sorted(all_ts[:4]) and all_ts[4] == all_ts[3]
    cam.select_item("water_bottle")
    assert cam.record_for(cam.capture("left")).stem == "002_water_bottle_far_left"
    cam.select_item("honey")  # nothing tagged with it: every frame
    assert cam.capture("left").timestamp_s == all_ts[0]


def test_replay_loops_when_asked() -> None:
    cam = ReplayCamera(REPLAY, loop=True)
    cam.select_item("soup_can")
    ts = [cam.capture("left").timestamp_s for _ in range(3)]
    assert ts[0] == ts[2] != ts[1]


def test_save_and_replay_round_trip(tmp_path: Path) -> None:
    k = CameraIntrinsics(50.0, 50.0, 16.0, 12.0, 32, 24)
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 255, (24, 32, 3), dtype=np.uint8)
    depth = rng.uniform(0.4, 2.0, (24, 32)).astype(np.float32)
    depth[0, 0] = np.nan
    frame = make_frame(rgb, depth, k, tool2camera(ROBOT, "right"), "right", 1.5)
    labels = np.zeros((24, 32), np.int32)
    labels[5:10, 5:10] = 2
    save_replay_frame(tmp_path, "a", frame, labels=labels, names={2: "egg_toy"}, q=np.zeros(6))
    cam = ReplayCamera(tmp_path)
    back = cam.capture("right")
    np.testing.assert_array_equal(back.rgb, rgb)
    np.testing.assert_array_equal(back.depth, depth)
    np.testing.assert_allclose(back.cam2flange, frame.cam2flange, atol=1e-12)
    assert back.intrinsics == k and back.timestamp_s == 1.5
    rec = cam.record_for(back)
    assert rec.names == {2: "egg_toy"}
    np.testing.assert_array_equal(read_labels(rec), labels)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{", "unreadable JSON"),
        ('{"format": "other"}', "not a lightgrasp-replay/1 frame"),
        ('{"format": "lightgrasp-replay/1"}', "missing or bad field"),
    ],
)
def test_bad_replay_frames(tmp_path: Path, content: str, message: str) -> None:
    (tmp_path / "x.json").write_text(content)
    with pytest.raises(CameraUnavailableError, match=message):
        ReplayCamera(tmp_path)


def test_empty_or_missing_replay_folder(tmp_path: Path) -> None:
    with pytest.raises(CameraUnavailableError, match="holds no frames"):
        ReplayCamera(tmp_path)
    with pytest.raises(CameraUnavailableError, match="not found"):
        ReplayCamera(tmp_path / "nope")


def test_replay_missing_image_is_camera_unavailable(tmp_path: Path) -> None:
    meta = json.loads((REPLAY / "000_soup_can_far_left.json").read_text())
    (tmp_path / "000.json").write_text(json.dumps(meta))
    with pytest.raises(CameraUnavailableError, match="image unreadable"):
        ReplayCamera(tmp_path).capture("left")


def test_planar_depth_from_xyz() -> None:
    P = np.zeros((2, 3, 4), np.float32)
    P[..., 2] = [[0.5, 1.0, np.nan], [np.inf, -1.0, 30.0]]
    z = planar_depth_from_xyz(P, (0.3, 20.0))
    assert z[0, 0] == 0.5 and z[0, 1] == 1.0
    assert np.isnan(z[0, 2]) and np.isnan(z[1]).all()
    with pytest.raises(CameraUnavailableError):
        planar_depth_from_xyz(np.zeros((4, 4)))


def test_make_frame_checks_sizes() -> None:
    k = CameraIntrinsics(50.0, 50.0, 16.0, 12.0, 32, 24)
    with pytest.raises(CameraUnavailableError, match="does not match the intrinsics"):
        make_frame(np.zeros((10, 10, 3), np.uint8), np.ones((10, 10)), k, np.eye(4), "left")
    with pytest.raises(CameraUnavailableError, match="uint8"):
        make_frame(np.zeros((24, 32, 3)), np.ones((24, 32)), k, np.eye(4), "left")
    f = make_frame(np.zeros((24, 32, 3), np.uint8), np.zeros((24, 32)), k, np.eye(4), "left")
    assert np.isnan(f.depth).all()  # zero depth is invalid


def test_realsense_without_a_device_is_unavailable() -> None:
    try:
        import pyrealsense2  # noqa: F401
    except ImportError as exc:
        pytest.skip(f"pyrealsense2 is not importable here: {exc}")
    cam = RealSenseCamera(cam2flange=np.eye(4))
    assert not cam.available("left") and not cam.available("right")
    with pytest.raises(CameraUnavailableError, match="realsense: No device connected"):
        cam.capture("left")
    with pytest.raises(CameraUnavailableError, match="one colour view"):
        cam.capture("right")


def test_zed_without_the_sdk_says_how_to_get_it(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pyzed", None)  # import fails like a missing SDK
    cam = ZedCamera(cam2flange={s: tool2camera(ROBOT, s) for s in ("left", "right")})
    assert not cam.available("left")
    with pytest.raises(CameraUnavailableError, match="ZED SDK.*'pyzed' is unrelated"):
        cam.capture("left")


def _fake_sl(h: int = 6, w: int = 8) -> types.SimpleNamespace:
    """A stand-in for the SDK's ``pyzed.sl`` with the names the adapter uses, behaving as
    Stereolabs documents: every grab / retrieve returns an ERROR_CODE, and the right
    camera's measures need ``InitParameters.enable_right_side_measure = True``."""

    class Mat:
        def __init__(self) -> None:
            self.data: np.ndarray | None = None

        def get_data(self) -> np.ndarray:
            assert self.data is not None
            return self.data

    class Camera:
        opened_with: object = None

        def open(self, init: object) -> str:
            Camera.opened_with = init
            return "SUCCESS"

        def get_camera_information(self) -> object:
            cam = types.SimpleNamespace(fx=100.0, fy=101.0, cx=4.0, cy=3.0)
            res = types.SimpleNamespace(width=w, height=h)
            calib = types.SimpleNamespace(left_cam=cam, right_cam=cam)
            conf = types.SimpleNamespace(calibration_parameters=calib, resolution=res)
            return types.SimpleNamespace(camera_configuration=conf, serial_number=12345)

        def grab(self, runtime: object) -> str:
            return "SUCCESS"

        def retrieve_image(self, mat: Mat, view: str) -> str:
            bgra = np.zeros((h, w, 4), np.uint8)
            bgra[..., 0], bgra[..., 2] = 10, 200  # B, R
            mat.data = bgra if view == "LEFT" else bgra // 2
            return "SUCCESS"

        def retrieve_measure(self, mat: Mat, measure: str) -> str:
            right_ok = getattr(Camera.opened_with, "enable_right_side_measure", False)
            if measure == "XYZRGBA_RIGHT" and not right_ok:
                return "INVALID_FUNCTION_PARAMETERS"
            xyz = np.zeros((h, w, 4), np.float32)
            xyz[..., 2] = 1.25 if measure == "XYZRGBA" else 1.5
            xyz[0, 0, 2] = np.nan
            mat.data = xyz
            return "SUCCESS"

        def close(self) -> None:
            pass

    ns = types.SimpleNamespace
    return ns(
        Camera=Camera,
        Mat=Mat,
        InitParameters=lambda: ns(set_from_serial_number=lambda s: None),
        RuntimeParameters=lambda: None,
        RESOLUTION=ns(VGA="VGA"),
        DEPTH_MODE=ns(NEURAL="NEURAL"),
        UNIT=ns(METER="METER"),
        COORDINATE_SYSTEM=ns(IMAGE="IMAGE"),
        ERROR_CODE=ns(SUCCESS="SUCCESS"),
        VIEW=ns(LEFT="LEFT", RIGHT="RIGHT"),
        MEASURE=ns(XYZRGBA="XYZRGBA", XYZRGBA_RIGHT="XYZRGBA_RIGHT"),
    )


def test_zed_adapter_over_a_stand_in_sdk(monkeypatch: pytest.MonkeyPatch) -> None:
    sl = _fake_sl()
    monkeypatch.setitem(sys.modules, "pyzed", types.SimpleNamespace(sl=sl))
    monkeypatch.setitem(sys.modules, "pyzed.sl", sl)
    c2f = {s: tool2camera(ROBOT, s) for s in ("left", "right")}
    cam = ZedCamera(cam2flange=c2f)
    assert cam.available("left") and cam.available("right")
    init = sl.Camera.opened_with
    assert init.coordinate_system == "IMAGE" and init.coordinate_units == "METER"
    assert init.enable_right_side_measure is True
    left, right = cam.capture("left"), cam.capture("right")
    assert left.rgb.shape == (6, 8, 3) and tuple(left.rgb[1, 1]) == (200, 0, 10)  # RGB
    assert left.depth[1, 1] == 1.25 and np.isnan(left.depth[0, 0])
    assert right.depth[1, 1] == 1.5
    assert left.intrinsics.fx == 100.0 and cam.describe()["serial"] == 12345
    np.testing.assert_allclose(right.cam2flange, c2f["right"])


def test_zed_non_success_codes_are_errors(monkeypatch: pytest.MonkeyPatch) -> None:
    sl = _fake_sl()
    monkeypatch.setitem(sys.modules, "pyzed", types.SimpleNamespace(sl=sl))
    monkeypatch.setitem(sys.modules, "pyzed.sl", sl)
    c2f = {s: tool2camera(ROBOT, s) for s in ("left", "right")}
    cam = ZedCamera(cam2flange=c2f)
    cam.open()
    sl.Camera.opened_with.enable_right_side_measure = False  # as if never set
    with pytest.raises(CameraUnavailableError, match="retrieve_measure failed .right.: INVALID"):
        cam.capture("right")
    cam._cam.grab = lambda rt: "CAMERA_NOT_DETECTED"
    with pytest.raises(CameraUnavailableError, match="grab failed .left.: CAMERA_NOT_DETECTED"):
        cam.capture("left")
    no_right = ZedCamera(cam2flange=c2f, right_side=False)
    assert not no_right.available("right")


def test_realsense_missing_bag_is_unavailable(tmp_path: Path) -> None:
    try:
        import pyrealsense2  # noqa: F401
    except ImportError as exc:
        pytest.skip(f"pyrealsense2 is not importable here: {exc}")
    cam = RealSenseCamera(cam2flange=np.eye(4), bag=str(tmp_path / "none.bag"))
    with pytest.raises(CameraUnavailableError, match="realsense: "):
        cam.capture("left")
