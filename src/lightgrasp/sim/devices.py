"""The simulated devices: UR16e arm, 2F-85 gripper, MiR100 base (hardware protocols).

Each blocking command plans a reference (UR-like trapezoidal profiles), writes it to the
position / velocity servos every physics step, steps the world and watches for robot
contacts above ``world.sim.contact_force_limit_n``.

- Arm: ``move_j`` synchronised joint trapezoid; ``move_l`` straight TCP line + slerp,
  each 10 ms waypoint solved by ``kinematics.inverse`` near the previous one. Failure
  reasons: "contact", "no_ik" (a waypoint has no solution or needs a joint jump),
  "joint_limits". A contact also sets ``is_protective_stopped()`` until the next move
  (the real UR needs an unlock; the simulation clears it on the next command).
- Gripper: one-DOF parallel jaw (two fingers coupled by an equality), 0-85 mm; closing
  drives the fingers at ``speed_mm_s`` until they stall, then squeezes with
  ``force_n`` per finger. ``object_detected`` mirrors Robotiq's OBJ 2 (fingers stopped
  before closing fully).
- Base: holonomic planar joints (x, y, yaw) with a synchronised trapezoid at the
  configured speed and acceleration. The real MiR100 drives differentially and reaches
  the same goal pose through its mission queue; the end pose is what the task uses.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.geometry import check_transform
from lightgrasp.hardware.protocols import BasePose, GripResult, MotionResult
from lightgrasp.kinematics import NoSolutionError, check_joints, forward, inverse
from lightgrasp.sim.mjcf_robot import FINGER_TRAVEL
from lightgrasp.sim.trajectory import joint_path, linear_path, profile_for, scaled_profile

if TYPE_CHECKING:
    from lightgrasp.sim.world import ContactEvent, SimWorld

WAYPOINT_DT = 0.01  # s between move_l IK waypoints
MAX_WAYPOINT_JUMP = 0.2  # rad between consecutive waypoints: more means a singular flip
SETTLE_Q_TOL = 2e-3  # rad
SETTLE_QD_TOL = 5e-3  # rad/s
CLOSE_OVERSHOOT = 0.01  # m beyond fully closed: the servo then always saturates at force_n
OBJECT_MIN_WIDTH_MM = 1.0
BACKOFF_STEPS = 40  # after a contact stop: return to the reference this many steps back


class SimArm:
    """``Arm`` protocol on the simulated UR16e (flange poses in the arm base frame)."""

    def __init__(self, world: SimWorld) -> None:
        self._w = world
        self._arm = world.arm_model
        self._pstop = False
        self.last_contact: ContactEvent | None = None
        sp = world.robot_cfg.speeds
        self._rot_speed, self._rot_acc = sp.joint_rad_s, sp.joint_acc_rad_s2
        self._limits = np.asarray(world.robot_cfg.arm.joint_limits)

    reading_filter: Callable[[np.ndarray], np.ndarray] | None = None  # fault injection

    def joint_positions(self) -> np.ndarray:
        q = self._joint_positions()
        return q if self.reading_filter is None else self.reading_filter(q)

    def _joint_positions(self) -> np.ndarray:
        return self._w.data.qpos[self._w.arm_qadr].copy()

    def joint_velocities(self) -> np.ndarray:
        return self._w.data.qvel[self._w.arm_dadr].copy()

    def flange_pose(self) -> np.ndarray:
        return forward(self._joint_positions(), self._arm)

    def is_protective_stopped(self) -> bool:
        return self._pstop

    def stop(self) -> None:
        self._hold()

    def move_j(self, q: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        q = check_joints(q)
        if np.any(q < self._limits[:, 0]) or np.any(q > self._limits[:, 1]):
            return MotionResult(False, "joint_limits")
        Q, QD = joint_path(self._joint_positions(), q, speed, acceleration, self._w.dt)
        return self._run(Q, QD, q)

    def move_l(self, flange2base: np.ndarray, *, speed: float, acceleration: float) -> MotionResult:
        T1 = check_transform(flange2base, name="flange2base")
        q_now = self._joint_positions()
        times, poses = linear_path(
            forward(q_now, self._arm),
            T1,
            speed=speed,
            acceleration=acceleration,
            rot_speed=self._rot_speed,
            rot_acceleration=self._rot_acc,
            dt=WAYPOINT_DT,
        )
        q_prev, qs = q_now, [q_now]
        for pose in poses:
            try:
                q = inverse(pose, q_prev, self._arm)
            except NoSolutionError:
                return MotionResult(False, "no_ik")
            if np.max(np.abs(q - q_prev)) > MAX_WAYPOINT_JUMP:
                return MotionResult(False, "no_ik")
            qs.append(q)
            q_prev = q
        t_way = np.concatenate([[0.0], times])
        Qw = np.array(qs)
        dt = self._w.dt
        t = dt * np.arange(1, max(int(math.ceil(t_way[-1] / dt)), 1) + 1)
        Q = np.stack([np.interp(t, t_way, Qw[:, j]) for j in range(6)], axis=1)
        QD = np.gradient(np.vstack([q_now, Q]), dt, axis=0)[1:]
        QD[-1] = 0.0
        return self._run(Q, QD, Qw[-1])

    # ------------------------------------------------------------------ internals
    def _hold(self) -> None:
        w = self._w
        w.data.ctrl[w.arm_p_act] = self._joint_positions()
        w.data.ctrl[w.arm_v_act] = 0.0

    def _run(self, Q: np.ndarray, QD: np.ndarray, q_goal: np.ndarray) -> MotionResult:
        w = self._w
        d = w.data
        self._pstop = False
        w.take_contact_event()
        t0 = w.sim_time
        pa, va = w.arm_p_act, w.arm_v_act
        for k in range(len(Q)):
            d.ctrl[pa] = Q[k]
            d.ctrl[va] = QD[k]
            w.step(1)
            if w._contact_event is not None:
                return self._stopped(t0, Q[max(k - BACKOFF_STEPS, 0)])
            if w.halt_requested():
                return self._halted(t0)
        d.ctrl[pa] = q_goal
        d.ctrl[va] = 0.0
        for _ in range(int(w.world_cfg.sim.settle_timeout_s / w.dt)):
            if (
                np.max(np.abs(d.qvel[w.arm_dadr])) < SETTLE_QD_TOL
                and np.max(np.abs(d.qpos[w.arm_qadr] - q_goal)) < SETTLE_Q_TOL
            ):
                break
            w.step(1)
            if w._contact_event is not None:
                return self._stopped(t0, Q[-1])
            if w.halt_requested():
                return self._halted(t0)
        return MotionResult(True, "", w.sim_time - t0)

    def _halted(self, t0: float) -> MotionResult:
        """A halt between two physics steps: hold where the arm is."""
        self._hold()
        return MotionResult(False, "halted", self._w.sim_time - t0)

    def _stopped(self, t0: float, q_back: np.ndarray) -> MotionResult:
        """Protective stop: back off along the path a little (the UR's brakes and joint
        compliance relieve the contact force), then hold."""
        w = self._w
        self.last_contact = w.take_contact_event()
        w.data.ctrl[w.arm_p_act] = q_back
        w.data.ctrl[w.arm_v_act] = 0.0
        w.step(BACKOFF_STEPS)
        w.take_contact_event()
        self._pstop = True
        return MotionResult(False, "contact", w.sim_time - t0)


class SimGripper:
    """``Gripper`` protocol on the simulated parallel-jaw gripper (2F-85 stroke)."""

    def __init__(self, world: SimWorld) -> None:
        self._w = world
        g = world.robot_cfg.gripper
        self._stroke = g.stroke_mm
        self._force_range = g.force_n
        self._speed_range = g.speed_mm_s
        self._force = g.default_force_n
        self._closed = False
        self.timeout_s = 3.0

    def width_mm(self) -> float:
        return max(float(1000.0 * np.sum(self._w.data.qpos[self._w.finger_qadr])), 0.0)

    def object_detected(self) -> bool:
        """Fingers stopped on something before closing fully (Robotiq OBJ 2)."""
        return self._closed and self.width_mm() > OBJECT_MIN_WIDTH_MM

    def set_force_limit(self, force_n: float) -> None:
        """Squeeze force per finger (N); the tendon servo carries both fingers."""
        w = self._w
        w.model.actuator_forcerange[w.grip_act] = (-2.0 * force_n, 2.0 * force_n)
        self._force = force_n

    def open(self, *, width_mm: float | None = None) -> GripResult:
        width = self._stroke[1] if width_mm is None else float(width_mm)
        if not (self._stroke[0] <= width <= self._stroke[1]):
            raise InputError(
                f"gripper width must be within {list(self._stroke)} mm, got {width_mm!r}"
            )
        self._closed = False
        self._drive(min(width / 2000.0, FINGER_TRAVEL), self._speed_range[1])
        return GripResult(False, self.width_mm())

    def close(self, *, force_n: float, speed_mm_s: float | None = None) -> GripResult:
        """Close until the fingers stall, then hold ``force_n`` per finger.

        Forces below the device's minimum (20 N) are accepted in simulation only, to
        test that grasps hold by friction.
        """
        if not (math.isfinite(force_n) and 0.0 < force_n <= self._force_range[1]):
            raise InputError(
                f"grip force must be in (0, {self._force_range[1]}] N, got {force_n!r}"
            )
        speed = self._speed_range[1] if speed_mm_s is None else float(speed_mm_s)
        if not (self._speed_range[0] <= speed <= self._speed_range[1]):
            raise InputError(
                f"gripper speed must be within {list(self._speed_range)} mm/s, got {speed_mm_s!r}"
            )
        self.set_force_limit(force_n)
        self._closed = True
        self._drive(-CLOSE_OVERSHOOT, speed)
        return GripResult(self.object_detected(), self.width_mm())

    def inject_release(self) -> None:
        """Fault injection: the fingers open by themselves (a lost grasp); returns at once,
        the physics carries it out as the world steps."""
        self._w.data.ctrl[self._w.grip_act] = FINGER_TRAVEL
        self._closed = False

    def _drive(self, target: float, speed_mm_s: float) -> None:
        """Ramp the servo to ``target`` (m per finger); jump there once the fingers stall."""
        w = self._w
        d = w.data
        rate = speed_mm_s / 2000.0 * w.dt  # per finger per step
        s = float(np.mean(d.qpos[w.finger_qadr]))
        ctrl = s
        quiet = 0
        for _ in range(int(self.timeout_s / w.dt)):
            s = float(np.mean(d.qpos[w.finger_qadr]))
            sdot = float(np.mean(d.qvel[w.finger_dadr]))
            if ctrl != target:
                ctrl = (
                    target
                    if abs(target - ctrl) <= rate
                    else ctrl + math.copysign(rate, target - ctrl)
                )
                # stalled on an object: the remaining travel would only build force
                if abs(sdot) < 2e-3 and abs(ctrl - s) > 0.004:
                    ctrl = target
            d.ctrl[w.grip_act] = ctrl
            w.step(1)
            if w.halt_requested():  # hold the fingers where they are
                d.ctrl[w.grip_act] = float(np.mean(d.qpos[w.finger_qadr]))
                break
            quiet = quiet + 1 if (ctrl == target and abs(sdot) < 1e-3) else 0
            if quiet >= 15:
                break


class SimBase:
    """``MobileBase`` protocol on the simulated MiR100 (holonomic planar joints)."""

    def __init__(self, world: SimWorld) -> None:
        self._w = world
        sp = world.robot_cfg.speeds
        self._v, self._a = sp.base_m_s, sp.base_acc_m_s2
        self._wmax, self._alpha = sp.base_yaw_rad_s, world.world_cfg.sim.base_yaw_acc
        self.last_contact: ContactEvent | None = None

    def pose(self) -> BasePose:
        x, y, yaw = self._w.data.qpos[self._w.base_qadr]
        return BasePose(float(x), float(y), float(math.remainder(yaw, 2.0 * math.pi)))

    def stop(self) -> None:
        w = self._w
        w.data.ctrl[w.base_p_act] = w.data.qpos[w.base_qadr]
        w.data.ctrl[w.base_v_act] = 0.0

    goal_filter: Callable[[BasePose], BasePose] | None = None  # fault injection (drift)

    def move_to(self, goal: BasePose) -> MotionResult:
        if self.goal_filter is not None:
            goal = self.goal_filter(goal)
        vals = (goal.x, goal.y, goal.yaw)
        if not all(math.isfinite(v) for v in vals):
            raise InputError(f"base goal must be finite, got {goal!r}")
        w = self._w
        d = w.data
        p0 = d.qpos[w.base_qadr].copy()
        delta = np.array(
            [goal.x - p0[0], goal.y - p0[1], math.remainder(goal.yaw - p0[2], 2.0 * math.pi)]
        )
        dist, turn = float(np.hypot(delta[0], delta[1])), abs(float(delta[2]))
        T_lin, _ = profile_for(dist, self._v, self._a)
        T_yaw, _ = profile_for(turn, self._wmax, self._alpha)
        if T_lin >= T_yaw:
            lead, v, a, T = dist, self._v, self._a, T_lin
        else:
            lead, v, a, T = turn, self._wmax, self._alpha, T_yaw
        t = w.dt * np.arange(1, max(int(math.ceil(T / w.dt)), 1) + 1)
        s, sd = scaled_profile(t, lead, v, a)
        w.take_contact_event()
        t0 = w.sim_time
        pa, va = w.base_p_act, w.base_v_act
        for k in range(len(t)):
            d.ctrl[pa] = p0 + s[k] * delta
            d.ctrl[va] = sd[k] * delta
            w.step(1)
            if w._contact_event is not None:
                self.stop()
                self.last_contact = w.take_contact_event()
                return MotionResult(False, "contact", w.sim_time - t0)
            if w.halt_requested():
                self.stop()
                return MotionResult(False, "halted", w.sim_time - t0)
        goal_q = p0 + delta
        d.ctrl[pa] = goal_q
        d.ctrl[va] = 0.0
        for _ in range(int(w.world_cfg.sim.settle_timeout_s / w.dt)):
            err = d.qpos[w.base_qadr] - goal_q
            if np.max(np.abs(err)) < 1e-3 and np.max(np.abs(d.qvel[w.base_dadr])) < 5e-3:
                break
            w.step(1)
            if w.halt_requested():
                self.stop()
                return MotionResult(False, "halted", w.sim_time - t0)
        return MotionResult(True, "", w.sim_time - t0)
