"""``lightgrasp hw check`` against the loopback Robotiq and MiR servers (both up, nothing
changed; the arm at 127.0.0.1 does not answer RTDE), and the dry-run ``pick`` / ``pack``
printing the full command sequence for the recorded frames."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from lightgrasp.cli.main import main
from lightgrasp.config.hardware import default_hardware_config_path
from lightgrasp.hardware.loopback import loopback_config, start_mir, start_robotiq

CONFIGS = default_hardware_config_path().parent
REPLAY = Path(__file__).resolve().parents[1] / "fixtures" / "replay"


def _write_config(tmp_path: Path, rq_port: int, mir_port: int, **arm: object) -> Path:
    cfg = loopback_config(rq_port, mir_port, replay_folder=str(REPLAY))
    for key, name in (("robot_config", "robot"), ("task_config", "task"),
                      ("world_config", "world"), ("items_config", "items")):  # fmt: skip
        cfg[key] = str(CONFIGS / f"{name}.yaml")
    cfg["arm"].update(arm)
    path = tmp_path / "loopback.yaml"
    path.write_text(yaml.safe_dump(cfg), encoding="utf-8")
    return path


@pytest.fixture
def servers():
    pytest.importorskip("httpx", reason="httpx (the 'robot' extra) is not installed")
    with start_robotiq() as rq, start_mir() as mir:
        yield rq, mir


def test_hw_check_reports_gripper_and_base_up(servers, tmp_path: Path, capsys) -> None:
    rq, mir = servers
    cfg = _write_config(tmp_path, rq.port, mir.port, enabled=False)
    code = main(["hw", "check", "--config", str(cfg), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["all_up"] is True
    status = {d["device"]: d["status"] for d in report["devices"]}
    assert status == {"arm": "disabled", "gripper": "up", "base": "up", "camera": "up"}
    detail = {d["device"]: d["detail"] for d in report["devices"]}
    assert detail["gripper"]["FLT"] == 0 and detail["base"]["state"] == "3 Ready"
    # changed nothing: GETs and one SET of SPE to its own value, no activation, no mission
    sets = [r for r in rq.emulator.requests if not r.startswith("GET ")]
    assert sets == ["SET SPE 255"] and detail["gripper"]["set"] == "ack"
    assert rq.emulator.act == 0 and rq.emulator.gto == 0
    assert {m for m, _ in mir.emulator.requests} == {"GET"} and not mir.emulator.queue


def test_hw_check_table_shows_what_did_not_answer(servers, tmp_path: Path, capsys) -> None:
    rq, mir = servers
    cfg = _write_config(tmp_path, rq.port, mir.port)
    code = main(["hw", "check", "--config", str(cfg)])
    out = capsys.readouterr().out
    assert code == 1  # the arm is down
    assert "3 of 4 enabled devices up" in out
    lines = {ln.split("│")[1].strip(): ln for ln in out.splitlines() if ln.count("│") > 4}
    assert " up " in lines["gripper"] and " up " in lines["base"]
    assert " down " in lines["arm"]


def test_hw_check_reports_a_server_that_went_away(tmp_path: Path, capsys) -> None:
    pytest.importorskip("httpx")
    with start_robotiq() as rq, start_mir() as mir:
        ports = rq.port, mir.port
    cfg = _write_config(tmp_path, *ports, enabled=False)
    code = main(["hw", "check", "--config", str(cfg), "--json", "--only", "gripper,base"])
    report = json.loads(capsys.readouterr().out)
    assert code == 1
    errors = {d["device"]: d["error"] for d in report["devices"]}
    assert "cannot connect" in errors["gripper"] and "connection failed" in errors["base"]


def test_hw_check_reports_a_gripper_that_cannot_answer_a_set_as_down(
    servers, tmp_path: Path, capsys
) -> None:
    rq, mir = servers
    rq.emulator.mode = "no_set"  # GETs answered, SETs never (the old newline-waiting bug)
    cfg = _write_config(tmp_path, rq.port, mir.port, enabled=False)
    code = main(["hw", "check", "--config", str(cfg), "--json", "--only", "gripper"])
    report = json.loads(capsys.readouterr().out)
    assert code == 1
    (dev,) = report["devices"]
    assert dev["status"] == "down" and "no reply to 'SET SPE 255'" in dev["error"]


def test_hw_check_bad_only(capsys) -> None:
    assert main(["hw", "check", "--only", "wheels"]) == 2
    assert "--only takes arm,gripper,base,camera" in capsys.readouterr().err


def test_dry_run_pick_prints_the_command_sequence(capsys) -> None:
    code = main(["pick", "--item", "soup_can", "--dry-run", "--perception", "mask_files"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert "rtde_c.moveJ(q=[" in out and "rtde_c.moveL(pose=[" in out
    # close with 337 g x 80 N/kg = 26.96 N: FOR 8 on the 20-235 N scale
    assert "SET POS 255 SPE 255 FOR 8 GTO 1" in out and "POST mission_queue" in out
    assert out.index("-- detect_far") < out.index("-- approach") < out.index("-- done")
    assert out.strip().splitlines()[-1].startswith("dry run: ")
    assert "soup_can: delivered" in out


def test_dry_run_pack_json(tmp_path: Path, capsys) -> None:
    order = tmp_path / "order.txt"
    order.write_text("# today's order\nsoup_can\nwater_bottle  # then this\n", encoding="utf-8")
    log = tmp_path / "events.jsonl"
    code = main(["pack", "--order", str(order), "--dry-run", "--perception", "mask_files",
                 "--json", "--log", str(log)])  # fmt: skip
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert code == 0 and data["dry_run"] is True
    assert [r["outcome"] for r in data["results"]] == ["delivered", "delivered"]
    assert len(data["results"][0]["grasp"]["tcp_pose"]) == 6
    assert "rtde_c.moveL" in captured.err  # commands go to stderr with --json
    kinds = {json.loads(ln)["kind"] for ln in log.read_text().splitlines()}
    assert {"state", "gate", "outcome"} <= kinds


def test_unknown_item_is_refused_before_anything_moves(capsys) -> None:
    assert main(["pick", "--item", "caviar", "--dry-run"]) == 2
    captured = capsys.readouterr()
    assert "caviar" in captured.err and "rtde_c.moveJ" not in captured.out


def test_live_camera_without_models_is_a_clear_error(tmp_path: Path, capsys) -> None:
    from lightgrasp.config.hardware import load_hardware_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.errors import InputError, ModelNotInstalledError
    from lightgrasp.task.real import make_perceiver

    hw = load_hardware_config()
    with pytest.raises(InputError, match="needs a replay camera"):
        make_perceiver(hw, load_task_config(), object(), "mask_files")
    try:
        make_perceiver(hw, load_task_config(), object(), "auto")
    except ModelNotInstalledError as exc:
        assert "no model for the live camera" in str(exc)


def test_loopback_module_serves_a_hw_check(tmp_path: Path, capsys) -> None:
    """``python -m lightgrasp.hardware.loopback --write-config`` (the demo) started by hand."""
    import subprocess
    import sys
    import time

    pytest.importorskip("httpx")
    cfg = tmp_path / "demo.yaml"
    proc = subprocess.Popen(
        [sys.executable, "-m", "lightgrasp.hardware.loopback", "--write-config", str(cfg),
         "--seconds", "30"],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 20
        while not cfg.is_file() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert cfg.is_file(), "the loopback module wrote no config"  # written atomically
        code = main(["hw", "check", "--config", str(cfg), "--json", "--only", "gripper,base"])
        report = json.loads(capsys.readouterr().out)
        assert code == 0 and [d["status"] for d in report["devices"]] == ["up", "up"]
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def test_replay_camera_is_refused_with_the_real_devices(capsys) -> None:
    """Without --dry-run a replay would steer the real robot by recorded images."""
    assert main(["pick", "--item", "soup_can", "--replay", str(REPLAY)]) == 2
    err = capsys.readouterr().err
    assert "would move the robot on recorded images" in err


def test_hw_check_deadline_bounds_a_silent_device(tmp_path: Path, capsys) -> None:
    from lightgrasp.hardware.loopback import RobotiqEmulator

    with start_robotiq(RobotiqEmulator(mode="silent")) as rq:
        cfg = loopback_config(rq.port, 1, replay_folder=str(REPLAY))
        cfg["gripper"]["timeout_s"] = 30.0  # longer than the check's deadline
        for key, name in (("robot_config", "robot"), ("task_config", "task"),
                          ("world_config", "world"), ("items_config", "items")):  # fmt: skip
            cfg[key] = str(CONFIGS / f"{name}.yaml")
        path = tmp_path / "silent.yaml"
        path.write_text(yaml.safe_dump(cfg), encoding="utf-8")
        code = main(["hw", "check", "--config", str(path), "--json", "--only", "gripper",
                     "--timeout", "0.3"])  # fmt: skip
    report = json.loads(capsys.readouterr().out)
    assert code == 1
    assert report["devices"][0]["error"] == "no answer within 0.3 s"
