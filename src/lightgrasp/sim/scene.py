"""The placement generator: which items stand where on the grasp board.

``make_scene(level, seed, catalogue, world_cfg)`` is pure and deterministic: one
``numpy.random.default_rng(seed)`` drives every random choice, in a fixed order, so the
same seed gives the same scene bit for bit. Items stand in a row on the grasp board,
left to right as the robot sees them (from world +y to -y), at least ``row.min_gap``
apart (footprint to footprint), with random extra gaps, a random row shift, small depth
and yaw jitter and, for Level 2, random upright / lying poses (at least one of each
when the items allow it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from lightgrasp.config.items import ItemCatalogue, ItemSpec
from lightgrasp.config.world import WorldConfig
from lightgrasp.errors import InputError
from lightgrasp.geometry import matrix_from_rpy, rot_z
from lightgrasp.sim.shapes import item_bounds, matrix_from_quat, quat_from_matrix

RANDOM_POSE_LEVELS = (2,)
"""Levels whose items get a random pose from their allowed ``poses``."""

DROP_HEIGHT = 0.0005
"""Items are placed this far above the board and settle onto it."""


@dataclass(frozen=True)
class PlacedItem:
    """One item's initial pose in the world (the item frame origin, MuJoCo quat w-x-y-z).

    ``footprint`` is the world-axis bounding box on the board: (x_min, x_max, y_min,
    y_max).
    """

    name: str
    pose: str
    position: tuple[float, float, float]
    quat: tuple[float, float, float, float]
    yaw: float
    footprint: tuple[float, float, float, float]

    @property
    def rotation(self) -> np.ndarray:
        return matrix_from_quat(np.asarray(self.quat))


@dataclass(frozen=True)
class SceneSpec:
    level: int
    seed: int
    items: tuple[PlacedItem, ...]
    board_top_z: float

    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.items)

    def get(self, name: str) -> PlacedItem:
        for p in self.items:
            if p.name == name:
                return p
        raise InputError(f"item {name!r} is not in the scene (items: {', '.join(self.names())})")


def pose_rotation(item: ItemSpec, pose: str, yaw: float = 0.0) -> np.ndarray:
    """World rotation of ``item`` in ``pose`` ("upright" or "lying") turned by ``yaw``."""
    if pose == "upright":
        R = np.eye(3)
    elif pose == "lying":
        R = matrix_from_rpy(*item.lying_rpy)
    else:
        raise InputError(f"pose must be 'upright' or 'lying', got {pose!r}")
    return rot_z(yaw) @ R


def _choose_poses(
    specs: Sequence[ItemSpec],
    level: int,
    rng: np.random.Generator,
    forced: Mapping[str, str],
) -> list[str]:
    draws = rng.random(len(specs))  # always drawn: the stream does not depend on level
    poses = []
    for spec, u in zip(specs, draws, strict=True):
        if spec.name in forced:
            pose = forced[spec.name]
            if pose not in spec.poses:
                raise InputError(
                    f"item {spec.name!r} does not allow pose {pose!r} (allowed: {list(spec.poses)})"
                )
        elif level in RANDOM_POSE_LEVELS:
            pose = spec.poses[min(int(u * len(spec.poses)), len(spec.poses) - 1)]
        else:
            pose = spec.poses[0]
        poses.append(pose)
    flip = int(rng.integers(0, 1 << 30))
    if level in RANDOM_POSE_LEVELS:
        free = [i for i, s in enumerate(specs) if s.name not in forced and len(s.poses) > 1]
        for wanted in ("upright", "lying"):
            if wanted not in poses:
                cands = [i for i in free if wanted in specs[i].poses]
                if cands:
                    poses[cands[flip % len(cands)]] = wanted
                    free.remove(cands[flip % len(cands)])
    return poses


def make_scene(
    level: int,
    seed: int,
    catalogue: ItemCatalogue,
    world_cfg: WorldConfig,
    *,
    items: Sequence[str] | None = None,
    poses: Mapping[str, str] | None = None,
) -> SceneSpec:
    """Place the items of ``level`` (or ``items``, in that order) on the grasp board.

    ``poses`` forces the pose of some items ({name: "upright" | "lying"}). Raises
    :class:`InputError` when the items do not fit on the board row.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    specs = _scene_specs(level, catalogue, items)
    forced = dict(poses or {})
    for name in forced:
        if name not in {s.name for s in specs}:
            raise InputError(f"poses names {name!r}, which is not among the scene's items")
    rng = np.random.default_rng(int(seed))
    row = world_cfg.shelf.row

    chosen = _choose_poses(specs, level, rng, forced)
    yaw_u = rng.uniform(-1.0, 1.0, size=len(specs))
    gap_u = rng.uniform(0.0, 1.0, size=max(len(specs) - 1, 0))
    shift_u = float(rng.uniform(-1.0, 1.0))
    depth_u = rng.uniform(-1.0, 1.0, size=len(specs))

    yaws = [
        float(u) * (row.lying_yaw if pose == "lying" else row.yaw_jitter)
        for pose, u in zip(chosen, yaw_u, strict=True)
    ]
    rotations = [
        pose_rotation(spec, pose, yaw) for spec, pose, yaw in zip(specs, chosen, yaws, strict=True)
    ]
    bounds = [item_bounds(spec, R) for spec, R in zip(specs, rotations, strict=True)]
    widths = np.array([hi[1] - lo[1] for lo, hi in bounds])
    extras, y_left = _row_layout(widths, gap_u, shift_u, world_cfg)
    placed = _place_row(
        specs, chosen, rotations, bounds, yaws, widths, extras, y_left, depth_u, world_cfg
    )
    return SceneSpec(
        level=int(level),
        seed=int(seed),
        items=tuple(placed),
        board_top_z=world_cfg.shelf.grasp_board_top,
    )


