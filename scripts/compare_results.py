#!/usr/bin/env python3
"""Compare two benchmark results.json files attempt by attempt.

Usage: ``python scripts/compare_results.py A.json B.json``

An attempt is keyed by (level, trial, item); its outcome and failure reason must be the
same in both files, and both files must hold the same attempts. Every difference is
printed; the exit status is 0 when there is none, 1 when there is any, 2 on bad input.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

Key = tuple[int, int, str]


def attempts(data: dict[str, Any]) -> dict[Key, tuple[str, str]]:
    """(level, trial, item) -> (outcome, reason) of a ``lightgrasp.bench/1`` document."""
    out: dict[Key, tuple[str, str]] = {}
    for level in data["levels"].values():
        for item in level["items"].values():
            for t in item["trials"]:
                key = (int(t["level"]), int(t["trial"]), str(t["item"]))
                out[key] = (str(t["outcome"]), str(t.get("failure_reason") or ""))
    return out


def differences(a: dict[Key, tuple[str, str]], b: dict[Key, tuple[str, str]]) -> list[str]:
    """One line per attempt that is missing from one side or differs."""
    lines = []
    for key in sorted(set(a) | set(b)):
        where = f"L{key[0]} t{key[1]} {key[2]}"
        if key not in b:
            lines.append(f"{where}: only in A ({a[key][0]})")
        elif key not in a:
            lines.append(f"{where}: only in B ({b[key][0]})")
        elif a[key] != b[key]:
            (oa, ra), (ob, rb) = a[key], b[key]
            lines.append(f"{where}: A {oa} {ra!r} != B {ob} {rb!r}")
    return lines


def load(path: str) -> dict[Key, tuple[str, str]]:
    try:
        return attempts(json.loads(Path(path).read_text(encoding="utf-8")))
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
        raise SystemExit(
            f"compare_results: cannot read {path}: {type(exc).__name__}: {exc}"
        ) from None


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: compare_results.py A.json B.json", file=sys.stderr)
        return 2
    try:
        a, b = load(argv[0]), load(argv[1])
    except SystemExit as exc:
        print(exc, file=sys.stderr)
        return 2
    diff = differences(a, b)
    for line in diff:
        print(line)
    print(f"{len(a)} attempts in A, {len(b)} in B, {len(diff)} differences")
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
