"""A stand-in for ur_rtde's ``rtde_control`` / ``rtde_receive`` written from ur_rtde's
own documentation (the installed module's pybind docstrings), not from our driver.

- The method names, parameters and defaults are ur_rtde 1.6's (a test compares them
  with the installed module's signatures): ``moveJ(q, speed=1.05, acceleration=1.4,
  asynchronous=False)``, ``moveL(pose, speed=0.25, acceleration=1.2,
  asynchronous=False)``, ``stopJ(a=2.0, asynchronous=False)``, ``stopL(a=10.0, ...)``.
- A blocking move blocks until the motion has completed and holds the command channel,
  so a ``stopJ`` / ``stopL`` from another thread only arrives after it (ur_rtde's
  "the function will block until the movement has completed"). An asynchronous move
  returns at once; ``getAsyncOperationProgress()`` is >= 0 while it runs and negative
  once it has finished (toggling -1 / -2 between operations); ``isSteady()`` is True
  when the arm is at rest; a stop freezes it where it is.
- Safety: ``getSafetyStatusBits()`` bits 0-10 (normal, reduced, protective stop,
  recovery, safeguard stop, system e-stop, robot e-stop, e-stop, violation, fault,
  stopped due to safety); a stopped robot refuses moves (they return False).
- With nothing registered at the host the constructors raise ``RuntimeError`` like
  ur_rtde's "Could not connect"; a dropped connection makes every call raise
  ``RuntimeError`` and ``isConnected()`` False.

:class:`FakeController` is the simulated controller; :func:`install` registers it
under a host name and puts the two stand-in modules in ``sys.modules`` (tests, the
real-path fault campaign, the STOP latency benchmark).
"""

from __future__ import annotations

import math
import threading
import time
import types
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from lightgrasp.geometry import matrix_to_pose, pose_to_matrix
from lightgrasp.kinematics import ArmModel, NoSolutionError, forward, inverse

BIT = {
    "normal": 0,
    "reduced": 1,
    "protective_stop": 2,
    "recovery": 3,
    "safeguard_stop": 4,
    "system_emergency_stop": 5,
    "robot_emergency_stop": 6,
    "emergency_stop": 7,
    "violation": 8,
    "fault": 9,
    "stopped_due_to_safety": 10,
}
SAFETY_MODE = {"protective_stop": 3, "safeguard_stop": 5, "emergency_stop": 7,
               "violation": 8, "fault": 9}  # fmt: skip
CONTROLLERS: dict[str, FakeController] = {}


def _trapezoid_s(d: float, v: float, a: float) -> float:
    if d <= 0.0:
        return 0.0
    return d / v + v / a if d >= v * v / a else 2.0 * math.sqrt(d / a)


class FakeController:
    """The controller behind both interfaces: joints, one motion at a time, safety."""

    def __init__(self, arm_model: ArmModel, q0: np.ndarray, *, time_scale: float = 1.0) -> None:
        self.model = arm_model
        self.time_scale = float(time_scale)  # < 1: motions run faster than real time
        self._q0 = np.asarray(q0, dtype=float).copy()
        self._q1 = self._q0.copy()
        self._kind = ""
        self._t0 = self._t1 = 0.0
        self._frozen: np.ndarray | None = None
        self._pose0 = self._pose1 = forward(self._q0, arm_model)
        self.bits = 1 << BIT["normal"]
        self.connected = True
        self.calls: list[tuple[float, str, tuple[Any, ...]]] = []
        self._ops = 0
        self._lock = threading.RLock()
        self.command_channel = threading.Lock()

    # ------------------------------------------------------------- bookkeeping
    def record(self, name: str, *args: Any) -> None:
        with self._lock:
            self.calls.append((time.monotonic(), name, args))
            if not self.connected:
                raise RuntimeError("RTDE control script is not running!")

    def commands(self, since: float = 0.0) -> list[str]:
        """Names of the motion / stop commands received after ``since`` (monotonic)."""
        cmd = ("moveJ", "moveL", "stopJ", "stopL", "setTcp")
        return [n for t, n, _ in self.calls if n in cmd and t >= since]

    def first(self, name: str, since: float = 0.0) -> float | None:
        return next((t for t, n, _ in self.calls if n == name and t >= since), None)

    # ------------------------------------------------------------- state
    def moving(self) -> bool:
        with self._lock:
            return self._frozen is None and time.monotonic() < self._t1

    def _fraction(self) -> float:
        if self._t1 <= self._t0:
            return 1.0
        return min(max((time.monotonic() - self._t0) / (self._t1 - self._t0), 0.0), 1.0)

    def q(self) -> np.ndarray:
        with self._lock:
            if self._frozen is not None:
                return self._frozen.copy()
            s = self._fraction()
            if self._kind == "moveL" and 0.0 < s < 1.0:
                return self._q_on_line(s)
            return self._q0 + s * (self._q1 - self._q0)

    def _q_on_line(self, s: float) -> np.ndarray:
        T = self._pose0.copy()
        T[:3, 3] = (1 - s) * self._pose0[:3, 3] + s * self._pose1[:3, 3]
        try:
            return inverse(T, self._q0 + s * (self._q1 - self._q0), self.model)
        except NoSolutionError:
            return self._q0 + s * (self._q1 - self._q0)

    def stopped_by_safety(self) -> bool:
        stop_bits = ("protective_stop", "safeguard_stop", "emergency_stop", "violation", "fault")
        return any(self.bits >> BIT[b] & 1 for b in stop_bits)

    def start(self, kind: str, q1: np.ndarray, duration_s: float) -> bool:
        with self._lock:
            if self.stopped_by_safety():
                return False
            self._q0, self._q1, self._kind = self.q(), np.asarray(q1, float).copy(), kind
            self._pose0, self._pose1 = forward(self._q0, self.model), forward(self._q1, self.model)
            self._frozen = None
            self._t0 = time.monotonic()
            self._t1 = self._t0 + duration_s * self.time_scale
            self._ops += 1
            return True

    def freeze(self) -> None:
        with self._lock:
            if self._frozen is None:
                self._frozen = self.q()

    def progress(self) -> int:
        with self._lock:
            return 0 if self.moving() else -1 - (self._ops % 2)

    def inject(self, fault: str) -> None:
        """ "protective_stop", "safeguard_stop", "emergency_stop", "violation", "fault"
        (the arm stops where it is), "reduced", "disconnect", or "clear"."""
        with self._lock:
            if fault == "disconnect":
                self.connected = False
                self.freeze()  # the controller stops a program that lost its client
            elif fault == "clear":
                self.bits = 1 << BIT["normal"]
            elif fault == "reduced":
                self.bits |= 1 << BIT["reduced"]
            else:
                self.freeze()
                self.bits = (1 << BIT[fault]) | (1 << BIT["stopped_due_to_safety"])

    def inject_after(self, delay_s: float, fault: str) -> threading.Timer:
        t = threading.Timer(delay_s, self.inject, args=(fault,))
        t.daemon = True
        t.start()
        return t


