"""Checks a new catalogue item must pass before ``lightgrasp items add`` writes it.

:func:`check_item` renders the item (a non-empty mask in the robot camera's
segmentation), drops it on the grasp board in every pose it allows with a small nudge
(it must settle within :data:`MAX_DRIFT_MM` and :data:`MAX_TILT_DEG` of the pose the
scene generator places it in) and applies the shelf / gripper rules of its level
(:func:`fit_problems`). Problems are returned as sentences, not raised, so the CLI
can print all of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lightgrasp.config.items import ItemCatalogue, ItemSpec
from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.world import WorldConfig
from lightgrasp.errors import InputError
from lightgrasp.sim.scene import make_scene, pose_rotation
from lightgrasp.sim.shapes import item_bounds, matrix_from_quat

MAX_DRIFT_MM = 5.0
MAX_TILT_DEG = 5.0
REST_S = 1.0
KICK_RAD_S = 0.3
"""Angular velocity about two horizontal axes given at the drop: a shelf is never still,
and a perfectly balanced cone on its tip would otherwise stand for ever."""
NOISE_MARGIN_MM = 3.0
"""Graspable width = the stroke less the finger clearance on both sides, less this."""
LIFT_MARGIN_M = 0.03
"""Free height an item needs above it on the grasp board (to lift it off)."""


@dataclass(frozen=True)
class Rest:
    """Where an item dropped in ``pose`` came to rest after :data:`REST_S` seconds."""

    pose: str
    drift_mm: float
    tilt_deg: float

    @property
    def stable(self) -> bool:
        return self.drift_mm <= MAX_DRIFT_MM and self.tilt_deg <= MAX_TILT_DEG


@dataclass(frozen=True)
class ItemCheck:
    name: str
    mask_pixels: int
    rests: tuple[Rest, ...]
    problems: tuple[str, ...]

    @property
    def ok(self) -> bool:
        return not self.problems


def graspable_width_m(robot_cfg: RobotConfig) -> float:
    """Widest face a grasp may close across (72 mm for the 2F-85 with 5 mm clearance)."""
    g = robot_cfg.gripper
    return (g.stroke_mm[1] - 2.0 * g.clearance_mm - NOISE_MARGIN_MM) / 1000.0


def fit_problems(
    item: ItemSpec, catalogue: ItemCatalogue, robot_cfg: RobotConfig, world_cfg: WorldConfig
) -> list[str]:
    """The shelf / gripper rules of the item's level it breaks (pure geometry).

    Every pose: height under the board above (less :data:`LIFT_MARGIN_M`), depth within
    the board. Level 1: upright only, at most the graspable width across the face (y).
    Level 2: that across the face upright and across the narrow horizontal side lying.
    Level 3: some horizontal side within the graspable width. The level's items must
    still fit the board row together.
    """
    shelf, grip = world_cfg.shelf, graspable_width_m(robot_cfg)
    tops = shelf.board_tops
    k = shelf.grasp_board
    ceiling = tops[k + 1] - shelf.board_thickness if k + 1 < len(tops) else shelf.height
    free = ceiling - shelf.grasp_board_top - LIFT_MARGIN_M
    out = []
    for pose in item.poses:
        lo, hi = item_bounds(item, pose_rotation(item, pose), collision_only=True)
        ext = hi - lo
        if ext[2] > free:
            out.append(f"{pose}: {_mm(ext[2])} mm tall, the shelf leaves {_mm(free)} mm")
        if ext[0] > shelf.depth - shelf.board_thickness:
            out.append(f"{pose}: {_mm(ext[0])} mm deep, deeper than the board")
        out += _level_rule(item.level, pose, ext, grip)
    if item.level == 1 and item.poses != ("upright",):
        out.append("level 1 items stand upright only (poses: [upright])")
    if item.level == 3 and not _narrow_somewhere(item, grip):
        out.append(f"level 3: wider than {_mm(grip)} mm in every pose and direction")
    try:
        make_scene(item.level, 0, catalogue, world_cfg)
    except InputError as exc:
        out.append(f"level {item.level} no longer fits the board row: {exc}")
    return out


def _level_rule(level: int, pose: str, ext: np.ndarray, grip: float) -> list[str]:
    if level not in (1, 2):
        return []
    if pose == "upright" and ext[1] > grip:
        return [f"upright: {_mm(ext[1])} mm across the face, the gripper takes {_mm(grip)}"]
    if pose == "lying" and min(ext[0], ext[1]) > grip:
        return [f"lying: {_mm(min(ext[0], ext[1]))} mm across, the gripper takes {_mm(grip)}"]
    return []


def _narrow_somewhere(item: ItemSpec, grip: float) -> bool:
    for pose in item.poses:
        lo, hi = item_bounds(item, pose_rotation(item, pose), collision_only=True)
        if min(hi[0] - lo[0], hi[1] - lo[1]) <= grip:
            return True
    return False


def _mm(v: float) -> str:
    return f"{1000.0 * float(v):.0f}"


def rest(
    item: ItemSpec, robot_cfg: RobotConfig, world_cfg: WorldConfig, pose: str
) -> tuple[Rest, int]:
    """Drop the item alone in ``pose`` with a small :data:`KICK_RAD_S` nudge and simulate
    :data:`REST_S` s: (rest, mask pixels of the item in the robot's left camera
    afterwards)."""
    from lightgrasp.sim.world import SimWorld

    cat = ItemCatalogue((item,))
    scene = make_scene(item.level, 0, cat, world_cfg, items=[item.name], poses={item.name: pose})
    placed = scene.items[0]
    with SimWorld(robot_cfg, world_cfg, cat, scene, settle_s=0.0) as w:
        v = w.item_dadr[item.name]
        w.data.qvel[v + 3 : v + 5] = KICK_RAD_S
        w.step(int(round(REST_S / w.dt)))
        p, q = w.item_pose(item.name)
        _, _, seg = w.camera.render("left")
    drift = float(np.linalg.norm(np.asarray(p) - np.asarray(placed.position)))
    R = matrix_from_quat(np.asarray(placed.quat)).T @ matrix_from_quat(np.asarray(q))
    tilt = math.degrees(math.acos(float(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))))
    return Rest(pose, 1000.0 * drift, tilt), int(np.count_nonzero(seg == 1))


def check_item(
    item: ItemSpec, catalogue: ItemCatalogue, robot_cfg: RobotConfig, world_cfg: WorldConfig
) -> ItemCheck:
    """All the checks of the module docstring; ``catalogue`` includes ``item``."""
    problems = fit_problems(item, catalogue, robot_cfg, world_cfg)
    rests, pixels = [], []
    for pose in item.poses:
        r, px = rest(item, robot_cfg, world_cfg, pose)
        rests.append(r)
        pixels.append(px)
        if not r.stable:
            problems.append(
                f"{pose}: not stable on the board (moved {r.drift_mm:.1f} mm, turned "
                f"{r.tilt_deg:.1f} deg in {REST_S:g} s; limits {MAX_DRIFT_MM:g} mm, "
                f"{MAX_TILT_DEG:g} deg)"
            )
    if min(pixels) == 0:
        problems.append("not visible: an empty mask in the robot camera's test render")
    return ItemCheck(item.name, min(pixels), tuple(rests), tuple(problems))
