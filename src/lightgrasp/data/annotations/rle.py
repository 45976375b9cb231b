"""COCO run-length encoded masks (pure numpy), as pycocotools writes them.

A mask (H, W) is read in column-major (Fortran) order; ``counts`` alternate runs of 0
and 1 starting with 0 (a mask whose first pixel is set starts with a 0-length run).
Uncompressed RLE: ``{"size": [H, W], "counts": [int, ...]}`` (CVAT's COCO 1.0 masks,
``iscrowd: 1``). Compressed RLE: ``counts`` is a string: each count (from the third on,
minus the count two before) in 5-bit groups, least significant first, 0x20 = more
groups follow, 0x10 = sign of the last group, each group + 48 as one ASCII character.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from lightgrasp.errors import InputError


def mask_to_counts(mask: np.ndarray) -> list[int]:
    """Run lengths of the column-major mask, starting with a (maybe empty) run of 0s."""
    flat = np.asarray(mask, bool).reshape(-1, order="F")
    if flat.size == 0:
        return []
    change = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    edges = np.concatenate(([0], change, [flat.size]))
    runs = np.diff(edges).tolist()
    return ([0] + runs) if flat[0] else runs


def counts_to_mask(counts: list[int], height: int, width: int) -> np.ndarray:
    """Inverse of :func:`mask_to_counts` (InputError when the runs do not fill H x W)."""
    c = np.asarray(counts, dtype=np.int64)
    if c.ndim != 1 or np.any(c < 0) or int(c.sum()) != height * width:
        raise InputError(
            f"RLE counts sum to {int(c.sum()) if c.ndim == 1 else '?'}, not {height}x{width}"
        )
    values = np.arange(len(c)) % 2 == 1
    flat = np.repeat(values, c)
    return flat.reshape((height, width), order="F")


def encode_string(counts: list[int]) -> str:
    """pycocotools' compressed ``counts`` string of run lengths."""
    out = []
    for i, n in enumerate(counts):
        x = int(n) - (int(counts[i - 2]) if i > 2 else 0)
        more = True
        while more:
            c = x & 0x1F
            x >>= 5
            more = (x != -1) if (c & 0x10) else (x != 0)
            if more:
                c |= 0x20
            out.append(chr(c + 48))
    return "".join(out)


def decode_string(text: str) -> list[int]:
    """Inverse of :func:`encode_string`."""
    counts: list[int] = []
    p = 0
    while p < len(text):
        x, k, more = 0, 0, True
        while more:
            if p >= len(text):
                raise InputError("compressed RLE string ends inside a count")
            c = ord(text[p]) - 48
            if not 0 <= c < 64:
                raise InputError(f"compressed RLE: bad character {text[p]!r}")
            x |= (c & 0x1F) << (5 * k)
            more = bool(c & 0x20)
            p += 1
            k += 1
            if not more and (c & 0x10):
                x |= -1 << (5 * k)
        if len(counts) > 2:
            x += counts[-2]
        counts.append(x)
    return counts


def decode_rle(rle: Any) -> np.ndarray:
    """A COCO RLE dict (uncompressed or compressed) -> (H, W) bool mask."""
    if not isinstance(rle, dict) or "size" not in rle or "counts" not in rle:
        raise InputError("an RLE mask needs 'size' [H, W] and 'counts'")
    try:
        h, w = (int(v) for v in rle["size"])
    except (TypeError, ValueError):
        raise InputError(f"RLE size must be [H, W], got {rle['size']!r}") from None
    counts = rle["counts"]
    if isinstance(counts, bytes):
        counts = counts.decode("ascii")
    if isinstance(counts, str):
        counts = decode_string(counts)
    return counts_to_mask(list(counts), h, w)


def encode_rle(mask: np.ndarray, *, compressed: bool) -> dict[str, Any]:
    m = np.asarray(mask, bool)
    counts = mask_to_counts(m)
    return {"size": [int(m.shape[0]), int(m.shape[1])],
            "counts": encode_string(counts) if compressed else counts}  # fmt: skip
