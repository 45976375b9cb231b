"""Loopback stand-ins for the Robotiq URCap socket and the MiR100 REST API.

They speak the documented protocols (``lightgrasp.hardware.robotiq``,
``lightgrasp.hardware.mir``) on 127.0.0.1, each in a daemon thread, with knobs to
inject faults: malformed replies, silence (timeouts), dropped connections, gripper
fault codes, an emergency stop, aborted missions. The tests start them on port 0;
run ``python -m lightgrasp.hardware.loopback`` to start both by hand for a demo
(``--write-config PATH`` writes a hardware YAML that points at them).

They emulate the protocols, not the physics: a gripper closing on ``object_width_mm``
stops there (OBJ 2), a MiR mission ends with the robot at the goal.
"""

from __future__ import annotations

import argparse
import json
import socketserver
import threading
import time
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from lightgrasp.hardware.mir import auth_header
from lightgrasp.io import atomic_write_text

# ----------------------------------------------------------------------------- Robotiq


CLOSED_STOP_POS = 228  # where a real 2F-85 ends a full close (POS 255 requested)


@dataclass
class RobotiqEmulator:
    """The 2F-85 register state behind the URCap socket (thread-safe), written from
    Robotiq's manual and URCap behaviour, not from our driver:

    - ``SET ...`` is answered by the 3 bytes ``ack`` and no newline; ``GET VAR`` by
      ``VAR n\n``; anything else by ``?`` (no newline after a SET, a line otherwise).
    - Activation happens only on a rising edge of ACT (0 -> 1): STA goes 0 -> 1
      (``activation_s``) -> 3. ``ACT 0`` resets: STA 0, GTO 0, OBJ 0, faults cleared.
      ``ACT 1`` while ACT is already 1 does nothing.
    - ``GTO 1`` with POS/SPE/FOR starts a motion: PRE echoes POS; OBJ is 0 while the
      fingers move, then 2 (stopped on ``object_width_mm`` while closing) or 3 (at the
      requested position, or at the mechanical stop ``closed_stop_pos`` when more was
      asked for). A motion before activation sets FLT 7 and does nothing.
    - ``flt`` set by a test is a gripper fault: motions are refused until a reset.

    ``mode``: "ok", "malformed" (GET replies garbled), "silent" (no reply at all),
    "drop" (the connection is closed on the next request), "nack" (SET answered "?"),
    "no_set" (GETs answered, SETs never: a gripper that cannot be driven). A motion
    takes ``motion_s`` (0: instant).
    """

    object_width_mm: float | None = None
    stroke_mm: float = 85.0
    closed_stop_pos: int = CLOSED_STOP_POS
    motion_s: float = 0.0
    activation_s: float = 0.0
    mode: str = "ok"
    act: int = 0
    sta: int = 0
    pos: int = 0
    pre: int = 0
    spe: int = 255
    force: int = 0
    gto: int = 0
    atr: int = 0
    flt: int = 0
    requests: list[str] = field(default_factory=list)
    move_times: list[float] = field(default_factory=list)  # monotonic, each motion started
    _t_move: float = 0.0
    _start_pos: int = 0
    _t_act: float = 0.0
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def _object_pos(self) -> int | None:
        if self.object_width_mm is None:
            return None
        frac = min(max(self.object_width_mm / self.stroke_mm, 0.0), 1.0)
        return int(round(self.closed_stop_pos * (1.0 - frac)))

    def _state(self) -> tuple[int, int]:
        """(actual POS, OBJ) now."""
        if self.sta != 3 or not self.gto:
            return self.pos, 0 if self.sta != 3 else 3
        target = min(self.pre, self.closed_stop_pos)
        stop = self._object_pos()
        contact = stop is not None and self._start_pos < stop < target
        end = stop if contact and stop is not None else target
        frac = 1.0 if self.motion_s <= 0 else (time.monotonic() - self._t_move) / self.motion_s
        if frac < 1.0:
            return int(round(self._start_pos + max(frac, 0.0) * (end - self._start_pos))), 0
        return end, 2 if contact else 3

    def handle(self, line: str) -> str | None:
        """The reply to one request line (None: stay silent)."""
        with self._lock:
            self.requests.append(line)
            if self.mode == "silent":
                return None
            if self.sta == 1 and time.monotonic() - self._t_act >= self.activation_s:
                self.sta = 3
            parts = line.split()
            if len(parts) >= 3 and parts[0] == "SET" and len(parts) % 2 == 1:
                if self.mode == "no_set":
                    return None
                if self.mode == "nack":
                    return "?"
                return self._set(dict(zip(parts[1::2], parts[2::2], strict=True)))
            if len(parts) == 2 and parts[0] == "GET":
                return self._get(parts[1])
            return "?"

    def _set(self, values: dict[str, str]) -> str:
        try:
            vals = {k: int(v) for k, v in values.items()}
        except ValueError:
            return "?"
        if vals.get("ACT") == 0:
            self.pos, _ = self._state()
            self.act, self.sta, self.gto, self.flt = 0, 0, 0, 0
        elif vals.get("ACT") == 1 and self.act == 0:  # rising edge only
            self.act, self.sta, self._t_act = 1, 1, time.monotonic()
            if self.activation_s <= 0:
                self.sta = 3
        self.atr = vals.get("ATR", self.atr)
        self.spe = vals.get("SPE", self.spe)
        self.force = vals.get("FOR", self.force)
        if "POS" in vals or "GTO" in vals:
            if self.sta != 3:
                self.flt = 7  # the activation bit must be set first
                return "ack"
            if self.flt:
                return "ack"  # a faulted gripper acknowledges but does not move
            self.pos, _ = self._state()
            self._start_pos = self.pos
            self.gto = vals.get("GTO", self.gto)
            if self.gto:
                self.pre = vals.get("POS", self.pre)
            self._t_move = time.monotonic()
            self.move_times.append(self._t_move)
        return "ack"

    def _get(self, var: str) -> str:
        pos, obj = self._state()
        values = {
            "ACT": self.act,
            "STA": self.sta,
            "POS": pos,
            "PRE": self.pre,
            "OBJ": obj,
            "FLT": self.flt,
            "SPE": self.spe,
            "FOR": self.force,
            "GTO": self.gto,
            "ATR": self.atr,
        }
        if var not in values:
            return "?"
        if self.mode == "malformed":
            return f"{var} ??{values[var]}"
        return f"{var} {values[var]}"


