"""Robotiq 2F-85 through the URCap's socket (TCP 63352 on the UR controller).

The protocol is ASCII requests ending in ``\n``: ``SET VAR VAL [VAR VAL ...]`` is
answered by the three bytes ``ack`` with **no newline** (Robotiq's URScript reads
exactly 3 bytes); ``GET VAR`` is answered by the line ``VAR VAL\n``. Variables used
here: ``ACT`` (1 = activate; only a rising edge 0 -> 1 activates), ``ATR`` (automatic
release), ``GTO`` (1 = go to the requested position), ``POS`` (0 open .. 255 closed;
on GET the actual position), ``PRE`` (the position request the gripper echoes), ``SPE``
and ``FOR`` (0..255), ``STA`` (0 reset, 1 activating, 3 activated), ``OBJ`` (0 moving,
1 contact while opening, 2 contact while closing = object held, 3 arrived without
contact), ``FLT`` (fault code).

Activation is the reset handshake: ``SET ACT 0 ATR 0``, wait for STA 0, ``SET ACT 1``,
wait for STA 3. Closing requests POS 255: a real 2F-85 stops at its mechanical end
(about POS 228-230), which :func:`calibrate` measures and ``hw calibrate-gripper``
writes into the hardware YAML.

Mappings (linear, calibratable): width ``stroke_mm`` (85 mm) at ``pos_open`` (0) ..
0 mm at ``pos_closed``; force 20 N = FOR 0 .. 235 N = FOR 255; speed 20 mm/s =
SPE 0 .. 150 mm/s = SPE 255. Every request has a timeout; a silent, dropped or
garbled reply and any gripper fault raise :class:`HardwareError`. After a timeout the
link reconnects before the next request, so a late reply cannot answer it.
"""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from lightgrasp.config.hardware import RobotiqCalibration, RobotiqConfig
from lightgrasp.errors import InputError
from lightgrasp.hardware.protocols import GripResult, HardwareError

FAULTS = {
    5: "action delayed: activation (reactivation) must complete first",
    7: "the activation bit must be set before an action",
    8: "maximum operating temperature exceeded",
    9: "no communication for at least 1 s",
    10: "under minimum operating voltage",
    11: "automatic release in progress",
    12: "internal fault",
    13: "activation fault: check that nothing blocks the fingers",
    14: "overcurrent triggered",
    15: "automatic release completed",
}


DEFAULT_CALIBRATION = RobotiqCalibration()
POS_FULL_CLOSE = 255  # a close requests the end; the fingers stop at the mechanical stop


def _linear_byte(value: float, lo: float, hi: float, what: str, unit: str) -> int:
    if not (lo - 1e-9 <= value <= hi + 1e-9):
        raise InputError(f"gripper {what} must be within [{lo}, {hi}] {unit}, got {value!r}")
    return int(round((min(max(value, lo), hi) - lo) / (hi - lo) * 255.0))


def force_byte(force_n: float, force_range_n: tuple[float, float] = (20.0, 235.0)) -> int:
    """Grip force (N) -> FOR 0..255 (20 N = 0, 235 N = 255)."""
    return _linear_byte(float(force_n), *force_range_n, "force", "N")


def speed_byte(speed_mm_s: float, speed_range: tuple[float, float] = (20.0, 150.0)) -> int:
    """Finger speed (mm/s) -> SPE 0..255."""
    return _linear_byte(float(speed_mm_s), *speed_range, "speed", "mm/s")


def pos_from_width_mm(width_mm: float, cal: RobotiqCalibration = DEFAULT_CALIBRATION) -> int:
    """Opening width (mm) -> POS (``pos_open`` at the full stroke, ``pos_closed`` at 0)."""
    w = float(width_mm)
    if not (-1e-9 <= w <= cal.stroke_mm + 1e-9):
        raise InputError(f"gripper width must be within [0, {cal.stroke_mm}] mm, got {width_mm!r}")
    frac = min(max(w, 0.0), cal.stroke_mm) / cal.stroke_mm
    return int(round(cal.pos_closed - frac * (cal.pos_closed - cal.pos_open)))


def width_mm_from_pos(pos: int, cal: RobotiqCalibration = DEFAULT_CALIBRATION) -> float:
    """POS -> opening width (mm), clipped to [0, stroke]."""
    frac = (cal.pos_closed - float(pos)) / (cal.pos_closed - cal.pos_open)
    return float(min(max(frac, 0.0), 1.0) * cal.stroke_mm)


def set_line(**values: int) -> str:
    """``SET A 1 B 2`` in the given order (variable names upper case)."""
    if not values:
        raise InputError("SET needs at least one variable")
    parts = []
    for name, v in values.items():
        if not (0 <= int(v) <= 255):
            raise InputError(f"{name} must be 0..255, got {v!r}")
        parts += [name.upper(), str(int(v))]
    return "SET " + " ".join(parts)


def parse_get(var: str, reply: str) -> int:
    """The integer of a ``VAR VAL`` reply to ``GET VAR`` (HardwareError otherwise)."""
    parts = reply.split()
    if len(parts) != 2 or parts[0] != var:
        raise HardwareError(f"robotiq: malformed reply to GET {var}: {reply!r}")
    try:
        return int(parts[1])
    except ValueError:
        raise HardwareError(f"robotiq: malformed reply to GET {var}: {reply!r}") from None


