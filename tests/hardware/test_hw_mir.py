"""MiR100 REST client against the loopback HTTP server (127.0.0.1, port 0): the auth
header, status, a move through the mission queue, and the failures: emergency stop,
pause, aborted missions, timeouts, malformed replies, dropped connections, 401."""

from __future__ import annotations

import base64
import hashlib
import math
import time
from dataclasses import replace

import pytest

pytest.importorskip("httpx", reason="httpx (the 'robot' extra) is not installed")

from lightgrasp.config.hardware import hardware_config_from_dict  # noqa: E402
from lightgrasp.hardware.loopback import MiREmulator, loopback_config, start_mir  # noqa: E402
from lightgrasp.hardware.mir import (  # noqa: E402
    MiRBase,
    MiRConnectionError,
    auth_header,
    mission_payload,
    parse_status,
    probe,
)
from lightgrasp.hardware.protocols import BasePose, HardwareError, MobileBase  # noqa: E402


def _cfg(port: int, **kw: object):
    hw = hardware_config_from_dict(loopback_config(1, port, replay_folder="x"))
    base = dict(timeout_s=0.3, poll_s=0.01, move_timeout_s=2.0)
    base.update(kw)
    return replace(hw.base, **base)


@pytest.fixture
def server():
    with start_mir(MiREmulator(drive_s=0.02)) as srv:
        yield srv


def test_auth_header_is_basic_user_and_sha256_of_the_password() -> None:
    digest = hashlib.sha256(b"secret").hexdigest()
    expected = "Basic " + base64.b64encode(f"admin:{digest}".encode()).decode()
    assert auth_header("admin", "secret") == expected
    assert (
        base64.b64decode(auth_header("u", "p")[6:]).decode().split(":")[1]
        == hashlib.sha256(b"p").hexdigest()
    )


def test_mission_payload_names_the_configured_parameters() -> None:
    cfg = _cfg(1)
    body = mission_payload(BasePose(1.25, -0.5, math.pi / 2), cfg)
    assert body["mission_id"] == cfg.move_mission.guid
    assert body["parameters"] == [
        {"id": "x", "value": 1.25},
        {"id": "y", "value": -0.5},
        {"id": "orientation", "value": 90.0},
    ]
    rad = replace(cfg, orientation_units="rad")
    assert mission_payload(BasePose(0, 0, 1.0), rad)["parameters"][2]["value"] == 1.0


@pytest.mark.parametrize(
    "data",
    [{}, {"position": {"x": 1, "y": 2}, "state_id": 3}, {"position": None}, [], "x",
     {"position": {"x": "a", "y": 0, "orientation": 0}, "state_id": 3},
     {"position": {"x": float("nan"), "y": 0, "orientation": 0}, "state_id": 3}],
)  # fmt: skip
def test_malformed_status_is_a_hardware_error(data: object) -> None:
    with pytest.raises(HardwareError, match="mir: "):
        parse_status(data)


def test_pose_and_move_through_the_mission_queue(server) -> None:
    base = MiRBase.connect(_cfg(server.port))
    assert isinstance(base, MobileBase)
    assert base.pose() == BasePose(0.5, 0.0, 0.0)
    assert base.battery() == 87.5 and base.errors() == () and not base.is_emergency_stopped()
    res = base.move_to(BasePose(1.3, 0.15, -math.pi / 2))
    assert res.completed, res
    p = base.pose()
    assert (p.x, p.y) == (1.3, 0.15) and p.yaw == pytest.approx(-math.pi / 2, abs=1e-4)
    assert ("POST", "mission_queue") in server.emulator.requests
    base.close()


@pytest.mark.parametrize(
    ("setup", "reason"),
    [
        ({"estop": True}, "emergency_stop"),
        ({"state_id": 4}, "paused"),
        ({"state_id": 12}, "base_error"),
        ({"mode": "abort"}, "mission_aborted"),
    ],
)
def test_blocked_moves_report_why(server, setup: dict, reason: str) -> None:
    for k, v in setup.items():
        setattr(server.emulator, k, v)
    res = MiRBase.connect(_cfg(server.port)).move_to(BasePose(1.0, 0.0, 0.0))
    assert not res.completed and res.reason == reason


def test_emergency_stop_during_the_move_stops_it(server) -> None:
    server.emulator.drive_s = 5.0
    base = MiRBase.connect(_cfg(server.port))
    calls = {"n": 0}

    def sleep(dt: float) -> None:
        calls["n"] += 1
        if calls["n"] == 3:
            server.emulator.estop = True
        time.sleep(dt)

    base._sleep = sleep
    res = base.move_to(BasePose(1.0, 0.0, 0.0))
    assert (res.completed, res.reason) == (False, "emergency_stop")


def test_a_move_that_does_not_finish_times_out_and_pauses(server) -> None:
    server.emulator.drive_s = 60.0
    t0 = time.monotonic()
    res = MiRBase.connect(_cfg(server.port, move_timeout_s=0.2)).move_to(BasePose(1, 0, 0))
    assert (res.completed, res.reason) == (False, "timeout")
    assert time.monotonic() - t0 < 2.0
    assert server.emulator.state_id == 4  # paused
    assert ("DELETE", "mission_queue") in server.emulator.requests