class _RobotiqHandler(socketserver.StreamRequestHandler):
    server: _RobotiqTCPServer

    def handle(self) -> None:
        emu = self.server.emulator
        for raw in self.rfile:
            if emu.mode == "drop":
                return
            line = raw.decode("ascii", "replace").strip()
            reply = emu.handle(line)
            if reply is None:
                continue
            end = b"" if line.startswith("SET ") else b"\n"  # the URCap: bare "ack"
            self.wfile.write(reply.encode("ascii") + end)


class _RobotiqTCPServer(socketserver.ThreadingTCPServer):
    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, addr: tuple[str, int], emulator: RobotiqEmulator) -> None:
        self.emulator = emulator
        super().__init__(addr, _RobotiqHandler)


# ----------------------------------------------------------------------------- MiR


@dataclass
class MiREmulator:
    """A MiR100's REST state: pose (orientation in degrees), state, battery, queue.

    The state machine of the MiR REST API v2.0.0: ``PUT status {"state_id": 4}``
    pauses the robot and an executing mission stays "Executing" without progressing
    until ``{"state_id": 3}``; ``DELETE mission_queue`` aborts every Pending /
    Executing entry; ``estop`` puts the robot in state 10 "EmergencyStop" with an error
    in ``errors`` and the mission does not progress (releasing it leaves the robot
    paused); one mission executes at a time, in queue order (``GET mission_queue``
    lists them).

    ``mode``: "ok", "malformed" (non-JSON bodies), "silent" (replies after
    ``silent_s``), "drop" (closes the connection without a reply), "abort" (missions
    end "Aborted"). ``drop_requests`` drops that many next requests, then answers
    again. ``drive_s`` is how long a mission executes.
    """

    user: str = "distributor"
    password: str = "distributor"
    mission_guid: str = "00000000-0000-0000-0000-000000000000"
    x: float = 0.5
    y: float = 0.0
    orientation_deg: float = 0.0
    state_id: int = 3
    battery: float = 87.5
    errors: list[dict[str, Any]] = field(default_factory=list)
    drive_s: float = 0.05
    mode: str = "ok"
    silent_s: float = 2.0
    estop: bool = False
    drop_requests: int = 0
    queue: dict[int, dict[str, Any]] = field(default_factory=dict)
    requests: list[tuple[str, str]] = field(default_factory=list)
    post_times: list[tuple[float, str]] = field(default_factory=list)  # missions queued
    max_speeds: list[Any] = field(default_factory=list)  # "speed" of each mission driven
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    STATES = {3: "Ready", 4: "Pause", 5: "Executing", 10: "EmergencyStop", 12: "Error"}

    def _advance(self) -> None:
        now = time.monotonic()
        for entry in self.queue.values():
            if entry["state"] in ("Done", "Aborted"):
                continue
            if self.mode == "abort":
                entry["state"] = "Aborted"
                continue
            if self.estop:
                self.state_id = 4  # after the e-stop is released the robot is paused
            if self.estop or self.state_id != 3:
                if entry["state"] == "Executing":
                    entry["t0"] += now - entry.get("t_seen", now)  # no progress while paused
                    entry["t_seen"] = now
                break
            entry["t_seen"] = now
            if entry["state"] == "Pending":
                entry["state"], entry["t0"] = "Executing", now
            if entry["state"] == "Executing" and now - entry["t0"] >= self.drive_s:
                p = entry["params"]
                self.max_speeds.append(p.get("speed"))
                self.x, self.y = float(p.get("x", self.x)), float(p.get("y", self.y))
                self.orientation_deg = float(p.get("orientation", self.orientation_deg))
                entry["state"] = "Done"
            break  # one mission at a time, in queue order

    def status(self) -> dict[str, Any]:
        sid = 10 if self.estop else self.state_id
        return {
            "position": {"x": self.x, "y": self.y, "orientation": self.orientation_deg},
            "state_id": sid,
            "state_text": self.STATES.get(sid, "Unknown"),
            "battery_percentage": self.battery,
            "errors": list(self.errors)
            + ([{"code": 10, "description": "Emergency stop"}] if self.estop else []),
            "mission_text": "",
        }

    def respond(self, method: str, path: str, body: Any, auth: str) -> tuple[int, Any]:
        """(HTTP status, JSON body) for one request under /api/v2.0.0/."""
        with self._lock:
            self.requests.append((method, path))
            if auth != auth_header(self.user, self.password):
                return 401, {"error_code": "401", "error_human": "Unauthorized"}
            self._advance()
            route = path.strip("/").split("/")
            if route == ["status"]:
                if method == "GET":
                    return 200, self.status()
                if method == "PUT" and isinstance(body, dict) and body.get("state_id") in (3, 4):
                    self.state_id = int(body["state_id"])
                    return 200, self.status()
                return 400, {"error_human": "bad state change"}
            if route == ["missions"] and method == "GET":
                return 200, [{"guid": self.mission_guid, "name": "lightgrasp move to"}]
            if route == ["positions"] and method == "GET":
                return 200, []
            if route == ["mission_queue"] and method == "GET":
                return 200, [{"id": e["id"], "state": e["state"],
                              "url": f"/v2.0.0/mission_queue/{e['id']}"}
                             for e in self.queue.values()]  # fmt: skip
            if route == ["mission_queue"] and method == "POST":
                self.post_times.append((time.monotonic(), path))
                return self._queue(body)
            if route == ["mission_queue"] and method == "DELETE":
                for e in self.queue.values():
                    if e["state"] in ("Pending", "Executing"):
                        e["state"] = "Aborted"
                return 204, None
            if len(route) == 2 and route[0] == "mission_queue" and method == "GET":
                entry = self.queue.get(int(route[1])) if route[1].isdigit() else None
                if entry is None:
                    return 404, {"error_human": "no such queue entry"}
                hidden = ("t0", "params", "t_seen")
                return 200, {k: v for k, v in entry.items() if k not in hidden}
            return 404, {"error_human": f"no route {method} {path}"}

    def _queue(self, body: Any) -> tuple[int, Any]:
        if not isinstance(body, dict) or body.get("mission_id") != self.mission_guid:
            return 400, {"error_human": "unknown mission_id"}
        params = {p["id"]: p["value"] for p in body.get("parameters", [])}
        qid = len(self.queue) + 1
        self.queue[qid] = {
            "id": qid,
            "mission_id": body["mission_id"],
            "state": "Pending",
            "params": params,
            "t0": 0.0,
        }
        return 201, {"id": qid, "state": "Pending", "mission_id": body["mission_id"]}


