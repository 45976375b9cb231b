"""The simulated ZED 2i (eye-in-hand stereo pair, WVGA) and an optional depth noise model.

``capture(side)`` renders RGB, planar metric depth (NaN where invalid: background,
outside the depth range, noise dropout) and instance segmentation from the MuJoCo
camera ``cam_<side>``, whose pose equals ``kinematics.camera2world``. Shadows and
reflections are off unless asked for.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.geometry import CameraIntrinsics
from lightgrasp.hardware.protocols import CameraUnavailableError, Frame, GroundTruth, Side
from lightgrasp.kinematics import tool2camera

if TYPE_CHECKING:
    from lightgrasp.sim.world import SimWorld

_SIDES: tuple[Side, ...] = ("left", "right")


@dataclass(frozen=True)
class DepthNoise:
    """Stereo-like depth errors: Gaussian with sigma = ``sigma_1m`` * z^2 (metres at
    1 m), random pixel ``dropout`` (probability), and ``edge_dropout`` of pixels whose
    depth jumps by more than ``edge_jump_m`` to a neighbour. Seeded: the k-th capture
    of a world always gets the same noise.
    """

    sigma_1m: float = 0.002
    dropout: float = 0.01
    edge_dropout: float = 0.5
    edge_jump_m: float = 0.05
    seed: int = 0

    def __post_init__(self) -> None:
        if not (
            self.sigma_1m >= 0.0
            and 0.0 <= self.dropout <= 1.0
            and 0.0 <= self.edge_dropout <= 1.0
            and self.edge_jump_m > 0.0
        ):
            raise InputError(f"invalid depth noise parameters: {self}")

    def apply(self, depth: np.ndarray, frame_index: int) -> np.ndarray:
        """Noisy copy of ``depth`` (float32, NaN invalid)."""
        rng = np.random.default_rng([self.seed, frame_index])
        z = depth.astype(np.float64)
        out = z + rng.standard_normal(z.shape) * self.sigma_1m * z * z
        drop = rng.random(z.shape) < self.dropout
        if self.edge_dropout > 0.0:
            zf = np.nan_to_num(z, nan=1e3)
            jump = np.zeros(z.shape, dtype=bool)
            jump[:, 1:] |= np.abs(np.diff(zf, axis=1)) > self.edge_jump_m
            jump[1:, :] |= np.abs(np.diff(zf, axis=0)) > self.edge_jump_m
            drop |= jump & (rng.random(z.shape) < self.edge_dropout)
        out[drop] = np.nan
        return out.astype(np.float32)


class SimCamera:
    """Camera protocol on the simulated stereo pair (``available``, ``capture``)."""

    def __init__(
        self, world: SimWorld, *, depth_noise: DepthNoise | None = None, shadows: bool = False
    ) -> None:
        self._w = world
        cfg = world.robot_cfg.camera
        self.width, self.height = cfg.width, cfg.height
        self.intrinsics = CameraIntrinsics.from_fovy(cfg.fovy_deg, cfg.width, cfg.height)
        self.depth_range = cfg.depth_range_m
        self.depth_noise = depth_noise
        self.shadows = shadows
        self._available = {"left": True, "right": True}
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._frames = 0
        self.last_capture_s = 0.0
        m = world.model
        self._cam_id = {s: m.camera(f"cam_{s}").id for s in _SIDES}
        self._cam2flange = {s: tool2camera(world.robot_cfg, s) for s in _SIDES}
        # geom id -> instance id (1-based scene order, 0 = not an item)
        self._geom_instance = np.concatenate([[0], world.geom_item + 1]).astype(np.int32)
        self._names = {k + 1: p.name for k, p in enumerate(world.scene.items)}

    # ------------------------------------------------------------------ protocol
    frame_filter: Callable[[Frame], Frame] | None = None

    def available(self, side: Side) -> bool:
        return self._available[self._side(side)]

    def set_available(self, side: Side, available: bool) -> None:
        """Simulate a failed sensor: ``capture(side)`` then raises."""
        self._available[self._side(side)] = bool(available)

    def capture(self, side: Side = "left") -> Frame:
        side = self._side(side)
        if not self._available[side]:
            raise CameraUnavailableError(f"the {side} camera is unavailable (simulated)")
        t0 = time.perf_counter()
        rgb, depth, seg = self.render(side)
        self._frames += 1
        if self.depth_noise is not None:
            depth = self.depth_noise.apply(depth, self._frames)
        frame = Frame(
            rgb=rgb,
            depth=depth,
            intrinsics=self.intrinsics,
            cam2flange=self._cam2flange[side].copy(),
            side=side,
            timestamp_s=self._w.sim_time,
            ground_truth=GroundTruth(instance_ids=seg, names=dict(self._names)),
        )
        if self.frame_filter is not None:  # fault injection: corrupt what the sensor gives
            frame = self.frame_filter(frame)
        self.last_capture_s = time.perf_counter() - t0
        return frame

    # ------------------------------------------------------------------ rendering
    def render(self, side: Side = "left") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Noise-free (rgb uint8, depth float32 NaN invalid, instance ids int32)."""
        w = self._w
        w.refresh()
        r = self._renderer(self.width, self.height)
        r.update_scene(w.data, camera=self._cam_id[self._side(side)])
        self._set_flags(r)
        rgb = r.render().copy()
        r.enable_depth_rendering()
        depth = r.render().copy()
        r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        seg = r.render()
        r.disable_segmentation_rendering()
        lo, hi = self.depth_range
        far = w.model.vis.map.zfar * w.model.stat.extent
        with np.errstate(invalid="ignore"):
            bad = ~np.isfinite(depth) | (depth >= 0.999 * far) | (depth < lo) | (depth > hi)
        depth[bad] = np.nan
        ids = np.where(seg[:, :, 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[:, :, 0] + 1, 0)
        instance = self._geom_instance[ids]
        return rgb, depth.astype(np.float32), instance.astype(np.int32)

    def render_free(self, cam: mujoco.MjvCamera, width: int, height: int) -> np.ndarray:
        """RGB from a free ``MjvCamera`` (overview images)."""
        self._w.refresh()
        r = self._renderer(int(width), int(height))
        r.update_scene(self._w.data, camera=cam)
        self._set_flags(r)
        return r.render().copy()

    def close(self) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()

    def _renderer(self, width: int, height: int) -> mujoco.Renderer:
        from lightgrasp.sim.mjcf_world import MAX_RENDER

        if not (16 <= width <= MAX_RENDER[0] and 16 <= height <= MAX_RENDER[1]):
            raise InputError(
                f"render size must be within 16x16..{MAX_RENDER[0]}x"
                f"{MAX_RENDER[1]}, got {width}x{height}"
            )
        key = (width, height)
        if key not in self._renderers:
            self._renderers[key] = mujoco.Renderer(self._w.model, height, width)
        return self._renderers[key]

    def _set_flags(self, r: mujoco.Renderer) -> None:
        flags = r.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.shadows
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = True

    @staticmethod
    def _side(side: str) -> Side:
        if side not in _SIDES:
            raise InputError(f"camera side must be 'left' or 'right', got {side!r}")
        return side  # type: ignore[return-value]
