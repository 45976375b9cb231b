"""Closed-form inverse kinematics for UR-type arms (standard DH).

The structure solved here is Universal Robots': alpha = (pi/2, 0, 0, pi/2, -pi/2, 0),
a1 = a4 = a5 = a6 = 0, d2 = d3 = 0; joints 2-4 are parallel. Any a2, a3, d1, d4, d5, d6
and theta offsets work (UR3e .. UR30). With ``theta_i = q_i + offset_i`` and X, Y, Z the
flange axes in the base frame:

1. shoulder: the wrist point ``p05 = p06 - d6 Z`` satisfies ``p05 . z1 = d4`` with
   ``z1 = (s1, -c1, 0)``: ``theta1 = atan2(p05y, p05x) + atan2(d4, +-sqrt(r^2 - d4^2))``;
2. wrist 2: ``Z . z1 = c5`` and ``|s5| = |(X . z1, Y . z1)|``: two signs of ``theta5``;
3. wrist 3: ``X . z1 = c6 s5``, ``Y . z1 = -s6 s5``. When ``s5 = 0`` (wrist singularity)
   joints 4 and 6 share one axis: ``theta6`` is free and set to the caller's value, or
   to the nearest value that keeps the elbow target in reach (arm stretched);
4. the joint-5 axis ``z4 = -(s6 X + c6 Y)`` gives ``theta2 + theta3 + theta4``;
5. joints 2 and 3 are a planar two-link arm reaching ``p14`` (elbow up / down).

Every candidate is checked by the closed-form forward kinematics
(:func:`ur_forward_closed_form`, tested against the DH product) and kept only when it
reproduces the pose to :data:`POSE_TOL`; singular poses therefore never produce NaN.
Pure-Python scalar math: numpy calls cost more than the arithmetic at this size.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.geometry.transforms import check_transform
from lightgrasp.kinematics.arm import UR16E, ArmModel
from lightgrasp.kinematics.dh import check_joints
from lightgrasp.kinematics.errors import NoSolutionError

POSE_TOL = 1e-9
"""Largest |FK(q) - pose| entry (metres or rotation-matrix units) a solution may have."""

_TWO_PI = 2.0 * math.pi
_SINGULAR = 1e-12  # |s5| below this: the wrist is singular, theta6 is free
_NEAR_SINGULAR = 1e-6  # |s5| below this: theta6 may be moved to bring the elbow in reach
_REACH_TOL = 1e-9  # slack (relative) on the shoulder and elbow reach conditions
_UR_ALPHA = (math.pi / 2.0, 0.0, 0.0, math.pi / 2.0, -math.pi / 2.0, 0.0)


@dataclass(frozen=True)
class _URParams:
    d1: float
    a2: float
    a3: float
    d4: float
    d5: float
    d6: float
    offset: tuple[float, ...]


_PARAMS: dict[int, tuple[ArmModel, _URParams]] = {}  # small memo: id(arm) -> params


def _ur_params(arm: ArmModel) -> _URParams:
    cached = _PARAMS.get(id(arm))
    if cached is not None and cached[0] is arm:
        return cached[1]
    c = arm.chain
    ok = (
        all(abs(x - y) < 1e-12 for x, y in zip(c.alpha, _UR_ALPHA, strict=True))
        and c.a[0] == c.a[3] == c.a[4] == c.a[5] == 0.0
        and c.d[1] == c.d[2] == 0.0
        and c.a[1] != 0.0
        and c.a[2] != 0.0
        and abs(abs(c.a[1]) - abs(c.a[2])) > 1e-9
    )
    if not ok:
        raise InputError(
            f"arm {arm.name!r} does not have the UR DH structure solved in closed form "
            "(alpha = [pi/2, 0, 0, pi/2, -pi/2, 0], a1 = a4 = a5 = a6 = 0, d2 = d3 = 0, "
            "|a2| != |a3|)"
        )
    params = _URParams(c.d[0], c.a[1], c.a[2], c.d[3], c.d[4], c.d[5], c.theta_offset)
    if len(_PARAMS) >= 16:
        _PARAMS.clear()
    _PARAMS[id(arm)] = (arm, params)
    return params


def wrap_to_pi(q: np.ndarray) -> np.ndarray:
    """Wrap angles (radians) into (-pi, pi]."""
    return math.pi - np.remainder(math.pi - np.asarray(q, dtype=float), _TWO_PI)


def _wrap(x: float) -> float:
    return x - _TWO_PI * math.ceil((x - math.pi) / _TWO_PI)


def ur_forward_closed_form(theta: Sequence[float], p: _URParams) -> tuple[float, ...]:
    """Closed-form flange2base of a UR arm for DH angles ``theta``: the top 3 rows,
    row-major (12 values).

    Frame 6 in frame-4 coordinates is ``x6 = (c5 c6, s5 c6, -s6)``, ``y6 = (-c5 s6,
    -s5 s6, -c6)``, ``z6 = (-s5, c5, 0)``, origin ``(-d6 s5, d6 c5, d5)``. A frame-4
    vector v is ``(vx c234 + vz s234, vx s234 - vz c234, vy)`` in frame 1 and a frame-1
    vector u is ``(ux c1 + uz s1, ux s1 - uz c1, uy)`` in the base frame; the origin of
    frame 4 in frame 1 is ``(a2 c2 + a3 c23, a2 s2 + a3 s23, d4)``, of frame 1 ``(0, 0, d1)``.
    """
    t1, t2, t3, t4, t5, t6 = theta
    c1, s1 = math.cos(t1), math.sin(t1)
    c5, s5 = math.cos(t5), math.sin(t5)
    c6, s6 = math.cos(t6), math.sin(t6)
    t23 = t2 + t3
    c234, s234 = math.cos(t23 + t4), math.sin(t23 + t4)
    c5c6, c5s6 = c5 * c6, c5 * s6
    xx, xy, xz = c5c6 * c234 - s6 * s234, c5c6 * s234 + s6 * c234, s5 * c6
    yx, yy, yz = -c5s6 * c234 - c6 * s234, c6 * c234 - c5s6 * s234, -s5 * s6
    zx, zy, zz = -s5 * c234, -s5 * s234, c5
    d6s5 = p.d6 * s5
    ox = -d6s5 * c234 + p.d5 * s234 + p.a2 * math.cos(t2) + p.a3 * math.cos(t23)
    oy = -d6s5 * s234 - p.d5 * c234 + p.a2 * math.sin(t2) + p.a3 * math.sin(t23)
    oz = p.d6 * c5 + p.d4
    return (
        xx * c1 + xz * s1, yx * c1 + yz * s1, zx * c1 + zz * s1, ox * c1 + oz * s1,
        xx * s1 - xz * c1, yx * s1 - yz * c1, zx * s1 - zz * c1, ox * s1 - oz * c1,
        xy, yy, zy, oy + p.d1,
    )  # fmt: skip


def _max_abs_diff(F: tuple[float, ...], T: tuple[float, ...]) -> float:
    return max(
        abs(F[0] - T[0]), abs(F[1] - T[1]), abs(F[2] - T[2]), abs(F[3] - T[3]),
        abs(F[4] - T[4]), abs(F[5] - T[5]), abs(F[6] - T[6]), abs(F[7] - T[7]),
        abs(F[8] - T[8]), abs(F[9] - T[9]), abs(F[10] - T[10]), abs(F[11] - T[11]),
    )  # fmt: skip


def _reachable_theta234(t234: float, u0: float, v0: float, p: _URParams) -> float | None:
    """theta2 + theta3 + theta4 nearest ``t234`` with the elbow target in reach, or None.

    The joint-4 origin is ``(u0 - d5 s234, v0 + d5 c234)`` in the arm plane; its squared
    distance ``r0^2 + d5^2 - 2 d5 r0 sin(t234 - beta)`` must lie in
    ``[(|a2| - |a3|)^2, (|a2| + |a3|)^2]``, with ``(u0, v0) = r0 (cos beta, sin beta)``.
    """
    r0 = math.hypot(u0, v0)
    if r0 == 0.0:
        return None
    r_min, r_max = abs(abs(p.a2) - abs(p.a3)), abs(p.a2) + abs(p.a3)
    k = 2.0 * p.d5 * r0
    lo = (r0 * r0 + p.d5 * p.d5 - r_max * r_max) / k
    hi = (r0 * r0 + p.d5 * p.d5 - r_min * r_min) / k
    if lo > 1.0 or hi < -1.0:
        return None
    a_lo, a_hi = math.asin(max(lo, -1.0)), math.asin(min(hi, 1.0))
    beta = math.atan2(v0, u0)
    ends = (beta + a_lo, beta + a_hi, beta + math.pi - a_lo, beta + math.pi - a_hi)
    return min(ends, key=lambda x: abs(_wrap(x - t234)))


def _candidates(T: list[list[float]], p: _URParams, theta6_free: float) -> list[list[float]]:
    """Joint solutions (offset-corrected, wrapped) that reproduce ``T`` to POSE_TOL."""
    Xx, Yx, Zx, px = T[0]
    Xy, Yy, Zy, py = T[1]
    Xz, Yz, Zz, pz = T[2]
    d1, d4, d6 = p.d1, p.d4, p.d6
    wx, wy, wz = px - d6 * Zx, py - d6 * Zy, pz - d6 * Zz
    h2 = wx * wx + wy * wy - d4 * d4
    if h2 < 0.0:
        if h2 < -_REACH_TOL * d4 * d4:
            return []
        h2 = 0.0
    h = math.sqrt(h2)
    phi = math.atan2(wy, wx)
    T_flat = (*T[0], *T[1], *T[2])
    out: list[list[float]] = []
    for shoulder in (h, -h) if h > 0.0 else (0.0,):
        t1 = _wrap(phi + math.atan2(d4, shoulder))
        c1, s1 = math.cos(t1), math.sin(t1)
        xz, yz, zz = Xx * s1 - Xy * c1, Yx * s1 - Yy * c1, Zx * s1 - Zy * c1
        s5_abs = math.hypot(xz, yz)
        singular = s5_abs < _SINGULAR
        for sign5 in (1.0,) if singular else (1.0, -1.0):
            t5 = math.atan2(sign5 * s5_abs, zz)
            t6 = _wrap(theta6_free if singular else math.atan2(-sign5 * yz, sign5 * xz))
            c6, s6 = math.cos(t6), math.sin(t6)
            z4x, z4y, z4z = -(s6 * Xx + c6 * Yx), -(s6 * Xy + c6 * Yy), -(s6 * Xz + c6 * Yz)
            s234, c234 = c1 * z4x + s1 * z4y, -z4z
            u0, v0 = c1 * wx + s1 * wy, wz - d1  # wrist point p15 in the arm plane
            elbow = _elbow_target(T, p, (s234, c234), t6, (u0, v0), (c1, s1), s5_abs)
            if elbow is None:
                continue
            t234, t6, u, v, c3 = elbow
            out.extend(_elbow_solutions(p, T_flat, t1, t5, t6, t234, u, v, c3))
    return out


def _elbow_target(
    T: list[list[float]],
    p: _URParams,
    sc234: tuple[float, float],
    t6: float,
    uv0: tuple[float, float],
    cs1: tuple[float, float],
    s5_abs: float,
) -> tuple[float, float, float, float, float] | None:
    """(theta234, theta6, u, v, cos theta3) of the elbow target, None when out of reach.

    ``sc234``: (sin, cos) of theta234 as read off the pose; ``uv0``: the wrist point in
    the arm plane; ``cs1``: (cos, sin) of theta1.
    """
    a2, a3, d5 = p.a2, p.a3, p.d5
    (s234, c234), (u0, v0), (c1, s1) = sc234, uv0, cs1
    t234 = math.atan2(s234, c234)
    u, v = u0 - d5 * s234, v0 + d5 * c234
    c3 = (u * u + v * v - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
    if abs(c3) <= 1.0 + _REACH_TOL:
        return t234, t6, u, v, c3
    if s5_abs > _NEAR_SINGULAR:
        return None
    # Joints 4 and 6 (nearly) share an axis, so theta6 and theta234 trade off; the
    # chosen theta6 puts the elbow target out of reach: move theta234 to the nearest
    # value in reach and take theta6 from that joint-5 axis.
    t234_reach = _reachable_theta234(t234, u0, v0, p)
    if t234_reach is None:
        return None
    (Xx, Yx, _, _), (Xy, Yy, _, _), (Xz, Yz, _, _) = T[0], T[1], T[2]
    s234, c234 = math.sin(t234_reach), math.cos(t234_reach)
    z4x, z4y, z4z = s234 * c1, s234 * s1, -c234  # z4 = s234 x1 - c234 y1
    t6 = _wrap(math.atan2(-(z4x * Xx + z4y * Xy + z4z * Xz), -(z4x * Yx + z4y * Yy + z4z * Yz)))
    u, v = u0 - d5 * s234, v0 + d5 * c234
    c3 = (u * u + v * v - a2 * a2 - a3 * a3) / (2.0 * a2 * a3)
    if abs(c3) > 1.0 + _REACH_TOL:
        return None
    return t234_reach, t6, u, v, c3


def _elbow_solutions(
    p: _URParams,
    T_flat: tuple[float, ...],
    t1: float,
    t5: float,
    t6: float,
    t234: float,
    u: float,
    v: float,
    c3: float,
) -> list[list[float]]:
    """Elbow up / down solutions for one shoulder + wrist branch that reproduce the pose."""
    a2, a3 = p.a2, p.a3
    if abs(c3) > 1.0:
        c3 = math.copysign(1.0, c3)
    s3_abs = math.sqrt(1.0 - c3 * c3)
    base2 = math.atan2(v, u)
    zero_offset = not any(p.offset)
    out: list[list[float]] = []
    for s3 in (s3_abs, -s3_abs) if s3_abs > 0.0 else (0.0,):
        t3 = math.atan2(s3, c3)
        t2 = base2 - math.atan2(a3 * s3, a2 + a3 * c3)
        theta = (t1, t2, t3, t234 - t2 - t3, t5, t6)
        if _max_abs_diff(ur_forward_closed_form(theta, p), T_flat) > POSE_TOL:
            continue
        if zero_offset:  # t1, t6 are wrapped, t3 and t5 come from atan2 (never -pi)
            out.append([t1, _wrap(t2), t3, _wrap(theta[3]), t5, t6])
        else:
            out.append([_wrap(t - o) for t, o in zip(theta, p.offset, strict=True)])
    return out


def _check_pose(flange2base: np.ndarray) -> tuple[np.ndarray, list[list[float]]]:
    """Validated pose as an array and as nested lists (rotation exactly orthonormal).

    A fast scalar check; anything doubtful goes through ``check_transform`` (which
    raises the descriptive error) and a rotation off SO(3) by more than 1e-12 is
    replaced by the nearest rotation.
    """
    T = np.asarray(flange2base, dtype=float)
    if T.shape == (4, 4):
        L = T.tolist()
        (Xx, Yx, Zx, px), (Xy, Yy, Zy, py), (Xz, Yz, Zz, pz), last = L
        dev = max(
            abs(Xx * Xx + Xy * Xy + Xz * Xz - 1.0),
            abs(Yx * Yx + Yy * Yy + Yz * Yz - 1.0),
            abs(Zx * Zx + Zy * Zy + Zz * Zz - 1.0),
            abs(Xx * Yx + Xy * Yy + Xz * Yz),
            abs(Xx * Zx + Xy * Zy + Xz * Zz),
            abs(Yx * Zx + Yy * Zy + Yz * Zz),
            # X x Y = Z for a proper rotation
            abs(Xy * Yz - Xz * Yy - Zx),
            abs(Xz * Yx - Xx * Yz - Zy),
            abs(Xx * Yy - Xy * Yx - Zz),
        )
        if dev <= 1e-12 and last == [0.0, 0.0, 0.0, 1.0] and math.isfinite(px + py + pz):
            return T, L
    T = check_transform(T, name="flange2base")
    U, _, Vt = np.linalg.svd(T[:3, :3])
    T = T.copy()
    T[:3, :3] = U @ Vt
    T[3] = (0.0, 0.0, 0.0, 1.0)
    return T, T.tolist()


def _solve(L: list[list[float]], arm: ArmModel, q6_free: float) -> np.ndarray:
    p = _ur_params(arm)
    rows = _candidates(L, p, q6_free + p.offset[5])
    return np.array(rows) if rows else np.empty((0, 6))


def _fit_limits(Q: np.ndarray, q_ref: np.ndarray, limits: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per joint, the 2pi-equivalent inside the limits closest to ``q_ref`` (N, 6).

    Returns (shifted Q, mask of rows whose every joint fits the limits).
    """
    lo, hi = limits[:, 0], limits[:, 1]
    shifted = Q + _TWO_PI * np.round((q_ref - Q) / _TWO_PI)
    if ((shifted >= lo) & (shifted <= hi)).all():
        return shifted, np.ones(len(Q), dtype=bool)
    cand = shifted[None] + _TWO_PI * np.array([-1.0, 0.0, 1.0])[:, None, None]
    dist = np.where((cand >= lo) & (cand <= hi), np.abs(cand - q_ref), np.inf)
    best = np.argmin(dist, axis=0)[None]
    ok = np.isfinite(np.take_along_axis(dist, best, axis=0)[0]).all(axis=1)
    return np.take_along_axis(cand, best, axis=0)[0], ok


