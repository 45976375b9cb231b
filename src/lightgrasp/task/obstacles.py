"""Fixed obstacles of the site for the motion gate's path check: the shelf's boards,
sides, back and the delivery table, as world-frame boxes built from the world config.

The items on the shelf are not obstacles (the gripper must reach them). The gate samples
points of the tool along each path (the TCP, the two fingertips, the wrist camera's
optical centres) and refuses a path when the segment between two consecutive samples of
any point passes through a box (grown by ``OBSTACLE_MARGIN_M``): a sampled point alone
could step over a 20 mm board.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.world import WorldConfig
from lightgrasp.geometry import invert

OBSTACLE_MARGIN_M = 0.005  # boxes grow by this much on every side
TABLE_TOP_THICKNESS_M = 0.03  # as the simulator builds it; the legs are inside the box


@dataclass(frozen=True)
class ObstacleBox:
    """An axis-aligned box in the world frame (metres)."""

    name: str
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]


def _box(name: str, centre: Sequence[float], half: Sequence[float]) -> ObstacleBox:
    c, h = np.asarray(centre, float), np.asarray(half, float)
    lo, hi = c - h, c + h
    return ObstacleBox(name, (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2]))


def site_obstacles(world_cfg: WorldConfig, *, table: bool = True) -> tuple[ObstacleBox, ...]:
    """The shelf's boards (the top one included), side panels and back panel, and the
    delivery table from its top down to the floor (``table=False`` leaves it out)."""
    s = world_cfg.shelf
    t = s.board_thickness
    cx, inner = s.front_x + s.depth / 2, s.width / 2 - t
    out = [
        _box(
            f"shelf board {k} (top z {top:.2f} m)",
            (cx, s.center_y, top - t / 2),
            (s.depth / 2, inner, t / 2),
        )  # fmt: skip
        for k, top in enumerate(s.board_tops)
    ]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        y = s.center_y + sign * (s.width / 2 - t / 2)
        out.append(_box(f"shelf {side} side", (cx, y, s.height / 2),
                        (s.depth / 2, t / 2, s.height / 2)))  # fmt: skip
    out.append(_box("shelf back", (s.front_x + s.depth - t / 2, s.center_y, s.height / 2),
                    (t / 2, inner, s.height / 2)))  # fmt: skip
    if table:
        tb = world_cfg.table
        out.append(_box("delivery table", (tb.center_x, tb.center_y, tb.height / 2),
                        (tb.size_x / 2, tb.size_y / 2, tb.height / 2)))  # fmt: skip
    return tuple(out)


def tool_points(robot_cfg: RobotConfig) -> np.ndarray:
    """(K, 3) points in the TCP frame: the TCP, the two fingertips (the pads' far ends
    with the gripper fully open) and the wrist camera's left and right optical centres."""
    from lightgrasp.kinematics import flange2tcp, tool2camera

    g = robot_cfg.gripper
    x = (g.stroke_mm[1] + g.finger_thickness_mm) / 2000.0
    z = g.finger_depth_mm / 2000.0
    tcp2flange = invert(flange2tcp(robot_cfg))
    cams = [(tcp2flange @ tool2camera(robot_cfg, side))[:3, 3] for side in ("left", "right")]
    return np.array([[0.0, 0.0, 0.0], [x, 0.0, z], [-x, 0.0, z], *cams])


TOOL_POINT_NAMES = ("TCP", "fingertip +x", "fingertip -x", "left camera", "right camera")


def _segment_hits(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(N,) bool: segment a[i] -> b[i] meets the box [lo, hi] (slab test)."""
    d = b - a
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - a) / d, (hi - a) / d
    parallel = d == 0.0
    inside = (a >= lo) & (a <= hi)
    tmin = np.where(parallel, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
    tmax = np.where(parallel, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
    enter = np.maximum(tmin.max(axis=1), 0.0)
    leave = np.minimum(tmax.min(axis=1), 1.0)
    return enter <= leave


@dataclass(frozen=True)
class PathHit:
    """Where a sampled path first meets an obstacle."""

    obstacle: str
    point: str
    sample: int
    samples: int
    position: np.ndarray  # (3,) world, the sample before the hit


def first_hit(
    tracks: np.ndarray, boxes: Sequence[ObstacleBox], margin: float = OBSTACLE_MARGIN_M
) -> PathHit | None:
    """The first obstacle any track (K, N, 3; world frame) runs into, or None.

    A point that starts inside a box is not held to that box until it has left it
    (a path may back out of a contact); re-entering is a hit.
    """
    tracks = np.asarray(tracks, float)
    K, N, _ = tracks.shape
    best: PathHit | None = None
    for box in boxes:
        lo, hi = np.asarray(box.lo) - margin, np.asarray(box.hi) + margin
        for k in range(K):
            P = tracks[k]
            inside = np.all((P >= lo) & (P <= hi), axis=1)
            start = int(np.argmin(inside)) if inside[0] else 0
            if inside[0] and inside.all():
                continue
            hits = np.nonzero(_segment_hits(P[start:-1], P[start + 1 :], lo, hi))[0]
            if hits.size and (best is None or start + hits[0] < best.sample):
                i = start + int(hits[0])
                name = TOOL_POINT_NAMES[k] if k < len(TOOL_POINT_NAMES) else f"point {k}"
                best = PathHit(box.name, name, i + 1, N, P[i].copy())
    return best
