"""Per-family results: families from item names, rates per level, halting outcomes."""

from __future__ import annotations

import json

from lightgrasp.bench.families import families_markdown, family_summary, write_families
from lightgrasp.bench.records import AttemptRecord


def _rec(level, trial, item, outcome):
    return AttemptRecord(
        level=level, trial=trial, item=item, seed=1, success=outcome == "delivered",
        outcome=outcome, failure_reason="" if outcome == "delivered" else "why",
    )  # fmt: skip


RECORDS = [
    _rec(1, 1, "bottle_01", "delivered"),
    _rec(2, 1, "bottle_02", "unreachable"),
    _rec(2, 2, "bottle_02", "delivered"),
    _rec(3, 1, "ring_01", "emergency_stop"),
    _rec(3, 1, "tape", "delivered"),  # a shipped item: the side table says ring
]


def test_family_summary_counts_per_level_and_halts():
    s = family_summary(RECORDS)
    b = s["families"]["bottle"]
    assert (b["successes"], b["attempts"]) == (2, 3)
    assert b["levels"]["2"] == {"successes": 1, "attempts": 2}
    assert b["outcomes"] == {"delivered": 2, "unreachable": 1}
    assert s["families"]["ring"]["attempts"] == 2
    assert [h["item"] for h in s["halting"]] == ["ring_01"]


def test_markdown_and_files(tmp_path):
    s = write_families(tmp_path, RECORDS, (1, 2, 3))
    md = (tmp_path / "families.md").read_text()
    assert md == families_markdown(s, (1, 2, 3))
    assert "| bottle | 100 % (1/1) | 50 % (1/2) | - | 67 % (2/3) | unreachable x1 |" in md
    assert "Halting outcomes: 1" in md
    assert json.loads((tmp_path / "families.json").read_text())["families"]["ring"]
