"""The site map (``configs/world.yaml``) as frozen dataclasses.

World frame: on the floor, z up; the shelf front faces -x, the robot starts in front of
it facing +x; the delivery table is >= 3 m away. Metres and radians in the dataclasses
(the YAML's ``_deg`` keys are converted).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lightgrasp.config.items import RGBA, parse_color
from lightgrasp.config.loader import ConfigReader, load_yaml
from lightgrasp.errors import ConfigError

_DEFAULT = Path(__file__).resolve().parents[3] / "configs" / "world.yaml"
MIN_SHELF_TABLE_DISTANCE = 3.0


def default_world_path() -> Path:
    """Path of the shipped ``configs/world.yaml`` (source checkout)."""
    return _DEFAULT


@dataclass(frozen=True)
class PlanarPoseConfig:
    """A mobile base pose in the world (metres, radians)."""

    x: float
    y: float
    yaw: float


@dataclass(frozen=True)
class RowConfig:
    setback: float
    length: float
    min_gap: float
    extra_gap: float
    shift: float
    depth_jitter: float
    yaw_jitter: float  # radians
    lying_yaw: float  # radians


@dataclass(frozen=True)
class ShelfConfig:
    front_x: float
    center_y: float
    width: float
    depth: float
    board_thickness: float
    board_tops: tuple[float, ...]
    grasp_board: int
    height: float
    rgba: RGBA
    row: RowConfig

    @property
    def grasp_board_top(self) -> float:
        return self.board_tops[self.grasp_board]

    @property
    def facing_yaw(self) -> float:
        """Base heading that faces the shelf front."""
        return 0.0


@dataclass(frozen=True)
class TableConfig:
    center_x: float
    center_y: float
    size_x: float
    size_y: float
    height: float
    rgba: RGBA
    zone_x: tuple[float, float]
    zone_y: tuple[float, float]
    slots: tuple[tuple[float, float], ...]
    approach: PlanarPoseConfig

    @property
    def top_z(self) -> float:
        return self.height

    @property
    def facing_yaw(self) -> float:
        """Base heading that faces the table (its front faces +x)."""
        return math.pi

    def in_zone(self, x: float, y: float) -> bool:
        return self.zone_x[0] <= x <= self.zone_x[1] and self.zone_y[0] <= y <= self.zone_y[1]


@dataclass(frozen=True)
class RobotPlacementConfig:
    start: PlanarPoseConfig
    observe_q: tuple[float, ...]  # radians


@dataclass(frozen=True)
class SimParamsConfig:
    timestep: float
    impratio: float
    contact_force_limit_n: float
    base_yaw_acc: float  # rad/s^2
    settle_timeout_s: float


@dataclass(frozen=True)
class WorldConfig:
    shelf: ShelfConfig
    table: TableConfig
    robot: RobotPlacementConfig
    sim: SimParamsConfig


def load_world_config(path: str | Path | None = None) -> WorldConfig:
    """Load and validate a world YAML (default: the shipped ``configs/world.yaml``)."""
    p = Path(path) if path is not None else _DEFAULT
    return world_config_from_dict(load_yaml(p), source=str(p))


def _pose(r: ConfigReader) -> PlanarPoseConfig:
    pose = PlanarPoseConfig(
        x=r.number("x", lo=-100.0, hi=100.0),
        y=r.number("y", lo=-100.0, hi=100.0),
        yaw=math.radians(r.number("yaw_deg", 0.0, lo=-360.0, hi=360.0)),
    )
    r.done()
    return pose


def _shelf(r: ConfigReader) -> ShelfConfig:
    tops = r.numbers("board_tops", lo=0.0, hi=3.0)
    if not tops or any(b <= a for a, b in zip(tops, tops[1:], strict=False)):
        raise r.error("board_tops", f"expected increasing board heights, got {list(tops)}")
    grasp = r.integer("grasp_board", lo=0, hi=len(tops) - 1)
    thickness = r.number("board_thickness", lo=0.005, hi=0.1)
    height = r.number("height", lo=0.1, hi=3.0)
    if height < tops[-1]:
        raise r.error("height", f"shelf height {height} is below the top board {tops[-1]}")
    width = r.number("width", lo=0.2, hi=10.0)
    depth = r.number("depth", lo=0.1, hi=2.0)
    row_r = r.section("row")
    row = RowConfig(
        setback=row_r.number("setback", lo=0.0, hi=depth),
        length=row_r.number("length", lo=0.1, hi=width),
        min_gap=row_r.number("min_gap", lo=0.0, hi=1.0),
        extra_gap=row_r.number("extra_gap", 0.0, lo=0.0, hi=1.0),
        shift=row_r.number("shift", 0.0, lo=0.0, hi=1.0),
        depth_jitter=row_r.number("depth_jitter", 0.0, lo=0.0, hi=0.2),
        yaw_jitter=math.radians(row_r.number("yaw_jitter_deg", 0.0, lo=0.0, hi=90.0)),
        lying_yaw=math.radians(row_r.number("lying_yaw_deg", 0.0, lo=0.0, hi=90.0)),
    )
    row_r.done()
    shelf = ShelfConfig(
        front_x=r.number("front_x", lo=-100.0, hi=100.0),
        center_y=r.number("center_y", lo=-100.0, hi=100.0),
        width=width,
        depth=depth,
        board_thickness=thickness,
        board_tops=tops,
        grasp_board=grasp,
        height=height,
        rgba=parse_color(r.raw("color", "#b98a5a"), lambda m: r.error("color", m)),
        row=row,
    )
    r.done()
    return shelf


def _table(r: ConfigReader, source: str) -> TableConfig:
    cx = r.number("center_x", lo=-100.0, hi=100.0)
    cy = r.number("center_y", lo=-100.0, hi=100.0)
    sx = r.number("size_x", lo=0.1, hi=10.0)
    sy = r.number("size_y", lo=0.1, hi=10.0)
    zone_x = r.interval("zone_x", lo=-100.0, hi=100.0)
    zone_y = r.interval("zone_y", lo=-100.0, hi=100.0)
    if not (cx - sx / 2 <= zone_x[0] and zone_x[1] <= cx + sx / 2):
        raise r.error("zone_x", f"zone {list(zone_x)} is not on the table top")
    if not (cy - sy / 2 <= zone_y[0] and zone_y[1] <= cy + sy / 2):
        raise r.error("zone_y", f"zone {list(zone_y)} is not on the table top")
    raw_slots = r.raw("slots")
    if not isinstance(raw_slots, list) or not raw_slots:
        raise r.error("slots", "expected a non-empty list of [x, y] points")
    slots = []
    for i, s in enumerate(raw_slots):
        sr = ConfigReader({f"slots[{i}]": s}, r.key("").rstrip("."), source)
        x, y = sr.numbers(f"slots[{i}]", length=2, lo=-100.0, hi=100.0)
        if not (zone_x[0] <= x <= zone_x[1] and zone_y[0] <= y <= zone_y[1]):
            raise r.error(f"slots[{i}]", f"slot ({x}, {y}) is outside the delivery zone")
        slots.append((x, y))
    table = TableConfig(
        center_x=cx,
        center_y=cy,
        size_x=sx,
        size_y=sy,
        height=r.number("height", lo=0.1, hi=2.0),
        rgba=parse_color(r.raw("color", "#8c8c8c"), lambda m: r.error("color", m)),
        zone_x=zone_x,
        zone_y=zone_y,
        slots=tuple(slots),
        approach=_pose(r.section("approach")),
    )
    r.done()
    return table


def world_config_from_dict(data: dict[str, Any], *, source: str = "world config") -> WorldConfig:
    top = ConfigReader(data, source=source)
    shelf = _shelf(top.section("shelf"))
    table = _table(top.section("table"), source)
    rr = top.section("robot")
    q = rr.numbers("observe_q_deg", length=6, lo=-360.0, hi=360.0)
    robot = RobotPlacementConfig(
        start=_pose(rr.section("start")), observe_q=tuple(math.radians(v) for v in q)
    )
    rr.done()
    sr = top.section("sim", optional=True)
    sim = SimParamsConfig(
        timestep=sr.number("timestep", 0.002, lo=1e-4, hi=0.01),
        impratio=sr.number("impratio", 10.0, lo=1.0, hi=100.0),
        contact_force_limit_n=sr.number("contact_force_limit_n", 150.0, lo=1.0, hi=1e4),
        base_yaw_acc=math.radians(sr.number("base_yaw_acc_deg_s2", 60.0, lo=1.0, hi=1000.0)),
        settle_timeout_s=sr.number("settle_timeout_s", 1.5, lo=0.0, hi=30.0),
    )
    sr.done()
    top.done()
    gap = shelf.front_x - (table.center_x + table.size_x / 2)
    if gap < MIN_SHELF_TABLE_DISTANCE:
        raise ConfigError(
            f"{source}: table: the table front is {gap:.2f} m from the shelf; the benchmark "
            f"needs >= {MIN_SHELF_TABLE_DISTANCE} m"
        )
    return WorldConfig(shelf, table, robot, sim)
