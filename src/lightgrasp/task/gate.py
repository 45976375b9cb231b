"""The one gate every arm command passes: envelope, joint limits, speeds, halts.

:class:`GatedArm` wraps any :class:`~lightgrasp.hardware.protocols.Arm` (the real UR
and the simulated one alike). Each command is checked, the verdict is logged
(``kind="gate"``) and only an accepted command reaches the device.

Speed limits at the fingertips: the TCP (between the pads, ``flange2tcp``) moves at
most ``TCP_SPEED_LIMIT_M_S`` (0.25 m/s) and accelerates at most ``TCP_ACC_LIMIT_M_S2``
(0.5 m/s^2), the paper's values, on every move. A move's path is sampled with our FK
(``PATH_STEP_RAD`` / ``PATH_STEP_M`` apart); with ``G = max |dp/ds|`` and ``H = max
|d2p/ds2|`` of the TCP over the path parameter s and ``L`` the lead axis' travel, a
trapezoid of speed v and acceleration a gives a TCP speed <= G v / L and acceleration
<= H (v / L)^2 + G a / L; the gate lowers v and a until both bounds hold (within 95 %
of the speed and 70 % of the acceleration limit: the servoed simulated arm overshoots
the planned acceleration by up to 25 %) and sends the scaled values. The target must lie
in the envelope and every sample of the path within ``PATH_MARGIN_M`` (0.20 m) of it:
the envelope bounds grasp targets, and a joint move between two of them sweeps past
its faces (up to 0.176 m, towards the arm's base, over the simulated Level 1-3 runs);
a path that starts outside may only leave towards it.
Higher limits need an explicit ``tcp_limits`` override, which is logged.

Halts: :meth:`GatedArm.halt` (any thread) stops the device at once, latches, tells the
``on_halt`` listeners (the real run pauses the base there) and refuses every later
command until :meth:`GatedArm.reset`.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.geometry import invert, matrix_to_pose
from lightgrasp.hardware.protocols import Arm, MotionResult
from lightgrasp.kinematics import (
    ArmModel,
    OutOfEnvelopeError,
    check_envelope,
    flange2tcp,
    forward,
)
from lightgrasp.task.events import EventLog
from lightgrasp.task.outcomes import Refusal, UnsafeCommandError

TCP_SPEED_LIMIT_M_S = 0.25  # the paper's TCP speed
TCP_ACC_LIMIT_M_S2 = 0.5  # the paper's TCP acceleration
MARGIN = 0.95  # planned TCP speed <= 95 % of the limit
ACC_MARGIN = 0.7  # planned TCP acceleration <= 70 %: the servoed sim arm overshoots by ~25 %
PATH_STEP_RAD = 0.02  # joint-path sampling (lead joint)
PATH_STEP_M = 0.005  # linear-path sampling
PATH_MARGIN_M = 0.20  # samples between the ends may be this far outside the envelope


def _path_bounds(P: np.ndarray) -> tuple[float, float]:
    """(max |dp/ds|, max |d2p/ds2|) of points P (N, 3) sampled evenly over s in [0, 1]."""
    if len(P) < 3:
        return 0.0, 0.0
    ds = 1.0 / (len(P) - 1)
    d1 = np.linalg.norm(np.diff(P, axis=0), axis=1) / ds
    d2 = np.linalg.norm(np.diff(P, 2, axis=0), axis=1) / ds**2
    return float(d1.max()), float(d2.max())


def scale_for_tcp(
    lead: float, G: float, H: float, speed: float, acc: float, vmax: float, amax: float
) -> tuple[float, float]:
    """Largest (v <= speed, a <= acc) of a trapezoid over ``lead`` whose TCP bounds
    G v / L <= vmax and H (v / L)^2 + G a / L <= amax hold (with the margins)."""
    if lead <= 0.0 or G <= 0.0:
        return speed, acc
    vmax, amax = vmax * MARGIN, amax * ACC_MARGIN
    v = min(speed, vmax * lead / G)
    if H > 0.0:
        v = min(v, lead * math.sqrt(0.5 * amax / H))  # centripetal: at most half of amax
    a = min(acc, (amax - H * (v / lead) ** 2) * lead / G)
    return v, a


class GatedArm:
    """An Arm whose every command is checked against the robot's limits first.

    ``tcp_limits`` (m/s, m/s^2) replaces the paper's TCP limits; it is logged once as
    ``kind="gate_override"``.
    """

    def __init__(
        self,
        arm: Arm,
        robot_cfg: RobotConfig,
        arm_model: ArmModel,
        log: EventLog,
        *,
        tcp_limits: tuple[float, float] | None = None,
    ) -> None:
        self._arm = arm
        self._cfg = robot_cfg
        self._model = arm_model
        self._log = log
        self._flange2tcp = flange2tcp(robot_cfg)
        self._tcp2flange = invert(self._flange2tcp)
        self.halted: str | None = None
        self.commands: list[dict[str, object]] = []
        self.on_halt: list[Callable[[str], None]] = []  # e.g. the real run's base.stop
        self._halt_lock = threading.Lock()
        self.tcp_speed_limit, self.tcp_acc_limit = TCP_SPEED_LIMIT_M_S, TCP_ACC_LIMIT_M_S2
        if tcp_limits is not None:
            self.tcp_speed_limit, self.tcp_acc_limit = (float(x) for x in tcp_limits)
            log.add("gate_override", tcp_speed_m_s=self.tcp_speed_limit,
                    tcp_acc_m_s2=self.tcp_acc_limit)  # fmt: skip

    @property
    def model(self) -> ArmModel:
        return self._model

    # -- reads pass through ------------------------------------------------------
    def joint_positions(self) -> np.ndarray:
        return self._arm.joint_positions()

    def flange_pose(self) -> np.ndarray:
        return self._arm.flange_pose()

    def tcp_pose(self) -> np.ndarray:
        return self._arm.flange_pose() @ self._flange2tcp

    def is_protective_stopped(self) -> bool:
        return self._arm.is_protective_stopped()

    def stop(self) -> None:
        self._arm.stop()

    def halt(self, reason: str, *, stop: bool = True, **fields: object) -> None:
        """Refuse every later command until :meth:`reset` (the first reason is kept), stop
        the device now unless ``stop=False`` (the caller's thread may not touch it; the
        device notices the halt itself), then run the ``on_halt`` listeners (each failure
        is logged, never raised). Called by :class:`~lightgrasp.task.halt.HaltSwitch`."""
        self.halted = self.halted or reason
        if stop:
            dev_halt = getattr(self._arm, "halt", None)
            (dev_halt(reason) if dev_halt is not None else self._arm.stop())  # type: ignore[func-returns-value]
        with self._halt_lock:
            self._log.add("halt", reason=reason, **fields)
            for listener in self.on_halt:
                try:
                    listener(reason)
                except Exception as exc:  # noqa: BLE001 - a halt must finish
                    self._log.add("halt_listener_failed", reason=str(exc))

    def reset(self) -> None:
        """Accept commands again (the device's own latch is reset by its owner)."""
        self.halted = None
        self._log.add("gate_reset")

    # -- checks ----------------------------------------------------------------------
    def _refuse(self, cmd: str, why: str, refusal: Refusal, **fields: object) -> UnsafeCommandError:
        self._log.add("gate", command=cmd, verdict="refused", reason=why, **fields)
        self.commands.append({"command": cmd, "verdict": "refused", "reason": why})
        return UnsafeCommandError(why, refusal)

    def _check_common(self, cmd: str, speed: float, acc: float, vmax: float, amax: float) -> None:
        if self.halted is not None:
            raise self._refuse(cmd, f"halted ({self.halted}): no further motion", Refusal.HALTED)
        if not (np.isfinite(speed) and np.isfinite(acc)) or speed <= 0 or acc <= 0:
            raise self._refuse(
                cmd, f"speed/acceleration must be positive, got {speed}, {acc}", Refusal.SPEED
            )
        if speed > vmax + 1e-12 or acc > amax + 1e-12:
            raise self._refuse(
                cmd,
                f"speed {speed} / acceleration {acc} above the limits {vmax} / {amax}",
                Refusal.SPEED,
            )

    def _check_q(self, cmd: str, q: np.ndarray) -> None:
        q = np.asarray(q, dtype=float)
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise self._refuse(
                cmd, f"joint target must be 6 finite values, got {q!r}", Refusal.BAD_TARGET
            )
        lim = np.asarray(self._model.joint_limits, dtype=float)
        bad = np.nonzero((q < lim[:, 0] - 1e-9) | (q > lim[:, 1] + 1e-9))[0]
        if bad.size:
            j = int(bad[0])
            why = f"joint {j + 1} target {q[j]:.3f} rad outside its limits"
            raise self._refuse(cmd, why, Refusal.JOINT_LIMITS)

    def _check_tcp(self, cmd: str, flange2base: np.ndarray) -> np.ndarray:
        tcp2base = flange2base @ self._flange2tcp
        try:
            check_envelope(tcp2base[:3, 3], self._cfg.envelope)
        except OutOfEnvelopeError as exc:
            tcp = matrix_to_pose(tcp2base)
            raise self._refuse(cmd, str(exc), Refusal.ENVELOPE, tcp=tcp) from exc
        return tcp2base

    # -- speed scaling -------------------------------------------------------------
    def _joint_path_tcp(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        lead = float(np.max(np.abs(q1 - q0)))
        n = max(int(math.ceil(lead / PATH_STEP_RAD)), 8) + 1
        s = np.linspace(0.0, 1.0, n)
        return np.array([(forward(q0 + si * (q1 - q0), self._model) @ self._flange2tcp)[:3, 3]
                         for si in s])  # fmt: skip

    def _linear_path_tcp(self, T0: np.ndarray, T1: np.ndarray) -> np.ndarray:
        from lightgrasp.geometry import matrix_to_rotvec, rotvec_to_matrix

        d = float(np.linalg.norm(T1[:3, 3] - T0[:3, 3]))
        n = max(int(math.ceil(d / PATH_STEP_M)), 8) + 1
        rv = matrix_to_rotvec(T0[:3, :3].T @ T1[:3, :3])
        r = self._flange2tcp[:3, 3]
        pts = []
        for si in np.linspace(0.0, 1.0, n):
            R = T0[:3, :3] @ rotvec_to_matrix(si * rv)
            pts.append((1 - si) * T0[:3, 3] + si * T1[:3, 3] + R @ r)
        return np.array(pts)

    def scaled_joint_speeds(
        self, q0: np.ndarray, q1: np.ndarray, speed: float, acc: float
    ) -> tuple[float, float]:
        """(speed, acceleration) for a moveJ q0 -> q1 that keeps the TCP in its limits."""
        q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
        G, H = _path_bounds(self._joint_path_tcp(q0, q1))
        lead = float(np.max(np.abs(q1 - q0)))
        return scale_for_tcp(lead, G, H, speed, acc, self.tcp_speed_limit, self.tcp_acc_limit)

    def _check_path(self, cmd: str, P: np.ndarray) -> None:
        e, m = self._cfg.envelope, PATH_MARGIN_M
        lo = np.array([e.x[0], e.y[0], e.z[0]]) - m
        hi = np.array([e.x[1], e.y[1], e.z[1]]) + m
        inside = list(np.all((P >= lo) & (P <= hi), axis=1))
        first_in = next((i for i, ok in enumerate(inside) if ok), len(P))
        bad = next((i for i in range(first_in, len(P)) if not inside[i]), None)
        if bad is None and first_in < len(P):
            return
        k = bad if bad is not None else len(P) - 1
        raise self._refuse(
            cmd,
            f"path leaves the envelope (+{m:g} m) at sample {k} of {len(P)}: TCP "
            f"({', '.join(f'{v:.3f}' for v in P[k])}) m",
            Refusal.ENVELOPE,
        )

    def _accept(self, cmd: str, tcp2base: np.ndarray, v: float, a: float,
                G: float, H: float, lead: float, **fields: object) -> None:  # fmt: skip
        vt = G * v / lead if lead > 0 else 0.0
        at = H * (v / lead) ** 2 + G * a / lead if lead > 0 else 0.0
        self._log.add("gate", command=cmd, verdict="accepted", tcp=matrix_to_pose(tcp2base),
                      speed=v, acceleration=a, tcp_speed_max=vt, tcp_acc_max=at,
                      **fields)  # fmt: skip
        self.commands.append({"command": cmd, "verdict": "accepted",
                              "tcp": matrix_to_pose(tcp2base).tolist(),
                              "tcp_speed_max": vt, "tcp_acc_max": at})  # fmt: skip

    def _motion(self, cmd: str, res: MotionResult) -> MotionResult:
        self._log.add("motion", command=cmd, completed=res.completed, reason=res.reason,
                      duration_s=res.duration_s)  # fmt: skip
        return res

    # -- commands ----------------------------------------------------------------
    def move_j(self, q: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        s = self._cfg.speeds
        self._check_common("move_j", speed, acceleration, s.joint_rad_s, s.joint_acc_rad_s2)
        self._check_q("move_j", q)
        q1 = np.asarray(q, float)
        tcp2base = self._check_tcp("move_j", forward(q1, self._model))
        q0 = np.asarray(self._arm.joint_positions(), float)
        P = self._joint_path_tcp(q0, q1)
        self._check_path("move_j", P)
        G, H = _path_bounds(P)
        lead = float(np.max(np.abs(q1 - q0)))
        v, a = scale_for_tcp(lead, G, H, speed, acceleration, self.tcp_speed_limit,
                             self.tcp_acc_limit)  # fmt: skip
        self._accept("move_j", tcp2base, v, a, G, H, lead, q=q1, q_start=q0,
                     requested_speed=speed)  # fmt: skip
        if self.halted is not None:  # a halt while planning: nothing goes out
            why = f"halted ({self.halted}): no further motion"
            raise self._refuse("move_j", why, Refusal.HALTED)
        return self._motion("move_j", self._arm.move_j(q1, speed=v, acceleration=a))

    def move_l(self, flange2base: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        s = self._cfg.speeds
        self._check_common("move_l", speed, acceleration, s.linear_m_s, s.linear_acc_m_s2)
        tcp2base = self._check_tcp("move_l", flange2base)
        T0 = self._arm.flange_pose()
        P = self._linear_path_tcp(T0, np.asarray(flange2base, float))
        self._check_path("move_l", P)
        G, H = _path_bounds(P)
        lead = float(np.linalg.norm(flange2base[:3, 3] - T0[:3, 3]))
        v, a = scale_for_tcp(lead, G, H, speed, acceleration, self.tcp_speed_limit,
                             self.tcp_acc_limit)  # fmt: skip
        start, end = matrix_to_pose(T0), matrix_to_pose(flange2base)
        self._accept("move_l", tcp2base, v, a, G, H, lead, requested_speed=speed,
                     flange_start=start, flange=end)  # fmt: skip
        if self.halted is not None:
            why = f"halted ({self.halted}): no further motion"
            raise self._refuse("move_l", why, Refusal.HALTED)
        return self._motion("move_l", self._arm.move_l(flange2base, speed=v, acceleration=a))

    def move_l_tcp(
        self, tcp2base: np.ndarray, *, speed: float, acceleration: float
    ) -> MotionResult:
        """Straight-line move with the target given as a TCP pose."""
        return self.move_l(tcp2base @ self._tcp2flange, speed=speed, acceleration=acceleration)
