"""Letterbox an image (or a crop of it) into a model's input, and map coordinates back.

The Ultralytics way: resize to ``round(w * r) x round(h * r)`` with ``r = min(H_in / h,
W_in / w)``, keeping the aspect ratio, and pad symmetrically with grey 114
(``round(d - 0.1)`` before, ``round(d + 0.1)`` after). Coordinates map with the exact
per-axis scales of that resize (``round(w * r) / w``, ``round(h * r) / h``), as
Ultralytics 8.4's ``scale_boxes`` does.
A 672 x 376 camera image into a 672 x 384 input is not resized at all, only padded by
4 rows above and below.

Coordinates: ``P_model = (P_image - origin) * scale + pad`` for continuous pixel
coordinates (a pixel spans [u, u + 1)); ``origin`` is the crop's top-left corner in the
full image (0, 0 without a crop).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from lightgrasp.errors import InputError

PAD_VALUE = 114


@dataclass(frozen=True)
class Letterbox:
    """The affine map between full-image pixels and model-input pixels."""

    scale: tuple[float, float]  # (x, y): model pixels per image pixel
    pad: tuple[int, int]  # (left, top) padding in model pixels
    origin: tuple[int, int]  # (x, y) of the crop in the full image
    src_shape: tuple[int, int]  # (h, w) of the (cropped) source
    dst_shape: tuple[int, int]  # (H, W) of the model input
    resized: tuple[int, int]  # (h', w') of the scaled source inside the input

    def to_model(self, xyxy: np.ndarray) -> np.ndarray:
        """Full-image xyxy boxes (N, 4) -> model-input pixels."""
        b = np.asarray(xyxy, dtype=np.float64).reshape(-1, 4)
        o = np.array(self.origin * 2, dtype=np.float64)
        p = np.array(self.pad * 2, dtype=np.float64)
        return (b - o) * np.array(self.scale * 2) + p

    def to_image(self, xyxy: np.ndarray, *, clip: bool = False) -> np.ndarray:
        """Model-input xyxy boxes (N, 4) -> full-image pixels (optionally clipped to the
        source region)."""
        b = np.asarray(xyxy, dtype=np.float64).reshape(-1, 4)
        o = np.array(self.origin * 2, dtype=np.float64)
        p = np.array(self.pad * 2, dtype=np.float64)
        out = (b - p) / np.array(self.scale * 2) + o
        if clip:
            (h, w), (ox, oy) = self.src_shape, self.origin
            out[:, [0, 2]] = np.clip(out[:, [0, 2]], ox, ox + w)
            out[:, [1, 3]] = np.clip(out[:, [1, 3]], oy, oy + h)
        return out

    def image_to_grid(self, stride: float) -> tuple[float, float, float, float]:
        """(ax, bx, ay, by): the centre of full-image pixel (u, v) lies at ``ax * u + bx``,
        ``ay * v + by`` on a model-output grid of ``stride`` input pixels per cell (cell
        centres at integers), e.g. the segmentation prototypes (stride 4)."""
        (sx, sy), (px, py), (ox, oy) = self.scale, self.pad, self.origin
        return (
            sx / stride,
            ((0.5 - ox) * sx + px) / stride - 0.5,
            sy / stride,
            ((0.5 - oy) * sy + py) / stride - 0.5,
        )


def letterbox_params(
    src_shape: tuple[int, int], dst_shape: tuple[int, int], origin: tuple[int, int] = (0, 0)
) -> Letterbox:
    h, w = (int(v) for v in src_shape)
    H, W = (int(v) for v in dst_shape)
    if min(h, w, H, W) <= 0:
        raise InputError(f"letterbox needs positive sizes, got {src_shape} -> {dst_shape}")
    r = min(H / h, W / w)
    nw, nh = max(int(round(w * r)), 1), max(int(round(h * r)), 1)
    dw, dh = (W - nw) / 2.0, (H - nh) / 2.0
    left, top = int(round(dw - 0.1)), int(round(dh - 0.1))
    return Letterbox(
        scale=(nw / w, nh / h),
        pad=(left, top),
        origin=(int(origin[0]), int(origin[1])),
        src_shape=(h, w),
        dst_shape=(H, W),
        resized=(nh, nw),
    )


def check_image(image: np.ndarray) -> np.ndarray:
    img = np.asarray(image)
    if img.ndim != 3 or img.shape[2] != 3:
        raise InputError(f"image must be (H, W, 3) RGB, got shape {img.shape}")
    if img.dtype != np.uint8:
        raise InputError(f"image must be uint8, got {img.dtype}")
    if img.shape[0] < 2 or img.shape[1] < 2:
        raise InputError(f"image is too small: {img.shape[:2]}")
    return img


def letterbox(
    image: np.ndarray,
    dst_shape: tuple[int, int],
    *,
    region: tuple[int, int, int, int] | None = None,
) -> tuple[np.ndarray, Letterbox]:
    """The (H, W, 3) letterboxed image and its :class:`Letterbox`.

    ``region``: integer ``(x1, y1, x2, y2)`` crop of ``image`` to letterbox instead of the
    whole image.
    """
    img = check_image(image)
    ox = oy = 0
    if region is not None:
        x1, y1, x2, y2 = (int(v) for v in region)
        h, w = img.shape[:2]
        if not (0 <= x1 < x2 <= w and 0 <= y1 < y2 <= h):
            raise InputError(f"crop region {region} is empty or outside the {w}x{h} image")
        img, ox, oy = img[y1:y2, x1:x2], x1, y1
    lb = letterbox_params(img.shape[:2], dst_shape, (ox, oy))
    nh, nw = lb.resized
    if (nh, nw) != img.shape[:2]:
        img = cv2.resize(img, (nw, nh), interpolation=cv2.INTER_LINEAR)
    H, W = lb.dst_shape
    left, top = lb.pad
    out = cv2.copyMakeBorder(
        img,
        top,
        H - nh - top,
        left,
        W - nw - left,
        cv2.BORDER_CONSTANT,
        value=(PAD_VALUE, PAD_VALUE, PAD_VALUE),
    )
    return out, lb


def to_blob(image: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 RGB -> (1, 3, H, W) float32 in [0, 1], contiguous."""
    blob = np.asarray(image).transpose(2, 0, 1).astype(np.float32, order="C")
    blob *= np.float32(1.0 / 255.0)  # ~0.5 ms for 384 x 672 (cv2.dnn.blobFromImage: ~3 ms)
    return blob[None]
