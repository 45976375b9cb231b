"""Picking by position: the target rules (pure geometry), the grasp board's region, the
far-view choice and the near-view re-identification on analytic frames."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.config.robot import load_robot_config
from lightgrasp.config.task import load_task_config
from lightgrasp.config.world import load_world_config
from lightgrasp.errors import InputError
from lightgrasp.hardware.protocols import Frame, GroundTruth
from lightgrasp.perception.synthetic import Cylinder, shelf_scene
from lightgrasp.task import EventLog, ItemNotFoundError, OraclePerceiver
from lightgrasp.task.attempt import Capture
from lightgrasp.task.perceivers import OBJECT, can_observe_all
from lightgrasp.task.targeting import TargetContext, detect_target
from lightgrasp.task.targets import (
    TARGET_RULES,
    BoardRegion,
    board_region,
    choose_target,
    left_axis,
    reidentify,
    target_rule,
)

P = np.array([[2.1, 0.30, 0.50], [2.2, -0.25, 0.50], [2.05, 0.02, 0.52]])


def test_target_rules_and_names() -> None:
    assert TARGET_RULES == ("leftmost", "rightmost", "nearest")
    assert [target_rule(t) for t in ("leftmost", "nearest", "soup_can")] == [
        "leftmost", "nearest", None,
    ]  # fmt: skip


def test_left_is_world_plus_y_facing_the_shelf_and_turns_with_it() -> None:
    np.testing.assert_allclose(left_axis(0.0), [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(left_axis(np.pi / 2), [-1.0, 0.0], atol=1e-12)


def test_choose_target_by_rule() -> None:
    assert choose_target(P, "leftmost", shelf_yaw=0.0, robot_xy=(0.5, 0.0)) == 0
    assert choose_target(P, "rightmost", shelf_yaw=0.0, robot_xy=(0.5, 0.0)) == 1
    assert choose_target(P, "nearest", shelf_yaw=0.0, robot_xy=(0.5, 0.0)) == 2
    assert choose_target(P, "nearest", shelf_yaw=0.0, robot_xy=(2.2, -0.6)) == 1
    # a shelf that faces +y (robot heading 90 deg): left is world -x
    assert choose_target(P, "leftmost", shelf_yaw=np.pi / 2, robot_xy=(0, 0)) == 2
    assert choose_target(P, "rightmost", shelf_yaw=np.pi / 2, robot_xy=(0, 0)) == 1
    assert choose_target(P[:1], "rightmost", shelf_yaw=0.0, robot_xy=(0, 0)) == 0


@pytest.mark.parametrize(
    ("points", "rule", "match"),
    [
        (np.zeros((0, 3)), "leftmost", "at least one object"),
        (P, "middle", "unknown target rule 'middle'"),
        (P[:, :2], "leftmost", r"points \(N, 3\)"),
        (np.array([[np.nan, 0.0, 0.0]]), "leftmost", "finite"),
    ],
)
def test_choose_target_bad_input(points: np.ndarray, rule: str, match: str) -> None:
    with pytest.raises(InputError, match=match):
        choose_target(points, rule, shelf_yaw=0.0, robot_xy=(0, 0))


def test_reidentify_takes_the_nearest_within_the_tolerance() -> None:
    assert reidentify(P[2] + [0.01, -0.01, 0.0], P, tolerance_m=0.05) == 2
    assert reidentify(P[2] + [0.0, 0.06, 0.0], P, tolerance_m=0.05) is None
    assert reidentify(P[0], np.zeros((0, 3)), tolerance_m=0.05) is None
    with pytest.raises(InputError, match="tolerance_m"):
        reidentify(P[0], P, tolerance_m=0.0)
    with pytest.raises(InputError, match="3-vector"):
        reidentify([1.0, 2.0], P, tolerance_m=0.05)


def test_board_region_of_the_shipped_world() -> None:
    w = load_world_config()
    region = board_region(w)
    s = w.shelf
    top = s.grasp_board_top
    on_board = [s.front_x + 0.12, s.center_y + 0.4, top + 0.06]
    below = [s.front_x + 0.12, 0.0, s.board_tops[0] + 0.06]  # the board underneath
    table = [w.table.center_x, 0.0, w.table.top_z + 0.06]  # delivered items
    beside = [s.front_x + 0.12, s.center_y + s.width, top + 0.06]
    assert region.contains(np.array([on_board, below, table, beside])).tolist() == [
        True, False, False, False,
    ]  # fmt: skip
    assert region.z[1] == pytest.approx(s.board_tops[s.grasp_board + 1] - s.board_thickness)
    with pytest.raises(InputError, match="lo < hi"):
        BoardRegion((1.0, 0.0), (0.0, 1.0), (0.0, 1.0))


# --------------------------------------------------------------- on analytic frames
BOARD = BoardRegion(x=(0.4, 0.8), y=(-0.5, 0.5), z=(0.07, 0.5))
# label -> a can on the board (the arm base frame is the world here)
CANS = {1: (0.55, 0.13), 2: (0.56, 0.0), 3: (0.54, -0.13)}


def _capture(cans: dict[int, tuple[float, float]]) -> Capture:
    shapes = [(k, Cylinder((x, y, 0.16), 0.033, 0.12)) for k, (x, y) in cans.items()]
    sc = shelf_scene(shapes, target=(0.55, 0.0, 0.13), distance=0.45)
    labels = np.where(sc.labels > 0, sc.labels, 0).astype(np.int32)
    frame = Frame(
        rgb=sc.rgb(),
        depth=sc.depth.astype(np.float32),
        intrinsics=sc.intrinsics,
        cam2flange=np.eye(4),
        side="left",
        timestamp_s=0.0,
        ground_truth=GroundTruth(labels, {k: f"can{k}" for k in (1, 2, 3)}),
    )
    return Capture(frame, sc.cam2base, "left")


def _detect(cap: Capture, ctx: TargetContext, log: EventLog | None = None):  # noqa: ANN202
    return detect_target(
        cap,
        ctx,
        perceiver=OraclePerceiver(min_pixels=50),
        task_cfg=load_task_config(),
        robot_cfg=load_robot_config(),
        arm2world=np.eye(4),
        log=log or EventLog(),
    )


@pytest.mark.parametrize(("rule", "label"), [("leftmost", 1), ("rightmost", 3)])
def test_far_view_chooses_by_rule_among_every_object(rule: str, label: int) -> None:
    cap = _capture(CANS)
    log = EventLog()
    det = _detect(cap, TargetContext(rule, BOARD, 0.0), log)
    truth = cap.frame.ground_truth.instance_ids == label  # type: ignore[union-attr]
    assert det.observation.name == OBJECT
    assert np.array_equal(det.observation.mask, truth)
    assert not (det.observation.mask & det.observation.obstacles).any()
    np.testing.assert_allclose(det.P_world[:2], CANS[label], atol=0.04)
    (ev,) = log.of_kind("objects")
    assert ev["view"] == "far" and len(ev["P_world"]) == 3


def test_objects_off_the_board_are_ignored() -> None:
    cap = _capture(CANS)
    narrow = BoardRegion(x=BOARD.x, y=(-0.5, 0.08), z=BOARD.z)  # can 1 (y 0.13) is off it
    det = _detect(cap, TargetContext("leftmost", narrow, 0.0))
    np.testing.assert_allclose(det.P_world[:2], CANS[2], atol=0.04)
    high = BoardRegion(x=BOARD.x, y=BOARD.y, z=(0.30, 0.60))  # the board above: all off
    with pytest.raises(ItemNotFoundError, match="no object on the grasp board"):
        _detect(cap, TargetContext("leftmost", high, 0.0))
    with pytest.raises(ItemNotFoundError, match="no object seen"):
        _detect(_capture({}), TargetContext("leftmost", BOARD, 0.0))


def test_objects_passed_over_are_not_chosen_again() -> None:
    cap = _capture(CANS)
    first = _detect(cap, TargetContext("leftmost", BOARD, 0.0))
    skip = (first.P_world + [0.01, 0.0, 0.0],)  # seen again from another viewpoint
    det = _detect(cap, TargetContext("leftmost", BOARD, 0.0, skip_world=skip))
    np.testing.assert_allclose(det.P_world[:2], CANS[2], atol=0.04)
    every = tuple(
        _detect(cap, TargetContext(r, BOARD, 0.0)).P_world for r in ("leftmost", "rightmost")
    )
    every += (det.P_world,)
    with pytest.raises(ItemNotFoundError, match="but the 3 passed over"):
        _detect(cap, TargetContext("leftmost", BOARD, 0.0, skip_world=every))


def test_near_view_reidentifies_the_far_choice() -> None:
    far = _detect(_capture(CANS), TargetContext("leftmost", BOARD, 0.0))
    # the near view sees the objects a little apart (a new viewpoint): still the same can
    moved = {k: (x + 0.01, y - 0.01) for k, (x, y) in CANS.items()}
    near = _detect(_capture(moved), TargetContext("leftmost", BOARD, 0.0, far.P_world))
    truth = near.frame.ground_truth.instance_ids == 1  # type: ignore[union-attr]
    assert np.array_equal(near.observation.mask, truth)
    # the chosen can has gone: the others are too far from its estimate
    gone = {k: v for k, v in CANS.items() if k != 1}
    with pytest.raises(ItemNotFoundError, match=r"not within 0.050 m of its far estimate"):
        _detect(_capture(gone), TargetContext("leftmost", BOARD, 0.0, far.P_world))


def test_a_perceiver_without_observe_all_is_refused() -> None:
    class Named:
        name = "named"

        def observe(self, frame, item, *, min_confidence=None):  # noqa: ANN001, ANN202
            raise AssertionError("not called")

    assert not can_observe_all(Named()) and can_observe_all(OraclePerceiver())
    with pytest.raises(InputError, match="cannot see objects by position"):
        detect_target(
            _capture(CANS), TargetContext("leftmost", BOARD, 0.0), perceiver=Named(),  # type: ignore[arg-type]
            task_cfg=load_task_config(), robot_cfg=load_robot_config(), arm2world=np.eye(4),
            log=EventLog(),
        )  # fmt: skip