class Link(Protocol):
    """One request (no newline) -> its reply: ``ack`` for a SET, ``VAR VAL`` for a GET."""

    def request(self, line: str) -> str: ...

    def close(self) -> None: ...


ACK = b"ack"


class SocketLink:
    """A TCP connection to the URCap socket; requests are serialised by a lock."""

    def __init__(self, host: str, port: int = 63352, *, timeout_s: float = 2.0) -> None:
        self.host, self.port, self.timeout_s = host, int(port), float(timeout_s)
        self._lock = threading.Lock()
        self._sock: socket.socket | None = None
        self._buf = b""
        self._connect()

    def _connect(self) -> None:
        try:
            sock = socket.create_connection((self.host, self.port), timeout=self.timeout_s)
        except OSError as exc:
            raise HardwareError(
                f"robotiq: cannot connect to {self.host}:{self.port}: {exc}"
            ) from None
        sock.settimeout(self.timeout_s)
        self._sock, self._buf = sock, b""

    def _drop(self) -> None:
        """Forget the connection: the next request reconnects (no stale replies)."""
        if self._sock is not None:
            try:
                self._sock.close()
            except OSError:
                pass
        self._sock, self._buf = None, b""

    def request(self, line: str) -> str:
        with self._lock:
            try:
                if self._sock is None:
                    self._connect()
                assert self._sock is not None
                self._sock.sendall(line.encode("ascii") + b"\n")
                if line.startswith("SET "):
                    return self._read_ack(line)
                return self._read_line(line)
            except TimeoutError:
                self._drop()
                raise HardwareError(
                    f"robotiq: no reply to {line!r} within {self.timeout_s:g} s"
                ) from None
            except HardwareError:
                self._drop()
                raise
            except OSError as exc:
                self._drop()
                raise HardwareError(f"robotiq: connection lost during {line!r}: {exc}") from None

    def _recv(self, line: str) -> None:
        assert self._sock is not None
        chunk = self._sock.recv(1024)
        if not chunk:
            raise HardwareError(f"robotiq: connection closed by the gripper during {line!r}")
        self._buf += chunk

    def _read_ack(self, line: str) -> str:
        """A SET's reply: exactly the three bytes ``ack`` (no newline follows)."""
        while len(self._buf) < len(ACK) and (not self._buf or ACK.startswith(self._buf)):
            self._recv(line)
        if self._buf.startswith(ACK):
            self._buf = self._buf[len(ACK) :]
            return "ack"
        raw = self._buf.split(b"\n", 1)[0]
        self._buf = b""
        return raw.decode("ascii", "replace").strip()

    def _read_line(self, line: str) -> str:
        while b"\n" not in self._buf:
            self._recv(line)
            if len(self._buf) > 4096:
                raise HardwareError(f"robotiq: reply to {line!r} too long (no newline)")
        raw, self._buf = self._buf.split(b"\n", 1)
        try:
            return raw.decode("ascii").strip()
        except UnicodeDecodeError:
            raise HardwareError(f"robotiq: non-ASCII reply to {line!r}: {raw[:40]!r}") from None

    def close(self) -> None:
        with self._lock:
            self._drop()


@dataclass(frozen=True)
class RobotiqStatus:
    act: int
    sta: int
    pos: int
    obj: int
    flt: int

    @property
    def active(self) -> bool:
        return self.act == 1 and self.sta == 3


