"""The dataset generator's configuration (``configs/dataset.yaml``) as frozen dataclasses.

Everything the domain randomisation draws from lives here; the generator takes a
:class:`DatasetConfig` and nothing else. Distractor shapes are written in the item
catalogue's own format and loaded with :func:`lightgrasp.config.items.item_catalogue_from_dict`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lightgrasp.config.items import ItemCatalogue, item_catalogue_from_dict
from lightgrasp.config.loader import ConfigReader, load_yaml
from lightgrasp.errors import ConfigError

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "dataset.yaml"
IMAGE_FORMATS = ("png", "jpg")


def default_dataset_config_path() -> Path:
    """Path of the shipped ``configs/dataset.yaml`` (source checkout)."""
    return _DEFAULT


@dataclass(frozen=True)
class SceneRandomConfig:
    row_items: tuple[int, int]
    level_prob: float
    lying_prob: float
    lower_board_prob: float
    lower_board_items: tuple[int, int]
    distractor_prob: float
    distractors: tuple[int, int]


@dataclass(frozen=True)
class ViewJitter:
    """Uniform +- jitter of one view (metres, radians)."""

    base_xy: tuple[float, float]
    base_yaw: float
    joint: float
    target: float = 0.0
    distance: float = 0.0


@dataclass(frozen=True)
class ViewConfig:
    far_prob: float
    right_prob: float
    far: ViewJitter
    near: ViewJitter


@dataclass(frozen=True)
class AppearanceConfig:
    light_diffuse: tuple[float, float]
    light_dir: float
    headlight: tuple[float, float]
    item_tint: float
    scene_tint: float
    shadow_prob: float


@dataclass(frozen=True)
class SensorConfig:
    brightness: float
    noise_sigma: tuple[float, float]
    blur_prob: float
    blur_sigma: tuple[float, float]


@dataclass(frozen=True)
class LabelConfig:
    min_visible_fraction: float
    min_pixels: int
    polygon_epsilon_px: float


@dataclass(frozen=True)
class SheetConfig:
    columns: int
    rows: int
    thumb_width: int


@dataclass(frozen=True)
class DatasetConfig:
    image_format: str
    jpeg_quality: int
    scene: SceneRandomConfig
    views: ViewConfig
    appearance: AppearanceConfig
    sensor: SensorConfig
    labels: LabelConfig
    sheet: SheetConfig
    distractors: ItemCatalogue
    source: str = ""


def load_dataset_config(path: str | Path | None = None) -> DatasetConfig:
    """Load and validate a dataset YAML (default: the shipped ``configs/dataset.yaml``)."""
    p = Path(path) if path is not None else _DEFAULT
    return dataset_config_from_dict(load_yaml(p), source=str(p))


def _count_range(r: ConfigReader, name: str, lo: int, hi: int) -> tuple[int, int]:
    a, b = r.interval(name, lo=lo, hi=hi)
    if a != int(a) or b != int(b):
        raise r.error(name, f"expected whole numbers, got [{a}, {b}]")
    return (int(a), int(b))


def _prob(r: ConfigReader, name: str) -> float:
    return r.number(name, lo=0.0, hi=1.0)


def _jitter(r: ConfigReader, *, near: bool) -> ViewJitter:
    xy = r.numbers("base_xy_m", length=2, lo=0.0, hi=1.0)
    out = ViewJitter(
        base_xy=(xy[0], xy[1]),
        base_yaw=math.radians(r.number("base_yaw_deg", lo=0.0, hi=45.0)),
        joint=math.radians(r.number("joint_deg", lo=0.0, hi=20.0)),
        target=r.number("target_m", lo=0.0, hi=0.2) if near else 0.0,
        distance=r.number("distance_m", lo=0.0, hi=0.2) if near else 0.0,
    )
    r.done()
    return out


def dataset_config_from_dict(
    data: dict[str, Any], *, source: str = "dataset config"
) -> DatasetConfig:
    top = ConfigReader(data, source=source)
    img = top.section("image")
    fmt = img.string("format", "png", choices=IMAGE_FORMATS)
    quality = img.integer("jpeg_quality", 95, lo=50, hi=100)
    img.done()

    s = top.section("scene")
    scene = SceneRandomConfig(
        row_items=_count_range(s, "row_items", 1, 12),
        level_prob=_prob(s, "level_prob"),
        lying_prob=_prob(s, "lying_prob"),
        lower_board_prob=_prob(s, "lower_board_prob"),
        lower_board_items=_count_range(s, "lower_board_items", 1, 6),
        distractor_prob=_prob(s, "distractor_prob"),
        distractors=_count_range(s, "distractors", 1, 6),
    )
    s.done()

    v = top.section("views")
    views = ViewConfig(
        far_prob=_prob(v, "far_prob"),
        right_prob=_prob(v, "right_prob"),
        far=_jitter(v.section("far"), near=False),
        near=_jitter(v.section("near"), near=True),
    )
    v.done()

    a = top.section("appearance")
    appearance = AppearanceConfig(
        light_diffuse=a.interval("light_diffuse", lo=0.0, hi=3.0),
        light_dir=a.number("light_dir", lo=0.0, hi=1.0),
        headlight=a.interval("headlight", lo=0.0, hi=3.0),
        item_tint=a.number("item_tint", lo=0.0, hi=0.5),
        scene_tint=a.number("scene_tint", lo=0.0, hi=0.5),
        shadow_prob=_prob(a, "shadow_prob"),
    )
    a.done()

    n = top.section("sensor")
    sensor = SensorConfig(
        brightness=n.number("brightness", lo=0.0, hi=0.9),
        noise_sigma=n.interval("noise_sigma", lo=0.0, hi=50.0),
        blur_prob=_prob(n, "blur_prob"),
        blur_sigma=n.interval("blur_sigma", lo=0.05, hi=5.0),
    )
    n.done()

    lab = top.section("labels")
    labels = LabelConfig(
        min_visible_fraction=lab.number("min_visible_fraction", lo=0.0, hi=1.0),
        min_pixels=lab.integer("min_pixels", lo=1, hi=100000),
        polygon_epsilon_px=lab.number("polygon_epsilon_px", lo=0.0, hi=10.0),
    )
    lab.done()

    sh = top.section("contact_sheet")
    sheet = SheetConfig(
        columns=sh.integer("columns", 4, lo=1, hi=16),
        rows=sh.integer("rows", 3, lo=1, hi=16),
        thumb_width=sh.integer("thumb_width", 336, lo=64, hi=1344),
    )
    sh.done()

    raw = top.raw("distractors", {})
    top.done()
    if raw:
        distractors = item_catalogue_from_dict({"items": raw}, source=f"{source}: distractors")
    else:
        distractors = ItemCatalogue(())
    if scene.distractor_prob > 0 and not distractors.items:
        raise ConfigError(f"{source}: scene.distractor_prob > 0 needs at least one distractor")
    return DatasetConfig(
        image_format=fmt,
        jpeg_quality=quality,
        scene=scene,
        views=views,
        appearance=appearance,
        sensor=sensor,
        labels=labels,
        sheet=sheet,
        distractors=distractors,
        source=source,
    )
