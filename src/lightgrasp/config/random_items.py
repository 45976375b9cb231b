"""Procedural catalogues of unseen grocery products (``lightgrasp items random``).

:func:`random_catalogue` draws ``count`` products from the families of
:mod:`lightgrasp.config.item_families`, spread over the benchmark levels in the paper's
proportions (6 : 5 : 5), and returns them in the ``configs/items.yaml`` format: the
same loader validates them, ``--catalogue`` / ``--items-config`` read the written YAML,
and a dataset for a class-agnostic segmenter can be rendered from it. Item names are
``<family>_<nn>`` (e.g. ``bottle_03``), so :func:`family_of` recovers the family from a
name alone (results files carry only names). Every seed gives a new catalogue; the same
seed gives the same one, bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import yaml

from lightgrasp.config.item_families import BUILDERS, FAMILIES, LEVEL_FAMILIES, Drawn
from lightgrasp.config.items import ItemCatalogue, item_catalogue_from_dict
from lightgrasp.config.shapes import _matrix_from_rpy
from lightgrasp.errors import InputError

#: The paper's benchmark sizes per level (6, 5 and 5 items): the default split.
LEVEL_WEIGHTS = {1: 6, 2: 5, 3: 5}
#: Families of the shipped catalogue's items (configs/items.yaml), for per-family reports.
SEEN_FAMILIES = {
    "water_bottle": "bottle",
    "sparkling_can": "can_jar",
    "cereal": "box",
    "egg_toy": "odd",
    "protein_drink": "bottle",
    "soup_can": "can_jar",
    "glass": "can_jar",
    "soap": "box",
    "toothpaste": "box",
    "lotion": "tube",
    "honey": "bottle",
    "conditioner": "bottle",
    "sweet_bag": "pouch",
    "cleaner_spray": "odd",
    "tape": "ring",
    "canned_meat": "box",
}
_YAW_MAX_DEG = 25.0  # the scene's largest yaw jitter (lying items)
_MAX_REDRAWS = 200


@dataclass(frozen=True)
class RandomCatalogue:
    """A drawn catalogue: the items.yaml mapping, the loaded catalogue, the families."""

    seed: int
    data: dict[str, Any]
    catalogue: ItemCatalogue
    families: Mapping[str, str]

    def yaml_text(self) -> str:
        head = (
            f"# lightgrasp procedural item catalogue: seed {self.seed}, "
            f"{len(self.catalogue.items)} items\n"
            "# written by `lightgrasp items random`; ranges and sources in docs/items.md\n"
        )
        return head + yaml.safe_dump(self.data, sort_keys=False, default_flow_style=None, width=96)


def family_of(name: str) -> str:
    """The family of an item name: ``<family>_<nn>`` or a shipped item; else "other"."""
    if name in SEEN_FAMILIES:
        return SEEN_FAMILIES[name]
    head, _, tail = name.rpartition("_")
    return head if head in FAMILIES and tail.isdigit() else "other"


def level_counts(count: int, levels: Sequence[int]) -> dict[int, int]:
    """Split ``count`` items over ``levels`` in the paper's 6 : 5 : 5 proportions
    (largest remainder), at least one per level."""
    levels = tuple(dict.fromkeys(levels))
    if not levels or any(lv not in LEVEL_WEIGHTS for lv in levels):
        raise InputError(f"levels must be among {sorted(LEVEL_WEIGHTS)}, got {list(levels)}")
    if count < len(levels):
        raise InputError(f"need at least one item per level: count {count} < {len(levels)} levels")
    total = sum(LEVEL_WEIGHTS[lv] for lv in levels)
    exact = {lv: count * LEVEL_WEIGHTS[lv] / total for lv in levels}
    out = {lv: max(1, math.floor(x)) for lv, x in exact.items()}
    by_rest = sorted(levels, key=lambda lv: (-(exact[lv] - math.floor(exact[lv])), lv))
    i = 0
    while sum(out.values()) < count:
        out[by_rest[i % len(by_rest)]] += 1
        i += 1
    while sum(out.values()) > count:
        lv = max(out, key=lambda k: out[k])
        out[lv] -= 1
    return out


def row_width_mm(drawn: Drawn, pose: str) -> float:
    """Upper bound of the product's width along the shelf row in ``pose`` (yaw jitter
    included): the rotated bounding box of its upright bounding box."""
    x, y, z = drawn.dims_mm
    R = np.eye(3)
    if pose == "lying":
        rpy = drawn.entry.get("lying_rpy_deg", [90, 0, 0])
        R = np.array(_matrix_from_rpy(*(math.radians(a) for a in rpy)))
    ext = np.abs(R) @ np.array([x, y, z])
    yaws = np.radians(np.linspace(0.0, _YAW_MAX_DEG, 6))
    return float(max(abs(math.cos(t)) * ext[1] + abs(math.sin(t)) * ext[0] for t in yaws))


def _fits(row: Sequence[Drawn], row_length_mm: float, min_gap_mm: float) -> bool:
    need = sum(max(row_width_mm(d, p) for p in d.entry["poses"]) for d in row)
    return need + min_gap_mm * (len(row) - 1) <= row_length_mm


def _draw_level(
    rng: np.random.Generator,
    level: int,
    n: int,
    row_length_mm: float,
    min_gap_mm: float,
    families: Sequence[str] | None = None,
) -> list[Drawn]:
    fams = [f for f in LEVEL_FAMILIES[level] if families is None or f in families]
    order = [fams[i] for i in rng.permutation(len(fams))]
    row = [BUILDERS[order[k % len(order)]](rng, level) for k in range(n)]
    for _ in range(_MAX_REDRAWS):
        if _fits(row, row_length_mm, min_gap_mm):
            return row
        widest = max(range(n), key=lambda k: row_width_mm(row[k], row[k].entry["poses"][0]))
        row[widest] = BUILDERS[row[widest].family](rng, level)
    raise InputError(
        f"{n} level-{level} items do not fit a {row_length_mm:.0f} mm shelf row: draw fewer"
    )


def check_families(families: Sequence[str]) -> tuple[str, ...]:
    """Family names, checked against the generator's families (InputError otherwise)."""
    out = tuple(dict.fromkeys(str(f).strip() for f in families if str(f).strip()))
    unknown = [f for f in out if f not in FAMILIES]
    if unknown or not out:
        raise InputError(
            f"unknown item families {unknown or list(families)}: choose from {list(FAMILIES)}"
        )
    return out


