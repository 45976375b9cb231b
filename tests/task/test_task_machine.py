"""The state table: consistent, drawn in docs/DESIGN.md, and the only way in is public."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from lightgrasp.task import Outcome, PickAndPlace, State
from lightgrasp.task.machine import FIRST, TABLE, mermaid, render_png

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src" / "lightgrasp"


def test_every_state_has_a_method_and_known_successors() -> None:
    for state, spec in TABLE.items():
        assert callable(getattr(PickAndPlace, spec.method, None)), spec.method
        assert set(spec.next) <= set(TABLE), state
        assert spec.retry_to is None or (spec.retry_to in TABLE and spec.value_retry)
        assert all(isinstance(o, Outcome) for o in spec.ends)
    assert set(TABLE) == set(State) - {State.FAULT, State.RECOVER}


def test_every_state_is_reachable_and_done_delivers() -> None:
    seen, todo = set(), [FIRST]
    while todo:
        s = todo.pop()
        if s not in seen:
            seen.add(s)
            todo.extend(TABLE[s].next)
    assert seen == set(TABLE)
    assert TABLE[State.DONE].ends == (Outcome.DELIVERED,) and not TABLE[State.DONE].next


def test_the_diagram_in_the_design_doc_is_the_table() -> None:
    text = (ROOT / "docs" / "DESIGN.md").read_text(encoding="utf-8")
    begin, end = "<!-- state-diagram:begin", "<!-- state-diagram:end -->"
    assert begin in text and end in text
    block = text.split(begin, 1)[1].split(end, 1)[0]
    body = block.split("```mermaid\n", 1)[1].split("```", 1)[0]
    assert body == mermaid(), "run: PYTHONPATH=src python scripts/state_diagram.py"
    for state in TABLE:
        assert f"    {state.value} --> " in body
    assert (ROOT / "docs" / "images" / "state-machine.png").is_file()


def test_the_picture_is_drawn_from_the_table(tmp_path) -> None:
    pytest.importorskip("matplotlib")
    out = render_png(tmp_path / "sm.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _private_task_methods() -> set[str]:
    names = set()
    for path in (SRC / "task").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef):
                for item in node.body:
                    if isinstance(item, ast.FunctionDef | ast.AsyncFunctionDef):
                        n = item.name
                        if n.startswith("_") and not n.startswith("__"):
                            names.add(n)
    return names


def _owner_name(node: ast.expr) -> str:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        return node.attr
    return ""


def _calls_private(node: ast.Attribute, private: set[str]) -> bool:
    """``x._m`` with ``_m`` a private method of a task class (``x`` not self / cls), or
    any private attribute of something named ``task`` / ``*.task``."""
    if not node.attr.startswith("_") or node.attr.startswith("__"):
        return False
    owner = _owner_name(node.value)
    if owner in ("self", "cls"):
        return False  # a class's own private method of the same name
    return node.attr in private or owner == "task" or owner.endswith("_task")


def test_the_private_call_scan_finds_the_old_calls() -> None:
    old = "goal = task._base_goal_for(P, y, x, 0.0)\nq = self.task._ik(t, q0)\nw._mobile2arm\n"
    private = _private_task_methods()
    found = [n.attr for n in ast.walk(ast.parse(old))
             if isinstance(n, ast.Attribute) and _calls_private(n, private)]  # fmt: skip
    assert sorted(found) == ["_base_goal_for", "_ik"]


def test_no_module_outside_task_calls_a_private_task_method() -> None:
    private = _private_task_methods()
    assert {"_run", "_detect_far", "_value_fault"} <= private  # the scan sees them
    files = [p for p in SRC.rglob("*.py") if (SRC / "task") not in p.parents]
    files += list((ROOT / "tests").rglob("*.py"))
    calls = []
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Attribute) and _calls_private(node, private):
                calls.append(f"{path.relative_to(ROOT)}:{node.lineno} .{node.attr}")
    assert not calls, calls
