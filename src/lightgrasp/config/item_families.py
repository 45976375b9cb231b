"""Builders of procedural grocery products, one per family (see ``docs/items.md``).

Each builder draws one product of its family for a benchmark level from a
``numpy.random.Generator`` and returns a :class:`Drawn`: an entry in the
``configs/items.yaml`` format (millimetres, grams, degrees) and the product's upright
bounding box. Sizes, masses and frictions come from the retail ranges stated in
``docs/items.md``; the levels follow the paper's rules (Level 1 upright and narrow
enough for the 85 mm stroke, Level 2 upright or lying, Level 3 wider than the stroke,
hollow, bag-like or with a limited graspable surface).
"""

from __future__ import annotations

import colorsys
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

Entry = dict[str, Any]
Rng = np.random.Generator

#: The families and the levels each can be drawn for.
LEVEL_FAMILIES: dict[int, tuple[str, ...]] = {
    1: ("box", "can_jar", "bottle"),
    2: ("box", "can_jar", "bottle", "tube"),
    3: ("box", "bottle", "pouch", "ring", "blister", "odd"),
}
FAMILIES = ("box", "can_jar", "bottle", "tube", "pouch", "ring", "blister", "odd")

#: Widest face a front grasp may close across: the 85 mm stroke less 2 x 5 mm
#: clearance, less a few mm of margin for measurement noise.
MAX_GRASP_MM = 72.0

_WORDS = ("FRESH", "BIO", "CLASSIC", "LIGHT", "ZERO", "GOLD", "NATURE", "PURE", "MAX", "DAILY")
_PATTERNS = ("plain", "bands", "stripes", "text", "checker", "dots")


@dataclass(frozen=True)
class Drawn:
    """One drawn product: its items.yaml entry and upright bounding box (x, y, z) mm."""

    family: str
    entry: Entry
    dims_mm: tuple[float, float, float]


