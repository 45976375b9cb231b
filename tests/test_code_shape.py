"""Every function in ``src/`` is shorter than 60 lines (def line to last line, as
``ast`` counts ``end_lineno - lineno + 1``; nested functions and methods count inside
the function that holds them, and on their own). ``ALLOWED`` would name a function
being split elsewhere (empty: every function is under the limit).
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
LIMIT = 60

# path relative to src/ :: qualified name (outer function or class first)
ALLOWED: frozenset[str] = frozenset()


def function_lengths(source: str) -> dict[str, int]:
    """Qualified name -> length in lines of every function (and method) in ``source``."""
    out: dict[str, int] = {}

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                name = f"{prefix}{child.name}"
                if not isinstance(child, ast.ClassDef):
                    assert child.end_lineno is not None
                    out[name] = child.end_lineno - child.lineno + 1
                visit(child, f"{name}.")
            else:
                visit(child, prefix)

    visit(ast.parse(source), "")
    return out


def long_functions(limit: int = LIMIT) -> dict[str, int]:
    """``path::name`` -> length for every function in src/ of ``limit`` lines or more."""
    found = {}
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        for name, n in function_lengths(path.read_text(encoding="utf-8")).items():
            if n >= limit:
                found[f"{rel}::{name}"] = n
    return found


def test_function_lengths_counts_def_to_last_line_and_nesting() -> None:
    src = "def f():\n    x = 1\n\n    def g():\n        return x\n\n    return g\n\n\n"
    src += "class C:\n    async def m(self):\n        pass\n"
    assert function_lengths(src) == {"f": 7, "f.g": 2, "C.m": 2}


def test_every_function_in_src_is_under_the_limit() -> None:
    offenders = {k: n for k, n in long_functions().items() if k not in ALLOWED}
    listing = "\n".join(f"  {n:4d} lines  {k}" for k, n in sorted(offenders.items()))
    assert not offenders, f"functions of {LIMIT} lines or more (split them):\n{listing}"


def test_every_allowed_entry_is_still_needed() -> None:
    stale = sorted(ALLOWED - set(long_functions()))
    assert not stale, f"under {LIMIT} lines (or gone) now: remove from ALLOWED: {stale}"
