"""Appearance randomisation on a MuJoCo model and the simulated sensor's image noise.

:class:`AppearanceState` snapshots the model's pristine colours and lights once;
:meth:`AppearanceState.apply` resets them and applies one frame's random draws, so a
frame never depends on the frames rendered before it (determinism per seed).
:func:`sensor_noise` is pure: blur (optics), brightness (the paper's +-20 %), Gaussian
noise (sensor), in that order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from lightgrasp.data.config import AppearanceConfig, SensorConfig


@dataclass(frozen=True)
class AppearanceDraw:
    """What one frame drew (kept in the frame's metadata)."""

    light_diffuse: tuple[float, ...]
    headlight: float
    scene_tint: tuple[float, float, float]
    shadows: bool


class AppearanceState:
    """Pristine copies of the arrays the randomisation touches, and the geoms of each
    object: ``objects`` maps a name to its geom ids; ``recolour`` names the objects that
    get random colours (distractors) instead of a tint."""

    def __init__(
        self,
        model: Any,
        objects: Mapping[str, np.ndarray],
        *,
        recolour: Sequence[str] = (),
        scene_geoms: np.ndarray,
        scene_materials: np.ndarray,
    ) -> None:
        self.model = model
        self.objects = {k: np.asarray(v, dtype=np.int64) for k, v in objects.items()}
        self.recolour = tuple(recolour)
        self.scene_geoms = np.asarray(scene_geoms, dtype=np.int64)
        self.scene_materials = np.asarray(scene_materials, dtype=np.int64)
        self.geom_rgba = model.geom_rgba.copy()
        self.mat_rgba = model.mat_rgba.copy()
        self.light_diffuse = model.light_diffuse.copy()
        self.light_dir = model.light_dir.copy()
        self.head_ambient = model.vis.headlight.ambient.copy()
        self.head_diffuse = model.vis.headlight.diffuse.copy()

    def reset(self) -> None:
        m = self.model
        m.geom_rgba[:] = self.geom_rgba
        m.mat_rgba[:] = self.mat_rgba
        m.light_diffuse[:] = self.light_diffuse
        m.light_dir[:] = self.light_dir
        m.vis.headlight.ambient[:] = self.head_ambient
        m.vis.headlight.diffuse[:] = self.head_diffuse

    def apply(self, rng: np.random.Generator, cfg: AppearanceConfig) -> AppearanceDraw:
        """Reset, then draw lights, tints and distractor colours (fixed draw order)."""
        self.reset()
        m = self.model
        n_light = len(self.light_diffuse)
        diffuse = rng.uniform(*cfg.light_diffuse, size=n_light)
        dirs = rng.uniform(-cfg.light_dir, cfg.light_dir, size=(n_light, 2))
        head = float(rng.uniform(*cfg.headlight))
        scene_tint = rng.uniform(1.0 - cfg.scene_tint, 1.0 + cfg.scene_tint, size=3)
        shadows = bool(rng.random() < cfg.shadow_prob)
        m.light_diffuse[:] = np.clip(self.light_diffuse * diffuse[:, None], 0.0, 1.0)
        d = self.light_dir.copy()
        d[:, :2] += dirs
        m.light_dir[:] = d / np.linalg.norm(d, axis=1, keepdims=True)
        m.vis.headlight.ambient[:] = np.clip(self.head_ambient * head, 0.0, 1.0)
        m.vis.headlight.diffuse[:] = np.clip(self.head_diffuse * head, 0.0, 1.0)
        g = self.scene_geoms
        m.geom_rgba[g, :3] = np.clip(self.geom_rgba[g, :3] * scene_tint, 0.0, 1.0)
        s = self.scene_materials
        m.mat_rgba[s, :3] = np.clip(self.mat_rgba[s, :3] * scene_tint, 0.0, 1.0)
        for name, geoms in self.objects.items():  # insertion order: fixed
            if name in self.recolour:
                colours = rng.uniform(0.08, 0.95, size=(len(geoms), 3))
                m.geom_rgba[geoms, :3] = colours
                continue
            tint = np.clip(1.0 + cfg.item_tint * rng.standard_normal(3), 0.5, 1.5)
            mats = m.geom_matid[geoms]
            plain = geoms[mats < 0]
            m.geom_rgba[plain, :3] = np.clip(self.geom_rgba[plain, :3] * tint, 0.0, 1.0)
            textured = np.unique(mats[mats >= 0])
            # textures are multiplied by mat_rgba (1 by default): tint below 1 only
            m.mat_rgba[textured, :3] = np.clip(
                self.mat_rgba[textured, :3] * np.minimum(tint, 1.0), 0.0, 1.0
            )
        return AppearanceDraw(
            light_diffuse=tuple(round(float(x), 4) for x in diffuse),
            headlight=round(head, 4),
            scene_tint=(float(scene_tint[0]), float(scene_tint[1]), float(scene_tint[2])),
            shadows=shadows,
        )


@dataclass(frozen=True)
class SensorDraw:
    brightness: float
    noise_sigma: float
    blur_sigma: float  # 0: no blur


def sensor_noise(
    rgb: np.ndarray, rng: np.random.Generator, cfg: SensorConfig
) -> tuple[np.ndarray, SensorDraw]:
    """Blur (probability ``blur_prob``), brightness factor in 1 +- ``brightness``,
    Gaussian noise; returns a new uint8 image and what was drawn."""
    import cv2

    u_blur, blur_s = rng.random(), float(rng.uniform(*cfg.blur_sigma))
    gain = float(rng.uniform(1.0 - cfg.brightness, 1.0 + cfg.brightness))
    sigma = float(rng.uniform(*cfg.noise_sigma))
    img = np.asarray(rgb)
    if u_blur < cfg.blur_prob:
        img = cv2.GaussianBlur(img, (0, 0), blur_s)
    else:
        blur_s = 0.0
    out = img.astype(np.float32) * gain
    if sigma > 0:
        out += sigma * rng.standard_normal(img.shape, dtype=np.float32)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8), SensorDraw(gain, sigma, blur_s)
