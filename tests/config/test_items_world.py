"""configs/items.yaml and configs/world.yaml: defaults load, paper values, bad values name
the key."""

import copy

import pytest

from lightgrasp.config.items import (
    default_items_path,
    item_catalogue_from_dict,
    load_item_catalogue,
)
from lightgrasp.config.loader import load_yaml
from lightgrasp.config.world import default_world_path, load_world_config, world_config_from_dict
from lightgrasp.errors import ConfigError, InputError

# Paper tables 2 and 3 (grams).
PAPER_MASSES_G = {
    "water_bottle": 526,
    "sparkling_can": 268,
    "cereal": 32,
    "egg_toy": 53,
    "protein_drink": 387,
    "soup_can": 337,
    "glass": 17,
    "soap": 95,
    "toothpaste": 130,
    "lotion": 167,
    "honey": 363,
}


def test_catalogue_has_the_paper_items_and_masses() -> None:
    cat = load_item_catalogue()
    assert [i.name for i in cat.level(1)] == [
        "water_bottle",
        "sparkling_can",
        "cereal",
        "egg_toy",
        "protein_drink",
        "soup_can",
    ]
    assert [i.name for i in cat.level(2)] == ["glass", "soap", "toothpaste", "lotion", "honey"]
    assert [i.name for i in cat.level(3)] == [
        "conditioner",
        "sweet_bag",
        "cleaner_spray",
        "tape",
        "canned_meat",
    ]
    for name, grams in PAPER_MASSES_G.items():
        assert cat.get(name).mass_kg == pytest.approx(grams / 1000.0)
        assert "paper" in cat.get(name).mass_source
    for item in cat.level(3):
        assert item.mass_kg > 0 and "chosen" in item.mass_source
    assert cat.get("sweet_bag").rigid_approximation
    assert any("lying" in i.poses for i in cat.level(2))
    assert all(i.poses == ("upright",) for i in cat.level(1))


def test_tape_ring_expands_into_box_segments() -> None:
    tape = load_item_catalogue().get("tape")
    assert len(tape.parts) == 16 and all(p.shape == "box" for p in tape.parts)
    # wall 17.5 mm, width 48 mm
    assert tape.parts[0].size[0] == pytest.approx(0.00875)
    assert tape.parts[0].size[2] == pytest.approx(0.024)


def _items() -> dict:
    return load_yaml(default_items_path())


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda d: d["items"]["soap"].update(mass_g=-3), r"items\.soap\.mass_g: value -3"),
        (
            lambda d: d["items"]["soap"].update(poses=["upright", "flying"]),
            r"items\.soap\.poses\[1\]: expected one of 'upright' or 'lying', got 'flying'",
        ),
        (
            lambda d: d["items"]["soap"]["parts"][0].update(shape="cone"),
            r"items\.soap\.parts\[0\]\.shape: expected one of",
        ),
        (
            lambda d: d["items"]["soap"]["parts"][0].update(size_mm=[1, 2]),
            r"items\.soap\.parts\[0\]\.size_mm: expected 3 values",
        ),
        (
            lambda d: d["items"]["soap"]["parts"][0].update(color="#12"),
            r"items\.soap\.parts\[0\]\.color: expected a colour",
        ),
        (lambda d: d["items"]["soap"].update(colour="red"), r"items\.soap\.colour: unknown key"),
        (
            lambda d: d["items"]["tape"]["parts"][0].update(size_mm=[50, 75, 48]),
            r"items\.tape\.parts\[0\]\.size_mm: ring inner diameter",
        ),
        (
            lambda d: d["items"]["soap"]["parts"][0]["label"].update(pattern="zigzag"),
            r"items\.soap\.parts\[0\]\.label\.pattern: expected one of",
        ),
        (
            lambda d: d["items"]["conditioner"]["grasp_hints"][0].update(close_axis="z"),
            r"items\.conditioner\.grasp_hints\[0\]\.close_axis",
        ),
        (lambda d: d["items"]["soap"].pop("level"), r"items\.soap\.level: missing required key"),
    ],
)
def test_bad_item_values_name_the_key(edit, match: str) -> None:
    data = copy.deepcopy(_items())
    edit(data)
    with pytest.raises(ConfigError, match=match):
        item_catalogue_from_dict(data)


def test_unknown_item_and_level_are_input_errors() -> None:
    cat = load_item_catalogue()
    with pytest.raises(InputError, match="unknown item 'banana'"):
        cat.get("banana")
    with pytest.raises(InputError, match="no items for level 7"):
        cat.level(7)


def test_world_layout_meets_the_benchmark() -> None:
    w = load_world_config()
    s, t = w.shelf, w.table
    assert 0.40 <= s.grasp_board_top <= 0.55
    above = s.board_tops[s.grasp_board + 1] - s.board_thickness - s.grasp_board_top
    assert above >= 0.45
    assert s.front_x - (t.center_x + t.size_x / 2) >= 3.0
    assert all(t.in_zone(x, y) for x, y in t.slots)
    assert s.front_x - w.robot.start.x == pytest.approx(1.5, abs=0.1)
    assert w.robot.start.yaw == 0.0 and len(w.robot.observe_q) == 6
    assert w.sim.impratio >= 5 and w.sim.timestep <= 0.0025


def _world() -> dict:
    return load_yaml(default_world_path())


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda d: d["shelf"].update(board_tops=[0.1, 0.5, 0.4]), r"shelf\.board_tops: expected"),
        (lambda d: d["shelf"].update(grasp_board=5), r"shelf\.grasp_board: value 5 is above"),
        (lambda d: d["table"].update(zone_x=[-3.0, -1.2]), r"table\.zone_x: zone"),
        (lambda d: d["table"]["slots"].append([0.0, 0.0]), r"table\.slots\[6\]: slot"),
        (lambda d: d["shelf"].update(front_x=1.5), r"the benchmark needs >= 3.0 m"),
        (lambda d: d["robot"].update(observe_q_deg=[0, 0]), r"robot\.observe_q_deg: expected 6"),
        (lambda d: d["sim"].update(timestep=1.0), r"sim\.timestep: value 1.0 is above"),
        (lambda d: d["shelf"]["row"].update(gap=1), r"shelf\.row\.gap: unknown key"),
    ],
)
def test_bad_world_values_name_the_key(edit, match: str) -> None:
    data = copy.deepcopy(_world())
    edit(data)
    with pytest.raises(ConfigError, match=match):
        world_config_from_dict(data)