class RobotiqGripper:
    """``Gripper`` protocol on a 2F-85 (see the module docstring for the mappings).

    ``echo`` (optional) receives one human-readable line per command sent (the dry run
    prints them). Opening and closing block until the fingers stop (OBJ != 0).
    """

    def __init__(
        self, link: Link, cfg: RobotiqConfig, *, echo: Callable[[str], None] | None = None
    ) -> None:
        self._link = link
        self.cfg = cfg
        self.echo = echo

    @classmethod
    def connect(cls, cfg: RobotiqConfig, **kw: object) -> RobotiqGripper:
        return cls(SocketLink(cfg.host, cfg.port, timeout_s=cfg.timeout_s), cfg, **kw)  # type: ignore[arg-type]

    # ---------------------------------------------------------------- low level
    def get(self, var: str) -> int:
        return parse_get(var, self._link.request(f"GET {var}"))

    def set(self, note: str = "", **values: int) -> None:
        line = set_line(**values)
        if self.echo is not None:
            self.echo(f"{line}" + (f"   # {note}" if note else ""))
        reply = self._link.request(line)
        if reply != "ack":
            raise HardwareError(f"robotiq: {line!r} not acknowledged: {reply!r}")

    def status(self) -> RobotiqStatus:
        return RobotiqStatus(*(self.get(v) for v in ("ACT", "STA", "POS", "OBJ", "FLT")))

    def check_fault(self) -> None:
        flt = self.get("FLT")
        if flt:
            why = FAULTS.get(flt, "unknown fault")
            raise HardwareError(f"robotiq: fault FLT {flt}: {why}")

    def _wait(self, what: str, done: Callable[[], bool], timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while not done():
            if time.monotonic() > deadline:
                raise HardwareError(f"robotiq: {what} not finished within {timeout_s:g} s")
            time.sleep(self.cfg.poll_s)

    # ---------------------------------------------------------------- commands
    def is_active(self) -> bool:
        return self.get("STA") == 3

    def activate(self) -> None:
        """Activate with the reset handshake unless already active (ACT 1, STA 3):
        ``SET ACT 0 ATR 0``, wait for STA 0, ``SET ACT 1``, wait for STA 3. Moves the
        fingers (they sweep open and closed once)."""
        st = self.status()
        if st.active and not st.flt:
            return
        t = self.cfg.motion_timeout_s
        self.set("reset before activating", ACT=0, ATR=0)
        self._wait("reset (STA 0)", lambda: self.get("STA") == 0, t)
        self.set("activate (rising edge of ACT)", ACT=1)
        self._wait("activation (STA 3)", self.is_active, t)
        self.check_fault()

    def _move(self, pos: int, spe: int, force: int, note: str) -> RobotiqStatus:
        if not self.is_active():
            raise HardwareError("robotiq: not activated (STA != 3): activate first")
        self.set(note, POS=pos, SPE=spe, FOR=force, GTO=1)
        self._wait("position request", lambda: self.get("PRE") == pos, self.cfg.timeout_s)
        self._wait("motion", lambda: self.get("OBJ") != 0, self.cfg.motion_timeout_s)
        self.check_fault()
        return self.status()

    def open(self, *, width_mm: float | None = None) -> GripResult:
        cal = self.cfg.calibration
        width = cal.stroke_mm if width_mm is None else float(width_mm)
        pos = pos_from_width_mm(width, cal)
        spe = speed_byte(self.cfg.speed_mm_s, self.cfg.speed_range_mm_s)
        st = self._move(pos, spe, 0, f"open to {width:.1f} mm")
        return GripResult(st.obj == 2, width_mm_from_pos(st.pos, cal))

    def close(self, *, force_n: float, speed_mm_s: float | None = None) -> GripResult:
        force = force_byte(force_n, self.cfg.force_n)
        speed = self.cfg.speed_mm_s if speed_mm_s is None else float(speed_mm_s)
        spe = speed_byte(speed, self.cfg.speed_range_mm_s)
        st = self._move(
            POS_FULL_CLOSE,
            spe,
            force,
            f"close with {float(force_n):g} N at {speed:g} mm/s",
        )
        return GripResult(st.obj == 2, width_mm_from_pos(st.pos, self.cfg.calibration))

    def object_detected(self) -> bool:
        return self.get("OBJ") == 2

    def width_mm(self) -> float:
        return width_mm_from_pos(self.get("POS"), self.cfg.calibration)

    def close_link(self) -> None:
        self._link.close()


def probe(cfg: RobotiqConfig) -> dict[str, object]:
    """Check for ``hw check``: connect, GET the status, and send one SET that changes
    nothing (``SET SPE`` to the value read back, no GTO: nothing moves). A gripper that
    cannot acknowledge a SET cannot be driven: that raises HardwareError (down)."""
    link = SocketLink(cfg.host, cfg.port, timeout_s=cfg.timeout_s)
    try:
        g = RobotiqGripper(link, cfg)
        st = g.status()
        g.set("probe: SPE to its current value", SPE=g.get("SPE"))
    finally:
        link.close()
    info: dict[str, object] = {
        "active": st.active,
        "STA": st.sta,
        "POS": st.pos,
        "width_mm": round(width_mm_from_pos(st.pos, cfg.calibration), 1),
        "OBJ": st.obj,
        "FLT": st.flt,
        "set": "ack",
    }
    if st.flt:
        info["fault"] = FAULTS.get(st.flt, "unknown fault")
    return info


@dataclass(frozen=True)
class Calibration:
    """Measured POS at the open and at the closed stop (no object between the fingers)."""

    pos_open: int
    pos_closed: int


def calibrate(gripper: RobotiqGripper) -> Calibration:
    """Activate, open fully (POS 0), read POS; close fully (POS 255) with nothing
    between the fingers, read POS. HardwareError when an object stopped the fingers or
    the two stops are too close to be a stroke."""
    gripper.activate()
    spe = speed_byte(gripper.cfg.speed_mm_s, gripper.cfg.speed_range_mm_s)
    opened = gripper._move(0, spe, 0, "calibrate: open to the stop")
    closed = gripper._move(POS_FULL_CLOSE, spe, 0, "calibrate: close to the stop")
    if closed.obj == 2 or opened.obj == 1:
        raise HardwareError("robotiq: calibration stopped on an object: clear the fingers")
    if closed.pos - opened.pos < 100:
        raise HardwareError(
            f"robotiq: calibration measured POS {opened.pos} open and {closed.pos} closed: "
            "too short a stroke for a 2F-85"
        )
    gripper._move(0, spe, 0, "calibrate: open again")
    return Calibration(opened.pos, closed.pos)
