"""Frame seeds, splits and shards: which frame is rendered from which seed, where.

Every frame is rendered from its own seed, so frames are independent of each other and
of the process that renders them. Splits come from disjoint seed ranges: the split is
folded into the seed,

    frame_seed(seed, split, index) = SEED_OFFSET + (3 * seed + SPLITS.index(split)) * SPAN + index

with ``0 <= index < SPAN``: train, val and test of one ``seed`` (and of different
``seed`` values) never share a frame seed. ``SEED_OFFSET`` keeps every dataset seed far
above the benchmark's trial seeds (``seed * 1000 + level * 100 + trial``), so the
benchmark scenes are never training scenes.

A shard ``k/n`` (1 <= k <= n) renders the contiguous slice of frame indices
``[floor((k - 1) * N / n), floor(k * N / n))``; the ``n`` slices cover ``range(N)``
exactly once. File names carry the split and the global frame index, so shards made
on different machines merge by copying their directories into one.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from lightgrasp.errors import InputError

SPLITS: tuple[str, ...] = ("train", "val", "test")
SEED_OFFSET = 1_000_000_000
SPAN = 10_000_000
"""Frame seeds of one (seed, split) pair: at most this many frames per split."""
MAX_SEED = 1000


def check_split(split: str) -> str:
    if split not in SPLITS:
        raise InputError(f"split must be one of {', '.join(SPLITS)}, got {split!r}")
    return split


def check_seed(seed: object) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < MAX_SEED:
        raise InputError(f"seed must be an integer in [0, {MAX_SEED}), got {seed!r}")
    return seed


def check_count(num: object) -> int:
    if isinstance(num, bool) or not isinstance(num, int) or not 0 < num <= SPAN:
        raise InputError(f"the number of frames must be an integer in [1, {SPAN}], got {num!r}")
    return num


def frame_seed(seed: int, split: str, index: int) -> int:
    """The seed of frame ``index`` of ``split`` (see the module docstring)."""
    check_seed(seed)
    check_split(split)
    if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < SPAN:
        raise InputError(f"frame index must be an integer in [0, {SPAN}), got {index!r}")
    return SEED_OFFSET + (3 * seed + SPLITS.index(split)) * SPAN + index


def seed_range(seed: int, split: str) -> range:
    """Every frame seed that ``split`` of ``seed`` can use."""
    start = frame_seed(seed, split, 0)
    return range(start, start + SPAN)


def frame_stem(split: str, index: int) -> str:
    """File name stem of a frame: ``train_000042`` (split + global frame index)."""
    return f"{check_split(split)}_{index:07d}"


_STEM = re.compile(r"^(train|val|test)_(\d{7})$")


def parse_stem(stem: str) -> tuple[str, int]:
    m = _STEM.match(stem)
    if not m:
        raise InputError(f"not a dataset frame name: {stem!r} (expected e.g. train_0000042)")
    return m.group(1), int(m.group(2))


@dataclass(frozen=True)
class Shard:
    """Shard ``k`` of ``n`` (1-based)."""

    k: int
    n: int

    def __post_init__(self) -> None:
        if not (isinstance(self.k, int) and isinstance(self.n, int) and 1 <= self.k <= self.n):
            raise InputError(f"shard must be k/n with 1 <= k <= n, got {self.k}/{self.n}")

    def indices(self, num: int) -> range:
        """The frame indices of this shard out of ``num`` frames."""
        check_count(num)
        return range((self.k - 1) * num // self.n, self.k * num // self.n)

    def __str__(self) -> str:
        return f"{self.k}/{self.n}"


def parse_shard(text: str | None) -> Shard:
    """``"2/4"`` -> ``Shard(2, 4)``; ``None`` -> the whole set (``1/1``)."""
    if text is None:
        return Shard(1, 1)
    m = re.fullmatch(r"\s*(\d+)\s*/\s*(\d+)\s*", str(text))
    if not m:
        raise InputError(f"--shard must look like k/n (e.g. 2/4), got {text!r}")
    return Shard(int(m.group(1)), int(m.group(2)))
