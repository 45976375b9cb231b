"""Procedural label textures for the items (PNG bytes handed to MuJoCo as assets).

MuJoCo wraps a 2-D texture once around a cylinder (u around, v along the axis) and
puts the whole texture on each face of a box; images are drawn accordingly, with the
text repeated so that some of it faces the camera whatever the yaw.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from lightgrasp.config.items import RGBA, LabelSpec, ShapePart


def _bgr(c: RGBA) -> tuple[int, int, int]:
    return (int(round(c[2] * 255)), int(round(c[1] * 255)), int(round(c[0] * 255)))


def texture_size(part: ShapePart) -> tuple[int, int]:
    """(width, height) in pixels, keeping the label's real aspect ratio."""
    if part.shape in ("cylinder", "capsule"):
        around, along = 2.0 * math.pi * part.size[0], 2.0 * part.size[1]
    elif part.shape == "box":
        around, along = 2.0 * part.size[1], 2.0 * part.size[2]
    else:
        around, along = 2.0 * math.pi * part.size[0], 2.0 * part.size[-1]
    w = 512
    h = int(np.clip(round(w * along / max(around, 1e-6)), 32, 1024))
    return w, h


def _text(img: np.ndarray, text: str, color: RGBA, y0: int, y1: int, repeats: int) -> None:
    h, w = img.shape[:2]
    band_h = max(y1 - y0, 8)
    scale = band_h / 40.0
    thick = max(1, int(round(scale * 2.5)))
    (tw, th), _ = cv2.getTextSize(text, cv2.FONT_HERSHEY_DUPLEX, scale, thick)
    while tw > 0.9 * w / repeats and scale > 0.2:
        scale *= 0.85
        thick = max(1, int(round(scale * 2.5)))
        (tw, th), _ = cv2.getTextSize(text, cv2.FONT_HERSHEY_DUPLEX, scale, thick)
    for k in range(repeats):
        cx = int((k + 0.5) * w / repeats)
        org = (cx - tw // 2, (y0 + y1) // 2 + th // 2)
        cv2.putText(img, text, org, cv2.FONT_HERSHEY_DUPLEX, scale, _bgr(color), thick, cv2.LINE_AA)


def label_image(part: ShapePart, label: LabelSpec) -> np.ndarray:
    """The label drawn over the part colour: (H, W, 3) uint8 RGB."""
    w, h = texture_size(part)
    img = np.empty((h, w, 3), np.uint8)
    img[:] = _bgr(part.rgba)
    cols = label.colors
    repeats = 1 if part.shape == "box" else 3
    text_color = cols[-1] if len(cols) > 1 else cols[0]
    if label.pattern == "bands":
        n = label.count
        band = h / (2 * n + 1)
        for k in range(n):
            y0, y1 = int((2 * k + 1) * band), int((2 * k + 2) * band)
            cv2.rectangle(img, (0, y0), (w, y1), _bgr(cols[0]), -1)
        if label.text:
            mid = n // 2
            y0, y1 = int((2 * mid + 1) * band), int((2 * mid + 2) * band)
            _text(img, label.text, cols[-1] if len(cols) > 1 else part.rgba, y0, y1, repeats)
    elif label.pattern == "stripes":
        n = 2 * label.count
        for k in range(0, n, 2):
            x0, x1 = int(k * w / n), int((k + 1) * w / n)
            cv2.rectangle(img, (x0, 0), (x1, h), _bgr(cols[0]), -1)
        if label.text:
            y0, y1 = int(0.38 * h), int(0.62 * h)
            cv2.rectangle(img, (0, y0), (w, y1), _bgr(part.rgba), -1)
            _text(img, label.text, text_color, y0, y1, repeats)
    elif label.pattern == "checker":
        n = label.count
        cell_w = w / (n * (1 if part.shape == "box" else 3))
        cell = max(int(cell_w), 4)
        for yy in range(0, h, cell):
            for xx in range(0, w, cell):
                if ((yy // cell) + (xx // cell)) % 2 == 0:
                    cv2.rectangle(img, (xx, yy), (xx + cell, yy + cell), _bgr(cols[0]), -1)
        if label.text:
            y0, y1 = int(0.35 * h), int(0.65 * h)
            cv2.rectangle(img, (0, y0), (w, y1), _bgr(part.rgba), -1)
            _text(img, label.text, text_color, y0, y1, repeats)
    elif label.pattern == "dots":
        n = label.count
        r = max(int(min(w, h) / (3.0 * math.sqrt(n))), 3)
        cols_n = max(int(round(math.sqrt(n * w / h))), 1)
        rows_n = max(int(math.ceil(n / cols_n)), 1)
        for k in range(cols_n * rows_n):
            cx = int((k % cols_n + 0.5) * w / cols_n)
            cy = int((k // cols_n + 0.5) * h / rows_n)
            cv2.circle(img, (cx, cy), r, _bgr(cols[(k // cols_n + k) % len(cols)]), -1, cv2.LINE_AA)
        if label.text:
            _text(img, label.text, text_color, int(0.4 * h), int(0.6 * h), repeats)
    elif label.pattern == "text":
        y0, y1 = int(0.3 * h), int(0.7 * h)
        cv2.rectangle(img, (0, y0), (w, y1), _bgr(cols[0]), -1)
        _text(img, label.text or "LG", text_color, y0, y1, repeats)
    # "plain": just the part colour
    # MuJoCo maps the texture mirrored onto the faces seen from outside: flip it back.
    return np.ascontiguousarray(img[:, ::-1, ::-1])


def label_png(part: ShapePart, label: LabelSpec) -> bytes:
    """PNG bytes of :func:`label_image`."""
    ok, buf = cv2.imencode(".png", label_image(part, label)[:, :, ::-1])
    if not ok:  # pragma: no cover - cv2 always encodes uint8 images
        raise RuntimeError("PNG encoding failed")
    return buf.tobytes()
