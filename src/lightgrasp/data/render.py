"""Render one labelled dataset frame from the simulator (one ``SimWorld`` per process).

:class:`FrameRenderer` builds a single world that holds every catalogue item and every
distractor, parked far behind the robot. A frame then only moves things, without
stepping the physics: it places its composition (:mod:`lightgrasp.data.compose`),
randomises the appearance (:mod:`lightgrasp.data.randomize`), puts the robot in one of
the task's two views and renders with the task's own camera (``world.camera.render``):

- far view: the base at the start pose (~1.5 m from the shelf) and the arm in the
  observe configuration, both jittered;
- near view: the base aligned as the task aligns it, in front of a random row item, and
  the arm in the task's near-view pose (``lightgrasp.task.geometry.aligned_near_view``),
  then the base landing error and joint jitter.

Every random draw of a frame comes from ``default_rng([frame_seed, 1])`` in a fixed
order and every model array it touches is reset first, so a frame's bytes depend on its
seed only, never on the process or on the frames rendered before it (the GL renderer
itself keeps a trace of the previous render: each view is drawn twice, see
:meth:`FrameRenderer.render`). Bytes are reproducible on one software stack (MuJoCo,
Mesa, OpenCV versions); another stack may differ in the last bit of some pixels.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lightgrasp.config.items import ItemCatalogue
from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.task import TaskConfig
from lightgrasp.config.world import WorldConfig
from lightgrasp.data.compose import Composition, compose_frame
from lightgrasp.data.config import DatasetConfig, ViewJitter
from lightgrasp.data.labels import ObjectLabel, keep_label, mask_box, mask_polygon
from lightgrasp.data.randomize import AppearanceDraw, AppearanceState, SensorDraw, sensor_noise
from lightgrasp.data.seeds import frame_seed
from lightgrasp.data.style import (
    CameraDraw,
    StyleDraw,
    StyleState,
    camera_before_noise,
    depth_holes,
    draw_camera,
    jpeg_roundtrip,
)
from lightgrasp.errors import LightgraspError

PARK_X = -30.0
"""Unused objects wait this far behind the robot (every view looks towards +x)."""
ISO_GROUP = 5
"""Geom group used to render objects alone (the default scene shows groups 0-2)."""
UNLABELLED = 255
"""Instance-map value of visible objects without a label (distractors, skipped)."""


@dataclass
class FrameSample:
    """One rendered frame: the noisy RGB, its labels and the instance map (value ``j`` =
    the object of label line ``j``, 1-based; ``UNLABELLED``; 0 background)."""

    split: str
    index: int
    seed: int
    rgb: np.ndarray
    instances: np.ndarray
    labels: tuple[ObjectLabel, ...]
    meta: dict[str, Any] = field(default_factory=dict)
    depth: np.ndarray | None = None


class FrameRenderer:
    """Renders frames of the dataset; build one per process (it owns GL contexts)."""

    def __init__(
        self,
        cfg: DatasetConfig,
        *,
        robot_cfg: RobotConfig,
        world_cfg: WorldConfig,
        task_cfg: TaskConfig,
        catalogue: ItemCatalogue,
        out_size: tuple[int, int] | None = None,
        with_depth: bool = False,
    ) -> None:
        os.environ.setdefault("MUJOCO_GL", "egl")
        import mujoco

        from lightgrasp.kinematics import arm_from_config
        from lightgrasp.task.site import site_from_world

        self._mj = mujoco
        self.cfg = cfg
        self.world_cfg = world_cfg
        self.catalogue = catalogue
        self.class_names = catalogue.names()
        self.with_depth = with_depth
        clash = set(self.class_names) & set(cfg.distractors.names())
        if clash:
            raise LightgraspError(f"distractor names clash with the catalogue: {sorted(clash)}")
        self.every = ItemCatalogue(catalogue.items + cfg.distractors.items)
        self.world = w = self._parked_world(robot_cfg, world_cfg)
        m = w.model
        self.size = (w.camera.width, w.camera.height)
        self.out_size = tuple(out_size) if out_size is not None else self.size
        self.site = site_from_world(world_cfg)
        self.robot_cfg = robot_cfg
        self.arm_model = arm_from_config(robot_cfg.arm)
        self.alignment = task_cfg.alignment
        objects = {n: np.flatnonzero(w.geom_item == k) for k, n in enumerate(self.every.names())}
        self._object_geoms = objects
        names = [m.geom(i).name for i in range(m.ngeom)]
        scene_geoms = np.array(
            [i for i, n in enumerate(names) if n.startswith(("shelf_", "table_"))], dtype=np.int64
        )
        self.appearance = AppearanceState(
            m,
            objects,
            recolour=cfg.distractors.names(),
            scene_geoms=scene_geoms,
            scene_materials=np.array([m.material("floor_mat").id], dtype=np.int64),
        )
        self.style = self._style_state(m, objects)
        self._geom_group = m.geom_group.copy()
        self._cam_fovy = m.cam_fovy.copy()
        self._open_iso_renderer()

    def _style_state(self, m: Any, objects: dict[str, np.ndarray]) -> StyleState:
        """The label materials of the catalogue items, the floor, the distractor geoms."""
        mats = m.geom_matid[np.concatenate([objects[n] for n in self.class_names])]
        return StyleState(
            m,
            item_materials=mats[mats >= 0],
            floor_material=m.material("floor_mat").id,
            distractor_geoms={n: objects[n] for n in self.cfg.distractors.names()},
            shelf_geoms=[i for i in range(m.ngeom) if m.geom(i).name.startswith("shelf_")],
        )

    def _parked_world(self, robot_cfg: RobotConfig, world_cfg: WorldConfig) -> Any:
        """One world holding every catalogue item and distractor, parked behind the robot."""
        from lightgrasp.sim import PlacedItem, SceneSpec, SimWorld

        self._parked = {name: (PARK_X, 1.5 * k, 1.0) for k, name in enumerate(self.every.names())}
        parked = tuple(
            PlacedItem(n, "upright", self._parked[n], (1.0, 0.0, 0.0, 0.0), 0.0, (0, 0, 0, 0))
            for n in self.every.names()
        )
        scene = SceneSpec(0, 0, parked, world_cfg.shelf.grasp_board_top)
        return SimWorld(robot_cfg, world_cfg, self.every, scene, settle_s=0.0)

    def _open_iso_renderer(self) -> None:
        """The padded renderer that draws objects alone, warmed up."""
        mujoco, m = self._mj, self.world.model
        W, H = self.size
        self._pad = (W // 4, H // 2)
        self._iso = mujoco.Renderer(m, H + 2 * self._pad[1], W + 2 * self._pad[0])
        self._iso_opt = mujoco.MjvOption()
        self._iso_opt.geomgroup[:] = 0
        self._iso_opt.geomgroup[ISO_GROUP] = 1
        self._iso_opt.sitegroup[:] = 0
        self._iso_opt.tendongroup[:] = 0
        # Warm-up: the first render of a GL context differs from later ones in the last
        # bit of a few pixels (lazy GL state in Mesa's llvmpipe).
        for side in ("left", "right"):
            self.world.camera.render(side)
            self._full_pixels(side, [self.class_names[0]])

    def close(self) -> None:
        self._iso.close()
        self.world.close()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ one frame
    def render(self, split: str, index: int, seed: int) -> FrameSample:
        fseed = frame_seed(seed, split, index)
        rng = np.random.default_rng([fseed, 1])
        comp = compose_frame(
            rng,
            fseed,
            cfg=self.cfg.scene,
            items=self.catalogue,
            distractors=self.cfg.distractors,
            world_cfg=self.world_cfg,
        )
        self._place(comp)
        look = self.appearance.apply(rng, self.cfg.appearance)
        style_rng = np.random.default_rng([fseed, 2])  # lightgrasp.data.style
        style = self.style.apply(style_rng, self.cfg.appearance)
        cam = draw_camera(style_rng, self.cfg.sensor)
        self.world.camera.shadows = look.shadows
        view, side, base, q, target = self._view(rng, comp)
        w = self.world
        w.data.qpos[w.base_qadr] = base
        w.data.qpos[w.arm_qadr] = q
        # llvmpipe carries a little state from one render to the next (+-1 in a few
        # pixels after a very different view): render the same view twice and keep the
        # second, which then depends on this frame only.
        w.camera.render(side)
        rgb, depth, ids = w.camera.render(side)
        labels, instances, skipped = self._labels(ids, side)
        noisy, sensor = sensor_noise(camera_before_noise(rgb, cam), rng, self.cfg.sensor)
        noisy = jpeg_roundtrip(noisy, cam.jpeg_quality)
        depth_out = None
        if self.with_depth:
            from lightgrasp.sim import DepthNoise

            depth_out = DepthNoise(seed=fseed).apply(depth, 0)
            depth_out = depth_holes(depth_out, rgb, style_rng, self.cfg.sensor)
        noisy, instances, depth_out = self._resize(noisy, instances, depth_out)
        meta = {
            "split": split,
            "index": index,
            "seed": seed,
            "frame_seed": fseed,
            "view": view,
            "side": side,
            "near_target": target,
            "base_pose": [round(float(v), 5) for v in base],
            "q": [round(float(v), 5) for v in q],
            "row_level": comp.level,
            "row": [[p.name, p.pose] for p in comp.row],
            "lower": [[p.name, p.pose] for p in comp.lower],
            "labels": _labels_meta(labels),
            "skipped": skipped,
            **_look_meta(look, sensor),
            **_style_meta(style, cam),
            "size": list(self.out_size),
        }
        return FrameSample(split, index, seed, noisy, instances, labels, meta, depth_out)

    # ------------------------------------------------------------------ internals
    def _place(self, comp: Composition) -> None:
        w = self.world
        d = w.data
        where = {p.name: (p.position, p.quat) for p in comp.placed}
        for name in self.every.names():
            a = w.item_qadr[name]
            pos, quat = where.get(name, (self._parked[name], (1.0, 0.0, 0.0, 0.0)))
            d.qpos[a : a + 3] = pos
            d.qpos[a + 3 : a + 7] = quat
        d.qvel[:] = 0.0
        w.refresh()

    def _jitter_q(self, rng: np.random.Generator, q: np.ndarray, j: ViewJitter) -> np.ndarray:
        return np.asarray(q, float) + rng.uniform(-j.joint, j.joint, size=6)

    def _jitter_base(
        self, rng: np.random.Generator, x: float, y: float, yaw: float, j: ViewJitter
    ) -> np.ndarray:
        dx, dy = rng.uniform(-1.0, 1.0, size=2) * np.asarray(j.base_xy)
        return np.array([x + dx, y + dy, yaw + rng.uniform(-j.base_yaw, j.base_yaw)])

    def _view(
        self, rng: np.random.Generator, comp: Composition
    ) -> tuple[str, str, np.ndarray, np.ndarray, str | None]:
        """(view, side, base (x, y, yaw), q, near target); draws in a fixed order."""
        v = self.cfg.views
        u_far, u_side = rng.random(2)
        side = "right" if u_side < v.right_prob else "left"
        start, q_obs = self.site.start, self.site.observe_q_array
        far_base = self._jitter_base(rng, start.x, start.y, start.yaw, v.far)
        far_q = self._jitter_q(rng, q_obs, v.far)
        targets = [p.name for p in comp.row if p.name in self.class_names]
        pick = int(rng.integers(0, max(len(targets), 1)))
        e_target = rng.uniform(-v.near.target, v.near.target, size=3)
        e_dist = float(rng.uniform(-v.near.distance, v.near.distance))
        near_base_u = rng.uniform(-1.0, 1.0, size=3)
        near_q_u = rng.uniform(-1.0, 1.0, size=6)
        if u_far < v.far_prob or not targets:
            return "far", side, far_base, far_q, None
        name = targets[pick]
        try:
            base, q = self._near(name, e_target, e_dist)
        except LightgraspError:  # no IK for this item's near view: keep the far view
            return "far", side, far_base, far_q, None
        j = v.near
        base = base + near_base_u * np.array([j.base_xy[0], j.base_xy[1], j.base_yaw])
        return "near", side, base, q + near_q_u * j.joint, name

    def _near(
        self, name: str, e_target: np.ndarray, e_dist: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """The task's aligned near view of ``name`` (base pose, arm joints)."""
        from lightgrasp.task.geometry import aligned_near_view

        lo, hi = self.world.item_bounds(name)
        try:
            view = aligned_near_view(
                0.5 * (lo + hi) + e_target,
                shelf_yaw=self.site.shelf_yaw,
                alignment=self.alignment,
                robot_cfg=self.robot_cfg,
                model=self.arm_model,
                q_near=self.site.observe_q_array,
                dx=e_dist,
            )
        except LightgraspError as exc:  # no joint solution: treat as "no near view"
            raise LightgraspError(f"no near view of {name}: {exc}") from None
        g = view.base
        return np.array([g.x, g.y, g.yaw]), view.q

    def _full_pixels(self, side: str, names: list[str]) -> dict[str, int]:
        """Pixels each object covers alone, on a canvas padded beyond the frame."""
        mj = self._mj
        w = self.world
        m = w.model
        cam = w.camera._cam_id[side]
        W, H = self.size
        pw, ph = self._pad
        fy = (H / 2.0) / math.tan(math.radians(self._cam_fovy[cam]) / 2.0)
        m.cam_fovy[cam] = math.degrees(2.0 * math.atan((H / 2.0 + ph) / fy))
        geom_inst = np.full(m.ngeom + 1, 0, dtype=np.int32)  # seg id + 1 -> object k + 1
        counts: dict[str, int] = {}

        def render_group(group_names: list[str]) -> np.ndarray:
            m.geom_group[:] = self._geom_group
            for n in group_names:
                m.geom_group[self._object_geoms[n]] = ISO_GROUP
            self._iso.update_scene(w.data, camera=cam, scene_option=self._iso_opt)
            self._iso.enable_segmentation_rendering()
            seg = self._iso.render()
            self._iso.disable_segmentation_rendering()
            ok = seg[:, :, 1] == int(mj.mjtObj.mjOBJ_GEOM)
            return np.where(ok, geom_inst[np.clip(seg[:, :, 0], -1, m.ngeom - 1) + 1], 0)

        try:
            for k, n in enumerate(names):
                geom_inst[self._object_geoms[n] + 1] = k + 1
            together = render_group(names)
            import cv2

            for k, n in enumerate(names):
                mine = together == k + 1
                grown = cv2.dilate(mine.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
                touches = bool(np.any((together[grown] > 0) & (together[grown] != k + 1)))
                if touches:  # another object in front of or beside it: render it alone
                    mine = render_group([n]) == k + 1
                counts[n] = int(np.count_nonzero(mine))
        finally:
            m.geom_group[:] = self._geom_group
            m.cam_fovy[:] = self._cam_fovy
        return counts

    def _labels(
        self, ids: np.ndarray, side: str
    ) -> tuple[tuple[ObjectLabel, ...], np.ndarray, list[dict[str, Any]]]:
        names = self.world.item_names()  # instance k + 1 = names[k]
        present = [int(k) for k in np.unique(ids) if k > 0]
        items = [names[k - 1] for k in present if names[k - 1] in self.class_names]
        full = self._full_pixels(side, items) if items else {}
        lc = self.cfg.labels
        instances = np.where(ids > 0, UNLABELLED, 0).astype(np.uint8)
        labels: list[ObjectLabel] = []
        skipped: list[dict[str, Any]] = []
        for k in present:
            name = names[k - 1]
            if name not in self.class_names:
                continue
            mask = ids == k
            px = int(np.count_nonzero(mask))
            frac = px / max(full.get(name, 0), px)
            reason = ""
            if not keep_label(
                px,
                full.get(name, 0),
                min_pixels=lc.min_pixels,
                min_fraction=lc.min_visible_fraction,
            ):
                reason = "too small" if px < lc.min_pixels else "mostly hidden"
            poly = None if reason else mask_polygon(mask, lc.polygon_epsilon_px)
            if not reason and poly is None:
                reason = "no polygon"
            if reason:
                skipped.append(
                    {
                        "name": name,
                        "pixels": px,
                        "visible_fraction": round(frac, 4),
                        "reason": reason,
                    }
                )
                continue
            assert poly is not None
            labels.append(
                ObjectLabel(
                    class_id=self.class_names.index(name),
                    name=name,
                    instance=len(labels) + 1,
                    box=mask_box(mask),
                    polygon=poly,
                    pixels=px,
                    visible_fraction=frac,
                )
            )
            instances[mask] = len(labels)
        return tuple(labels), instances, skipped

    def _resize(
        self, rgb: np.ndarray, instances: np.ndarray, depth: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        if tuple(self.out_size) == tuple(self.size):
            return rgb, instances, depth
        import cv2

        size = (int(self.out_size[0]), int(self.out_size[1]))
        rgb = cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)
        instances = cv2.resize(instances, size, interpolation=cv2.INTER_NEAREST)
        if depth is not None:
            depth = cv2.resize(depth, size, interpolation=cv2.INTER_NEAREST)
        return rgb, instances, depth


def _labels_meta(labels: Sequence[ObjectLabel]) -> list[dict[str, Any]]:
    """Each kept label's name, class, pixel count and visible fraction."""
    return [
        {
            "name": lb.name,
            "class": lb.class_id,
            "pixels": lb.pixels,
            "visible_fraction": round(lb.visible_fraction, 4),
        }
        for lb in labels
    ]


def _look_meta(look: AppearanceDraw, sensor: SensorDraw) -> dict[str, Any]:
    """The frame's drawn appearance and sensor effects, rounded for the metadata."""
    return {
        "appearance": {
            "light_diffuse": list(look.light_diffuse),
            "headlight": look.headlight,
            "scene_tint": [round(v, 4) for v in look.scene_tint],
            "shadows": look.shadows,
        },
        "sensor": {
            "brightness": round(sensor.brightness, 4),
            "noise_sigma": round(sensor.noise_sigma, 4),
            "blur_sigma": round(sensor.blur_sigma, 4),
        },
    }


def _style_meta(style: StyleDraw, cam: CameraDraw) -> dict[str, Any]:
    """The frame's real-camera style draws (lightgrasp.data.style)."""
    return {
        "style": {
            "light_kelvin": style.light_kelvin,
            "glossy_materials": style.glossy,
            "background_texture": style.background,
            "distractor_labels": style.distractor_labels,
            "shelf_material": style.shelf_material,
            "motion_blur_px": cam.motion_px,
            "motion_angle_deg": cam.motion_angle_deg,
            "exposure_gain": cam.exposure_gain,
            "white_balance": list(cam.white_balance),
            "jpeg_quality": cam.jpeg_quality,
        }
    }
