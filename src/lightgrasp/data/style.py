"""Domain randomisation for a real camera: light colour, gloss, backgrounds, camera effects.

These draws come from their own generator, ``default_rng([frame_seed, 2])``, in a fixed
order whatever the probabilities, so a frame's bytes depend on its seed only and the
draws of :mod:`lightgrasp.data.randomize` (generator ``[frame_seed, 1]``) are unchanged:
with every key at its default ("off") a frame is byte-identical to one rendered before
these effects existed.

- :class:`StyleState` (model side): colour temperature of the lights, glossy label
  materials (specular / shininess / reflectance), a random label texture on the floor
  (background), on the shelf (boards, sides and back: the "wall" behind the items) and
  on distractor parts.
- :func:`camera_before_noise` (optics and exposure): linear motion blur at a random
  angle, exposure gain ``2**ev`` with clipping, white-balance error of R and B.
- :func:`jpeg_roundtrip` after the sensor noise; :func:`depth_holes` for ZED-like holes
  at depth edges, on dark and on saturated (glossy) pixels.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from lightgrasp.data.config import AppearanceConfig, SensorConfig
from lightgrasp.errors import LightgraspError

_RGB_ROLE = 1  # mjtTextureRole.mjTEXROLE_RGB


def kelvin_rgb(kelvin: float) -> np.ndarray:
    """RGB factor of a black body at ``kelvin`` (Tanner Helland's fit), 6500 K = 1."""

    def raw(k: float) -> np.ndarray:
        t = k / 100.0
        r = 255.0 if t <= 66 else 329.698727446 * (t - 60) ** -0.1332047592
        g = (
            99.4708025861 * math.log(t) - 161.1195681661
            if t <= 66
            else (288.1221695283 * (t - 60) ** -0.0755148492)
        )
        b = (
            255.0
            if t >= 66
            else (0.0 if t <= 19 else 138.5177312231 * math.log(t - 10) - 305.0447927307)
        )
        return np.clip(np.array([r, g, b]), 1.0, 255.0)

    return raw(kelvin) / raw(6500.0)


@dataclass(frozen=True)
class StyleDraw:
    """What one frame drew on the model side (kept in the frame's metadata)."""

    light_kelvin: float
    glossy: int  # item materials made glossy
    background: int  # texture id on the floor, -1: unchanged
    distractor_labels: int  # distractor parts given a label texture
    shelf_material: int = -1  # label material on the shelf (boards, sides, back), -1: none


class StyleState:
    """Pristine copies of the material arrays the style draws touch.

    ``item_materials``: the label materials of catalogue items (glossy candidates and
    the textures a background or distractor may borrow); ``floor_material``: the floor's
    material id; ``distractor_geoms``: the geoms of every distractor."""

    def __init__(
        self,
        model: Any,
        *,
        item_materials: Sequence[int],
        floor_material: int,
        distractor_geoms: Mapping[str, np.ndarray],
        shelf_geoms: Sequence[int] = (),
    ) -> None:
        self.model = model
        self.items = np.asarray(sorted(set(int(i) for i in item_materials)), dtype=np.int64)
        self.floor = int(floor_material)
        self.distractors = {k: np.asarray(v, np.int64) for k, v in distractor_geoms.items()}
        self.specular = model.mat_specular.copy()
        self.shininess = model.mat_shininess.copy()
        self.reflectance = model.mat_reflectance.copy()
        self.shelf = np.asarray(shelf_geoms, dtype=np.int64)
        self.texid = model.mat_texid.copy()
        self.geom_matid = model.geom_matid.copy()

    def reset(self) -> None:
        m = self.model
        m.mat_specular[:] = self.specular
        m.mat_shininess[:] = self.shininess
        m.mat_reflectance[:] = self.reflectance
        m.mat_texid[:] = self.texid
        m.geom_matid[:] = self.geom_matid

    def apply(self, rng: np.random.Generator, cfg: AppearanceConfig) -> StyleDraw:
        """Reset, then draw (fixed order, every value drawn whether used or not). Call
        after :meth:`AppearanceState.apply` (the light colour multiplies its lights)."""
        self.reset()
        m = self.model
        kelvin = float(rng.uniform(*cfg.light_kelvin))
        n = len(self.items)
        gloss_u = rng.random(n)
        spec, shine, refl = (rng.uniform(*r, size=n) for r in _gloss(cfg))
        bg_u, bg_pick = rng.random(), int(rng.integers(0, max(n, 1)))
        n_d = sum(len(g) for g in self.distractors.values())
        d_u, d_pick = rng.random(n_d), rng.integers(0, max(n, 1), size=n_d)
        shelf_u, shelf_pick = rng.random(), int(rng.integers(0, max(n, 1)))
        if cfg.light_kelvin != (6500.0, 6500.0):
            rgb = kelvin_rgb(kelvin)
            m.light_diffuse[:] = np.clip(m.light_diffuse * rgb, 0.0, 1.0)
            m.vis.headlight.diffuse[:] = np.clip(m.vis.headlight.diffuse * rgb, 0.0, 1.0)
        glossy = self.items[gloss_u < cfg.gloss_prob]
        sel = gloss_u < cfg.gloss_prob
        m.mat_specular[glossy] = spec[sel]
        m.mat_shininess[glossy] = shine[sel]
        m.mat_reflectance[glossy] = refl[sel]
        background = -1
        if n and bg_u < cfg.background_prob:
            background = int(self.texid[self.items[bg_pick], _RGB_ROLE])
            m.mat_texid[self.floor, _RGB_ROLE] = background
        labelled = 0
        if n:
            geoms = np.concatenate([g for g in self.distractors.values()] or [np.zeros(0, int)])
            on = d_u < cfg.distractor_label_prob
            m.geom_matid[geoms[on]] = self.items[d_pick[on]]
            labelled = int(np.count_nonzero(on))
        shelf = -1
        if n and len(self.shelf) and shelf_u < cfg.shelf_texture_prob:
            shelf = int(self.items[shelf_pick])
            m.geom_matid[self.shelf] = shelf  # the shelf's (tinted) colour multiplies it
        return StyleDraw(round(kelvin, 1), int(len(glossy)), background, labelled, shelf)


def _gloss(cfg: AppearanceConfig) -> tuple[tuple[float, float], ...]:
    return (cfg.specular, cfg.shininess, cfg.reflectance)


@dataclass(frozen=True)
class CameraDraw:
    """One frame's camera effects (0 / 1 where off)."""

    motion_px: float
    motion_angle_deg: float
    exposure_gain: float
    white_balance: tuple[float, float, float]
    jpeg_quality: int  # 0: no JPEG


def draw_camera(rng: np.random.Generator, cfg: SensorConfig) -> CameraDraw:
    """Every camera value, drawn in a fixed order whatever the probabilities."""
    u_motion, length = rng.random(), float(rng.uniform(*cfg.motion_blur_px))
    angle = float(rng.uniform(0.0, 180.0))
    ev = float(rng.uniform(*cfg.exposure_ev))
    wb_mag = rng.uniform(*cfg.white_balance, size=2)
    wb_sign = np.where(rng.random(2) < 0.5, -1.0, 1.0)
    u_jpeg, q = rng.random(), float(rng.uniform(*cfg.jpeg_quality))
    motion = length if u_motion < cfg.motion_blur_prob else 0.0
    wb = 1.0 + wb_mag * wb_sign
    quality = int(round(q)) if u_jpeg < cfg.jpeg_prob else 0
    return CameraDraw(
        round(motion, 3),
        round(angle, 2) if motion else 0.0,
        round(2.0**ev, 4),
        (round(float(wb[0]), 4), 1.0, round(float(wb[1]), 4)),
        quality,
    )


def motion_kernel(length_px: float, angle_deg: float) -> np.ndarray:
    """A normalised line kernel ``length_px`` long at ``angle_deg`` (image x to the right,
    y down): points along the line, splatted bilinearly (sub-pixel lengths and angles)."""
    size = int(math.ceil(length_px)) | 1
    c = (size - 1) / 2.0
    t = np.linspace(-0.5 * (length_px - 1.0), 0.5 * (length_px - 1.0), 8 * size + 1)
    x = c + t * math.cos(math.radians(angle_deg))
    y = c + t * math.sin(math.radians(angle_deg))
    k = np.zeros((size + 1, size + 1), np.float64)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = x - x0, y - y0
    np.add.at(k, (y0, x0), (1 - fx) * (1 - fy))
    np.add.at(k, (y0, x0 + 1), fx * (1 - fy))
    np.add.at(k, (y0 + 1, x0), (1 - fx) * fy)
    np.add.at(k, (y0 + 1, x0 + 1), fx * fy)
    k = k[:size, :size]
    return (k / max(float(k.sum()), 1e-12)).astype(np.float32)


def camera_before_noise(rgb: np.ndarray, draw: CameraDraw) -> np.ndarray:
    """Motion blur, exposure gain and white balance, clipped to uint8 (the sensor
    saturates); the input itself when every effect is off."""
    import cv2

    gains = np.asarray(draw.white_balance, np.float32) * draw.exposure_gain
    if draw.motion_px <= 0.0 and np.all(gains == 1.0):
        return rgb
    img = np.asarray(rgb)
    if draw.motion_px > 0.0:
        img = cv2.filter2D(img, -1, motion_kernel(draw.motion_px, draw.motion_angle_deg))
    if np.all(gains == 1.0):
        return img
    out = img.astype(np.float32) * gains
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)


