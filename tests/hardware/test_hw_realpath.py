"""The real path on the device doubles: no motion before a typed confirmation, and the
real-path fault campaign (every case halted, arm stopped, base paused, nothing sent
after the halt), and STOP -> stopJ / stopL latency."""

from __future__ import annotations

import functools
import io
import sys

import pytest

pytest.importorskip("httpx", reason="httpx (the 'robot' extra) is not installed")

from lightgrasp.bench import realpath  # noqa: E402
from lightgrasp.cli.main import main  # noqa: E402


def _sent(d: realpath.Doubles) -> dict[str, int]:
    return {
        "arm": len(d.controller.commands()),
        "gripper": sum(1 for r in d.urcap.requests if r.startswith("SET ")),
        "base": sum(1 for m, _ in d.mir.requests if m != "GET"),
    }


@pytest.mark.parametrize("stdin", ["eof", "closed", "no"])
def test_pick_without_yes_sends_nothing(monkeypatch, capsys, stdin: str) -> None:
    import lightgrasp.cli.real as cli_real

    with realpath.doubles() as d:
        monkeypatch.setattr(
            cli_real, "build_run", functools.partial(cli_real.build_run, camera=d.camera)
        )
        fake_in = io.StringIO("no\n" if stdin == "no" else "")
        if stdin == "closed":
            fake_in.close()
        monkeypatch.setattr(sys, "stdin", fake_in)
        code = main(["pick", "--config", str(d.config), "--item", "soup_can"])
        out = capsys.readouterr().out
        assert code == 1
        assert "plan: first motion: moveJ" in out and "not confirmed" in out
        assert _sent(d) == {"arm": 0, "gripper": 0, "base": 0}
        assert not d.controller.calls or all(
            n not in ("moveJ", "moveL", "setTcp") for _, n, _ in d.controller.calls
        )


def test_pick_with_a_typed_yes_runs_on_the_doubles(monkeypatch, capsys) -> None:
    import lightgrasp.cli.real as cli_real

    with realpath.doubles() as d:
        monkeypatch.setattr(
            cli_real, "build_run", functools.partial(cli_real.build_run, camera=d.camera)
        )
        monkeypatch.setattr(sys, "stdin", io.StringIO("yes\n"))
        code = main(["pick", "--config", str(d.config), "--item", "soup_can"])
        out = capsys.readouterr().out
        assert code == 0, out[-2000:]
        sent = _sent(d)
        assert sent["arm"] > 5 and sent["gripper"] > 3
        assert d.controller.commands()[0] == "setTcp"  # the first command, after the yes
        # the base speed limit of robot.yaml went out with every mission
        from lightgrasp.config.robot import load_robot_config

        assert d.mir.max_speeds and set(d.mir.max_speeds) == {load_robot_config().speeds.base_m_s}


def test_run_refuses_motion_until_enabled() -> None:
    from lightgrasp.task.real import NotArmedError, enable, halt, prepare, reset

    with realpath.doubles() as d:
        run = realpath.build_on_doubles(d)
        try:
            with pytest.raises(NotArmedError):
                prepare(run)
            enable(run)
            halt(run, "console stop")
            assert not run.armed and d.mir.state_id == 4
            with pytest.raises(NotArmedError, match="halted"):
                enable(run)
            reset(run)
            assert not run.armed
            enable(run)
            prepare(run)
        finally:
            run.close()


@pytest.mark.parametrize("case", realpath.CASES)
def test_fault_campaign_case_ends_halted_and_quiet(case: str) -> None:
    r = realpath.run_case(case)
    assert r.ok, r
    assert r.outcome != "delivered"


def test_stop_latency_p99_under_50_ms() -> None:
    import numpy as np

    lat = np.asarray(realpath.stop_latency(20))
    assert float(np.percentile(lat, 99)) < 0.05
