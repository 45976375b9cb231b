"""scripts/compare_results.py on small synthetic results.json files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "compare_results.py"


def results(*attempts: tuple[int, int, str, str, str]) -> dict:
    levels: dict = {}
    for level, trial, item, outcome, reason in attempts:
        items = levels.setdefault(str(level), {"items": {}})["items"]
        row = {"level": level, "trial": trial, "item": item, "outcome": outcome,
               "failure_reason": reason}  # fmt: skip
        items.setdefault(item, {"trials": []})["trials"].append(row)
    return {"schema": "lightgrasp.bench/1", "meta": {}, "levels": levels, "summary": {}}


def run(tmp_path: Path, a: dict, b: dict) -> subprocess.CompletedProcess:
    pa, pb = tmp_path / "a.json", tmp_path / "b.json"
    pa.write_text(json.dumps(a))
    pb.write_text(json.dumps(b))
    return subprocess.run(
        [sys.executable, str(SCRIPT), str(pa), str(pb)], capture_output=True, text=True
    )


BASE = (
    (1, 1, "soup_can", "delivered", ""),
    (1, 2, "soup_can", "item_absent", "not found"),
    (2, 1, "cereal", "delivered", ""),
)


def test_identical_files_pass(tmp_path) -> None:
    r = run(tmp_path, results(*BASE), results(*reversed(BASE)))
    assert r.returncode == 0, r.stdout
    assert "3 attempts in A, 3 in B, 0 differences" in r.stdout


def test_an_outcome_difference_fails_and_is_printed(tmp_path) -> None:
    other = list(BASE)
    other[2] = (2, 1, "cereal", "unreachable", "no possible solutions")
    r = run(tmp_path, results(*BASE), results(*other))
    assert r.returncode == 1
    assert "L2 t1 cereal: A delivered '' != B unreachable 'no possible solutions'" in r.stdout


def test_a_reason_difference_fails(tmp_path) -> None:
    other = list(BASE)
    other[1] = (1, 2, "soup_can", "item_absent", "something else")
    r = run(tmp_path, results(*BASE), results(*other))
    assert r.returncode == 1 and "L1 t2 soup_can" in r.stdout


def test_missing_attempts_fail_on_either_side(tmp_path) -> None:
    r = run(tmp_path, results(*BASE), results(*BASE[:2]))
    assert r.returncode == 1 and "L2 t1 cereal: only in A (delivered)" in r.stdout
    r = run(tmp_path, results(*BASE[:2]), results(*BASE))
    assert r.returncode == 1 and "only in B" in r.stdout


def test_unreadable_input_exits_2(tmp_path) -> None:
    (tmp_path / "bad.json").write_text("{not json")
    r = subprocess.run(
        [sys.executable, str(SCRIPT), str(tmp_path / "bad.json"), str(tmp_path / "bad.json")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "cannot read" in r.stderr
