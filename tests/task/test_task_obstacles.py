"""The gate's path check against the shelf and the table (world-frame boxes)."""

import numpy as np
import pytest
from _arm_double import CFG, MODEL, Q_OK, RecordingArm  # tests/task/_arm_double.py

from lightgrasp.config.world import load_world_config
from lightgrasp.errors import InputError
from lightgrasp.geometry import make_transform
from lightgrasp.kinematics import flange2tcp, forward
from lightgrasp.task import EventLog, GatedArm, UnsafeCommandError
from lightgrasp.task.obstacles import ObstacleBox, first_hit, site_obstacles, tool_points

WORLD = load_world_config()


Q_DOWN = Q_OK + np.radians([0.0, -10.0, 0.0, 0.0, 0.0, 0.0])  # TCP ~0.11 m lower


def _tcp(q):
    return (forward(q, MODEL) @ flange2tcp(CFG))[:3, 3]


def _arm_base_putting_midpoint_at(p_world):
    """Arm base -> world such that the TCP halfway along Q_OK -> Q_DOWN is at p_world."""
    mid = _tcp(0.5 * (Q_OK + Q_DOWN))
    return make_transform(np.eye(3), np.asarray(p_world, float) - mid)


def _gate(arm2world):
    arm, log = RecordingArm(), EventLog()
    gate = GatedArm(arm, CFG, MODEL, log, obstacles=site_obstacles(WORLD), arm2world=arm2world)
    return arm, gate, log


BOARD = WORLD.shelf.board_tops[WORLD.shelf.grasp_board]
T_THROUGH_BOARD = _arm_base_putting_midpoint_at(
    [WORLD.shelf.front_x + 0.2, WORLD.shelf.center_y, BOARD - 0.01]
)


def test_joint_move_sweeping_the_tcp_through_a_board_is_refused() -> None:
    arm, gate, log = _gate(lambda: T_THROUGH_BOARD)
    # both ends are clear of every box: only the path crosses the board
    for q in (Q_OK, Q_DOWN):
        z = (T_THROUGH_BOARD @ np.append(_tcp(q), 1.0))[2]
        assert abs(z - BOARD) > 0.04
    with pytest.raises(UnsafeCommandError, match=r"into the shelf board 1 \(top z 0\.45 m\)"):
        gate.move_j(Q_DOWN, speed=0.5, acceleration=0.5)
    assert arm.calls == []
    refused = log.of_kind("gate")[-1]
    assert refused["verdict"] == "refused" and refused["obstacle"].startswith("shelf board 1")


def test_the_same_move_is_accepted_away_from_the_shelf() -> None:
    away = make_transform(np.eye(3), np.array([0.0, 0.0, 0.0]))  # the start pose, 1.5 m off
    arm, gate, _ = _gate(lambda: away)
    gate.move_j(Q_DOWN, speed=0.5, acceleration=0.5)
    assert arm.calls == ["move_j"]


def test_a_linear_move_into_the_table_is_refused() -> None:
    tb = WORLD.table
    # the TCP 3 cm above the table top; a 6 cm move straight down ends 3 cm inside it
    over = _tcp(Q_OK)
    T = make_transform(np.eye(3), np.array([tb.center_x, tb.center_y, tb.height + 0.03]) - over)
    arm, gate, _ = _gate(lambda: T)
    target = gate.tcp_pose()
    target[2, 3] -= 0.06
    with pytest.raises(UnsafeCommandError, match="delivery table"):
        gate.move_l_tcp(target, speed=0.25, acceleration=0.5)
    assert arm.calls == []


def test_obstacles_need_the_arm_base_pose() -> None:
    with pytest.raises(InputError, match="arm2world"):
        GatedArm(RecordingArm(), CFG, MODEL, EventLog(), obstacles=site_obstacles(WORLD))


def test_a_step_over_a_thin_box_between_two_samples_is_a_hit() -> None:
    board = ObstacleBox("board", (0.0, -1.0, 0.0), (1.0, 1.0, 0.02))
    track = np.array([[[0.5, 0.0, 0.10], [0.5, 0.0, -0.10], [0.5, 0.0, -0.2]]])
    hit = first_hit(track, [board], margin=0.0)
    assert hit is not None and hit.sample == 1 and hit.obstacle == "board"
    beside = track + np.array([2.0, 0.0, 0.0])
    assert first_hit(beside, [board], margin=0.0) is None


def test_backing_out_of_a_box_is_allowed_and_re_entering_is_not() -> None:
    box = ObstacleBox("b", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    out = np.array([[[0.5, 0.5, 0.5], [0.5, 0.5, 1.5], [0.5, 0.5, 2.0]]])
    assert first_hit(out, [box], margin=0.0) is None
    back_in = np.array([[[0.5, 0.5, 0.5], [0.5, 0.5, 1.5], [0.5, 0.5, 0.8]]])
    hit = first_hit(back_in, [box], margin=0.0)
    assert hit is not None and hit.sample == 2


def test_site_obstacles_follow_the_world_config() -> None:
    boxes = {b.name: b for b in site_obstacles(WORLD)}
    s = WORLD.shelf
    assert len(boxes) == len(s.board_tops) + 3 + 1  # boards, two sides, back, table
    top = boxes[f"shelf board {len(s.board_tops) - 1} (top z {s.board_tops[-1]:.2f} m)"]
    assert top.hi[2] == pytest.approx(s.board_tops[-1])
    assert top.lo[0] == pytest.approx(s.front_x)
    assert boxes["shelf left side"].hi[1] == pytest.approx(s.center_y + s.width / 2)
    assert boxes["delivery table"].hi[2] == pytest.approx(WORLD.table.height)
    assert "delivery table" not in {b.name for b in site_obstacles(WORLD, table=False)}


def test_tool_points_are_the_tcp_fingertips_and_cameras() -> None:
    pts = tool_points(CFG)
    assert pts.shape == (5, 3) and np.allclose(pts[0], 0.0)
    g = CFG.gripper
    assert pts[1, 2] == pytest.approx(g.finger_depth_mm / 2000.0)
    assert pts[1, 0] == pytest.approx(-pts[2, 0]) and pts[1, 0] > g.stroke_mm[1] / 2000.0