def _lookup(hostname: str) -> FakeController:
    ctl = CONTROLLERS.get(hostname)
    if ctl is None or not ctl.connected:
        raise RuntimeError(f"One of the RTDE input registers are already in use! Could not "
                           f"connect to: {hostname} at 30004")  # fmt: skip
    return ctl


class RTDEControlInterface:  # noqa: D101 - ur_rtde's name
    def __init__(
        self,
        hostname: str,
        frequency: float = -1.0,
        flags: int = 1,
        ur_cap_port: int = 50002,
        rt_priority: int = 0,
    ) -> None:
        self._ctl = _lookup(hostname)
        self._open = True

    def _move(self, kind: str, q1: np.ndarray, d: float, speed: float, acc: float,
              asynchronous: bool) -> bool:  # fmt: skip
        ok = self._ctl.start(kind, q1, _trapezoid_s(d, speed, acc))
        if ok and not asynchronous:
            with self._ctl.command_channel:  # blocking: nothing else gets through
                while self._ctl.moving():
                    time.sleep(0.001)
            return not self._ctl.stopped_by_safety() and self._ctl.connected
        return ok

    def moveJ(self, q: list[float], speed: float = 1.05, acceleration: float = 1.4,  # noqa: N802
              asynchronous: bool = False) -> bool:  # fmt: skip
        self._ctl.record("moveJ", list(q), speed, acceleration, asynchronous)
        q1 = np.asarray(q, float)
        lead = float(np.max(np.abs(q1 - self._ctl.q())))
        return self._move("moveJ", q1, lead, speed, acceleration, asynchronous)

    def moveL(self, pose: list[float], speed: float = 0.25, acceleration: float = 1.2,  # noqa: N802
              asynchronous: bool = False) -> bool:  # fmt: skip
        self._ctl.record("moveL", list(pose), speed, acceleration, asynchronous)
        T1 = pose_to_matrix(np.asarray(pose, float))
        try:
            q1 = inverse(T1, self._ctl.q(), self._ctl.model)
        except NoSolutionError:
            return False
        d = float(np.linalg.norm(T1[:3, 3] - forward(self._ctl.q(), self._ctl.model)[:3, 3]))
        return self._move("moveL", q1, d, speed, acceleration, asynchronous)

    def _stop(self, name: str, a: float) -> None:
        with self._ctl.command_channel:  # waits for a blocking move to end
            self._ctl.record(name, a)
            self._ctl.freeze()

    def stopJ(self, a: float = 2.0, asynchronous: bool = False) -> None:  # noqa: N802
        self._stop("stopJ", a)

    def stopL(self, a: float = 10.0, asynchronous: bool = False) -> None:  # noqa: N802
        self._stop("stopL", a)

    def getAsyncOperationProgress(self) -> int:  # noqa: N802
        self._ctl.record("getAsyncOperationProgress")
        return self._ctl.progress()

    def isSteady(self) -> bool:  # noqa: N802
        self._ctl.record("isSteady")
        return not self._ctl.moving()

    def setTcp(self, arg0: list[float]) -> bool:  # noqa: N802 - pybind's positional name
        self._ctl.record("setTcp", list(arg0))
        return True

    def isConnected(self) -> bool:  # noqa: N802
        return self._ctl.connected and self._open

    def disconnect(self) -> None:
        self._open = False

    def getInverseKinematics(self, x: list[float], qnear: list[float] = [],  # noqa: N802, B006
                             max_position_error: float = 1e-10,
                             max_orientation_error: float = 1e-10) -> list[float]:  # fmt: skip
        self._ctl.record("getInverseKinematics", list(x), list(qnear))
        qn = np.asarray(qnear, float) if len(qnear) == 6 else self._ctl.q()
        return [float(v) for v in inverse(pose_to_matrix(np.asarray(x)), qn, self._ctl.model)]

    def getInverseKinematicsHasSolution(self, x: list[float], qnear: list[float] = [],  # noqa: N802, B006
                                        max_position_error: float = 1e-10,
                                        max_orientation_error: float = 1e-10) -> bool:  # fmt: skip
        try:
            self.getInverseKinematics(x, qnear)
        except NoSolutionError:
            return False
        return True

    def getForwardKinematics(self, q: list[float] = [], tcp_offset: list[float] = []  # noqa: N802, B006
                             ) -> list[float]:  # fmt: skip
        self._ctl.record("getForwardKinematics", list(q))
        qq = np.asarray(q, float) if len(q) == 6 else self._ctl.q()
        return [float(v) for v in matrix_to_pose(forward(qq, self._ctl.model))]

    def isPoseWithinSafetyLimits(self, arg0: list[float]) -> bool:  # noqa: N802
        self._ctl.record("isPoseWithinSafetyLimits", list(arg0))
        return True