def inverse_all(
    flange2base: np.ndarray, arm: ArmModel = UR16E, *, q6_free: float = 0.0
) -> np.ndarray:
    """All closed-form joint solutions (n, 6), n <= 8, joints wrapped into (-pi, pi].

    Each row reproduces ``flange2base`` to :data:`POSE_TOL`. Rows for which some joint
    has no 2pi-equivalent inside the arm's joint limits are dropped. At a wrist
    singularity (q5 = 0 or pi) joint 6 is set to ``q6_free`` (or the nearest value that
    keeps the elbow in reach). Raises :class:`NoSolutionError` when the pose is out of
    reach.
    """
    T, L = _check_pose(flange2base)
    Q = _solve(L, arm, float(q6_free))
    if len(Q) and not arm.covers_circle:
        _, ok = _fit_limits(Q, Q, arm._limits)
        Q = Q[ok]
    if not len(Q):
        raise NoSolutionError(_unreachable_message(T, arm))
    return Q


def elbow_up(q: np.ndarray, arm: ArmModel = UR16E) -> bool:
    """True when the elbow is above the shoulder -> wrist line and the upper arm leans
    towards the wrist (the "front shoulder, elbow up" family the task keeps to)."""
    from lightgrasp.kinematics.arm import forward_all

    F = forward_all(np.asarray(q, dtype=float), arm)
    shoulder, elbow, wrist = F[1][:3, 3], F[2][:3, 3], F[3][:3, 3]
    sw = wrist - shoulder
    t = float(np.dot(elbow - shoulder, sw) / max(float(np.dot(sw, sw)), 1e-12))
    on_line = shoulder + t * sw
    up = elbow[2] > on_line[2]
    front = float(np.dot((elbow - shoulder)[:2], sw[:2])) >= 0.0
    return bool(up and front)


