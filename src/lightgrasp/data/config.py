"""The dataset generator's configuration (``configs/dataset.yaml``) as frozen pydantic models.

Everything the domain randomisation draws from lives here; the generator takes a
:class:`DatasetConfig` and nothing else. Distractor shapes are written in the item
catalogue's own format (:class:`lightgrasp.config.items.ItemSpec`).
"""

from __future__ import annotations

import functools
import math
import typing
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field
from pydantic.json_schema import SkipJsonSchema

from lightgrasp.config.items import ItemCatalogue, ItemName, ItemSpec, catalogue_from_specs
from lightgrasp.config.loader import load_yaml, validate
from lightgrasp.config.types import FieldError, Int, Items, Num, Pair, config_model

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "dataset.yaml"
ImageFormat = Literal["png", "jpg"]
IMAGE_FORMATS: tuple[str, ...] = typing.get_args(ImageFormat)
Prob = Annotated[Num, Field(ge=0.0, le=1.0)]


def _ordered(v: tuple[int, int]) -> tuple[int, int]:
    if v[0] > v[1]:
        raise ValueError(f"interval must be [min, max] with min <= max, got {list(v)}")
    return v


Count = Annotated[tuple[Int, Int], AfterValidator(_ordered)]
"""A ``[min, max]`` range of whole numbers; bound it with ``Items(lo, hi)``."""


def default_dataset_config_path() -> Path:
    """Path of the shipped ``configs/dataset.yaml`` (source checkout)."""
    return _DEFAULT


@config_model
class ImageConfig:
    format: ImageFormat = Field("png", description="png (lossless) | jpg")
    jpeg_quality: Int = Field(95, ge=50, le=100)


@config_model
class SceneRandomConfig:
    row_items: Annotated[Count, Items(1, 12)] = Field(description="items in the grasp row")
    level_prob: Prob = Field(description="the row is exactly one level's item set")
    lying_prob: Prob = Field(description="an item that may lie, lies")
    lower_board_prob: Prob = Field(description="more labelled items on the board below")
    lower_board_items: Annotated[Count, Items(1, 6)]
    distractor_prob: Prob = Field(description="unlabelled distractor shapes in the row")
    distractors: Annotated[Count, Items(1, 6)]


@config_model
class ViewJitter:
    """Uniform +- jitter of the far view (metres, degrees in the YAML)."""

    base_xy_m: Annotated[tuple[Num, Num], Items(0.0, 1.0)] = Field(description="base x, y")
    base_yaw_deg: Num = Field(ge=0.0, le=45.0)
    joint_deg: Num = Field(ge=0.0, le=20.0, description="every observe joint")

    @property
    def base_xy(self) -> tuple[float, float]:
        return self.base_xy_m

    @property
    def base_yaw(self) -> float:
        return math.radians(self.base_yaw_deg)

    @property
    def joint(self) -> float:
        return math.radians(self.joint_deg)

    @property
    def target(self) -> float:
        return 0.0

    @property
    def distance(self) -> float:
        return 0.0


@config_model
class NearJitter(ViewJitter):
    """The near view's jitter: also the far estimate's error and the distance error."""

    target_m: Num = Field(ge=0.0, le=0.2, description="error of the far item estimate")
    distance_m: Num = Field(ge=0.0, le=0.2, description="nearer / further than designed")

    @property
    def target(self) -> float:
        return self.target_m

    @property
    def distance(self) -> float:
        return self.distance_m


@config_model
class ViewConfig:
    far_prob: Prob = Field(description="far view (start pose); else the near view")
    right_prob: Prob = Field(description="right sensor instead of the left one")
    far: ViewJitter
    near: NearJitter


@config_model
class AppearanceConfig:
    light_diffuse: Annotated[Pair, Items(0.0, 3.0)] = Field(description="factor per light")
    light_dir: Num = Field(ge=0.0, le=1.0, description="+- on each light direction x, y")
    headlight: Annotated[Pair, Items(0.0, 3.0)]
    item_tint: Num = Field(ge=0.0, le=0.5, description="sigma of the per-item colour factor")
    scene_tint: Num = Field(ge=0.0, le=0.5, description="+- factor on the scene colours")
    shadow_prob: Prob
    # Domain randomisation for a real camera (docs/dataset.md); every default is "off".
    light_kelvin: Annotated[Pair, Items(1500.0, 20000.0)] = Field(
        (6500.0, 6500.0), description="colour temperature of the lights, kelvin (6500 = white)"
    )
    gloss_prob: Prob = Field(0.0, description="an item's label material gets a random gloss")
    specular: Annotated[Pair, Items(0.0, 1.0)] = Field((0.2, 0.2), description="glossy labels")
    shininess: Annotated[Pair, Items(0.0, 1.0)] = Field((0.3, 0.3), description="glossy labels")
    reflectance: Annotated[Pair, Items(0.0, 1.0)] = Field(
        (0.0, 0.0), description="glossy labels (mirror-like fraction)"
    )
    background_prob: Prob = Field(0.0, description="the floor gets a random label texture")
    shelf_texture_prob: Prob = Field(
        0.0, description="the shelf (boards, sides, back) gets a random label texture"
    )
    distractor_label_prob: Prob = Field(
        0.0, description="a distractor part gets a random label texture"
    )


