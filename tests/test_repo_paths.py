"""No absolute path of a development machine in any committed text file.

Defaults, help texts, docs, configs and model cards must say where things go relative
to the repository, the working directory or the user's home (``~``); a path such as
``/work/...``, ``/root/...``, ``/home/<user>/...`` or ``/tmp/...`` only works on the
machine that wrote it.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MACHINE_PATH = re.compile(r"(?<![\w.~-])/(?:work|root|home|tmp)/")
SKIP_DIRS = {".git", "__pycache__", ".venv", "runs", "out", "datasets", ".pytest_cache"}


def committed_files() -> list[Path]:
    """The repository's tracked files (every file outside build folders without git)."""
    git = shutil.which("git")
    if git and (ROOT / ".git").exists():
        out = subprocess.run(
            [git, "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True
        ).stdout
        return [ROOT / p for p in out.decode().split("\0") if p]
    return [
        p for p in ROOT.rglob("*") if p.is_file() and not SKIP_DIRS & set(p.parts)
    ]  # pragma: no cover - only in an exported tree


def text_of(path: Path) -> str | None:
    """The file's text, or None for a binary file (NUL bytes or not UTF-8)."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    if b"\0" in data:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def machine_paths(text: str) -> list[tuple[int, str]]:
    """(line number, line) of every line that names a machine's absolute path."""
    return [
        (i, line.strip())
        for i, line in enumerate(text.splitlines(), 1)
        if MACHINE_PATH.search(line)
    ]


@pytest.mark.parametrize(
    "line, found",
    [
        ("lightgrasp train --data /work/datasets/grocery", True),
        ('"weights": "/root/runs/best.pt"', True),
        ("--annotate /tmp/grasp.png", True),
        ("see /home/me/x", True),
        ("--data datasets/grocery --out runs/train", False),
        ("~/.cache/lightgrasp/work/ and src/lightgrasp/work/x", False),
        ("https://example.org/home/page", False),
    ],
)
def test_the_pattern(line: str, found: bool) -> None:
    assert bool(machine_paths(line)) is found


def test_no_committed_text_names_a_machine_path() -> None:
    files = committed_files()
    assert len(files) > 50
    this = Path(__file__).resolve()
    bad = []
    for path in files:
        text = None if path.resolve() == this else text_of(path)
        for i, line in machine_paths(text or ""):
            bad.append(f"{path.relative_to(ROOT)}:{i}: {line[:100]}")
    assert bad == [], "absolute paths of a machine:\n" + "\n".join(bad)


def test_portable_path_is_relative_or_under_home(tmp_path: Path, monkeypatch) -> None:
    from lightgrasp.io import portable_path

    monkeypatch.chdir(tmp_path)
    assert portable_path(tmp_path / "runs" / "best.pt") == "runs/best.pt"
    assert portable_path(tmp_path) == "."
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    home_file = tmp_path / "home" / "data" / "x.yaml"
    assert portable_path(home_file, start=tmp_path / "repo") == "~/data/x.yaml"
    other = portable_path(tmp_path.parent / "elsewhere" / "f.json", start=tmp_path / "a")
    assert other == "../../elsewhere/f.json" and not Path(other).is_absolute()


def test_training_defaults_are_relative() -> None:
    from lightgrasp.data.training import DEFAULT_PROJECT, TRAIN_EXTRA_HINT

    assert not DEFAULT_PROJECT.is_absolute()
    assert not machine_paths(TRAIN_EXTRA_HINT)