def inverse(
    flange2base: np.ndarray,
    q_near: np.ndarray,
    arm: ArmModel = UR16E,
    *,
    prefer_elbow_up: bool = False,
) -> np.ndarray:
    """The solution closest to ``q_near`` (6,), like the UR controller's q-near IK.

    Each joint of each closed-form solution is shifted by the multiple of 2pi that
    brings it closest to ``q_near`` while staying inside the joint limits; the solution
    with the smallest Euclidean joint distance wins. At a wrist singularity joint 6
    keeps ``q_near``'s value where the elbow allows it. ``prefer_elbow_up`` first keeps
    only the solutions of :func:`elbow_up` when there are any (a task-level choice of
    arm configuration; the UR controller itself has none). Raises
    :class:`NoSolutionError`.
    """
    q_ref = check_joints(q_near, name="q_near")
    T, L = _check_pose(flange2base)
    Q = _solve(L, arm, float(q_ref[5]))
    if len(Q):
        Q, ok = _fit_limits(Q, q_ref, arm._limits)
        Q = Q[ok]
    if not len(Q):
        raise NoSolutionError(_unreachable_message(T, arm))
    if prefer_elbow_up:
        keep = np.array([elbow_up(q, arm) for q in Q])
        if keep.any():
            Q = Q[keep]
    return Q[int(np.argmin(((Q - q_ref) ** 2).sum(axis=1)))]


def is_reachable(flange2base: np.ndarray, arm: ArmModel = UR16E) -> bool:
    """Whether :func:`inverse_all` finds at least one solution within the joint limits."""
    try:
        inverse_all(flange2base, arm)
    except NoSolutionError:
        return False
    return True


def _unreachable_message(T: np.ndarray, arm: ArmModel) -> str:
    x, y, z = T[:3, 3]
    return (
        f"no IK solution for {arm.name}: flange at ({x:.4f}, {y:.4f}, {z:.4f}) m "
        "(arm base frame) is out of reach or outside the joint limits"
    )
