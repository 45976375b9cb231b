"""The item catalogue (``configs/items.yaml``) as frozen pydantic models.

Units in the YAML: millimetres, grams and degrees (the keys say so); properties give
metres, kilograms and radians. Every size is a *full* real-world dimension:

- ``box``: ``size_mm: [x, y, z]``;
- ``cylinder``: ``size_mm: [diameter, height]`` (axis along the part's z);
- ``capsule``: ``size_mm: [diameter, total_length]`` (axis along z);
- ``ellipsoid``: ``size_mm: [x, y, z]``;
- ``sphere``: ``size_mm: [diameter]``;
- ``ring``: ``size_mm: [outer_diameter, inner_diameter, width]`` (axis along z), expanded
  into ``segments`` boxes (a hollow roll of tape);
- ``mesh``: no ``size_mm``; ``mesh`` names an OBJ (with its MTL and image texture), STL
  or MuJoCo XML file, relative to the catalogue file, ``scale`` multiplies its
  coordinates (a mesh in millimetres: 0.001). The mesh is moved so that the centre of
  its bounding box's bottom is the part origin. A mesh part must be the item's only
  colliding part (its mass and inertia come from the mesh volume).

Item frame (upright pose): origin at the centre of the item's bottom, z up, x pointing
into the shelf (away from the robot), y to the robot's left; the camera sees the y-z
face. ``lying_rpy_deg`` is the rotation (UR roll-pitch-yaw, R = Rz Ry Rx) that lays
the item down; its default rolls it 90 degrees about x.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import typing
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field, ValidationInfo
from pydantic.json_schema import SkipJsonSchema

from lightgrasp.config.loader import load_yaml, validate
from lightgrasp.config.shapes import MeshRef, ShapePart, expand_part
from lightgrasp.config.types import (
    RGBA,
    Bool,
    Color,
    FieldError,
    Int,
    Items,
    Num,
    Str,
    config_model,
    parse_color,
    radians,
    triple,
)
from lightgrasp.errors import InputError

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "items.yaml"

Shape = Literal["box", "cylinder", "capsule", "ellipsoid", "sphere", "ring", "mesh"]
Pattern = Literal["plain", "bands", "stripes", "text", "checker", "dots"]
Pose = Literal["upright", "lying"]
SHAPES: tuple[str, ...] = typing.get_args(Shape)
PATTERNS: tuple[str, ...] = typing.get_args(Pattern)
POSES: tuple[str, ...] = typing.get_args(Pose)
APPROACHES = ("front", "top")
_N_SIZE = {"box": 3, "cylinder": 2, "capsule": 2, "ellipsoid": 3, "sphere": 1, "ring": 3, "mesh": 0}
MESH_SUFFIXES = (".obj", ".stl", ".xml")
Collision = Literal["auto", "coacd", "hulls"]
Deg3 = Annotated[tuple[Num, Num, Num], Items(-360.0, 360.0)]


def default_items_path() -> Path:
    """Path of the shipped ``configs/items.yaml`` (source checkout)."""
    return _DEFAULT


@config_model
class LabelSpec:
    """A procedural label texture: ``pattern`` drawn in ``colors`` over the part colour."""

    pattern: Pattern
    colors: tuple[Color, ...] = ()
    text: Str = ""
    count: Int = Field(3, ge=1, le=64, description="repeats of the pattern")

    def __post_init__(self) -> None:
        if self.pattern != "plain" and not self.colors:
            raise FieldError("colors", f"pattern {self.pattern!r} needs at least one colour")


def _mesh_file(v: str | None, info: ValidationInfo) -> str | None:
    """A mesh path relative to the catalogue's folder (``context["base_dir"]``, else the
    cwd), made absolute; the file must exist and be OBJ, STL or MuJoCo XML."""
    if v is None:
        return None
    base = Path((info.context or {}).get("base_dir") or Path.cwd())
    p = Path(os.path.normpath(Path(v) if Path(v).is_absolute() else base / v))
    if p.suffix.lower() not in MESH_SUFFIXES:
        raise ValueError(f"expected an {', '.join(MESH_SUFFIXES)} file, got {v!r}")
    if not p.is_file():
        raise ValueError(f"mesh file not found: {p}")
    return str(p)


MeshFile = Annotated[Str | None, AfterValidator(_mesh_file)]


@config_model
class PartSpec:
    """One primitive of an item as written in the YAML (millimetres, degrees)."""

    shape: Shape
    size_mm: Annotated[tuple[Num, ...], Items(0.5, 2000.0)] = Field(
        (), description="full sizes; how many depends on the shape (see the file header)"
    )
    mesh: MeshFile = Field(None, description="mesh only: OBJ / STL / MuJoCo XML file")
    scale: Num = Field(1.0, gt=0.0, le=1000.0, description="mesh only: coordinate scale")
    collision: Collision = Field("auto", description="mesh only: auto, coacd or hulls")
    pos_mm: Annotated[tuple[Num, Num, Num], Items(-2000.0, 2000.0)] = (0.0, 0.0, 0.0)
    rpy_deg: Deg3 = (0.0, 0.0, 0.0)
    color: Color | None = Field(None, description="default: the item's colour")
    label: LabelSpec | None = None
    visual_only: Bool = Field(False, description="drawn, not colliding, no mass")
    friction: Num | None = Field(None, ge=0.0, le=3.0, description="default: the item's")
    segments: Int | None = Field(None, ge=6, le=64, description="ring only (default 16)")

    def __post_init__(self) -> None:
        n, s = _N_SIZE[self.shape], self.size_mm
        if len(s) != n:
            raise FieldError("size_mm", f"expected {n} values, got {len(s)}")
        self._check_mesh_keys()
        if self.shape == "capsule" and s[1] <= s[0]:
            raise FieldError("size_mm", "capsule total length must exceed its diameter")
        if self.shape == "ring" and s[1] >= s[0]:
            raise FieldError("size_mm", "ring inner diameter must be smaller than the outer one")
        if self.segments is not None and self.shape != "ring":
            raise FieldError("segments", "only a ring has segments")

    def _check_mesh_keys(self) -> None:
        if self.shape != "mesh":
            for key, default in (("mesh", None), ("scale", 1.0), ("collision", "auto")):
                if getattr(self, key) != default:
                    raise FieldError(key, "only a mesh part has this key")
            return
        if self.mesh is None:
            raise FieldError("mesh", "a mesh part needs a mesh file")
        if self.label is not None:
            raise FieldError("label", "a mesh part keeps its own texture: no label")

    def shape_parts(self, item_rgba: RGBA) -> list[ShapePart]:
        """The MuJoCo primitives of this part (metres, radians, half sizes)."""
        pos = triple(tuple(v / 1000.0 for v in self.pos_mm))
        if self.shape == "mesh":
            assert self.mesh is not None  # checked in __post_init__
            ref = MeshRef(path=self.mesh, scale=float(self.scale), collision=self.collision)
            part = ShapePart(
                shape="mesh",
                size=(),
                pos=pos,
                rpy=triple(radians(self.rpy_deg)),
                rgba=self.color or item_rgba,
                label=None,
                collide=not self.visual_only,
                friction=self.friction,
                mesh=ref,
            )
            return [part]
        return expand_part(
            self.shape,
            tuple(v / 2000.0 for v in self.size_mm),
            pos,
            triple(radians(self.rpy_deg)),
            rgba=self.color or item_rgba,
            label=self.label,
            collide=not self.visual_only,
            friction=self.friction,
            segments=self.segments or 16,
        )


@config_model
class GraspHint:
    """Known-in-advance grasp metadata (the paper's "object metadata stored per class").

    ``point`` is in the item frame (metres); the fingers close along the item's
    ``close_axis`` across ``width`` metres; ``approach`` is "front" (tool z along the
    item +x, horizontal) or "top" (tool z down).
    """

    name: Str
    approach: Literal["front", "top"]
    point_mm: Annotated[tuple[Num, Num, Num], Items(-1000.0, 1000.0)]
    close_axis: Literal["x", "y"]
    width_mm: Num = Field(ge=0.0, le=1000.0)
    note: Str = ""

    @property
    def point(self) -> tuple[float, float, float]:
        return triple(tuple(v / 1000.0 for v in self.point_mm))

    @property
    def width(self) -> float:
        return self.width_mm / 1000.0


def _unique(poses: tuple[str, ...]) -> tuple[str, ...]:
    if len(set(poses)) != len(poses):
        raise ValueError(f"expected distinct poses, got {list(poses)}")
    return poses


@config_model
class ItemSpec:
    name: SkipJsonSchema[Str] = Field("", description="the catalogue key")
    level: Int = Field(ge=1, le=9, description="benchmark level")
    display_name: Str = Field("", description="default: the name with spaces")
    mass_g: Num = Field(ge=1.0, le=20000.0)
    mass_source: Str = ""
    poses: Annotated[tuple[Pose, ...], AfterValidator(_unique)] = Field(("upright",), min_length=1)
    lying_rpy_deg: Deg3 = Field((90.0, 0.0, 0.0), description="rotation that lays it down")
    friction: Num = Field(0.6, ge=0.05, le=3.0)
    color: Color = parse_color("#b0b0b0")
    part_specs: tuple[PartSpec, ...] = Field(validation_alias="parts", min_length=1)
    grasp_hints: tuple[GraspHint, ...] = ()
    rigid_approximation: Bool = Field(False, description="a deformable item made rigid")
    notes: Str = ""

    def __post_init__(self) -> None:
        if all(p.visual_only for p in self.part_specs):
            raise FieldError("parts", "at least one part must collide (visual_only: false)")
        colliding = [p for p in self.part_specs if not p.visual_only]
        if any(p.shape == "mesh" for p in colliding) and len(colliding) > 1:
            raise FieldError("parts", "a colliding mesh part must be the only colliding part")
        if not self.display_name:
            object.__setattr__(self, "display_name", self.name.replace("_", " "))

    @functools.cached_property
    def parts(self) -> tuple[ShapePart, ...]:
        """The MuJoCo primitives, colours inherited (rings expanded into boxes)."""
        return tuple(p for spec in self.part_specs for p in spec.shape_parts(self.color))

    @property
    def mass_kg(self) -> float:
        return self.mass_g / 1000.0

    @property
    def lying_rpy(self) -> tuple[float, float, float]:
        return triple(radians(self.lying_rpy_deg))

    @property
    def collision_parts(self) -> tuple[ShapePart, ...]:
        return tuple(p for p in self.parts if p.collide)


def _identifier(name: str) -> str:
    if not name.isidentifier():
        raise ValueError(f"item names must be identifiers, got {name!r}")
    return name


ItemName = Annotated[Str, AfterValidator(_identifier)]


@config_model
class CatalogueFile:
    """The YAML file: item name -> item, in shelf order (left to right)."""

    items: dict[ItemName, ItemSpec] = Field(min_length=1)


@dataclasses.dataclass(frozen=True)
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
    """Load and validate an item YAML (default: the shipped ``configs/items.yaml``);
    mesh files are relative to the YAML's folder."""
    p = Path(path) if path is not None else _DEFAULT
    return item_catalogue_from_dict(load_yaml(p), source=str(p), base_dir=p.resolve().parent)


def item_catalogue_from_dict(
    data: dict[str, Any], *, source: str = "items", base_dir: Path | None = None
) -> ItemCatalogue:
    """Validate a catalogue mapping; mesh paths are relative to ``base_dir`` (else cwd)."""
    ctx = {"base_dir": base_dir if base_dir is not None else Path.cwd()}
    return catalogue_from_specs(validate(CatalogueFile, data, source=source, context=ctx).items)


def catalogue_from_specs(specs: dict[str, ItemSpec]) -> ItemCatalogue:
    """The catalogue of validated ``name -> item`` entries, in order, named by their keys."""
    return ItemCatalogue(tuple(dataclasses.replace(s, name=name) for name, s in specs.items()))
