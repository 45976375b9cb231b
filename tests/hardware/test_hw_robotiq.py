"""Robotiq 2F-85 URCap client against the loopback socket server (127.0.0.1, port 0):
the mappings, activation, open / close with object detection, and every way the
link can fail (malformed, silent, dropped, not acknowledged, gripper faults)."""

from __future__ import annotations

import time
from dataclasses import replace

import pytest

from lightgrasp.config.hardware import RobotiqCalibration, hardware_config_from_dict
from lightgrasp.errors import InputError
from lightgrasp.hardware.loopback import RobotiqEmulator, loopback_config, start_robotiq
from lightgrasp.hardware.protocols import Gripper, HardwareError
from lightgrasp.hardware.robotiq import (
    RobotiqGripper,
    force_byte,
    parse_get,
    pos_from_width_mm,
    probe,
    set_line,
    speed_byte,
    width_mm_from_pos,
)

CAL = RobotiqCalibration(pos_open=0, pos_closed=228, stroke_mm=85.0)  # a measured 2F-85


def _cfg(port: int, **kw: float):
    hw = hardware_config_from_dict(loopback_config(port, 1, replay_folder="x"))
    return replace(
        hw.gripper, timeout_s=0.3, motion_timeout_s=0.5, poll_s=0.005, calibration=CAL, **kw
    )


@pytest.fixture
def server():
    with start_robotiq(RobotiqEmulator(object_width_mm=40.0)) as srv:
        yield srv


@pytest.mark.parametrize(("force_n", "byte"), [(20.0, 0), (235.0, 255), (127.5, 128), (21.0, 1)])
def test_force_maps_20n_to_for_0_linearly(force_n: float, byte: int) -> None:
    assert force_byte(force_n) == byte


@pytest.mark.parametrize("bad", [19.0, 236.0, float("nan")])
def test_force_outside_the_range_is_refused(bad: float) -> None:
    with pytest.raises(InputError, match="force"):
        force_byte(bad)


def test_speed_and_width_mappings() -> None:
    assert speed_byte(20.0) == 0 and speed_byte(150.0) == 255
    assert pos_from_width_mm(85.0) == 0 and pos_from_width_mm(0.0) == 255
    assert pos_from_width_mm(42.5) == 128
    for pos in range(0, 256, 17):
        assert pos_from_width_mm(width_mm_from_pos(pos)) == pos
    cal = RobotiqCalibration(pos_open=3, pos_closed=230, stroke_mm=85.0)
    assert pos_from_width_mm(85.0, cal) == 3 and pos_from_width_mm(0.0, cal) == 230
    assert width_mm_from_pos(250, cal) == 0.0  # beyond the calibrated stop: clipped
    with pytest.raises(InputError, match="width"):
        pos_from_width_mm(90.0)


def test_line_format_and_reply_parsing() -> None:
    assert set_line(POS=128, SPE=255, FOR=0, GTO=1) == "SET POS 128 SPE 255 FOR 0 GTO 1"
    assert parse_get("OBJ", "OBJ 2") == 2
    for bad in ("OBJ", "POS 3", "OBJ two", "OBJ 2 3", ""):
        with pytest.raises(HardwareError, match="malformed"):
            parse_get("OBJ", bad)


def test_activate_open_close_detects_the_object(server) -> None:
    g = RobotiqGripper.connect(_cfg(server.port))
    try:
        assert isinstance(g, Gripper)
        assert not g.is_active()
        g.activate()
        assert g.is_active()
        opened = g.open(width_mm=60.0)
        assert not opened.object_detected and opened.width_mm == pytest.approx(60.0, abs=0.4)
        held = g.close(force_n=20.0)
        assert held.object_detected and held.width_mm == pytest.approx(40.0, abs=0.4)
        assert g.object_detected()
        assert "SET POS 255 SPE 255 FOR 0 GTO 1" in server.emulator.requests
        server.emulator.object_width_mm = None
        g.open()
        empty = g.close(force_n=235.0, speed_mm_s=20.0)
        assert not empty.object_detected and empty.width_mm == 0.0
        assert "SET POS 255 SPE 0 FOR 255 GTO 1" in server.emulator.requests
    finally:
        g.close_link()


def test_motion_is_waited_for(server) -> None:
    server.emulator.motion_s = 0.1
    g = RobotiqGripper.connect(_cfg(server.port))
    g.activate()
    t0 = time.monotonic()
    assert g.close(force_n=20.0).object_detected
    assert time.monotonic() - t0 >= 0.1
    g.close_link()


def test_moving_before_activation_is_an_error(server) -> None:
    g = RobotiqGripper.connect(_cfg(server.port))
    with pytest.raises(HardwareError, match="not activated"):
        g.close(force_n=20.0)
    g.close_link()