class _MiRHandler(BaseHTTPRequestHandler):
    server: _MiRHTTPServer
    protocol_version = "HTTP/1.1"
    wbufsize = -1  # one send per response (no delayed-ACK stalls between header and body)

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - stdlib name
        pass

    def _serve(self) -> None:
        emu = self.server.emulator
        prefix = "/api/v2.0.0/"
        length = int(self.headers.get("Content-Length") or 0)
        raw = self.rfile.read(length) if length else b""
        dropped = emu.drop_requests > 0
        if dropped:
            emu.drop_requests -= 1
        if emu.mode == "drop" or dropped:
            self.close_connection = True
            self.connection.close()
            return
        if emu.mode == "silent":
            time.sleep(emu.silent_s)
        try:
            body = json.loads(raw) if raw else None
        except ValueError:
            body = None
        if not self.path.startswith(prefix):
            code, out = 404, {"error_human": "unknown API version"}
        else:
            code, out = emu.respond(
                self.command, self.path[len(prefix) :], body, self.headers.get("Authorization", "")
            )
        data = b"" if out is None else json.dumps(out).encode()
        if emu.mode == "malformed" and data:
            data = b"<html>not json" + data[:10]
        self.send_response(code)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)

    do_GET = do_PUT = do_POST = do_DELETE = _serve  # noqa: N815 - stdlib names


