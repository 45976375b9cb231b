"""UR e-series through ur_rtde (``RTDEControlInterface`` / ``RTDEReceiveInterface``).

Frames: the ``Arm`` protocol commands *flange* poses in the arm base frame. On connect
the adapter sets the controller's TCP offset to zero (``setTcp([0] * 6)``), so
``moveL`` targets and ``getActualTCPPose()`` are flange poses; the task applies its own
``flange2tcp``. (The controller's TCP is therefore changed by ``pick`` / ``pack``; never
by ``hw check``, which opens only the receive interface.)

IK (``ik`` in the hardware YAML), for ``move_l`` targets:
- ``ours``: the project's closed-form IK near the actual joints must solve the target;
- ``controller``: ``getInverseKinematicsHasSolution`` / ``getInverseKinematics(x, qnear)``;
- ``both``: both must solve and agree within ``ik_tolerance_deg`` (joint-wise, modulo
  2 pi); ``move_j`` targets are then also checked: our FK against the controller's
  ``getForwardKinematics(q)`` within ``fk_tolerance_mm``.

Motion you can stop: every ``moveJ`` / ``moveL`` is sent with ``asynchronous=True``
and watched every ``POLL_S`` (``getAsyncOperationProgress``, ``isSteady``,
``getSafetyStatusBits``, the connection) until it ends. :meth:`URArm.stop` may be
called from any thread: it sends the matching ``stopJ`` / ``stopL`` at once (RTDE
calls are serialised by a lock held only for one call) and the watching move returns
"stopped". :meth:`URArm.halt` also latches: every later move is refused ("halted")
until :meth:`URArm.reset`.

Outcomes: a move that did not complete becomes ``MotionResult(False, reason)`` with
reason "connection_lost" (an RTDE call raised or the interface reports disconnected),
"protective_stop", "emergency_stop", "safeguard_stop", "safety_violation",
"safety_fault" (the safety status bits), "no_ik", "ik_mismatch", "safety_limits",
"timeout", "halted" or "stopped". The task maps "protective_stop" / "emergency_stop" to
its emergency-stop outcome, "no_ik" to "unreachable" and the others to
"critical_error"; all of those halt the robot.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from lightgrasp.config.hardware import URConfig
from lightgrasp.geometry import matrix_to_pose, pose_to_matrix
from lightgrasp.hardware.protocols import HardwareError, MotionResult
from lightgrasp.kinematics import ArmModel, NoSolutionError, forward, inverse, wrap_to_pi

ZERO_TCP = [0.0] * 6
POLL_S = 0.002  # watch period of a running move
REACHED_RAD = 0.01  # a finished move within this of its joint target completed
# getSafetyStatusBits: bit -> the reason a move stops (ur_rtde's bit order)
SAFETY_STOPS = ((7, "emergency_stop"), (6, "emergency_stop"), (5, "emergency_stop"),
                (2, "protective_stop"), (4, "safeguard_stop"), (8, "safety_violation"),
                (9, "safety_fault"))  # fmt: skip


def safety_reason(bits: int) -> str | None:
    """The stop a safety status word reports (None: the arm may move)."""
    for bit, reason in SAFETY_STOPS:
        if int(bits) >> bit & 1:
            return reason
    return None


def _fmt(v: Any, nd: int = 4) -> str:
    return "[" + ", ".join(f"{float(x):.{nd}f}" for x in v) + "]"


def _six(values: Any, what: str) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    if a.shape != (6,) or not np.all(np.isfinite(a)):
        raise HardwareError(f"ur: {what} is not 6 finite numbers: {values!r}")
    return a


class URArm:
    """``Arm`` protocol over an RTDE control and receive interface.

    ``control`` and ``receive`` are ur_rtde's interfaces (see :meth:`connect`) or any
    objects with the same methods (the dry run's planning stand-in, the tests' recording
    fake). ``echo`` receives one line per command sent.
    """

    def __init__(
        self,
        control: Any,
        receive: Any,
        *,
        arm_model: ArmModel,
        cfg: URConfig,
        echo: Callable[[str], None] | None = None,
    ) -> None:
        self._c = control
        self._r = receive
        self._model = arm_model
        self.cfg = cfg
        self.echo = echo
        self.last_target_q: np.ndarray | None = None
        self._io = threading.Lock()  # one RTDE call at a time (the watch loop, stop)
        self._stop_event = threading.Event()
        self._active = ""  # "moveJ" / "moveL" while a move is watched
        self._last_kind = "moveL"
        self.latched: str | None = None  # set by halt(): no move until reset()
        self.enabled = False
        self.stop_sent_at: list[float] = []  # monotonic times stopJ / stopL were sent

    @classmethod
    def connect(cls, cfg: URConfig, arm_model: ArmModel, **kw: Any) -> URArm:
        """Open both RTDE interfaces to ``cfg.host`` (reads only until :meth:`enable`);
        whatever opened is closed again when the other fails."""
        try:
            import rtde_control  # type: ignore[import-not-found]
            import rtde_receive  # type: ignore[import-not-found]
        except ImportError as exc:
            raise HardwareError(
                f"ur: ur_rtde is not installed ({exc}); install the 'robot' extra"
            ) from exc
        receive = None
        try:
            receive = rtde_receive.RTDEReceiveInterface(cfg.host, cfg.frequency_hz)
            control = rtde_control.RTDEControlInterface(cfg.host, cfg.frequency_hz)
        except RuntimeError as exc:  # "... Could not connect to: HOST at 30004 ..."
            if receive is not None:
                _quiet_disconnect(receive)
            raise HardwareError(f"ur: {cfg.host}: {str(exc).strip()}") from None
        return cls(control, receive, arm_model=arm_model, cfg=cfg, **kw)

    def enable(self) -> None:
        """Zero the controller's TCP (``setTcp([0]*6)``): the first command a run sends,
        after the person confirmed. HardwareError when refused or the link failed."""
        if self.echo is not None:
            self.echo(
                "rtde_c.setTcp([0, 0, 0, 0, 0, 0])   # moveL / getActualTCPPose in flange poses"
            )
        try:
            ok = self._c.setTcp(ZERO_TCP)
        except RuntimeError as exc:
            raise HardwareError(f"ur: setTcp failed: {exc}") from None
        if not ok:
            raise HardwareError("ur: setTcp([0]*6) was refused by the controller")
        self.enabled = True

    # ------------------------------------------------------------------ reads
    def joint_positions(self) -> np.ndarray:
        try:
            return _six(self._r.getActualQ(), "actual q")
        except RuntimeError as exc:
            raise HardwareError(f"ur: reading q failed: {exc}") from None

    def flange_pose(self) -> np.ndarray:
        try:
            return pose_to_matrix(_six(self._r.getActualTCPPose(), "actual TCP pose"))
        except RuntimeError as exc:
            raise HardwareError(f"ur: reading the TCP pose failed: {exc}") from None

    def is_protective_stopped(self) -> bool:
        try:
            return safety_reason(self._r.getSafetyStatusBits()) is not None
        except RuntimeError:
            return True  # cannot tell: treat as stopped

    def safety_state(self) -> str | None:
        """The safety stop now, "connection_lost", or None."""
        try:
            if not self._r.isConnected():
                return "connection_lost"
            return safety_reason(self._r.getSafetyStatusBits())
        except RuntimeError:
            return "connection_lost"

    def stop(self) -> None:
        """Stop now, from any thread: the matching stopJ / stopL (stopL when idle)."""
        self._stop_event.set()
        kind = self._active or self._last_kind
        name = "stopJ" if kind == "moveJ" else "stopL"
        if self.echo is not None:
            self.echo(f"rtde_c.{name}({self.cfg.stop_deceleration:g})")
        with self._io:
            self.stop_sent_at.append(time.monotonic())
            try:
                getattr(self._c, name)(self.cfg.stop_deceleration)
            except RuntimeError:
                pass  # a dead connection: the controller stops a program without a client

    def halt(self, reason: str) -> None:
        """Stop and refuse every later move until :meth:`reset`."""
        self.latched = reason
        self.stop()

    def reset(self) -> None:
        """Allow moves again after a halt (the operator has cleared the cause)."""
        self.latched = None
        self._stop_event.clear()

    # ------------------------------------------------------------------ IK
    def _ours(self, flange2base: np.ndarray, q_near: np.ndarray) -> np.ndarray | None:
        try:
            return inverse(flange2base, q_near, self._model)
        except NoSolutionError:
            return None

    def _controller(self, pose: list[float], q_near: np.ndarray) -> np.ndarray | None:
        qn = [float(v) for v in q_near]
        if not self._c.getInverseKinematicsHasSolution(pose, qn):
            return None
        return _six(self._c.getInverseKinematics(pose, qn), "controller IK solution")

    def inverse(self, flange2base: np.ndarray, q_near: np.ndarray) -> tuple[np.ndarray | None, str]:
        """Joint target for ``flange2base`` from the configured source: (q, "") or
        (None, reason) with reason "no_ik" or "ik_mismatch"."""
        src = self.cfg.ik_source
        pose = [float(v) for v in matrix_to_pose(flange2base)]
        q_ours = self._ours(flange2base, q_near) if src in ("ours", "both") else None
        q_ctrl = self._controller(pose, q_near) if src in ("controller", "both") else None
        if src == "ours":
            return (q_ours, "") if q_ours is not None else (None, "no_ik")
        if src == "controller":
            return (q_ctrl, "") if q_ctrl is not None else (None, "no_ik")
        if q_ours is None or q_ctrl is None:
            return None, "no_ik" if q_ours is None and q_ctrl is None else "ik_mismatch"
        if float(np.max(np.abs(wrap_to_pi(q_ours - q_ctrl)))) > self.cfg.ik_tolerance_rad:
            return None, "ik_mismatch"
        return q_ctrl, ""

    def _fk_agrees(self, q: np.ndarray) -> bool:
        theirs = pose_to_matrix(
            _six(self._c.getForwardKinematics([float(v) for v in q], ZERO_TCP), "controller FK")
        )
        ours = forward(q, self._model)
        return float(np.linalg.norm(theirs[:3, 3] - ours[:3, 3])) <= self.cfg.fk_tolerance_m

    # ------------------------------------------------------------------ moves
    def _precheck(self) -> str | None:
        if self.latched is not None:
            return "halted"
        if not self._c.isConnected() or not self._r.isConnected():
            return "connection_lost"
        return safety_reason(self._r.getSafetyStatusBits())

    def _call(self, fn: Callable[[], Any]) -> Any:
        with self._io:
            return fn()

    def _watch(self, kind: str, send: Callable[[], bool], q_target: np.ndarray,
               t0: float, timeout_s: float) -> MotionResult:  # fmt: skip
        """Send one asynchronous move and watch it until it ends, stops or fails."""
        self._stop_event.clear()
        self._active, self._last_kind = kind, kind
        try:
            try:
                if not self._call(send):
                    return MotionResult(False, self.safety_state() or "refused", 0.0)
            except RuntimeError:
                return MotionResult(False, "connection_lost", 0.0)
            return self._watch_loop(q_target, t0, timeout_s)
        finally:
            self._active = ""

    def _watch_loop(self, q_target: np.ndarray, t0: float, timeout_s: float) -> MotionResult:
        deadline = t0 + timeout_s
        while True:
            if self._stop_event.is_set():
                return MotionResult(False, "stopped", time.monotonic() - t0)
            why = self.safety_state()
            if why is not None:
                self.stop()  # the controller stopped it; make sure no motion is left
                return MotionResult(False, why, time.monotonic() - t0)
            try:
                done = self._call(self._c.getAsyncOperationProgress) < 0
                done = done and self._call(self._c.isSteady)
            except RuntimeError:
                return MotionResult(False, "connection_lost", time.monotonic() - t0)
            if done:
                break
            if time.monotonic() > deadline:
                self.stop()
                return MotionResult(False, "timeout", time.monotonic() - t0)
            time.sleep(POLL_S)
        if self._stop_event.is_set():
            return MotionResult(False, "stopped", time.monotonic() - t0)
        reached = float(np.max(np.abs(wrap_to_pi(self.joint_positions() - q_target))))
        if reached > REACHED_RAD:
            return MotionResult(False, "stopped", time.monotonic() - t0)
        return MotionResult(True, "", time.monotonic() - t0)

    def _timeout(self, distance: float, speed: float, acc: float) -> float:
        return 3.0 * (distance / speed + speed / acc) + 5.0

    def move_j(self, q: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        t0 = time.monotonic()
        q = np.asarray(q, dtype=float)
        try:
            why = self._precheck()
            if why is None and self.cfg.ik_source == "both" and not self._fk_agrees(q):
                why = "ik_mismatch"
            lead = float(np.max(np.abs(q - self.joint_positions()))) if why is None else 0.0
        except (RuntimeError, HardwareError):
            why = "connection_lost"
        if why is not None:
            return MotionResult(False, why, 0.0)
        qs = [float(v) for v in q]
        self.last_target_q = q.copy()
        if self.echo is not None:
            flange = matrix_to_pose(forward(q, self._model))
            self.echo(
                f"rtde_c.moveJ(q={_fmt(qs)}, speed={speed:g}, acceleration={acceleration:g}, "
                f"asynchronous=True)   # flange -> {_fmt(flange)}"
            )
        send = lambda: self._c.moveJ(qs, speed, acceleration, True)  # noqa: E731
        return self._watch("moveJ", send, q, t0, self._timeout(lead, speed, acceleration))

    def move_l(self, flange2base: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        t0 = time.monotonic()
        pose = [float(v) for v in matrix_to_pose(flange2base)]
        q_target = None
        try:
            why = self._precheck()
            if why is None:
                q_target, why = self.inverse(flange2base, self.joint_positions())
                why = why or None
            if why is None and not self._c.isPoseWithinSafetyLimits(pose):
                why = "safety_limits"
            dist = float(np.linalg.norm(flange2base[:3, 3] - self.flange_pose()[:3, 3]))
        except (RuntimeError, HardwareError):
            why = "connection_lost"
        if why is not None or q_target is None:
            if self.echo is not None:
                self.echo(f"moveL to {_fmt(pose)} not sent: {why}")
            return MotionResult(False, why or "no_ik", 0.0)
        self.last_target_q = q_target
        if self.echo is not None:
            self.echo(
                f"rtde_c.moveL(pose={_fmt(pose)}, speed={speed:g}, acceleration={acceleration:g}, "
                f"asynchronous=True)   # q -> {_fmt(q_target)} ({self.cfg.ik_source} IK)"
            )
        send = lambda: self._c.moveL(pose, speed, acceleration, True)  # noqa: E731
        return self._watch("moveL", send, q_target, t0, self._timeout(dist, speed, acceleration))

    def close(self) -> None:
        for iface in (self._c, self._r):
            _quiet_disconnect(iface)


def _quiet_disconnect(iface: Any) -> None:
    try:
        iface.disconnect()
    except (RuntimeError, AttributeError):
        pass


def probe(cfg: URConfig, arm_model: ArmModel) -> dict[str, object]:
    """Read-only check for ``hw check``: the receive interface only (no script upload,
    no TCP change): joints, flange pose, modes, stop states, FK cross-check."""
    try:
        import rtde_receive  # type: ignore[import-not-found]
    except ImportError as exc:
        raise HardwareError(f"ur: ur_rtde is not installed ({exc})") from exc
    try:
        r = rtde_receive.RTDEReceiveInterface(cfg.host, cfg.frequency_hz)
    except RuntimeError as exc:
        raise HardwareError(f"ur: {cfg.host}: {str(exc).strip()}") from None
    try:
        q = _six(r.getActualQ(), "actual q")
        tcp = pose_to_matrix(_six(r.getActualTCPPose(), "actual TCP pose"))
        fk_err = float(np.linalg.norm(forward(q, arm_model)[:3, 3] - tcp[:3, 3]))
        info: dict[str, object] = {
            "q_deg": [round(float(v), 1) for v in np.degrees(q)],
            "robot_mode": int(r.getRobotMode()),
            "safety_mode": int(r.getSafetyMode()),
            "protective_stop": bool(r.isProtectiveStopped()),
            "emergency_stop": bool(r.isEmergencyStopped()),
            "safety_status_bits": int(r.getSafetyStatusBits()),
            "safety_stop": safety_reason(int(r.getSafetyStatusBits())) or "none",
            "fk_vs_tcp_mm": round(fk_err * 1000.0, 2),
        }
        if fk_err > cfg.fk_tolerance_m:
            info["note"] = "TCP pose != our flange FK: controller TCP offset not zero, or DH?"
        return info
    finally:
        r.disconnect()
