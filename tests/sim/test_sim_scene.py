"""make_scene: deterministic placement on the grasp board, gaps, poses; item geometry."""

import numpy as np
import pytest

from lightgrasp.config.items import load_item_catalogue
from lightgrasp.config.world import load_world_config
from lightgrasp.errors import InputError
from lightgrasp.sim.scene import make_scene, pose_rotation
from lightgrasp.sim.shapes import item_bounds, matrix_from_quat, quat_from_matrix, width_through

CAT = load_item_catalogue()
WORLD = load_world_config()
STROKE_M = 0.085


@pytest.mark.parametrize("level", [1, 2, 3])
@pytest.mark.parametrize("seed", [0, 1, 7, 123])
def test_items_stand_in_a_row_on_the_board(level: int, seed: int) -> None:
    scene = make_scene(level, seed, CAT, WORLD)
    s = WORLD.shelf
    assert scene.names() == tuple(i.name for i in CAT.level(level))
    prints = [p.footprint for p in scene.items]
    for x0, x1, y0, y1 in prints:
        assert s.front_x < x0 < x1 < s.front_x + s.depth
        assert abs(y0 - s.center_y) <= s.row.length / 2 + 1e-9
        assert abs(y1 - s.center_y) <= s.row.length / 2 + 1e-9
    # left to right as the robot sees them: +y to -y, >= 5 cm between footprints
    for (_, _, y0_left, _), (_, _, _, y1_right) in zip(prints, prints[1:], strict=False):
        assert y0_left - y1_right >= s.row.min_gap - 1e-9
    for p in scene.items:
        lo, _ = item_bounds(CAT.get(p.name), p.rotation)
        assert p.position[2] + lo[2] == pytest.approx(s.grasp_board_top, abs=1e-3)


def test_same_seed_same_scene_and_seeds_differ() -> None:
    assert make_scene(2, 5, CAT, WORLD) == make_scene(2, 5, CAT, WORLD)
    assert make_scene(2, 5, CAT, WORLD) != make_scene(2, 6, CAT, WORLD)


def test_level2_mixes_upright_and_lying_and_others_stay_upright() -> None:
    for seed in range(20):
        poses = {p.pose for p in make_scene(2, seed, CAT, WORLD).items}
        assert poses == {"upright", "lying"}
        assert {p.pose for p in make_scene(1, seed, CAT, WORLD).items} == {"upright"}
        assert {p.pose for p in make_scene(3, seed, CAT, WORLD).items} == {"upright"}


def test_items_and_forced_poses() -> None:
    scene = make_scene(2, 0, CAT, WORLD, items=["honey", "soap"], poses={"honey": "lying"})
    assert scene.names() == ("honey", "soap")
    assert scene.get("honey").pose == "lying"


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"items": ["banana"]}, "unknown item 'banana'"),
        ({"items": ["soap", "soap"]}, "items must be distinct"),
        ({"items": ["glass"], "poses": {"glass": "lying"}}, "does not allow pose 'lying'"),
        ({"poses": {"tape": "lying"}}, "not among the scene's items"),
    ],
)
def test_bad_scene_requests(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        make_scene(2, 0, CAT, WORLD, **kwargs)


def test_too_many_items_do_not_fit() -> None:
    every = list(CAT.names())
    with pytest.raises(InputError, match="need .* of board"):
        make_scene(1, 0, CAT, WORLD, items=every)
    with pytest.raises(InputError, match="seed must be a non-negative integer"):
        make_scene(1, -1, CAT, WORLD)


def test_level1_items_fit_the_gripper_and_level3_needs_other_grasps() -> None:
    for item in CAT.level(1):
        lo, hi = item_bounds(item, collision_only=True)
        assert hi[1] - lo[1] < STROKE_M, item.name  # all narrower than 85 mm
    wide = []
    for item in CAT.level(3):
        lo, hi = item_bounds(item, collision_only=True)
        centroid = 0.5 * (lo + hi)
        if width_through(item, centroid, axis=1) > STROKE_M:
            wide.append(item.name)
        for hint in item.grasp_hints:  # every alternative fits the stroke
            assert hint.width < STROKE_M
            axis = {"x": 0, "y": 1}[hint.close_axis]
            assert width_through(item, np.array(hint.point), axis) == pytest.approx(
                hint.width, abs=0.003
            )
    assert len(wide) >= 3 and {"conditioner", "canned_meat", "tape"} <= set(wide)


def test_quaternion_round_trip_and_lying_pose() -> None:
    rng = np.random.default_rng(0)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q = q if q[0] >= 0 else -q
        assert np.allclose(quat_from_matrix(matrix_from_quat(q)), q, atol=1e-12)
    R = pose_rotation(CAT.get("toothpaste"), "lying")
    assert abs(R[2, 2]) < 1e-12  # the item's z axis is horizontal