class _MiRHTTPServer(ThreadingHTTPServer):
    daemon_threads = True

    def __init__(self, addr: tuple[str, int], emulator: MiREmulator) -> None:
        self.emulator = emulator
        super().__init__(addr, _MiRHandler)


# ----------------------------------------------------------------------------- servers


class LoopbackServer:
    """A started server on 127.0.0.1 (``port`` 0 = any free port); use as a context."""

    def __init__(self, server: socketserver.BaseServer, emulator: Any) -> None:
        self._server = server
        self.emulator = emulator
        addr: Any = server.server_address  # type: ignore[attr-defined]
        self.host: str = str(addr[0])
        self.port: int = int(addr[1])
        self._thread = threading.Thread(
            target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
        )
        self._thread.start()

    def close(self) -> None:
        self._server.shutdown()
        self._server.server_close()
        self._thread.join(timeout=2.0)

    def __enter__(self) -> LoopbackServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def start_robotiq(emulator: RobotiqEmulator | None = None, port: int = 0) -> LoopbackServer:
    emu = emulator if emulator is not None else RobotiqEmulator()
    return LoopbackServer(_RobotiqTCPServer(("127.0.0.1", port), emu), emu)


def start_mir(emulator: MiREmulator | None = None, port: int = 0) -> LoopbackServer:
    emu = emulator if emulator is not None else MiREmulator()
    return LoopbackServer(_MiRHTTPServer(("127.0.0.1", port), emu), emu)


def loopback_config(robotiq_port: int, mir_port: int, *, replay_folder: str) -> dict[str, Any]:
    """A hardware config mapping for the two loopback servers (the arm: 127.0.0.1,
    where nothing answers RTDE; the camera: a replay folder)."""
    emu = MiREmulator()
    return {
        "name": "loopback",
        "arm": {"host": "127.0.0.1"},
        "gripper": {"host": "127.0.0.1", "port": robotiq_port, "timeout_s": 1.0},
        "base": {
            "host": "127.0.0.1",
            "port": mir_port,
            "user": emu.user,
            "password": emu.password,
            "timeout_s": 1.0,
            "poll_s": 0.02,
            "move_timeout_s": 5.0,
            "move_mission": {"guid": emu.mission_guid},
        },
        "camera": {"type": "replay", "replay": {"folder": replay_folder}},
        "perception": {"kind": "mask_files"},
    }


def main(argv: list[str] | None = None) -> int:
    import yaml

    from lightgrasp.config.hardware import default_hardware_config_path

    p = argparse.ArgumentParser(
        prog="python -m lightgrasp.hardware.loopback",
        description="Start the loopback Robotiq and MiR servers on 127.0.0.1 until Ctrl-C.",
    )
    p.add_argument("--robotiq-port", type=int, default=0, help="0 = any free port")
    p.add_argument("--mir-port", type=int, default=0, help="0 = any free port")
    p.add_argument("--write-config", type=Path, default=None, help="write a hardware YAML here")
    p.add_argument("--seconds", type=float, default=None, help="stop after this long")
    args = p.parse_args(argv)
    replay = default_hardware_config_path().parents[1] / "tests" / "fixtures" / "replay"
    with start_robotiq(port=args.robotiq_port) as rq, start_mir(port=args.mir_port) as mir:
        print(f"robotiq URCap socket on 127.0.0.1:{rq.port}")
        print(f"MiR REST API on http://127.0.0.1:{mir.port}/api/v2.0.0/")
        if args.write_config is not None:
            cfg = loopback_config(rq.port, mir.port, replay_folder=str(replay))
            cfg["robot_config"] = str(default_hardware_config_path().parent / "robot.yaml")
            for key in ("task_config", "world_config", "items_config"):
                name = key.split("_")[0] + ".yaml"
                cfg[key] = str(default_hardware_config_path().parent / name)
            atomic_write_text(args.write_config, yaml.safe_dump(cfg, sort_keys=False))
            print(f"wrote {args.write_config}: lightgrasp hw check --config {args.write_config}")
        print("Ctrl-C to stop", flush=True)
        try:
            t_end = None if args.seconds is None else time.monotonic() + args.seconds
            while t_end is None or time.monotonic() < t_end:
                time.sleep(0.2)
        except KeyboardInterrupt:
            pass
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