class RTDEReceiveInterface:  # noqa: D101 - ur_rtde's name
    def __init__(
        self,
        hostname: str,
        frequency: float = -1.0,
        variables: list[str] = [],  # noqa: B006 - ur_rtde's signature
        verbose: bool = False,
        use_upper_range_registers: bool = False,
        rt_priority: int = 0,
    ) -> None:
        self._ctl = _lookup(hostname)
        self._open = True

    def _read(self, name: str) -> None:
        if not self._ctl.connected:
            raise RuntimeError(f"{name}: RTDE receive interface is not connected")

    def getActualQ(self) -> list[float]:  # noqa: N802
        self._read("getActualQ")
        return [float(v) for v in self._ctl.q()]

    def getActualTCPPose(self) -> list[float]:  # noqa: N802
        self._read("getActualTCPPose")
        return [float(v) for v in matrix_to_pose(forward(self._ctl.q(), self._ctl.model))]

    def getSafetyStatusBits(self) -> int:  # noqa: N802
        self._read("getSafetyStatusBits")
        return int(self._ctl.bits)

    def isProtectiveStopped(self) -> bool:  # noqa: N802
        return bool(self.getSafetyStatusBits() >> BIT["protective_stop"] & 1)

    def isEmergencyStopped(self) -> bool:  # noqa: N802
        return bool(self.getSafetyStatusBits() >> BIT["emergency_stop"] & 1)

    def getRobotMode(self) -> int:  # noqa: N802
        self._read("getRobotMode")
        return 7  # ROBOT_MODE_RUNNING

    def getSafetyMode(self) -> int:  # noqa: N802
        bits = self.getSafetyStatusBits()
        for name, mode in SAFETY_MODE.items():
            if bits >> BIT[name] & 1:
                return mode
        return 2 if bits >> BIT["reduced"] & 1 else 1

    def isConnected(self) -> bool:  # noqa: N802
        return self._ctl.connected and self._open

    def disconnect(self) -> None:
        self._open = False


@contextmanager
def install(controller: FakeController, host: str = "127.0.0.1") -> Iterator[FakeController]:
    """Register ``controller`` at ``host`` and make ``import rtde_control`` /
    ``import rtde_receive`` give this module's stand-ins until the block ends."""
    import sys

    saved = {m: sys.modules.get(m) for m in ("rtde_control", "rtde_receive")}
    ctl_mod = types.ModuleType("rtde_control")
    ctl_mod.RTDEControlInterface = RTDEControlInterface  # type: ignore[attr-defined]
    rcv_mod = types.ModuleType("rtde_receive")
    rcv_mod.RTDEReceiveInterface = RTDEReceiveInterface  # type: ignore[attr-defined]
    sys.modules["rtde_control"], sys.modules["rtde_receive"] = ctl_mod, rcv_mod
    CONTROLLERS[host] = controller
    try:
        yield controller
    finally:
        CONTROLLERS.pop(host, None)
        for name, mod in saved.items():
            if mod is None:
                sys.modules.pop(name, None)
            else:
                sys.modules[name] = mod
