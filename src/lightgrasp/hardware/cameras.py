"""Real and recorded cameras behind the ``Camera`` protocol.

- :class:`ZedCamera`: a ZED / ZED 2i through ``pyzed.sl``, which only the Stereolabs ZED
  SDK installs (the PyPI package named ``pyzed`` is an unrelated project). Left and right
  views; depth is the Z of the SDK's XYZ point cloud in metres with the IMAGE
  coordinate system (x right, y down, z forward = the OpenCV camera frame), i.e. planar
  depth.
- :class:`RealSenseCamera`: an Intel RealSense through ``pyrealsense2``: colour plus
  depth aligned to colour (``rs.align``), or a ``.bag`` recording played back. One
  colour view: ``"left"`` is it, ``"right"`` is never available.
- :class:`ReplayCamera`: a folder of recorded frames (see :func:`save_replay_frame`)
  for offline runs and the dry run.

Driver packages are imported when a camera is opened, never at import time. A camera
that cannot deliver raises :class:`CameraUnavailableError`, which the task turns into
the right-sensor fallback and then ``camera_fault``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from lightgrasp.geometry import CameraIntrinsics, check_transform
from lightgrasp.hardware.protocols import CameraUnavailableError, Frame, Side
from lightgrasp.hardware.replay import ReplayCamera, save_replay_frame

__all__ = [
    "RealSenseCamera",
    "ReplayCamera",
    "ZedCamera",
    "make_frame",
    "planar_depth_from_xyz",
    "save_replay_frame",
]

_SIDES = ("left", "right")


def planar_depth_from_xyz(
    P_cam: np.ndarray, depth_range: tuple[float, float] = (0.0, np.inf)
) -> np.ndarray:
    """(H, W, 3+) point cloud in the camera frame (z forward, metres) -> (H, W) float32
    planar depth with NaN where the point is missing, non-finite or out of range."""
    P = np.asarray(P_cam)
    if P.ndim != 3 or P.shape[2] < 3:
        raise CameraUnavailableError(f"point cloud must be (H, W, >=3), got {P.shape}")
    z = P[:, :, 2].astype(np.float32)
    lo, hi = depth_range
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(z) | (z <= 0) | (z < lo) | (z > hi)
    z = z.copy()
    z[bad] = np.nan
    return z


def make_frame(
    rgb: np.ndarray,
    depth: np.ndarray,
    intrinsics: CameraIntrinsics,
    cam2flange: np.ndarray,
    side: Side,
    timestamp_s: float | None = None,
) -> Frame:
    """A checked :class:`Frame`: uint8 (H, W, 3) RGB, float32 (H, W) depth, same size as
    the intrinsics; depth <= 0 or non-finite becomes NaN."""
    rgb = np.ascontiguousarray(rgb)
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
        raise CameraUnavailableError(f"rgb must be uint8 (H, W, 3), got {rgb.dtype} {rgb.shape}")
    d = np.asarray(depth, dtype=np.float32)
    if d.shape != rgb.shape[:2]:
        raise CameraUnavailableError(f"depth {d.shape} does not match rgb {rgb.shape[:2]}")
    if (intrinsics.height, intrinsics.width) != d.shape:
        raise CameraUnavailableError(
            f"image {d.shape[1]}x{d.shape[0]} does not match the intrinsics "
            f"{intrinsics.width}x{intrinsics.height}"
        )
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(d) | (d <= 0)
    if bad.any():
        d = d.copy()
        d[bad] = np.nan
    return Frame(
        rgb=rgb,
        depth=d,
        intrinsics=intrinsics,
        cam2flange=check_transform(cam2flange, name="cam2flange").copy(),
        side=side,
        timestamp_s=time.time() if timestamp_s is None else float(timestamp_s),
    )


def _check_side(side: str) -> Side:
    if side not in _SIDES:
        raise CameraUnavailableError(f"camera side must be 'left' or 'right', got {side!r}")
    return side  # type: ignore[return-value]


class ZedCamera:
    """ZED / ZED 2i through the ZED SDK's ``pyzed.sl`` (opened on first use)."""

    def __init__(
        self,
        *,
        cam2flange: dict[str, np.ndarray],
        serial: int = 0,
        resolution: str = "VGA",
        depth_mode: str = "NEURAL",
        fps: int = 30,
        depth_range: tuple[float, float] = (0.3, 20.0),
        right_side: bool = True,
    ) -> None:
        self.right_side = bool(right_side)  # enable_right_side_measure (XYZRGBA_RIGHT)
        self._cam2flange = {
            s: check_transform(cam2flange[s], name=f"{s} cam2flange") for s in _SIDES
        }
        self.serial, self.resolution, self.depth_mode = int(serial), resolution, depth_mode
        self.fps, self.depth_range = int(fps), depth_range
        self._sl: Any = None
        self._cam: Any = None
        self._error: str | None = None
        self.intrinsics: dict[str, CameraIntrinsics] = {}

    @staticmethod
    def import_sdk() -> Any:
        """``pyzed.sl`` or CameraUnavailableError that says how to get it."""
        try:
            from pyzed import sl  # type: ignore[import-not-found]
        except ImportError as exc:
            raise CameraUnavailableError(
                "zed: pyzed.sl is not importable: install the Stereolabs ZED SDK and its "
                "Python API (the PyPI package 'pyzed' is unrelated)"
            ) from exc
        if not hasattr(sl, "Camera"):
            raise CameraUnavailableError("zed: the imported pyzed has no sl.Camera (not the SDK)")
        return sl

    def open(self) -> None:
        if self._cam is not None:
            return
        if self._error is not None:
            raise CameraUnavailableError(self._error)
        try:
            self._open()
        except CameraUnavailableError as exc:
            self._error = str(exc)
            raise

    def _open(self) -> None:
        sl = self.import_sdk()
        init = sl.InitParameters()
        try:
            init.camera_resolution = getattr(sl.RESOLUTION, self.resolution)
            init.depth_mode = getattr(sl.DEPTH_MODE, self.depth_mode)
        except AttributeError as exc:
            raise CameraUnavailableError(f"zed: unknown SDK setting: {exc}") from exc
        init.coordinate_units = sl.UNIT.METER
        init.coordinate_system = sl.COORDINATE_SYSTEM.IMAGE  # x right, y down, z forward
        init.camera_fps = self.fps
        init.depth_minimum_distance = float(self.depth_range[0])
        init.depth_maximum_distance = float(self.depth_range[1])
        # the right camera's measures (XYZRGBA_RIGHT, DEPTH_RIGHT) exist only with this set
        init.enable_right_side_measure = self.right_side
        if self.serial:
            init.set_from_serial_number(self.serial)
        cam = sl.Camera()
        err = cam.open(init)
        if err != sl.ERROR_CODE.SUCCESS:
            raise CameraUnavailableError(f"zed: cannot open the camera: {err}")
        info = cam.get_camera_information()
        conf = getattr(info, "camera_configuration", info)  # SDK 4 nests it, SDK 3 does not
        calib = conf.calibration_parameters
        res = getattr(conf, "resolution", None) or info.camera_resolution
        w, h = int(res.width), int(res.height)
        for side, c in (("left", calib.left_cam), ("right", calib.right_cam)):
            self.intrinsics[side] = CameraIntrinsics(
                fx=float(c.fx), fy=float(c.fy), cx=float(c.cx), cy=float(c.cy), width=w, height=h
            )
        self._sl, self._cam = sl, cam
        self.serial = int(getattr(info, "serial_number", self.serial))

    def available(self, side: Side) -> bool:
        _check_side(side)
        if side == "right" and not self.right_side:
            return False
        try:
            self.open()
        except CameraUnavailableError:
            return False
        return True

    def _ok(self, err: Any, what: str, side: str) -> None:
        """Every grab / retrieve returns an ERROR_CODE: anything but SUCCESS is a fault."""
        if err != self._sl.ERROR_CODE.SUCCESS:
            raise CameraUnavailableError(f"zed: {what} failed ({side}): {err}")

    def capture(self, side: Side = "left") -> Frame:
        side = _check_side(side)
        if side == "right" and not self.right_side:
            raise CameraUnavailableError("zed: the right side measure is not enabled")
        self.open()
        sl, cam = self._sl, self._cam
        self._ok(cam.grab(sl.RuntimeParameters()), "grab", side)
        image, cloud = sl.Mat(), sl.Mat()
        view = sl.VIEW.LEFT if side == "left" else sl.VIEW.RIGHT
        measure = sl.MEASURE.XYZRGBA if side == "left" else sl.MEASURE.XYZRGBA_RIGHT
        self._ok(cam.retrieve_image(image, view), "retrieve_image", side)
        self._ok(cam.retrieve_measure(cloud, measure), "retrieve_measure", side)
        bgra = np.asarray(image.get_data())
        rgb = np.ascontiguousarray(bgra[:, :, 2::-1])  # BGRA -> RGB
        depth = planar_depth_from_xyz(np.asarray(cloud.get_data()), self.depth_range)
        return make_frame(rgb, depth, self.intrinsics[side], self._cam2flange[side], side)

    def close(self) -> None:
        if self._cam is not None:
            self._cam.close()
        self._cam = None

    def describe(self) -> dict[str, Any]:
        """Opened camera facts for ``hw check`` (opens it; no settings are changed)."""
        self.open()
        k = self.intrinsics["left"]
        return {"serial": self.serial, "size": f"{k.width}x{k.height}", "fx": round(k.fx, 2)}


