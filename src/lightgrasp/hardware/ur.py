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

Outcomes: a move that did not complete becomes ``MotionResult(False, reason)`` with
reason "connection_lost" (an RTDE call raised or the interface reports disconnected),
"protective_stop", "emergency_stop", "no_ik", "ik_mismatch", "safety_limits" or
"stopped". The task maps "protective_stop" to its emergency-stop outcome, "no_ik" to
"unreachable" and the others to "critical_error"; all of those halt the robot.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from lightgrasp.config.hardware import URConfig
from lightgrasp.geometry import matrix_to_pose, pose_to_matrix
from lightgrasp.hardware.protocols import HardwareError, MotionResult
from lightgrasp.kinematics import ArmModel, NoSolutionError, forward, inverse, wrap_to_pi

ZERO_TCP = [0.0] * 6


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

    @classmethod
    def connect(cls, cfg: URConfig, arm_model: ArmModel, **kw: Any) -> URArm:
        """Open both RTDE interfaces to ``cfg.host`` and zero the controller's TCP."""
        try:
            import rtde_control  # type: ignore[import-not-found]
            import rtde_receive  # type: ignore[import-not-found]
        except ImportError as exc:
            raise HardwareError(
                f"ur: ur_rtde is not installed ({exc}); install the 'robot' extra"
            ) from exc
        try:
            receive = rtde_receive.RTDEReceiveInterface(cfg.host, cfg.frequency_hz)
            control = rtde_control.RTDEControlInterface(cfg.host, cfg.frequency_hz)
        except RuntimeError as exc:  # "... Could not connect to: HOST at 30004 ..."
            raise HardwareError(f"ur: {cfg.host}: {str(exc).strip()}") from None
        arm = cls(control, receive, arm_model=arm_model, cfg=cfg, **kw)
        if not control.setTcp(ZERO_TCP):
            raise HardwareError("ur: setTcp([0]*6) was refused by the controller")
        return arm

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
            return bool(self._r.isProtectiveStopped() or self._r.isEmergencyStopped())
        except RuntimeError:
            return True  # cannot tell: treat as stopped

    def stop(self) -> None:
        if self.echo is not None:
            self.echo(f"rtde_c.stopL({self.cfg.stop_deceleration:g})")
        try:
            self._c.stopL(self.cfg.stop_deceleration)
        except RuntimeError:
            pass  # a dead connection cannot move either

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
        if not self._c.isConnected() or not self._r.isConnected():
            return "connection_lost"
        if self._r.isEmergencyStopped():
            return "emergency_stop"
        if self._r.isProtectiveStopped():
            return "protective_stop"
        return None

    def _state(self) -> str | None:
        """Why the arm cannot move now (None: nothing wrong)."""
        try:
            return self._precheck()
        except RuntimeError:
            return "connection_lost"

    def _run(self, send: Callable[[], bool], t0: float) -> MotionResult:
        """Send one blocking move; a False return or an exception is explained by the
        stop states (a RuntimeError with no stop state = the connection was lost)."""
        try:
            ok, fallback = bool(send()), "stopped"
        except RuntimeError:
            ok, fallback = False, "connection_lost"
        state = self._state()
        dt = time.monotonic() - t0
        if ok and state in (None, "connection_lost"):
            return MotionResult(True, "", dt)
        return MotionResult(False, state or fallback, dt)

    def move_j(self, q: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        t0 = time.monotonic()
        q = np.asarray(q, dtype=float)
        try:
            why = self._precheck()
            if why is None and self.cfg.ik_source == "both" and not self._fk_agrees(q):
                why = "ik_mismatch"
        except RuntimeError:
            why = "connection_lost"
        if why is not None:
            return MotionResult(False, why, 0.0)
        qs = [float(v) for v in q]
        self.last_target_q = q.copy()
        if self.echo is not None:
            flange = matrix_to_pose(forward(q, self._model))
            self.echo(
                f"rtde_c.moveJ(q={_fmt(qs)}, speed={speed:g}, acceleration={acceleration:g})"
                f"   # flange -> {_fmt(flange)}"
            )
        return self._run(lambda: self._c.moveJ(qs, speed, acceleration), t0)

    def move_l(self, flange2base: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        t0 = time.monotonic()
        pose = [float(v) for v in matrix_to_pose(flange2base)]
        try:
            why = self._precheck()
            if why is None:
                q_target, why = self.inverse(flange2base, self.joint_positions())
                why = why or None
            if why is None and not self._c.isPoseWithinSafetyLimits(pose):
                why = "safety_limits"
        except (RuntimeError, HardwareError):
            why = "connection_lost"
        if why is not None:
            if self.echo is not None:
                self.echo(f"moveL to {_fmt(pose)} not sent: {why}")
            return MotionResult(False, why, 0.0)
        self.last_target_q = q_target
        if self.echo is not None:
            self.echo(
                f"rtde_c.moveL(pose={_fmt(pose)}, speed={speed:g}, acceleration={acceleration:g})"
                f"   # q -> {_fmt(q_target)} ({self.cfg.ik_source} IK)"
            )
        return self._run(lambda: self._c.moveL(pose, speed, acceleration), t0)

    def close(self) -> None:
        for iface in (self._c, self._r):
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
            "fk_vs_tcp_mm": round(fk_err * 1000.0, 2),
        }
        if fk_err > cfg.fk_tolerance_m:
            info["note"] = "TCP pose != our flange FK: controller TCP offset not zero, or DH?"
        return info
    finally:
        r.disconnect()
