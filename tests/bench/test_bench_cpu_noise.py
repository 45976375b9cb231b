"""Machine noise beside a timing: steal time from /proc/stat, the same input's spread."""

from __future__ import annotations

from pathlib import Path

import pytest

from lightgrasp.bench.cpu_noise import cpu_times, load_1min, repeat_spread, steal_pct


def test_steal_share_between_two_readings(tmp_path: Path) -> None:
    stat = tmp_path / "stat"
    stat.write_text("cpu  100 0 50 800 10 0 0 40 7 0\ncpu0 1 2 3 4 5 6 7 8\n")
    a = cpu_times(stat)
    assert a == (100, 0, 50, 800, 10, 0, 0, 40, 7, 0)
    stat.write_text("cpu  160 0 60 820 10 0 0 60 9 0\n")
    b = cpu_times(stat)
    # 20 stolen of 60 + 10 + 20 + 20 = 110 ticks (guest time is inside user already)
    assert steal_pct(a, b) == pytest.approx(18.18, abs=0.01)
    assert steal_pct(a, a) is None and steal_pct(None, b) is None


@pytest.mark.parametrize("text", ["", "intr 1 2 3\n", "cpu 1 2 x 4 5 6 7 8\n", "cpu 1 2\n"])
def test_unreadable_stat_gives_none(tmp_path: Path, text: str) -> None:
    stat = tmp_path / "stat"
    stat.write_text(text)
    assert cpu_times(stat) is None
    assert cpu_times(tmp_path / "absent") is None


def test_this_machine_reads() -> None:
    t = cpu_times()
    if t is not None:
        assert len(t) >= 8 and all(v >= 0 for v in t)
    assert load_1min() is None or load_1min() >= 0


def test_repeat_spread_is_over_each_inputs_own_median() -> None:
    # frame a: 10, 10, 20 (median 10); frame b: 30, 30, 30; frame c once (left out)
    keys = ["a", "a", "a", "b", "b", "b", "c"]
    times = [10.0, 10.0, 20.0, 30.0, 30.0, 30.0, 99.0]
    assert repeat_spread(keys, times, q=100) == 2.0
    assert repeat_spread(keys, times, q=50) == 1.0
    assert repeat_spread(["a", "b"], [1.0, 2.0]) is None
