"""``pick --target leftmost`` on the real path (the real drivers against the device
doubles): the same plan and typed confirmation as a named pick, then the pick by position."""

from __future__ import annotations

import functools
import io
import sys

import pytest

pytest.importorskip("httpx", reason="httpx (the 'robot' extra) is not installed")

from lightgrasp.bench import realpath  # noqa: E402
from lightgrasp.cli.main import main  # noqa: E402


@pytest.mark.parametrize("answer", ["", "yes"])
def test_pick_leftmost_needs_the_typed_yes(monkeypatch, capsys, answer: str) -> None:
    import lightgrasp.cli.real as cli_real

    with realpath.doubles() as d:
        monkeypatch.setattr(
            cli_real, "build_run", functools.partial(cli_real.build_run, camera=d.camera)
        )
        monkeypatch.setattr(sys, "stdin", io.StringIO(answer + "\n" if answer else ""))
        code = main(["pick", "--config", str(d.config), "--target", "leftmost"])
        out = capsys.readouterr().out
        assert "plan: target: the leftmost object" in out and "plan: first motion" in out
        commands = d.controller.commands()
        if not answer:
            assert code == 1 and "not confirmed" in out and commands == []
            return
        assert code == 0, out[-2000:]
        assert commands[0] == "setTcp" and "moveL" in commands
        assert "leftmost: delivered" in out
