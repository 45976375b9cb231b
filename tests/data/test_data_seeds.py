"""Frame seeds, disjoint splits, shards and frame names (pure)."""

import pytest

from lightgrasp.data.seeds import (
    SPAN,
    SPLITS,
    Shard,
    frame_seed,
    frame_stem,
    parse_shard,
    parse_stem,
    seed_range,
)
from lightgrasp.errors import InputError


def test_split_seed_ranges_are_disjoint_across_splits_and_seeds() -> None:
    ranges = [seed_range(seed, split) for seed in range(4) for split in SPLITS]
    for i, a in enumerate(ranges):
        for b in ranges[i + 1 :]:
            assert a.stop <= b.start or b.stop <= a.start
    assert frame_seed(0, "train", SPAN - 1) < frame_seed(0, "val", 0)


def test_dataset_seeds_stay_clear_of_benchmark_trial_seeds() -> None:
    # bench trial seeds are seed * 1000 + level * 100 + trial
    assert frame_seed(0, "train", 0) > 999 * 1000 + 3 * 100 + 99


@pytest.mark.parametrize("num", [1, 2, 7, 10, 101, 2400])
@pytest.mark.parametrize("n", [1, 2, 3, 4, 7])
def test_shards_cover_every_frame_exactly_once(num: int, n: int) -> None:
    seen = [i for k in range(1, n + 1) for i in Shard(k, n).indices(num)]
    assert seen == list(range(num))
    sizes = [len(Shard(k, n).indices(num)) for k in range(1, n + 1)]
    assert max(sizes) - min(sizes) <= 1


def test_parse_shard() -> None:
    assert parse_shard("2/4") == Shard(2, 4)
    assert parse_shard(" 1 / 1 ") == Shard(1, 1)
    assert parse_shard(None) == Shard(1, 1)
    assert str(Shard(3, 5)) == "3/5"


@pytest.mark.parametrize("text", ["0/4", "5/4", "2", "a/b", "1/0", "-1/2", "1/2/3", ""])
def test_bad_shards(text: str) -> None:
    with pytest.raises(InputError):
        parse_shard(text)


def test_frame_names_round_trip() -> None:
    assert frame_stem("val", 42) == "val_0000042"
    assert parse_stem(frame_stem("test", 1234567)) == ("test", 1234567)
    with pytest.raises(InputError):
        parse_stem("train_12")


@pytest.mark.parametrize(
    "seed, split, index",
    [
        (-1, "train", 0),
        (1000, "train", 0),
        (0, "dev", 0),
        (0, "train", -1),
        (0, "train", SPAN),
        (True, "train", 0),
        (0, "train", 1.0),
    ],
)
def test_bad_frame_seed_arguments(seed, split, index) -> None:
    with pytest.raises(InputError):
        frame_seed(seed, split, index)
