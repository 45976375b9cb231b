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


def _cfg(port: int, **kw: float):
    hw = hardware_config_from_dict(loopback_config(port, 1, replay_folder="x"))
    return replace(hw.gripper, timeout_s=0.3, motion_timeout_s=0.5, poll_s=0.005, **kw)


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
        ("malformed", "malformed reply to GET STA"),
        ("silent", "no reply to 'GET STA' within 0.3 s"),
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


def test_probe_only_reads(server) -> None:
    info = probe(_cfg(server.port))
    assert info["STA"] == 0 and info["active"] is False and info["width_mm"] == 85.0
    assert server.emulator.requests and all(r.startswith("GET ") for r in server.emulator.requests)
