"""Motion profiles like the UR controller's: trapezoidal velocity, synchronised joints,
straight-line TCP paths with slerped rotation. Pure numpy.
"""

from __future__ import annotations

import math

import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.geometry import matrix_to_rotvec, rotvec_to_matrix


def _check_limits(speed: float, acceleration: float) -> None:
    for name, v in (("speed", speed), ("acceleration", acceleration)):
        if not (math.isfinite(v) and v > 0.0):
            raise InputError(f"{name} must be a positive finite number, got {v!r}")


def trapezoid_duration(distance: float, vmax: float, amax: float) -> float:
    """Time (s) to cover ``distance`` from rest to rest with |v| <= vmax, |a| <= amax."""
    _check_limits(vmax, amax)
    d = abs(float(distance))
    if d == 0.0:
        return 0.0
    if d >= vmax * vmax / amax:
        return d / vmax + vmax / amax
    return 2.0 * math.sqrt(d / amax)


def profile_for(distance: float, vmax: float, amax: float) -> tuple[float, float]:
    """(duration, acceleration time) of the time-optimal trapezoid for one axis."""
    T = trapezoid_duration(distance, vmax, amax)
    d = abs(float(distance))
    ta = vmax / amax if d >= vmax * vmax / amax else T / 2.0
    return T, ta


def _profile(t: np.ndarray, T: float, ta: float) -> tuple[np.ndarray, np.ndarray]:
    ta = min(ta, T / 2.0)
    vpk = 1.0 / (T - ta)  # peak of ds/dt so that s(T) = 1
    a = vpk / ta if ta > 0 else 0.0
    s = np.where(
        t < ta,
        0.5 * a * t**2,
        np.where(t <= T - ta, 0.5 * a * ta**2 + vpk * (t - ta), 1.0 - 0.5 * a * (T - t) ** 2),
    )
    v = np.where(t < ta, a * t, np.where(t <= T - ta, vpk, a * (T - t)))
    return np.clip(s, 0.0, 1.0), v


def scaled_profile(
    t: np.ndarray, distance: float, vmax: float, amax: float, duration: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Normalised s(t), ds/dt for the leading axis, optionally stretched to ``duration``."""
    T, ta = profile_for(distance, vmax, amax)
    if duration is not None and duration > T:
        ta *= duration / T
        T = duration
    t = np.clip(np.asarray(t, dtype=float), 0.0, T)
    if T <= 0.0:
        return np.ones_like(t), np.zeros_like(t)
    return _profile(t, T, ta)


def joint_path(
    q0: np.ndarray, q1: np.ndarray, speed: float, acceleration: float, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """Synchronised joint move sampled every ``dt``: (Q (N, n), QD (N, n)), N >= 1.

    The joint with the largest travel moves at ``speed`` / ``acceleration`` (rad/s,
    rad/s^2); the others are scaled so that all arrive together (UR moveJ).
    """
    _check_limits(speed, acceleration)
    q0 = np.asarray(q0, dtype=float)
    dq = np.asarray(q1, dtype=float) - q0
    lead = float(np.max(np.abs(dq))) if dq.size else 0.0
    T, _ = profile_for(lead, speed, acceleration)
    n = max(int(math.ceil(T / dt)), 1)
    t = dt * np.arange(1, n + 1)
    s, v = scaled_profile(t, lead, speed, acceleration)
    return q0 + s[:, None] * dq, v[:, None] * dq


def interpolate_pose(T0: np.ndarray, T1: np.ndarray, s: float) -> np.ndarray:
    """Straight line in position, slerp (constant axis) in rotation, s in [0, 1]."""
    R0 = T0[:3, :3]
    rv = matrix_to_rotvec(R0.T @ T1[:3, :3])
    out = np.eye(4)
    out[:3, :3] = R0 @ rotvec_to_matrix(s * rv)
    out[:3, 3] = (1.0 - s) * T0[:3, 3] + s * T1[:3, 3]
    return out


def linear_path(
    T0: np.ndarray,
    T1: np.ndarray,
    *,
    speed: float,
    acceleration: float,
    rot_speed: float,
    rot_acceleration: float,
    dt: float,
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Waypoint times (N,) and poses for a straight TCP move (UR moveL).

    Position follows a trapezoid at ``speed`` / ``acceleration`` (m/s, m/s^2); the
    rotation angle's trapezoid (rad/s, rad/s^2) stretches it when it takes longer.
    """
    _check_limits(speed, acceleration)
    dist = float(np.linalg.norm(T1[:3, 3] - T0[:3, 3]))
    angle = float(np.linalg.norm(matrix_to_rotvec(T0[:3, :3].T @ T1[:3, :3])))
    T_pos, _ = profile_for(dist, speed, acceleration)
    T_rot, _ = profile_for(angle, rot_speed, rot_acceleration)
    if T_pos >= T_rot:
        lead, v, a, dur = dist, speed, acceleration, T_pos
    else:
        lead, v, a, dur = angle, rot_speed, rot_acceleration, T_rot
    n = max(int(math.ceil(dur / dt)), 1)
    t = dt * np.arange(1, n + 1)
    s, _ = scaled_profile(t, lead, v, a)
    return t, [interpolate_pose(T0, T1, float(si)) for si in s]