def _u(rng: Rng, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def _mm(x: float) -> float:
    return round(float(x), 1)


def _hex(rgb: tuple[float, float, float]) -> str:
    return "#" + "".join(f"{int(round(255 * min(max(c, 0.0), 1.0))):02x}" for c in rgb)


def _colour(rng: Rng, *, light: bool | None = None) -> str:
    h = _u(rng, 0.0, 1.0)
    s = _u(rng, 0.35, 0.95)
    bright = rng.random() < 0.5 if light is None else light
    v = _u(rng, 0.75, 0.98) if bright else _u(rng, 0.25, 0.6)
    return _hex(colorsys.hsv_to_rgb(h, s, v))


def _label(rng: Rng) -> dict[str, Any]:
    pattern = _PATTERNS[int(rng.integers(len(_PATTERNS)))]
    n_col = 1 if pattern in ("text", "plain") else int(rng.integers(1, 3))
    label: dict[str, Any] = {"pattern": pattern, "colors": [_colour(rng) for _ in range(n_col)]}
    if pattern in ("bands", "stripes", "checker", "dots"):
        label["count"] = int(rng.integers(1, 9))
    if rng.random() < 0.6:
        label["text"] = _WORDS[int(rng.integers(len(_WORDS)))]
    return label


def _part(shape: str, size: list[float], pos: list[float], **extra: Any) -> dict[str, Any]:
    part: dict[str, Any] = {"shape": shape, "size_mm": [_mm(s) for s in size]}
    part["pos_mm"] = [_mm(p) for p in pos]
    part.update(extra)
    return part


def _entry(
    kind: str,
    level: int,
    mass_g: float,
    friction: float,
    poses: list[str],
    parts: list[dict[str, Any]],
    rng: Rng,
    **extra: Any,
) -> Entry:
    entry: Entry = {
        "level": level,
        "display_name": kind,
        "mass_g": round(float(np.clip(mass_g, 5.0, 3000.0)), 1),
        "mass_source": "procedural: retail range (docs/items.md)",
        "friction": round(friction, 2),
        "poses": poses,
        "color": _colour(rng),
        "parts": parts,
    }
    entry.update(extra)
    return entry


def _level2_poses(rng: Rng, level: int) -> list[str]:
    return ["upright", "lying"] if level == 2 else ["upright"]


# ------------------------------------------------------------------------ families
def box(rng: Rng, level: int) -> Drawn:
    """Boxes and cartons: cereal, tea, butter, toothpaste, drink cartons, tins of meat."""
    if level == 3:  # face wider than the stroke, shallow enough for a top pinch
        kind, x, y, z, dens = "wide box", _u(rng, 40, 68), _u(rng, 90, 140), _u(rng, 70, 190), 0.5
    else:
        kinds = (
            ("cereal box", (25, 60), (45, MAX_GRASP_MM), (90, 200), 0.25),
            ("tea box", (55, 72), (55, MAX_GRASP_MM), (70, 130), 0.3),
            ("butter block", (30, 36), (60, 70), (105, 125), 1.0),
            ("drink carton", (35, 64), (50, MAX_GRASP_MM), (100, 200), 1.0),
        )
        kind, xr, yr, zr, dens = kinds[int(rng.integers(len(kinds)))]
        x, y, z = _u(rng, *xr), _u(rng, *yr), _u(rng, *zr)
    mass = x * y * z / 1000.0 * dens * _u(rng, 0.8, 1.1)
    body = _part("box", [x, y, z], [0, 0, z / 2], label=_label(rng))
    extra: dict[str, Any] = {}
    if level == 2:
        extra["lying_rpy_deg"] = [90, 0, 0] if rng.random() < 0.5 else [0, -90, 0]
    entry = _entry(kind, level, mass, _u(rng, 0.45, 0.65), _level2_poses(rng, level), [body], rng)
    entry.update(extra)
    return Drawn("box", entry, (x, y, z))


_CANS = (  # (diameter, height) mm of common cans, jittered a few per cent
    ("330 ml can", 66.0, 115.0),
    ("250 ml slim can", 53.0, 134.0),
    ("500 ml can", 66.0, 168.0),
    ("400 g food tin", 73.0, 110.0),
    ("soup can", 66.0, 101.0),
)


def can_jar(rng: Rng, level: int) -> Drawn:
    """Cans (drinks, food tins) and jars with a lid."""
    if rng.random() < 0.6:
        kind, d0, h0 = _CANS[int(rng.integers(len(_CANS)))]
        d, h = min(d0 * _u(rng, 0.97, 1.03), MAX_GRASP_MM), h0 * _u(rng, 0.97, 1.03)
        vol = math.pi * (d / 2) ** 2 * h / 1000.0
        mass = vol * _u(rng, 0.85, 0.95) + 15.0
        parts = [
            _part("cylinder", [d, h], [0, 0, h / 2], label=_label(rng)),
            _part("cylinder", [d * 0.82, 2], [0, 0, h + 1], color="#d0d0d0", visual_only=True),
        ]
        top = h + 2
        friction = _u(rng, 0.4, 0.55)
    else:
        kind = "jar"
        d, h = _u(rng, 55, MAX_GRASP_MM - 3), _u(rng, 70, 135)
        lid_h = _u(rng, 10, 16)
        vol = math.pi * (d / 2) ** 2 * h / 1000.0
        mass = vol * 0.85 * _u(rng, 0.9, 1.3) + _u(rng, 120, 250)
        parts = [
            _part("cylinder", [d, h], [0, 0, h / 2], label=_label(rng)),
            _part("cylinder", [d + 2, lid_h], [0, 0, h + lid_h / 2], color=_colour(rng)),
        ]
        top = h + lid_h
        friction = _u(rng, 0.45, 0.6)
    entry = _entry(kind, level, mass, friction, _level2_poses(rng, level), parts, rng)
    return Drawn("can_jar", entry, (d + 2, d + 2, top))


def bottle(rng: Rng, level: int) -> Drawn:
    """Bottles with a shoulder, neck and cap; Level 3: a flat bottle wider than the stroke."""
    if level == 3:
        x, y, z = _u(rng, 40, 62), _u(rng, 88, 112), _u(rng, 140, 185)
        cap_w, cap_h = _u(rng, 25, 35), _u(rng, 15, 25)
        mass = x * y * z / 1000.0 * _u(rng, 0.75, 0.95) + 30.0
        parts = [
            _part("box", [x, y, z], [0, 0, z / 2], label=_label(rng)),
            _part("box", [cap_w, cap_w * 1.4, cap_h], [0, 0, z + cap_h / 2], color=_colour(rng)),
        ]
        entry = _entry("flat bottle", 3, mass, _u(rng, 0.5, 0.65), ["upright"], parts, rng)
        return Drawn("bottle", entry, (x, y, z + cap_h))
    d, body_h = _u(rng, 50, MAX_GRASP_MM - 2), _u(rng, 90, 190)
    shoulder = d * _u(rng, 0.5, 0.8)
    neck_d, neck_h = _u(rng, 24, 30), _u(rng, 10, 28)
    cap_d, cap_h = neck_d + _u(rng, 2, 5), _u(rng, 10, 20)
    vol = math.pi * (d / 2) ** 2 * (body_h + shoulder / 3) / 1000.0
    mass = vol * _u(rng, 0.9, 1.05) + _u(rng, 15, 30)
    z_neck = body_h + shoulder / 2 - 2
    parts = [
        _part("cylinder", [d, body_h], [0, 0, body_h / 2], label=_label(rng)),
        _part("ellipsoid", [d, d, shoulder], [0, 0, body_h]),
        _part("cylinder", [neck_d, neck_h], [0, 0, z_neck + neck_h / 2]),
        _part("cylinder", [cap_d, cap_h], [0, 0, z_neck + neck_h + cap_h / 2], color=_colour(rng)),
    ]
    top = z_neck + neck_h + cap_h
    kind = f"{round(vol / 10) * 10:.0f} ml bottle"
    entry = _entry(kind, level, mass, _u(rng, 0.45, 0.65), _level2_poses(rng, level), parts, rng)
    return Drawn("bottle", entry, (d, d, top))


def tube(rng: Rng, level: int) -> Drawn:
    """Squeeze tubes (toothpaste, cream), a flattened body with a cap on top."""
    x, y, z = _u(rng, 26, 38), _u(rng, 40, 60), _u(rng, 110, 185)
    cap_d, cap_h = _u(rng, 24, min(34, y - 6)), _u(rng, 12, 24)
    mass = x * y * z / 1000.0 * _u(rng, 0.6, 0.9) + 10.0
    parts = [
        _part("box", [x, y, z], [0, 0, z / 2], label=_label(rng)),
        _part("cylinder", [cap_d, cap_h], [0, 0, z + cap_h / 2], color=_colour(rng)),
    ]
    entry = _entry(
        "tube",
        level,
        mass,
        _u(rng, 0.5, 0.7),
        _level2_poses(rng, level),
        parts,
        rng,
        lying_rpy_deg=[0, -90, -90 if rng.random() < 0.5 else 90],
    )
    return Drawn("tube", entry, (x, y, z + cap_h))


def pouch(rng: Rng, level: int) -> Drawn:
    """Stand-up pouches and bags (rigid approximation) with a thin sealed top seam."""
    x, y, z = _u(rng, 35, 60), _u(rng, 100, 165), _u(rng, 90, 150)
    dome, seam_h = _u(rng, 0.45, 0.6) * z, _u(rng, 25, 40)
    mass = x * y * z / 1000.0 * _u(rng, 0.2, 0.45)
    top = z + dome * 0.4
    parts = [
        _part("box", [x, y, z], [0, 0, z / 2], label=_label(rng)),
        _part("ellipsoid", [x, y, dome], [0, 0, z]),
        _part("box", [_u(rng, 6, 10), y - 4, seam_h], [0, 0, top + seam_h / 2 - 6]),
    ]
    entry = _entry(
        "stand-up pouch",
        level,
        mass,
        _u(rng, 0.6, 0.8),
        ["upright"],
        parts,
        rng,
        rigid_approximation=True,
    )
    return Drawn("pouch", entry, (x, y, top + seam_h - 6))


def ring(rng: Rng, level: int) -> Drawn:
    """Rolls of tape (76 mm core) and other rings, on their edge or flat."""
    if rng.random() < 0.5:
        kind, od = "tape roll", _u(rng, 95, 125)
        idm, w = 76.0 * _u(rng, 0.99, 1.01), float(rng.choice([19.0, 25.0, 38.0, 48.0]))
    else:
        kind, od = "ring", _u(rng, 80, 125)
        idm, w = od * _u(rng, 0.4, 0.65), _u(rng, 25, 45)
    vol = math.pi * ((od / 2) ** 2 - (idm / 2) ** 2) * w / 1000.0
    mass = vol * _u(rng, 0.9, 1.3)
    flat = rng.random() < 0.35
    part = _part(
        "ring",
        [od, idm, w],
        [0, 0, od / 2 + 0.5],
        segments=16,
        rpy_deg=[0, 90, 0],
        label=_label(rng),
    )
    poses = ["lying", "upright"] if flat else ["upright", "lying"]
    friction = _u(rng, 0.55, 0.7)
    entry = _entry(kind, level, mass, friction, poses, [part], rng, lying_rpy_deg=[0, 90, 0])
    return Drawn("ring", entry, (w, od, od))


def blister(rng: Rng, level: int) -> Drawn:
    """Blister packs lying flat: a thin card with a clear bubble, pinched on the bubble."""
    cx, cy, ct = _u(rng, 90, 150), _u(rng, 70, 120), _u(rng, 2.5, 4.0)
    bx, by, bz = _u(rng, 30, min(65, cx - 20)), _u(rng, 25, min(60, cy - 20)), _u(rng, 18, 35)
    mass = cx * cy * ct / 1000.0 * 0.7 + bx * by * bz / 1000.0 * _u(rng, 0.1, 0.35)
    parts = [
        _part("box", [cx, cy, ct], [0, 0, ct / 2], label=_label(rng)),
        _part("box", [bx, by, bz], [0, 0, ct + bz / 2], color="#e8f4ff"),
    ]
    entry = _entry("blister pack", level, mass, _u(rng, 0.45, 0.6), ["upright"], parts, rng)
    return Drawn("blister", entry, (cx, cy, ct + bz))


def odd(rng: Rng, level: int) -> Drawn:
    """Odd shapes: a trigger spray (wide head) or a bottle with a side handle."""
    x, y, z = _u(rng, 50, 65), _u(rng, 60, 70), _u(rng, 150, 200)
    if rng.random() < 0.5:
        head_y, head_z = _u(rng, 95, 120), _u(rng, 40, 55)
        off = _u(rng, 10, 20)
        z_head = z + 22 + head_z / 2
        parts = [
            _part("box", [x, y, z], [0, 0, z / 2], label=_label(rng)),
            _part("cylinder", [28, 24], [0, 0, z + 12], color="#ffffff"),
            _part("box", [_u(rng, 40, 52), head_y, head_z], [0, off, z_head], color=_colour(rng)),
            _part("box", [14, 12, 40], [0, off + head_y / 2 - 8, z_head - head_z / 2 - 16]),
        ]
        kind, top, width = "trigger spray", z + 22 + head_z, max(y, head_y + 2 * off)
    else:
        hz = z * _u(rng, 0.35, 0.45)
        hy = _u(rng, 25, 35)
        z_h = z - hz / 2 - 10
        parts = [
            _part("box", [x, y, z], [0, 0, z / 2], label=_label(rng)),
            _part("cylinder", [32, 20], [0, 0, z + 10], color=_colour(rng)),
            _part("box", [14, 10, hz], [0, y / 2 + hy - 5, z_h]),
            _part("box", [14, hy, 10], [0, y / 2 + hy / 2, z_h + hz / 2 - 5]),
            _part("box", [14, hy, 10], [0, y / 2 + hy / 2, z_h - hz / 2 + 5]),
        ]
        kind, top, width = "handle bottle", z + 20, y + 2 * hy
    mass = x * y * z / 1000.0 * _u(rng, 0.7, 0.95) + 40.0
    entry = _entry(kind, level, mass, _u(rng, 0.5, 0.65), ["upright"], parts, rng)
    return Drawn("odd", entry, (x, width, top))


BUILDERS: dict[str, Callable[[Rng, int], Drawn]] = {
    "box": box,
    "can_jar": can_jar,
    "bottle": bottle,
    "tube": tube,
    "pouch": pouch,
    "ring": ring,
    "blister": blister,
    "odd": odd,
}
