"""What stands where in one dataset frame (pure: a seeded generator in, placements out).

The grasp-board row is either one benchmark level's item set (probability
``scene.level_prob``) or a random subset of the catalogue in a random order, with
random upright / lying poses, sometimes with unlabelled distractor shapes mixed in;
sometimes more catalogue items stand on the board below. Placement itself is the
simulator's own :func:`lightgrasp.sim.make_scene` (spacing, jitter, footprints); items
that do not fit on the row are dropped from its end until they do.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from lightgrasp.config.items import ItemCatalogue
from lightgrasp.config.world import WorldConfig
from lightgrasp.data.config import SceneRandomConfig
from lightgrasp.errors import InputError
from lightgrasp.sim import PlacedItem, make_scene


@dataclass(frozen=True)
class Composition:
    """The placed objects of one frame: ``row`` on the grasp board, ``lower`` on the board
    below (both catalogue items and distractors carry their names)."""

    row: tuple[PlacedItem, ...]
    lower: tuple[PlacedItem, ...]
    level: int | None  # the benchmark level whose set the row is, else None

    @property
    def placed(self) -> tuple[PlacedItem, ...]:
        return self.row + self.lower


def _count(rng: np.random.Generator, lo_hi: tuple[int, int], cap: int) -> int:
    lo, hi = lo_hi
    return min(int(rng.integers(lo, hi + 1)), cap)


def _poses(
    rng: np.random.Generator, names: list[str], catalogue: ItemCatalogue, lying_prob: float
) -> dict[str, str]:
    draws = rng.random(len(names))
    poses = {}
    for name, u in zip(names, draws, strict=True):
        allowed = catalogue.get(name).poses
        poses[name] = "lying" if ("lying" in allowed and u < lying_prob) else allowed[0]
    return poses


def _place(
    names: list[str],
    poses: dict[str, str],
    seed: int,
    catalogue: ItemCatalogue,
    world_cfg: WorldConfig,
) -> tuple[PlacedItem, ...]:
    """make_scene on the grasp board, dropping items from the end until they fit."""
    names = list(names)
    while names:
        try:
            scene = make_scene(
                1,
                seed,
                catalogue,
                world_cfg,
                items=names,
                poses={n: poses[n] for n in names},
            )
            return scene.items
        except InputError:
            if len(names) == 1:
                raise
            names = names[:-1]
    return ()


def compose_frame(
    rng: np.random.Generator,
    seed: int,
    *,
    cfg: SceneRandomConfig,
    items: ItemCatalogue,
    distractors: ItemCatalogue,
    world_cfg: WorldConfig,
) -> Composition:
    """Draw one frame's objects. ``items`` are the labelled catalogue, ``distractors``
    the unlabelled shapes; ``seed`` seeds the placements (``make_scene``)."""
    every = ItemCatalogue(items.items + distractors.items)
    names = list(items.names())
    levels = sorted({i.level for i in items.items})
    # every draw happens in a fixed order whatever the branch: streams stay aligned
    u_level, u_lower, u_distract = rng.random(3)
    level = int(levels[int(rng.integers(0, len(levels)))])
    order = [names[i] for i in rng.permutation(len(names))]
    n_row = _count(rng, cfg.row_items, len(names))
    n_lower = _count(rng, cfg.lower_board_items, len(names))
    n_distract = _count(rng, cfg.distractors, len(distractors.items) or 1)
    d_order = [distractors.names()[i] for i in rng.permutation(len(distractors.items))]
    d_slots = rng.random(max(n_distract, 1))

    if u_level < cfg.level_prob:
        row = [i.name for i in items.level(level)]
        row_level: int | None = level
    else:
        row = order[:n_row]
        row_level = None
    rest = [n for n in order if n not in row]
    lower = rest[:n_lower] if (u_lower < cfg.lower_board_prob and rest) else []
    if u_distract < cfg.distractor_prob and distractors.items:
        for d, u in zip(d_order[:n_distract], d_slots, strict=False):
            row.insert(int(u * (len(row) + 1)), d)
    poses = _poses(rng, row + lower, every, cfg.lying_prob)
    placed_row = _place(row, poses, seed, every, world_cfg)
    placed_lower: tuple[PlacedItem, ...] = ()
    shelf = world_cfg.shelf
    if lower and shelf.grasp_board > 0:
        dz = shelf.board_tops[shelf.grasp_board - 1] - shelf.grasp_board_top
        on_grasp = _place(lower, poses, seed + 1, every, world_cfg)
        placed_lower = tuple(
            replace(p, position=(p.position[0], p.position[1], p.position[2] + dz))
            for p in on_grasp
        )
    return Composition(row=placed_row, lower=placed_lower, level=row_level)
