"""The item catalogue (``configs/items.yaml``) as frozen dataclasses.

Units in the YAML: millimetres, grams and degrees (the keys say so); the dataclasses
hold metres, kilograms and radians. Every size is a *full* real-world dimension:

- ``box``: ``size_mm: [x, y, z]``;
- ``cylinder``: ``size_mm: [diameter, height]`` (axis along the part's z);
- ``capsule``: ``size_mm: [diameter, total_length]`` (axis along z);
- ``ellipsoid``: ``size_mm: [x, y, z]``;
- ``sphere``: ``size_mm: [diameter]``;
- ``ring``: ``size_mm: [outer_diameter, inner_diameter, width]`` (axis along z), expanded
  here into ``segments`` boxes (a hollow roll of tape).

Item frame (upright pose): origin at the centre of the item's bottom, z up, x pointing
into the shelf (away from the robot), y to the robot's left; the camera sees the y-z
face. ``lying_rpy_deg`` is the rotation (UR roll-pitch-yaw, R = Rz Ry Rx) that lays
the item down; its default rolls it 90 degrees about x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lightgrasp.config.loader import ConfigReader, load_yaml
from lightgrasp.errors import ConfigError, InputError

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "items.yaml"

SHAPES = ("box", "cylinder", "capsule", "ellipsoid", "sphere", "ring")
POSES = ("upright", "lying")
PATTERNS = ("plain", "bands", "stripes", "text", "checker", "dots")
APPROACHES = ("front", "top")
_N_SIZE = {"box": 3, "cylinder": 2, "capsule": 2, "ellipsoid": 3, "sphere": 1, "ring": 3}

RGBA = tuple[float, float, float, float]


def default_items_path() -> Path:
    """Path of the shipped ``configs/items.yaml`` (source checkout)."""
    return _DEFAULT


@dataclass(frozen=True)
class LabelSpec:
    """A procedural label texture: ``pattern`` drawn in ``colors`` over the part colour."""

    pattern: str
    colors: tuple[RGBA, ...]
    text: str
    count: int


@dataclass(frozen=True)
class ShapePart:
    """One primitive of an item, in the item frame (metres, radians).

    ``size`` holds MuJoCo half-sizes: box (hx, hy, hz), cylinder (r, half_height),
    capsule (r, half_cylinder_length), ellipsoid (rx, ry, rz), sphere (r,).
    ``ring`` parts never appear here: the loader expands them into boxes.
    """

    shape: str
    size: tuple[float, ...]
    pos: tuple[float, float, float]
    rpy: tuple[float, float, float]
    rgba: RGBA
    label: LabelSpec | None
    collide: bool
    friction: float | None


@dataclass(frozen=True)
class GraspHint:
    """Known-in-advance grasp metadata (the paper's "object metadata stored per class").

    ``point`` is in the item frame (metres); the fingers close along the item's
    ``close_axis`` across ``width`` metres; ``approach`` is "front" (tool z along the
    item +x, horizontal) or "top" (tool z down).
    """

    name: str
    approach: str
    point: tuple[float, float, float]
    close_axis: str
    width: float
    note: str


@dataclass(frozen=True)
class ItemSpec:
    name: str
    display_name: str
    level: int
    mass_kg: float
    mass_source: str
    poses: tuple[str, ...]
    lying_rpy: tuple[float, float, float]
    friction: float
    parts: tuple[ShapePart, ...]
    grasp_hints: tuple[GraspHint, ...]
    rigid_approximation: bool
    notes: str

    @property
    def collision_parts(self) -> tuple[ShapePart, ...]:
        return tuple(p for p in self.parts if p.collide)


@dataclass(frozen=True)
class ItemCatalogue:
    items: tuple[ItemSpec, ...]

    def names(self) -> tuple[str, ...]:
        return tuple(i.name for i in self.items)

    def masses_kg(self) -> dict[str, float]:
        """Item name -> mass (kg), for the task's grip force."""
        return {item.name: item.mass_kg for item in self.items}

    def get(self, name: str) -> ItemSpec:
        for item in self.items:
            if item.name == name:
                return item
        raise InputError(f"unknown item {name!r} (known: {', '.join(self.names())})")

    def level(self, level: int) -> tuple[ItemSpec, ...]:
        """The items of one benchmark level, in catalogue order (left to right)."""
        found = tuple(i for i in self.items if i.level == level)
        if not found:
            levels = sorted({i.level for i in self.items})
            raise InputError(f"no items for level {level} (levels: {levels})")
        return found


def load_item_catalogue(path: str | Path | None = None) -> ItemCatalogue:
    """Load and validate an item YAML (default: the shipped ``configs/items.yaml``)."""
    p = Path(path) if path is not None else _DEFAULT
    return item_catalogue_from_dict(load_yaml(p), source=str(p))


def item_catalogue_from_dict(data: dict[str, Any], *, source: str = "items") -> ItemCatalogue:
    top = ConfigReader(data, source=source)
    raw_items = top.raw("items")
    top.done()
    if not isinstance(raw_items, dict) or not raw_items:
        raise ConfigError(f"{source}: items: expected a non-empty mapping of item names")
    items = []
    for name, body in raw_items.items():
        if not isinstance(name, str) or not name.isidentifier():
            raise ConfigError(f"{source}: items: item names must be identifiers, got {name!r}")
        items.append(_item(name, ConfigReader(body, f"items.{name}", source), source))
    return ItemCatalogue(tuple(items))


def _color(r: ConfigReader, name: str, default: Any = ...) -> RGBA:
    v = r.raw(name, default)
    return parse_color(v, lambda msg: r.error(name, msg))


def parse_color(v: Any, error: Any = None) -> RGBA:
    """``"#rrggbb"``, ``"#rrggbbaa"`` or 3-4 numbers in [0, 1] -> RGBA floats."""

    def fail(msg: str) -> Exception:
        return error(msg) if error is not None else InputError(msg)

    if isinstance(v, str):
        s = v.lstrip("#")
        if len(s) not in (6, 8) or any(c not in "0123456789abcdefABCDEF" for c in s):
            raise fail(f"expected a colour '#rrggbb', got {v!r}")
        vals = [int(s[i : i + 2], 16) / 255.0 for i in range(0, len(s), 2)]
    elif isinstance(v, list | tuple) and len(v) in (3, 4):
        if not all(isinstance(x, int | float) and not isinstance(x, bool) for x in v):
            raise fail(f"expected colour numbers in [0, 1], got {v!r}")
        vals = [float(x) for x in v]
        if not all(0.0 <= x <= 1.0 for x in vals):
            raise fail(f"colour values must be in [0, 1], got {v!r}")
    else:
        raise fail(f"expected a colour '#rrggbb' or [r, g, b(, a)], got {v!r}")
    if len(vals) == 3:
        vals.append(1.0)
    return (vals[0], vals[1], vals[2], vals[3])


def _rpy(r: ConfigReader, name: str, default: Any) -> tuple[float, float, float]:
    a, b, c = r.numbers(name, default, length=3, lo=-360.0, hi=360.0)
    return (math.radians(a), math.radians(b), math.radians(c))


def _label(r: ConfigReader) -> LabelSpec:
    pattern = r.string("pattern", choices=PATTERNS)
    raw_colors = r.raw("colors", [])
    if not isinstance(raw_colors, list):
        raise r.error("colors", f"expected a list of colours, got {raw_colors!r}")
    colors = tuple(
        parse_color(c, lambda msg, i=i: r.error(f"colors[{i}]", msg))
        for i, c in enumerate(raw_colors)
    )
    if pattern != "plain" and not colors:
        raise r.error("colors", f"pattern {pattern!r} needs at least one colour")
    label = LabelSpec(
        pattern=pattern,
        colors=colors,
        text=r.string("text", ""),
        count=r.integer("count", 3, lo=1, hi=64),
    )
    r.done()
    return label


def _parts(r: ConfigReader, inherited_rgba: RGBA) -> list[ShapePart]:
    shape = r.string("shape", choices=SHAPES)
    size_mm = r.numbers("size_mm", length=_N_SIZE[shape], lo=0.5, hi=2000.0)
    pos = tuple(x / 1000.0 for x in r.numbers("pos_mm", [0, 0, 0], length=3, lo=-2000, hi=2000))
    rpy = _rpy(r, "rpy_deg", [0, 0, 0])
    rgba = _color(r, "color", list(inherited_rgba))
    label = _label(r.section("label")) if r.has("label") else None
    collide = not r.boolean("visual_only", False)
    friction = r.number("friction", None, lo=0.0, hi=3.0) if r.has("friction") else None
    segments = r.integer("segments", 16, lo=6, hi=64) if shape == "ring" else 0
    r.done()
    half = [s / 2000.0 for s in size_mm]
    p3 = (pos[0], pos[1], pos[2])
    if shape == "ring":
        return _ring(r, half, segments, p3, rpy, rgba, label, collide, friction)
    if shape == "cylinder" or shape == "capsule":
        size: tuple[float, ...] = (
            (half[0], half[1]) if shape == "cylinder" else (half[0], half[1] - half[0])
        )
        if shape == "capsule" and size[1] <= 0.0:
            raise r.error("size_mm", "capsule total length must exceed its diameter")
    else:
        size = tuple(half)
    return [ShapePart(shape, size, p3, rpy, rgba, label, collide, friction)]


def _ring(
    r: ConfigReader,
    half: list[float],
    segments: int,
    pos: tuple[float, float, float],
    rpy: tuple[float, float, float],
    rgba: RGBA,
    label: LabelSpec | None,
    collide: bool,
    friction: float | None,
) -> list[ShapePart]:
    """A hollow ring (axis along the part z) as ``segments`` boxes around the axis."""
    r_out, r_in, half_w = half
    if r_in >= r_out:
        raise r.error("size_mm", "ring inner diameter must be smaller than the outer one")
    wall = r_out - r_in
    r_mid = 0.5 * (r_out + r_in)
    tangential = r_out * math.tan(math.pi / segments)  # half length: closes the outside
    R_part = _matrix_from_rpy(*rpy)
    parts = []
    for k in range(segments):
        phi = 2.0 * math.pi * k / segments
        local = (r_mid * math.cos(phi), r_mid * math.sin(phi), 0.0)
        c = [pos[i] + sum(R_part[i][j] * local[j] for j in range(3)) for i in range(3)]
        seg_rpy = _rpy_from_matrix(_matmul(R_part, _matrix_from_rpy(0.0, 0.0, phi)))
        parts.append(
            ShapePart(
                "box",
                (wall / 2.0, tangential, half_w),
                (c[0], c[1], c[2]),
                seg_rpy,
                rgba,
                label,
                collide,
                friction,
            )
        )
    return parts


# Tiny rotation helpers (the config layer sits below lightgrasp.geometry).
Mat3 = list[list[float]]


def _matmul(a: Mat3, b: Mat3) -> Mat3:
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def _matrix_from_rpy(roll: float, pitch: float, yaw: float) -> Mat3:
    """R = Rz(yaw) Ry(pitch) Rx(roll), as lightgrasp.geometry.matrix_from_rpy."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]]
    ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]]
    rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]]
    return _matmul(rz, _matmul(ry, rx))


def _rpy_from_matrix(R: Mat3) -> tuple[float, float, float]:
    pitch = math.asin(max(-1.0, min(1.0, -R[2][0])))
    if abs(math.cos(pitch)) < 1e-9:
        return (0.0, pitch, math.atan2(-R[0][1], R[1][1]))
    return (math.atan2(R[2][1], R[2][2]), pitch, math.atan2(R[1][0], R[0][0]))


def _hint(r: ConfigReader) -> GraspHint:
    name = r.string("name")
    hint = GraspHint(
        name=name,
        approach=r.string("approach", choices=APPROACHES),
        point=tuple(x / 1000.0 for x in r.numbers("point_mm", length=3, lo=-1000, hi=1000)),  # type: ignore[arg-type]
        close_axis=r.string("close_axis", choices=("x", "y")),
        width=r.number("width_mm", lo=0.0, hi=1000.0) / 1000.0,
        note=r.string("note", ""),
    )
    r.done()
    return hint


def _item(name: str, r: ConfigReader, source: str) -> ItemSpec:
    level = r.integer("level", lo=1, hi=9)
    mass_kg = r.number("mass_g", lo=1.0, hi=20000.0) / 1000.0
    poses = r.raw("poses", ["upright"])
    if (
        not isinstance(poses, list)
        or not poses
        or any(p not in POSES for p in poses)
        or len(set(poses)) != len(poses)
    ):
        raise r.error("poses", f"expected a non-empty list from {list(POSES)}, got {poses!r}")
    rgba = _color(r, "color", "#b0b0b0")
    raw_parts = r.raw("parts")
    if not isinstance(raw_parts, list) or not raw_parts:
        raise r.error("parts", "expected a non-empty list of shape parts")
    parts: list[ShapePart] = []
    for i, body in enumerate(raw_parts):
        parts.extend(_parts(ConfigReader(body, r.key(f"parts[{i}]"), source), rgba))
    if not any(p.collide for p in parts):
        raise r.error("parts", "at least one part must collide (visual_only: false)")
    raw_hints = r.raw("grasp_hints", [])
    if not isinstance(raw_hints, list):
        raise r.error("grasp_hints", "expected a list")
    hints = tuple(
        _hint(ConfigReader(h, r.key(f"grasp_hints[{i}]"), source)) for i, h in enumerate(raw_hints)
    )
    item = ItemSpec(
        name=name,
        display_name=r.string("display_name", name.replace("_", " ")),
        level=level,
        mass_kg=mass_kg,
        mass_source=r.string("mass_source", ""),
        poses=tuple(poses),
        lying_rpy=_rpy(r, "lying_rpy_deg", [90, 0, 0]),
        friction=r.number("friction", 0.6, lo=0.05, hi=3.0),
        parts=tuple(parts),
        grasp_hints=hints,
        rigid_approximation=r.boolean("rigid_approximation", False),
        notes=r.string("notes", ""),
    )
    r.done()
    return item