def _levels_served(levels: Sequence[int], families: Sequence[str] | None) -> tuple[int, ...]:
    if families is None:
        return tuple(levels)
    fams = check_families(families)
    served = tuple(lv for lv in levels if set(LEVEL_FAMILIES.get(lv, ())) & set(fams))
    if not served:
        raise InputError(f"families {list(fams)} serve none of the levels {list(levels)}")
    return served


def random_catalogue(
    seed: int,
    count: int,
    *,
    levels: Sequence[int] = (1, 2, 3),
    row_length_m: float = 1.20,
    min_gap_m: float = 0.05,
    families: Sequence[str] | None = None,
) -> RandomCatalogue:
    """Draw ``count`` products for ``levels`` (see the module doc); every level's items
    fit a shelf row of ``row_length_m`` with ``min_gap_m`` between them. ``families``:
    draw only from these (e.g. a training set with some families held out); the levels
    that none of them serves are dropped."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 200:
        raise InputError(f"count must be an integer in [1, 200], got {count!r}")
    if not (row_length_m > 0 and min_gap_m >= 0):
        raise InputError(f"need row_length_m > 0, min_gap_m >= 0: {row_length_m}, {min_gap_m}")
    allowed = None if families is None else check_families(families)
    levels = _levels_served(levels, allowed)
    counts = level_counts(count, levels)
    rng = np.random.default_rng([int(seed), 15])
    items: dict[str, Any] = {}
    family_of_item: dict[str, str] = {}
    serial: dict[str, int] = {}
    for level in sorted(counts):
        row = _draw_level(rng, level, counts[level], row_length_m * 1000, min_gap_m * 1000, allowed)
        for d in row:
            serial[d.family] = serial.get(d.family, 0) + 1
            name = f"{d.family}_{serial[d.family]:02d}"
            items[name] = d.entry
            family_of_item[name] = d.family
    data = {"items": items}
    catalogue = item_catalogue_from_dict(data, source=f"random items (seed {seed})")
    return RandomCatalogue(int(seed), data, catalogue, family_of_item)