def _scene_specs(
    level: int, catalogue: ItemCatalogue, items: Sequence[str] | None
) -> list[ItemSpec]:
    """The scene's items: the level's catalogue entries, or the named ones in order."""
    if items is None:
        return list(catalogue.level(level))
    if not items:
        raise InputError("items must name at least one item")
    if len(set(items)) != len(items):
        raise InputError(f"items must be distinct, got {list(items)}")
    return [catalogue.get(n) for n in items]


def _row_layout(
    widths: np.ndarray, gap_u: np.ndarray, shift_u: float, world_cfg: WorldConfig
) -> tuple[np.ndarray, float]:
    """Extra gaps between the items and the y of the row's left edge (+y end)."""
    shelf = world_cfg.shelf
    row = shelf.row
    n = len(widths)
    tight = float(widths.sum() + row.min_gap * (n - 1))
    if tight > row.length:
        raise InputError(
            f"the {n} items need {tight:.3f} m of board but the row is "
            f"{row.length:.3f} m long (shelf.row.length in the world config)"
        )
    extras = gap_u * row.extra_gap
    if tight + extras.sum() > row.length:
        extras *= (row.length - tight) / extras.sum()
    total = tight + float(extras.sum())
    max_shift = min(row.shift, 0.5 * (row.length - total))
    return extras, shelf.center_y + 0.5 * total + shift_u * max_shift


def _place_row(
    specs: Sequence[ItemSpec],
    chosen: Sequence[str],
    rotations: Sequence[np.ndarray],
    bounds: Sequence[tuple[np.ndarray, np.ndarray]],
    yaws: Sequence[float],
    widths: np.ndarray,
    extras: np.ndarray,
    y_left: float,
    depth_u: np.ndarray,
    world_cfg: WorldConfig,
) -> list[PlacedItem]:
    """Items side by side from ``y_left`` towards -y, each at its drop height."""
    shelf = world_cfg.shelf
    row = shelf.row
    x_front, x_back = shelf.front_x, shelf.front_x + shelf.depth - shelf.board_thickness
    placed = []
    y_cursor = y_left
    for i, (spec, pose, R, (lo, hi)) in enumerate(
        zip(specs, chosen, rotations, bounds, strict=True)
    ):
        depth = hi[0] - lo[0]
        x_c = x_front + row.setback + float(depth_u[i]) * row.depth_jitter
        x_c = float(np.clip(x_c, x_front + 0.5 * depth + 0.005, x_back - 0.5 * depth))
        y_hi, y_lo = y_cursor, y_cursor - widths[i]
        y_c = 0.5 * (y_hi + y_lo)
        pos = (
            x_c - 0.5 * (lo[0] + hi[0]),
            y_c - 0.5 * (lo[1] + hi[1]),
            shelf.grasp_board_top + DROP_HEIGHT - lo[2],
        )
        q = quat_from_matrix(R)
        placed.append(
            PlacedItem(
                name=spec.name,
                pose=pose,
                position=tuple(float(v) for v in pos),  # type: ignore[arg-type]
                quat=tuple(float(v) for v in q),  # type: ignore[arg-type]
                yaw=yaws[i],
                footprint=(x_c - 0.5 * depth, x_c + 0.5 * depth, float(y_lo), float(y_hi)),
            )
        )
        if i < len(extras):
            y_cursor = y_lo - row.min_gap - float(extras[i])
    return placed
