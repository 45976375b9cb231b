"""The task's geometry as pure functions of configs and measured points.

Where to stand (``base_goal_for``), where to look from (``near_view_tcp``), the joint
solution near the current one (``ik_near``), the arm <-> world transforms and the
approach / lift / retreat / carry / place / return poses. Nothing here touches a
device: :class:`~lightgrasp.task.pick.PickAndPlace` only sequences these, and the perf
tool, the dataset renderer and the fault campaign call them directly.

Frames follow docs/DESIGN.md: ``arm2world`` maps arm-base coordinates into the world,
TCP poses are ``tcp2base`` (arm base frame), base poses are ``BasePose`` on the floor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.task import AlignmentConfig, MotionConfig
from lightgrasp.errors import LightgraspError
from lightgrasp.geometry import invert, make_transform, transform_points
from lightgrasp.hardware.protocols import BasePose
from lightgrasp.kinematics import (
    ArmModel,
    NoSolutionError,
    flange2tcp,
    inverse,
    mobile2arm_base,
    mobile2world,
    tool2camera,
)
from lightgrasp.task.outcomes import ValueRangeError
from lightgrasp.task.poses import upright_tool_rotation


class UnreachableError(LightgraspError):
    """No joint solution reaches the pose ("no possible solutions")."""


# ------------------------------------------------------------------ frames
def arm2world(base: BasePose, robot_cfg: RobotConfig) -> np.ndarray:
    """Arm base frame -> world for the mobile base at ``base``."""
    return mobile2world(base) @ mobile2arm_base(robot_cfg)


def tcp_world(tcp2base: np.ndarray, arm_base2world: np.ndarray) -> np.ndarray:
    """The TCP position of ``tcp2base`` in the world."""
    return transform_points(arm_base2world, tcp2base[:3, 3])


def base_goal_for(
    P_world: np.ndarray, yaw: float, dx: float, dy: float, robot_cfg: RobotConfig
) -> BasePose:
    """Base pose with heading ``yaw`` that puts ``P_world`` at (dx, dy) in the arm frame."""
    offset = transform_points(mobile2arm_base(robot_cfg), np.array([dx, dy, 0.0]))
    c, s = np.cos(yaw), np.sin(yaw)
    bx = P_world[0] - (c * offset[0] - s * offset[1])
    by = P_world[1] - (s * offset[0] + c * offset[1])
    return BasePose(float(bx), float(by), float(yaw))


def backed_out(here: BasePose, start: BasePose) -> BasePose:
    """The base pose straight back from ``here`` to the start pose's distance."""
    c, s = np.cos(here.yaw), np.sin(here.yaw)
    ahead = (here.x - start.x) * c + (here.y - start.y) * s  # along the heading
    if ahead <= 0.0:
        return here
    return BasePose(here.x - ahead * c, here.y - ahead * s, here.yaw)