class RealSenseCamera:
    """Intel RealSense colour + aligned depth through ``pyrealsense2`` (or a ``.bag``)."""

    def __init__(
        self,
        *,
        cam2flange: np.ndarray,
        serial: str = "",
        size: Sequence[int] = (640, 480),
        fps: int = 30,
        bag: str = "",
        timeout_s: float = 2.0,
        depth_range: tuple[float, float] = (0.1, 10.0),
    ) -> None:
        self._cam2flange = check_transform(cam2flange, name="cam2flange")
        self.serial, self.size, self.fps, self.bag = serial, tuple(size), int(fps), bag
        self.timeout_ms = int(timeout_s * 1000)
        self.depth_range = depth_range
        self._pipe: Any = None
        self._align: Any = None
        self._scale = 0.001
        self._error: str | None = None
        self.intrinsics: CameraIntrinsics | None = None
        self.device_name = ""

    def open(self) -> None:
        if self._pipe is not None:
            return
        if self._error is not None:
            raise CameraUnavailableError(self._error)
        try:
            self._open()
        except CameraUnavailableError as exc:
            self._error = str(exc)
            raise

    def _open(self) -> None:
        try:
            import pyrealsense2 as rs  # type: ignore[import-not-found]
        except ImportError as exc:
            raise CameraUnavailableError(
                f"realsense: pyrealsense2 is not importable ({exc}); install the 'robot' "
                "extra (and Debian's libusb-1.0-0)"
            ) from exc
        if not self.bag:
            # pipeline.start() waits ~15 s for a device to appear: ask the context first
            serials = [d.get_info(rs.camera_info.serial_number) for d in rs.context().devices]
            if not serials:
                raise CameraUnavailableError("realsense: No device connected")
            if self.serial and str(self.serial) not in serials:
                raise CameraUnavailableError(
                    f"realsense: no device with serial {self.serial} (found {serials})"
                )
        pipe, cfg = rs.pipeline(), rs.config()
        if self.bag:
            cfg.enable_device_from_file(self.bag, repeat_playback=False)
        else:
            if self.serial:
                cfg.enable_device(str(self.serial))
            w, h = self.size
            cfg.enable_stream(rs.stream.depth, w, h, rs.format.z16, self.fps)
            cfg.enable_stream(rs.stream.color, w, h, rs.format.rgb8, self.fps)
        try:
            profile = pipe.start(cfg)
        except RuntimeError as exc:  # 'No device connected', bad bag file, busy device
            raise CameraUnavailableError(f"realsense: {exc}") from exc
        dev = profile.get_device()
        if self.bag:
            dev.as_playback().set_real_time(False)
        self._scale = float(dev.first_depth_sensor().get_depth_scale())
        vi = profile.get_stream(rs.stream.color).as_video_stream_profile().get_intrinsics()
        self.intrinsics = CameraIntrinsics(
            fx=vi.fx, fy=vi.fy, cx=vi.ppx, cy=vi.ppy, width=vi.width, height=vi.height
        )
        self.device_name = str(dev.get_info(rs.camera_info.name))
        self._align = rs.align(rs.stream.color)
        self._pipe = pipe

    def available(self, side: Side) -> bool:
        if _check_side(side) != "left":
            return False
        try:
            self.open()
        except CameraUnavailableError:
            return False
        return True

    def capture(self, side: Side = "left") -> Frame:
        if _check_side(side) != "left":
            raise CameraUnavailableError("realsense: one colour view only ('left')")
        self.open()
        try:
            frames = self._align.process(self._pipe.wait_for_frames(self.timeout_ms))
        except RuntimeError as exc:  # timeout, unplugged, end of a bag
            raise CameraUnavailableError(f"realsense: no frame: {exc}") from exc
        color, depth = frames.get_color_frame(), frames.get_depth_frame()
        if not color or not depth:
            raise CameraUnavailableError("realsense: frame set without colour or depth")
        rgb = np.asanyarray(color.get_data())  # rgb8 (a bag keeps its recorded format)
        z = np.asanyarray(depth.get_data()).astype(np.float32) * self._scale
        lo, hi = self.depth_range
        z[(z < lo) | (z > hi)] = np.nan
        assert self.intrinsics is not None
        return make_frame(rgb, z, self.intrinsics, self._cam2flange, "left")

    def close(self) -> None:
        if self._pipe is not None:
            self._pipe.stop()
        self._pipe = None

    def describe(self) -> dict[str, Any]:
        self.open()
        k = self.intrinsics
        assert k is not None
        return {"device": self.device_name, "size": f"{k.width}x{k.height}", "bag": self.bag}
