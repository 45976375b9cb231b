"""``lightgrasp fk`` / ``lightgrasp ik`` through their own argparse parser."""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np
import pytest

from lightgrasp.cli import kin
from lightgrasp.errors import LightgraspError
from lightgrasp.geometry import matrix_to_pose
from lightgrasp.kinematics import forward


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """Parse and run like ``lightgrasp.cli.main.main`` (errors -> one line, exit 2)."""
    parser = argparse.ArgumentParser(prog="lightgrasp")
    kin.register(parser.add_subparsers(dest="command"))
    try:
        args = parser.parse_args(argv)
        code = int(args.func(args) or 0)
    except SystemExit as exc:
        code = int(exc.code or 0)
    except LightgraspError as exc:
        print(f"lightgrasp {argv[0]}: error: {exc}", file=sys.stderr)
        code = 2
    out, err = capsys.readouterr()
    return code, out, err


Q = [0.3, -1.2, 1.4, -0.5, 1.1, 0.7]


def test_register_adds_both_commands() -> None:
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command")
    kin.register(sub)
    assert {"fk", "ik"} <= set(sub.choices)


def test_fk_json(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(["fk", *map(str, Q), "--json"], capsys)
    assert code == 0
    data = json.loads(out)
    np.testing.assert_allclose(data["flange2base"], forward(np.array(Q)), atol=1e-12)
    np.testing.assert_allclose(data["flange_pose"], matrix_to_pose(forward(np.array(Q))))
    assert set(data) >= {"tcp_pose", "camera_left_pose"}


def test_fk_text_in_degrees(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(["fk", "0", "-90", "90", "-90", "-90", "0", "--deg"], capsys)
    assert code == 0
    assert "flange pose" in out and "TCP pose" in out and "left camera pose" in out
    assert "-0.479850" in out  # x of the UR "home" pose


def test_ik_nearest_round_trip(capsys: pytest.CaptureFixture[str]) -> None:
    pose = matrix_to_pose(forward(np.array(Q)))
    near = [str(v + 0.01) for v in Q]
    code, out, _ = _run(["ik", *map(str, pose), "--near", *near, "--json"], capsys)
    assert code == 0
    np.testing.assert_allclose(json.loads(out)["q"], Q, atol=1e-9)


def test_ik_all_in_degrees(capsys: pytest.CaptureFixture[str]) -> None:
    pose = matrix_to_pose(forward(np.array(Q)))
    code, out, _ = _run(["ik", *map(str, pose), "--all", "--deg", "--json"], capsys)
    assert code == 0
    sols = np.array(json.loads(out)["solutions"])
    assert sols.shape == (8, 6)
    assert np.any(np.all(np.abs(sols - np.degrees(Q)) < 1e-7, axis=1))
    code, out, _ = _run(["ik", *map(str, pose), "--all"], capsys)
    assert code == 0 and out.startswith("8 solutions")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["ik", "3", "0", "0", "0", "0", "0"], "no IK solution"),
        (["fk", "0", "0", "0", "0", "0", "nan"], "NaN or inf"),
        (["ik", "0.5", "0", "0.3", "0", "0", "inf"], "finite"),
        (["fk", "0", "0", "0", "--json"], "arguments are required"),
        (["ik", "0.5", "0", "0.3", "0", "0", "x"], "invalid float"),
        (["fk", *map(str, Q), "--config", "/nonexistent/robot.yaml"], "robot.yaml"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = _run(argv, capsys)
    assert code == 2
    assert out == ""
    last = err.rstrip("\n").splitlines()[-1]  # argparse prints its usage line first
    assert last.startswith(f"lightgrasp {argv[0]}: error: ") and message in last
    if not err.startswith("usage:"):
        assert err.count("\n") == 1


def test_main_dispatches_kin_commands(capsys: pytest.CaptureFixture[str]) -> None:
    main_mod = pytest.importorskip("lightgrasp.cli.main")
    try:
        parser = main_mod.build_parser()
    except ImportError as exc:  # another command module is not written yet
        pytest.skip(f"CLI registry incomplete: {exc}")
    del parser
    assert main_mod.main(["ik", "3", "0", "0", "0", "0", "0"]) == 2
    assert "no IK solution" in capsys.readouterr().err
    assert main_mod.main(["fk", *map(str, Q), "--deg"]) == 0
    line = next(ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("flange pose"))
    assert math.isfinite(float(line.split(": [")[1].split(",")[0]))