def test_gripper_fault_is_reported(server) -> None:
    g = RobotiqGripper.connect(_cfg(server.port))
    g.activate()
    server.emulator.flt = 14
    with pytest.raises(HardwareError, match="FLT 14: overcurrent"):
        g.open()
    g.close_link()


def test_motion_that_never_ends_times_out(server) -> None:
    server.emulator.motion_s = 60.0
    g = RobotiqGripper.connect(_cfg(server.port))
    g.activate()
    t0 = time.monotonic()
    with pytest.raises(HardwareError, match="motion not finished within 0.5 s"):
        g.close(force_n=20.0)
    assert time.monotonic() - t0 < 2.0
    g.close_link()


@pytest.mark.parametrize(
    ("mode", "message"),
    [
        ("malformed", "malformed reply to GET ACT"),
        ("silent", "no reply to 'GET ACT' within 0.3 s"),
        ("drop", "connection closed by the gripper"),
    ],
)
def test_link_failures_raise_hardware_error(server, mode: str, message: str) -> None:
    g = RobotiqGripper.connect(_cfg(server.port))
    server.emulator.mode = mode
    t0 = time.monotonic()
    with pytest.raises(HardwareError, match=message):
        g.activate()
    assert time.monotonic() - t0 < 2.0
    g.close_link()


def test_unacknowledged_set_is_an_error(server) -> None:
    g = RobotiqGripper.connect(_cfg(server.port))
    server.emulator.mode = "nack"
    with pytest.raises(HardwareError, match="not acknowledged: '\\?'"):
        g.activate()
    g.close_link()


def test_nothing_listening_is_a_connect_error() -> None:
    with start_robotiq() as srv:
        port = srv.port
    with pytest.raises(HardwareError, match="cannot connect to 127.0.0.1"):
        RobotiqGripper.connect(_cfg(port))


def test_probe_reads_and_sends_one_set_that_changes_nothing(server) -> None:
    info = probe(_cfg(server.port))
    assert info["STA"] == 0 and info["active"] is False and info["width_mm"] == 85.0
    sets = [r for r in server.emulator.requests if r.startswith("SET ")]
    assert sets == ["SET SPE 255"]  # the value it read back: no GTO, nothing moves
    assert server.emulator.act == 0 and server.emulator.gto == 0


def test_probe_reports_a_gripper_that_cannot_answer_a_set(server) -> None:
    server.emulator.mode = "no_set"
    with pytest.raises(HardwareError, match="no reply to 'SET SPE 255' within 0.3 s"):
        probe(_cfg(server.port))


def test_set_is_answered_by_a_bare_ack_on_the_wire(server) -> None:
    import socket

    with socket.create_connection(("127.0.0.1", server.port), timeout=1.0) as s:
        s.sendall(b"SET SPE 10\n")
        time.sleep(0.05)
        assert s.recv(64) == b"ack"  # three bytes, no newline
        s.sendall(b"GET SPE\n")
        time.sleep(0.05)
        assert s.recv(64) == b"SPE 10\n"


def test_activation_needs_a_rising_edge_so_the_driver_resets_first(server) -> None:
    emu = server.emulator
    emu.act, emu.sta, emu.activation_s = 1, 0, 0.02  # ACT left at 1, gripper not active
    g = RobotiqGripper.connect(_cfg(server.port))
    g.activate()
    sets = [r for r in emu.requests if r.startswith("SET ")]
    assert sets == ["SET ACT 0 ATR 0", "SET ACT 1"]
    assert g.is_active()
    g.activate()  # already active: nothing sent
    assert [r for r in emu.requests if r.startswith("SET ")] == sets
    g.close_link()


def test_activate_close_on_an_object_open_against_the_urcap_double(server) -> None:
    g = RobotiqGripper.connect(_cfg(server.port))
    server.emulator.motion_s = 0.03
    g.activate()
    held = g.close(force_n=20.0)
    assert held.object_detected and held.width_mm == pytest.approx(40.0, abs=0.5)
    opened = g.open()
    assert not opened.object_detected and opened.width_mm == pytest.approx(85.0)
    g.close_link()


def test_calibrate_measures_the_closed_stop(server) -> None:
    from lightgrasp.hardware.robotiq import calibrate

    server.emulator.object_width_mm = None
    g = RobotiqGripper.connect(replace(_cfg(server.port), calibration=RobotiqCalibration()))
    cal = calibrate(g)
    assert (cal.pos_open, cal.pos_closed) == (0, 228)
    server.emulator.object_width_mm = 30.0
    with pytest.raises(HardwareError, match="object"):
        calibrate(g)
    g.close_link()


def test_a_late_reply_after_a_timeout_does_not_answer_the_next_request(server) -> None:
    g = RobotiqGripper.connect(_cfg(server.port))
    server.emulator.mode = "silent"
    with pytest.raises(HardwareError, match="no reply"):
        g.get("STA")
    server.emulator.mode = "ok"
    assert g.get("POS") == 0  # reconnected: a fresh link, no stale bytes
    g.close_link()