def reposition(here: BasePose, k: int, *, step_m: float, ahead_m: float) -> BasePose:
    """The ``k``-th alternative viewpoint: sideways (alternating sides, growing) and
    ``ahead_m`` along the heading."""
    step = step_m * (1 if k % 2 == 0 else -1) * (k // 2 + 1)
    c, s = np.cos(here.yaw), np.sin(here.yaw)
    return BasePose(here.x - s * step + c * ahead_m, here.y + c * step + s * ahead_m, here.yaw)


# ------------------------------------------------------------------ views and joints
def near_view_tcp(P_base: np.ndarray, robot_cfg: RobotConfig, distance_m: float) -> np.ndarray:
    """TCP pose that puts the left camera on the line of sight to ``P_base``, ``distance_m``
    from it, with the tool level and pointing along the arm base +x."""
    R_tool = upright_tool_rotation(np.array([1.0, 0.0, 0.0]))
    tool2cam = tool2camera(robot_cfg, "left")
    optical = R_tool @ tool2cam[:3, :3] @ np.array([0.0, 0.0, 1.0])
    cam_pos = P_base - distance_m * optical
    flange_pos = cam_pos - R_tool @ tool2cam[:3, 3]
    return make_transform(R_tool, flange_pos) @ flange2tcp(robot_cfg)


def checked_joints(q: np.ndarray) -> np.ndarray:
    """``q`` as six finite floats; anything else is a joint reading out of range
    (:class:`ValueRangeError`: a sensor fault, retried, unlike a pose out of reach)."""
    q = np.asarray(q, dtype=float)
    if q.shape != (6,) or not np.all(np.isfinite(q)):
        raise ValueRangeError(f"joint readings out of range: {q!r}")
    return q


def ik_near(
    tcp2base: np.ndarray, q_near: np.ndarray, robot_cfg: RobotConfig, model: ArmModel
) -> np.ndarray:
    """The joint solution of ``tcp2base`` nearest ``q_near`` (the UR controller's rule).

    :class:`ValueRangeError` for a non-finite reading or a solution further than
    ``arm.max_joint_jump`` from it; :class:`UnreachableError` when there is none.
    """
    flange2base = tcp2base @ invert(flange2tcp(robot_cfg))
    q_near = checked_joints(q_near)
    try:
        q = inverse(flange2base, q_near, model)
    except NoSolutionError as exc:
        raise UnreachableError(f"no possible solutions: {exc}") from exc
    jump = float(np.max(np.abs(q - q_near)))
    if jump > robot_cfg.arm.max_joint_jump:
        raise ValueRangeError(
            f"joint solution {np.degrees(jump):.0f} deg away from q_near "
            f"(limit {np.degrees(robot_cfg.arm.max_joint_jump):.0f} deg)"
        )
    return q


def wrap_into_limits(value: float, limits: tuple[float, float]) -> float:
    """``value`` shifted by a full turn when that brings it into ``limits``."""
    lo, hi = limits
    for k in (0.0, -2 * np.pi, 2 * np.pi):
        if lo <= value + k <= hi:
            return float(value + k)
    return float(value)


@dataclass(frozen=True)
class NearView:
    """The aligned near view of an item: the base goal and the arm joints."""

    base: BasePose
    q: np.ndarray
    P_expected: np.ndarray  # where the item will be in the arm frame at ``base``


def aligned_near_view(
    P_world: np.ndarray,
    *,
    shelf_yaw: float,
    alignment: AlignmentConfig,
    robot_cfg: RobotConfig,
    model: ArmModel,
    q_near: np.ndarray,
    dx: float = 0.0,
    dy: float | None = None,
) -> NearView:
    """Where the task stands and how it holds the arm to look at ``P_world`` from near:
    the base goal puts it at (designed_x + ``dx``, ``dy`` or designed_y) in the arm
    frame, the arm the near-view pose solved near ``q_near``."""
    a = alignment
    goal = base_goal_for(
        P_world, shelf_yaw, a.designed_x_m + dx, a.designed_y_m if dy is None else dy, robot_cfg
    )
    P_base = transform_points(invert(arm2world(goal, robot_cfg)), P_world)
    P_expected = np.array([a.designed_x_m, a.designed_y_m, P_base[2]])
    tcp = near_view_tcp(P_expected, robot_cfg, a.near_view_distance_m)
    return NearView(goal, ik_near(tcp, q_near, robot_cfg, model), P_expected)


# ------------------------------------------------------------------ motion poses
def lift_pose(grasp_tcp: np.ndarray, m: MotionConfig) -> np.ndarray:
    """Straight up off the board by ``lift_height_m``."""
    lift = grasp_tcp.copy()
    lift[2, 3] += m.lift_height_m
    return lift


def retreat_pose(
    lift: np.ndarray, approach: np.ndarray, from_above: bool, m: MotionConfig
) -> np.ndarray:
    """Back along the approach by ``pregrasp_distance_m`` (a top grasp: straight up)."""
    retreat = lift.copy()
    if from_above:
        retreat[2, 3] += m.pregrasp_distance_m
    else:
        retreat[:3, 3] -= m.pregrasp_distance_m * approach
    return retreat


def carry_pose(
    retreat: np.ndarray,
    *,
    grasp_height_m: float,
    table_in_arm_z: float,
    robot_cfg: RobotConfig,
    m: MotionConfig,
) -> np.ndarray:
    """Pulled in towards the base and high enough that the item's bottom clears the
    table top by ``carry_clearance_m`` when the base arrives there."""
    env = robot_cfg.envelope
    carry = retreat.copy()
    carry[0, 3] = max(env.x[0] + m.carry_envelope_margin_m, carry[0, 3] - m.carry_pull_in_m)
    carry[2, 3] = min(
        max(carry[2, 3], table_in_arm_z + grasp_height_m + m.carry_clearance_m), env.z[1]
    )
    return carry


def place_height(P_slot_base: np.ndarray, grasp_height_m: float, m: MotionConfig) -> np.ndarray:
    """The TCP position of the release above the slot (``place_clearance_m``)."""
    return P_slot_base + np.array([0.0, 0.0, grasp_height_m + m.place_clearance_m])


def above_pose(place: np.ndarray, m: MotionConfig) -> np.ndarray:
    """Above the release point, ``place_above_fraction`` x the pre-grasp distance."""
    above = place.copy()
    above[2, 3] += m.pregrasp_distance_m * m.place_above_fraction
    return above


def back_off_pose(
    place: np.ndarray, approach: np.ndarray, from_above: bool, m: MotionConfig
) -> np.ndarray:
    """After the release: the retreat move from the place pose (up for a top grasp, back
    along the approach otherwise), a front grasp also rising ``return_rise_m``."""
    back = retreat_pose(place, approach, from_above, m)
    if not from_above:
        back[2, 3] += m.return_rise_m
    return back


def clear_pose(
    back: np.ndarray, table_in_arm_z: float, robot_cfg: RobotConfig, m: MotionConfig
) -> np.ndarray:
    """Straight up above the placed items before the joint move swings the arm."""
    clear = back.copy()
    clear[2, 3] = min(
        max(back[2, 3], table_in_arm_z + m.return_clearance_m), robot_cfg.envelope.z[1]
    )
    return clear


def recover_poses(
    tcp: np.ndarray, robot_cfg: RobotConfig, m: MotionConfig
) -> tuple[np.ndarray, np.ndarray]:
    """After a failure: up by ``recover_lift_m``, then back by ``recover_back_m``."""
    up = tcp.copy()
    up[2, 3] = min(up[2, 3] + m.recover_lift_m, robot_cfg.envelope.z[1])
    back = up.copy()
    back[:3, 3] -= m.recover_back_m * tcp[:3, 2] * np.array([1.0, 1.0, 0.0])
    return up, back
