"""The procedural item generator: deterministic per seed, new per seed, the paper's level
rules, retail-range sizes, the items.yaml format round trip and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.config.item_families import FAMILIES, LEVEL_FAMILIES, MAX_GRASP_MM
from lightgrasp.config.items import load_item_catalogue
from lightgrasp.config.random_items import (
    family_of,
    level_counts,
    random_catalogue,
    row_width_mm,
)
from lightgrasp.errors import InputError

SEEDS = range(1, 21)  # development seeds only (900-999 are held out)


def test_same_seed_same_catalogue_new_seed_new_one():
    a, b = random_catalogue(7, 16), random_catalogue(7, 16)
    assert a.yaml_text() == b.yaml_text()
    texts = {random_catalogue(s, 16).yaml_text() for s in SEEDS}
    assert len(texts) == len(SEEDS)


def test_levels_follow_the_papers_split_and_families():
    rc = random_catalogue(3, 16)
    levels = [i.level for i in rc.catalogue.items]
    assert [levels.count(lv) for lv in (1, 2, 3)] == [6, 5, 5]
    for item in rc.catalogue.items:
        fam = rc.families[item.name]
        assert family_of(item.name) == fam and fam in LEVEL_FAMILIES[item.level]
        assert item.name.startswith(fam + "_")


@pytest.mark.parametrize("seed", SEEDS)
def test_level_rules_and_retail_ranges(seed):
    rc = random_catalogue(seed, 16)
    for item in rc.catalogue.items:
        assert 5.0 <= item.mass_kg * 1000.0 <= 3000.0
        assert 0.3 <= item.friction <= 0.9
        lo = np.min([np.asarray(p.pos) - max(p.size) for p in item.collision_parts], axis=0)
        hi = np.max([np.asarray(p.pos) + max(p.size) for p in item.collision_parts], axis=0)
        assert np.all(hi - lo < 0.32)  # fits the board's headroom and depth
        if item.level == 1:
            assert item.poses == ("upright",)
        if item.level == 2:
            assert set(item.poses) == {"upright", "lying"}
    for name, fam in rc.families.items():
        item = rc.catalogue.get(name)
        if item.level in (1, 2) and fam in ("box", "can_jar", "bottle"):
            body = item.collision_parts[0]
            width = 2000.0 * (body.size[1] if body.shape == "box" else body.size[0])
            assert width <= MAX_GRASP_MM + 2.5  # Level 1/2: graspable across the face
        if item.level == 3 and fam in ("box", "bottle"):
            body = item.collision_parts[0]
            assert body.size[1] * 2000.0 > 85.0  # Level 3: wider than the stroke
            assert body.size[0] * 2000.0 <= MAX_GRASP_MM  # ... but not from above


def test_every_family_appears_over_the_dev_seeds():
    seen = set()
    for s in SEEDS:
        seen |= set(random_catalogue(s, 16).families.values())
    assert seen == set(FAMILIES)


def test_row_width_bounds_the_rotated_item():
    rc = random_catalogue(2, 16)
    from lightgrasp.config.item_families import Drawn

    entry = rc.data["items"][rc.catalogue.level(2)[0].name]
    d = Drawn("box", entry, (30.0, 60.0, 150.0))
    assert row_width_mm(d, "upright") >= 60.0
    assert row_width_mm(d, "lying") >= max(60.0, 30.0) - 1e-9


def test_yaml_round_trip(tmp_path):
    rc = random_catalogue(4, 16)
    path = tmp_path / "items.yaml"
    path.write_text(rc.yaml_text())
    again = load_item_catalogue(path)
    assert again.names() == rc.catalogue.names()
    for a, b in zip(again.items, rc.catalogue.items, strict=True):
        assert a.mass_kg == pytest.approx(b.mass_kg) and a.poses == b.poses
        assert len(a.parts) == len(b.parts)


def test_level_counts():
    assert level_counts(16, (1, 2, 3)) == {1: 6, 2: 5, 3: 5}
    assert level_counts(3, (1, 2, 3)) == {1: 1, 2: 1, 3: 1}
    assert level_counts(4, (3,)) == {3: 4}
    assert sum(level_counts(31, (1, 2, 3)).values()) == 31


def test_family_of_names():
    assert family_of("can_jar_03") == "can_jar"
    assert family_of("tape") == "ring" and family_of("honey") == "bottle"
    assert family_of("mystery") == "other" and family_of("box_x") == "other"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"seed": -1, "count": 16}, "seed must be"),
        ({"seed": 1, "count": 0}, "count must be"),
        ({"seed": 1, "count": 2}, "at least one item per level"),
        ({"seed": 1, "count": 16, "levels": (4,)}, "levels must be"),
        ({"seed": 1, "count": 40, "levels": (3,)}, "do not fit"),
        ({"seed": 1, "count": 16, "row_length_m": 0.0}, "row_length_m"),
    ],
)
def test_bad_input(kwargs, match):
    with pytest.raises(InputError, match=match):
        random_catalogue(**kwargs)


def test_a_drawn_catalogue_survives_pickling_for_the_bench_workers() -> None:
    """bench --workers / --ray send the catalogue to spawned processes by pickle."""
    import pickle

    rc = random_catalogue(5, 8)
    back = pickle.loads(pickle.dumps(rc.catalogue))
    assert back == rc.catalogue
    assert [i.name for i in back.items] == [i.name for i in rc.catalogue.items]


def test_families_restrict_the_draw_and_drop_levels_they_cannot_serve() -> None:
    """A training catalogue with families held out never draws them; ring and blister
    serve only Level 3, so a held-out-family catalogue is all Level 3."""
    train = ("box", "can_jar", "bottle", "tube", "pouch", "odd")
    for seed in range(5):
        rc = random_catalogue(seed, 16, families=train)
        assert set(rc.families.values()) <= set(train)
    held = random_catalogue(3, 6, families=("ring", "blister"))
    assert set(held.families.values()) <= {"ring", "blister"}
    assert {i.level for i in held.catalogue.items} == {3}


@pytest.mark.parametrize(
    ("families", "match"),
    [(("sock",), "unknown item families"), ((), "unknown item families")],
)
def test_bad_families(families, match) -> None:
    with pytest.raises(InputError, match=match):
        random_catalogue(1, 16, families=families)


def test_families_serving_none_of_the_levels() -> None:
    with pytest.raises(InputError, match="serve none of the levels"):
        random_catalogue(1, 6, families=("ring",), levels=(1, 2))
