"""The site map (``configs/world.yaml``) as frozen pydantic models.

World frame: on the floor, z up; the shelf front faces -x, the robot starts in front of
it facing +x; the delivery table is >= 3 m away. Fields mirror the YAML (metres,
degrees where the key says ``_deg``); properties give radians.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

from pydantic import Field

from lightgrasp.config.loader import load_yaml, validate
from lightgrasp.config.types import (
    Color,
    FieldError,
    Int,
    Items,
    Num,
    Pair,
    config_model,
    parse_color,
    radians,
)

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "world.yaml"
MIN_SHELF_TABLE_DISTANCE = 3.0
Coord = Annotated[Num, Field(ge=-100.0, le=100.0)]
Span = Annotated[Pair, Items(-100.0, 100.0)]


def default_world_path() -> Path:
    """Path of the shipped ``configs/world.yaml`` (source checkout)."""
    return _DEFAULT


@config_model
class PlanarPoseConfig:
    """A mobile base pose in the world (metres, degrees)."""

    x: Coord
    y: Coord
    yaw_deg: Num = Field(0.0, ge=-360.0, le=360.0)

    @property
    def yaw(self) -> float:
        """Radians."""
        return math.radians(self.yaw_deg)


@config_model
class RowConfig:
    """Where the scene generator puts the items on the grasp board."""

    setback: Num = Field(ge=0.0, description="footprint centre behind the front edge (<= depth)")
    length: Num = Field(ge=0.1, description="usable board length (<= width)")
    min_gap: Num = Field(ge=0.0, le=1.0, description="least spacing between footprints")
    extra_gap: Num = Field(0.0, ge=0.0, le=1.0, description="random extra spacing per gap")
    shift: Num = Field(0.0, ge=0.0, le=1.0, description="random shift of the row along y")
    depth_jitter: Num = Field(0.0, ge=0.0, le=0.2, description="random +- x offset per item")
    yaw_jitter_deg: Num = Field(0.0, ge=0.0, le=90.0, description="random +- yaw of every item")
    lying_yaw_deg: Num = Field(0.0, ge=0.0, le=90.0, description="random +- yaw, lying items")

    @property
    def yaw_jitter(self) -> float:
        return math.radians(self.yaw_jitter_deg)

    @property
    def lying_yaw(self) -> float:
        return math.radians(self.lying_yaw_deg)


@config_model
class ShelfConfig:
    front_x: Coord = Field(description="world x of the boards' front edge")
    center_y: Coord
    width: Num = Field(ge=0.2, le=10.0)
    depth: Num = Field(ge=0.1, le=2.0)
    board_thickness: Num = Field(ge=0.005, le=0.1)
    board_tops: Annotated[tuple[Num, ...], Items(0.0, 3.0)] = Field(
        description="z of each board's top surface, increasing"
    )
    grasp_board: Int = Field(ge=0, description="index into board_tops")
    height: Num = Field(ge=0.1, le=3.0, description="side and back panels (>= top board)")
    rgba: Color = Field(parse_color("#b98a5a"), validation_alias="color")
    row: RowConfig

    def __post_init__(self) -> None:
        tops = self.board_tops
        if not tops or any(b <= a for a, b in zip(tops, tops[1:], strict=False)):
            raise FieldError("board_tops", f"expected increasing board heights, got {list(tops)}")
        if self.grasp_board > len(tops) - 1:
            raise FieldError(
                "grasp_board", f"value {self.grasp_board} is above the maximum {len(tops) - 1}"
            )
        if self.height < tops[-1]:
            raise FieldError("height", f"shelf height {self.height} is below the top board")
        if self.row.setback > self.depth:
            raise FieldError("row", f"setback {self.row.setback} exceeds the depth {self.depth}")
        if self.row.length > self.width:
            raise FieldError("row", f"length {self.row.length} exceeds the width {self.width}")

    @property
    def grasp_board_top(self) -> float:
        return self.board_tops[self.grasp_board]

    @property
    def facing_yaw(self) -> float:
        """Base heading that faces the shelf front."""
        return 0.0


@config_model
class TableConfig:
    center_x: Coord
    center_y: Coord
    size_x: Num = Field(ge=0.1, le=10.0)
    size_y: Num = Field(ge=0.1, le=10.0)
    height: Num = Field(ge=0.1, le=2.0, description="top surface z")
    rgba: Color = Field(parse_color("#8c8c8c"), validation_alias="color")
    zone_x: Span = Field(description="delivery zone on the table top (world x)")
    zone_y: Span = Field(description="delivery zone on the table top (world y)")
    slots: Annotated[tuple[Annotated[tuple[Coord, Coord], Items()], ...], Items()] = Field(
        min_length=1, description="delivery points (x, y) inside the zone, used in order"
    )
    approach: PlanarPoseConfig = Field(description="base pose that faces the table")

    def __post_init__(self) -> None:
        cx, cy, hx, hy = self.center_x, self.center_y, self.size_x / 2, self.size_y / 2
        if not (cx - hx <= self.zone_x[0] and self.zone_x[1] <= cx + hx):
            raise FieldError("zone_x", f"zone {list(self.zone_x)} is not on the table top")
        if not (cy - hy <= self.zone_y[0] and self.zone_y[1] <= cy + hy):
            raise FieldError("zone_y", f"zone {list(self.zone_y)} is not on the table top")
        for i, (x, y) in enumerate(self.slots):
            if not self.in_zone(x, y):
                raise FieldError(f"slots[{i}]", f"slot ({x}, {y}) is outside the delivery zone")

    @property
    def top_z(self) -> float:
        return self.height

    @property
    def facing_yaw(self) -> float:
        """Base heading that faces the table (its front faces +x)."""
        return math.pi

    def in_zone(self, x: float, y: float) -> bool:
        return self.zone_x[0] <= x <= self.zone_x[1] and self.zone_y[0] <= y <= self.zone_y[1]


@config_model
class RobotPlacementConfig:
    start: PlanarPoseConfig
    observe_q_deg: Annotated[tuple[Num, Num, Num, Num, Num, Num], Items(-360.0, 360.0)] = Field(
        description="the observe joints (deg)"
    )

    @property
    def observe_q(self) -> tuple[float, ...]:
        """Radians."""
        return radians(self.observe_q_deg)


@config_model
class SimParamsConfig:
    timestep: Num = Field(0.002, ge=1e-4, le=0.01)
    impratio: Num = Field(10.0, ge=1.0, le=100.0)
    contact_force_limit_n: Num = Field(
        150.0, ge=1.0, le=1e4, description="arm / gripper body contact force that stops a move"
    )
    base_yaw_acc_deg_s2: Num = Field(60.0, ge=1.0, le=1000.0)
    settle_timeout_s: Num = Field(1.5, ge=0.0, le=30.0)

    @property
    def base_yaw_acc(self) -> float:
        """rad/s^2."""
        return math.radians(self.base_yaw_acc_deg_s2)


@config_model
class WorldConfig:
    shelf: ShelfConfig
    table: TableConfig
    robot: RobotPlacementConfig
    sim: SimParamsConfig = SimParamsConfig()

    def __post_init__(self) -> None:
        gap = self.shelf.front_x - (self.table.center_x + self.table.size_x / 2)
        if gap < MIN_SHELF_TABLE_DISTANCE:
            raise FieldError(
                "table",
                f"the table front is {gap:.2f} m from the shelf; the benchmark needs "
                f">= {MIN_SHELF_TABLE_DISTANCE} m",
            )


def load_world_config(path: str | Path | None = None) -> WorldConfig:
    """Load and validate a world YAML (default: the shipped ``configs/world.yaml``)."""
    p = Path(path) if path is not None else _DEFAULT
    return world_config_from_dict(load_yaml(p), source=str(p))


def world_config_from_dict(data: dict[str, Any], *, source: str = "world config") -> WorldConfig:
    return validate(WorldConfig, data, source=source)
