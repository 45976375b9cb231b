"""The README's quick start and the CI script must agree."""

from __future__ import annotations

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TEST_COMMAND = (
    'pip install -e ".[sim,dev,robot,ros,console,cluster,quantize,mesh]" && python -m pytest'
)


def quick_start_commands() -> list[str]:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = re.search(r"^## Quick start\n(.*?)(?=^## )", readme, re.MULTILINE | re.DOTALL)
    assert section, "README.md has no '## Quick start' section"
    block = re.search(r"^```[a-z]*\n(.*?)^```", section.group(1), re.MULTILINE | re.DOTALL)
    assert block, "the Quick start has no fenced code block"
    return [line.strip() for line in block.group(1).splitlines() if line.strip()]


def test_quick_start_has_exactly_two_commands():
    commands = quick_start_commands()
    assert len(commands) == 2, commands
    assert commands[0].startswith('pip install -e ".[sim]" && lightgrasp bench')
    assert commands[1] == TEST_COMMAND


def test_ci_runs_the_readme_test_command():
    ci = ROOT / ".ci" / "run"
    assert os.access(ci, os.X_OK), ".ci/run must be executable"
    lines = [line.strip() for line in ci.read_text(encoding="utf-8").splitlines()]
    assert lines[0].startswith("#!") and "bash" in lines[0]
    assert "set -euo pipefail" in lines
    assert "export MUJOCO_GL=egl" in lines
    # Each part of the README's command, in order, as its own line (so set -e stops on
    # a failed install: a failing left side of && would not stop the script).
    parts = [part.strip() for part in quick_start_commands()[1].split("&&")]
    positions = [lines.index(part) for part in parts]
    assert positions == sorted(positions)
    assert any("python -m pytest -m slow" in line for line in lines)
