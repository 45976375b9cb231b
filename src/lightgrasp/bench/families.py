"""Per-family results of a benchmark run (``families.json`` / ``families.md``).

The family of an item comes from its name (:func:`lightgrasp.config.random_items.
family_of`: ``bottle_03`` -> ``bottle``; the shipped items have a side table), so the
table can be built from any ``results.json`` without changing its schema.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from lightgrasp.bench.records import AttemptRecord
from lightgrasp.config.random_items import family_of
from lightgrasp.io import atomic_write_text

HALTING = ("camera_fault", "critical_error", "emergency_stop")


def family_summary(records: Iterable[AttemptRecord]) -> dict[str, Any]:
    """{family: {"levels": {level: {successes, attempts}}, "successes", "attempts",
    "outcomes": {outcome: count}}} plus ``"halting"``: the halting attempts."""
    fams: dict[str, Any] = {}
    halting = []
    for r in records:
        f = fams.setdefault(
            family_of(r.item), {"levels": {}, "successes": 0, "attempts": 0, "outcomes": Counter()}
        )
        lv = f["levels"].setdefault(str(r.level), {"successes": 0, "attempts": 0})
        for d in (f, lv):
            d["attempts"] += 1
            d["successes"] += int(r.success)
        f["outcomes"][r.outcome] += 1
        if r.outcome in HALTING:
            halting.append(
                {"level": r.level, "trial": r.trial, "item": r.item, "outcome": r.outcome,
                 "reason": r.failure_reason}
            )  # fmt: skip
    out = {
        name: {**f, "outcomes": dict(sorted(f["outcomes"].items()))}
        for name, f in sorted(fams.items())
    }
    return {"families": out, "halting": halting}


def _rate(successes: int, attempts: int) -> str:
    if attempts == 0:
        return "-"
    return f"{round(100 * successes / attempts)} % ({successes}/{attempts})"


def families_markdown(summary: dict[str, Any], levels: Iterable[int]) -> str:
    names = [str(lv) for lv in levels]
    head = "| Family | " + " | ".join(f"L{lv}" for lv in names) + " | All | Failures |"
    lines = ["# Results per item family", "", head, "|" + " --- |" * (len(names) + 3)]
    for name, f in summary["families"].items():
        cells = [_rate(**f["levels"].get(lv, {"successes": 0, "attempts": 0})) for lv in names]
        fails = ", ".join(f"{k} x{v}" for k, v in f["outcomes"].items() if k != "delivered")
        row = [name, *cells, _rate(f["successes"], f["attempts"]), fails or "-"]
        lines.append("| " + " | ".join(row) + " |")
    lines += ["", f"Halting outcomes: {len(summary['halting'])}"]
    lines += [
        f"- L{h['level']} t{h['trial']} {h['item']}: {h['outcome']}: {h['reason']}"
        for h in summary["halting"]
    ]
    return "\n".join(lines) + "\n"


def write_families(
    out_dir: str | Path, records: Iterable[AttemptRecord], levels: Iterable[int]
) -> dict[str, Any]:
    """Write ``families.json`` and ``families.md`` to ``out_dir``; returns the summary."""
    out = Path(out_dir)
    summary = family_summary(records)
    atomic_write_text(out / "families.json", json.dumps(summary, indent=2) + "\n")
    atomic_write_text(out / "families.md", families_markdown(summary, levels))
    return summary