def test_goal_not_reached_is_detected(server) -> None:
    base = MiRBase.connect(_cfg(server.port))
    orig = server.emulator._advance

    def short() -> None:  # the mission ends 20 cm off the goal
        orig()
        for e in server.emulator.queue.values():
            if e["state"] == "Done" and not e.get("moved"):
                server.emulator.x -= 0.2
                e["moved"] = True

    server.emulator._advance = short
    res = base.move_to(BasePose(1.0, 0.0, 0.0))
    assert (res.completed, res.reason) == (False, "goal_not_reached")


def test_malformed_reply(server) -> None:
    server.emulator.mode = "malformed"
    with pytest.raises(HardwareError, match="malformed reply \\(not JSON\\)"):
        MiRBase.connect(_cfg(server.port)).pose()


def test_silent_robot_times_out(server) -> None:
    server.emulator.mode, server.emulator.silent_s = "silent", 1.0
    t0 = time.monotonic()
    base = MiRBase.connect(_cfg(server.port))
    with pytest.raises(MiRConnectionError, match="no reply within 0.3 s"):
        base.pose()
    assert time.monotonic() - t0 < 1.0
    assert base.move_to(BasePose(1, 0, 0)).reason == "connection_lost"


def test_dropped_connection(server) -> None:
    server.emulator.mode = "drop"
    base = MiRBase.connect(_cfg(server.port))
    with pytest.raises(MiRConnectionError, match="connection failed"):
        base.pose()
    assert base.move_to(BasePose(1, 0, 0)).reason == "connection_lost"


def test_nothing_listening() -> None:
    with start_mir() as srv:
        port = srv.port
    base = MiRBase.connect(_cfg(port))
    with pytest.raises(MiRConnectionError):
        base.pose()
    assert base.move_to(BasePose(1, 0, 0)).reason == "connection_lost"


def test_wrong_password_is_401(server) -> None:
    base = MiRBase.connect(replace(_cfg(server.port), password="wrong"))
    with pytest.raises(HardwareError, match="401 Unauthorized"):
        base.pose()


def test_password_from_the_environment(server, monkeypatch: pytest.MonkeyPatch) -> None:
    cfg = replace(_cfg(server.port), password="", password_env="LG_TEST_MIR_PW")
    with pytest.raises(HardwareError, match="no password configured \\(set \\$LG_TEST_MIR_PW\\)"):
        MiRBase.connect(cfg)
    monkeypatch.setenv("LG_TEST_MIR_PW", server.emulator.password)
    assert MiRBase.connect(cfg).pose().x == 0.5


def test_probe_only_reads(server) -> None:
    info = probe(_cfg(server.port))
    assert info["state"] == "3 Ready" and info["move_mission"] == "found"
    assert {m for m, _ in server.emulator.requests} == {"GET"}
    server.emulator.mission_guid = "other"
    assert probe(_cfg(server.port))["move_mission"] == "MISSING"


def test_a_paused_mission_stays_paused_and_is_noticed_at_once(server) -> None:
    emu = server.emulator
    emu.drive_s = 5.0
    base = MiRBase.connect(_cfg(server.port, move_timeout_s=10.0))
    import threading

    def pause_it() -> None:
        emu.state_id = 4  # someone pressed pause on the MiR's own interface

    threading.Timer(0.1, pause_it).start()
    t0 = time.monotonic()
    res = base.move_to(BasePose(1.0, 0.0, 0.0))
    assert (res.completed, res.reason) == (False, "paused")
    assert time.monotonic() - t0 < 1.0  # not the move timeout
    assert emu.state_id == 4 and all(e["state"] == "Aborted" for e in emu.queue.values())
    base.close()


def test_a_mission_ahead_of_ours_refuses_the_move(server) -> None:
    emu = server.emulator
    emu.queue[1] = {"id": 1, "mission_id": "other", "state": "Pending", "params": {}, "t0": 0.0}
    emu.state_id = 4  # paused with someone else's mission waiting
    base = MiRBase.connect(_cfg(server.port))
    emu.state_id = 3
    emu.drive_s = 5.0
    res = base.move_to(BasePose(1.0, 0.0, 0.0))
    assert res.reason in ("queue_busy",) and ("POST", "mission_queue") not in emu.requests
    base.close()


def test_lost_connection_mid_mission_pauses_the_base_when_it_answers_again(server) -> None:
    emu = server.emulator
    emu.drive_s = 5.0
    base = MiRBase.connect(_cfg(server.port, move_timeout_s=10.0))
    import threading

    threading.Timer(0.1, lambda: setattr(emu, "drop_requests", 3)).start()
    res = base.move_to(BasePose(1.0, 0.0, 0.0))
    assert (res.completed, res.reason) == (False, "connection_lost")
    assert emu.state_id == 4  # the pause went through on a retry
    assert not [e for e in emu.queue.values() if e["state"] in ("Pending", "Executing")]
    base.close()


def test_estop_during_a_mission_stops_and_reports(server) -> None:
    emu = server.emulator
    emu.drive_s = 5.0
    base = MiRBase.connect(_cfg(server.port, move_timeout_s=10.0))
    import threading

    threading.Timer(0.1, lambda: setattr(emu, "estop", True)).start()
    res = base.move_to(BasePose(1.0, 0.0, 0.0))
    assert (res.completed, res.reason) == (False, "emergency_stop")
    assert "Emergency stop" in base.errors()[0]
    base.close()