def jpeg_roundtrip(rgb: np.ndarray, quality: int) -> np.ndarray:
    """Encode and decode at ``quality`` (RGB in and out); identity for quality 0."""
    if quality <= 0:
        return rgb
    import cv2

    ok, buf = cv2.imencode(".jpg", rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    decoded = cv2.imdecode(buf, cv2.IMREAD_COLOR) if ok else None
    if decoded is None:  # pragma: no cover - cv2 failure
        raise LightgraspError(f"JPEG round trip failed (quality {quality})")
    return np.ascontiguousarray(decoded[:, :, ::-1])


def depth_holes(
    depth: np.ndarray, rgb: np.ndarray, rng: np.random.Generator, cfg: SensorConfig
) -> np.ndarray:
    """ZED-like holes (NaN) added to a noisy depth map: existing holes (depth edges)
    grown by ``depth_edge_px``, and dropouts on dark and on saturated pixels of ``rgb``
    (same size). The uniform draws happen whatever the settings."""
    import cv2

    u_dark = rng.random(depth.shape)
    u_bright = rng.random(depth.shape)
    out = np.array(depth, dtype=np.float32, copy=True)
    holes = np.isnan(out)
    if cfg.depth_edge_px > 0 and holes.any():
        k = np.ones((2 * cfg.depth_edge_px + 1,) * 2, np.uint8)
        holes = cv2.dilate(holes.astype(np.uint8), k) > 0
    luma = np.asarray(rgb, np.float32) @ np.array([0.299, 0.587, 0.114], np.float32)
    holes |= (luma < cfg.depth_dark_luma) & (u_dark < cfg.depth_dark_dropout)
    holes |= (luma > cfg.depth_bright_luma) & (u_bright < cfg.depth_bright_dropout)
    out[holes] = np.nan
    return out