@config_model
class SensorConfig:
    brightness: Num = Field(ge=0.0, le=0.9, description="+- fraction")
    noise_sigma: Annotated[Pair, Items(0.0, 50.0)] = Field(description="RGB noise (0-255)")
    blur_prob: Prob
    blur_sigma: Annotated[Pair, Items(0.05, 5.0)]
    # Camera effects (lightgrasp.data.style); every default is "off" (today's frames).
    motion_blur_prob: Prob = Field(0.0, description="a linear motion-blur kernel")
    motion_blur_px: Annotated[Pair, Items(1.0, 64.0)] = Field(
        (3.0, 7.0), description="kernel length, pixels (at a uniform random angle)"
    )
    exposure_ev: Annotated[Pair, Items(-4.0, 4.0)] = Field(
        (0.0, 0.0), description="exposure gain 2**ev, then clipping at 255 (stops)"
    )
    white_balance: Annotated[Pair, Items(0.0, 0.9)] = Field(
        (0.0, 0.0), description="|gain error| of the R and B channels, random sign (fraction)"
    )
    jpeg_prob: Prob = Field(0.0, description="JPEG-compress the frame in memory")
    jpeg_quality: Annotated[Pair, Items(5.0, 100.0)] = Field(
        (90.0, 95.0), description="JPEG quality range (cv2 IMWRITE_JPEG_QUALITY)"
    )
    depth_edge_px: Int = Field(0, ge=0, le=10, description="grow depth-edge holes (pixels)")
    depth_dark_luma: Num = Field(40.0, ge=0.0, le=255.0, description="'dark' below (0-255)")
    depth_dark_dropout: Prob = Field(0.0, description="holes on dark pixels (stereo)")
    depth_bright_luma: Num = Field(245.0, ge=0.0, le=255.0, description="'glossy' above")
    depth_bright_dropout: Prob = Field(0.0, description="holes on saturated highlights")


@config_model
class LabelConfig:
    min_visible_fraction: Num = Field(ge=0.0, le=1.0, description="visible / unoccluded")
    min_pixels: Int = Field(ge=1, le=100000)
    polygon_epsilon_px: Num = Field(ge=0.0, le=10.0, description="cv2.approxPolyDP")


@config_model
class SheetConfig:
    columns: Int = Field(4, ge=1, le=16)
    rows: Int = Field(3, ge=1, le=16)
    thumb_width: Int = Field(336, ge=64, le=1344)


@config_model
class DatasetConfig:
    image: ImageConfig
    scene: SceneRandomConfig
    views: ViewConfig
    appearance: AppearanceConfig
    sensor: SensorConfig
    labels: LabelConfig
    sheet: SheetConfig = Field(validation_alias="contact_sheet")
    distractor_specs: dict[ItemName, ItemSpec] = Field(
        default_factory=dict,
        validation_alias="distractors",
        description="unlabelled shapes, in the item catalogue's format",
    )
    source: SkipJsonSchema[str] = ""

    def __post_init__(self) -> None:
        if self.scene.distractor_prob > 0 and not self.distractor_specs:
            raise FieldError("scene", "distractor_prob > 0 needs at least one distractor")

    @property
    def image_format(self) -> str:
        return self.image.format

    @property
    def jpeg_quality(self) -> int:
        return self.image.jpeg_quality

    @functools.cached_property
    def distractors(self) -> ItemCatalogue:
        return catalogue_from_specs(self.distractor_specs)


def load_dataset_config(path: str | Path | None = None) -> DatasetConfig:
    """Load and validate a dataset YAML (default: the shipped ``configs/dataset.yaml``)."""
    p = Path(path) if path is not None else _DEFAULT
    return dataset_config_from_dict(load_yaml(p), source=str(p))


def dataset_config_from_dict(
    data: dict[str, Any], *, source: str = "dataset config"
) -> DatasetConfig:
    body = {**data, "source": source} if isinstance(data, dict) else data
    return validate(DatasetConfig, body, source=source)
