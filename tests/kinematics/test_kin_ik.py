"""Forward kinematics against ur_analytic_ik, closed-form IK round trips, singularities."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from lightgrasp.errors import InputError
from lightgrasp.kinematics import (
    POSE_TOL,
    UR16E,
    ArmModel,
    DHChain,
    NoSolutionError,
    forward,
    forward_batch,
    inverse,
    inverse_all,
    is_reachable,
    wrap_to_pi,
)
from lightgrasp.kinematics.ik import _ur_params, ur_forward_closed_form


@pytest.fixture(scope="module")
def ur16e() -> object:
    """The independent reference (PyPI ur-analytic-ik), a cross-check only."""
    return pytest.importorskip("ur_analytic_ik").ur16e


A2, A3, D4, D5 = -0.4784, -0.36, 0.17415, 0.11985


def _pose_error(q: np.ndarray, flange2base: np.ndarray) -> float:
    return float(np.abs(forward(q) - flange2base).max())


def _same_angles(a: np.ndarray, b: np.ndarray, tol: float = 1e-8) -> bool:
    return bool(np.abs(wrap_to_pi(a - b)).max() < tol)


def test_forward_equals_ur_analytic_ik(ur16e: Any) -> None:
    # ur_analytic_ik's forward_kinematics IS the standard-DH flange2base: the fixed
    # relation is the identity (unlike ur_kin.cpp's Rz(pi) * T * R_ee).
    rng = np.random.default_rng(1)
    Q = rng.uniform(-2 * np.pi, 2 * np.pi, (1000, 6))
    ours = forward_batch(Q)
    for q, T in zip(Q, ours, strict=True):
        np.testing.assert_allclose(T, ur16e.forward_kinematics(*q), atol=1e-12)
    np.testing.assert_allclose(ours[7], forward(Q[7]), atol=1e-15)


def test_closed_form_forward_equals_dh_product() -> None:
    p = _ur_params(UR16E)
    for q in np.random.default_rng(2).uniform(-np.pi, np.pi, (300, 6)):
        F = np.array(ur_forward_closed_form(q, p)).reshape(3, 4)
        np.testing.assert_allclose(F, forward(q)[:3], atol=1e-14)


def test_every_solution_reproduces_the_pose() -> None:
    rng = np.random.default_rng(3)
    for q in rng.uniform(-np.pi, np.pi, (600, 6)):
        T = forward(q)
        Q = inverse_all(T)
        assert 1 <= len(Q) <= 8
        assert np.all(Q > -np.pi) and np.all(Q <= np.pi)
        assert any(_same_angles(s, q) for s in Q), "the generating q must be among them"
        for s in Q:
            assert _pose_error(s, T) <= POSE_TOL


def test_solution_set_matches_ur_analytic_ik(ur16e: Any) -> None:
    rng = np.random.default_rng(4)
    for q in rng.uniform(-np.pi, np.pi, (200, 6)):
        T = forward(q)
        ours, ref = inverse_all(T), ur16e.inverse_kinematics(T)
        assert len(ours) == len(ref)
        for r in ref:
            assert any(_same_angles(s, r, 1e-7) for s in ours)


def test_inverse_returns_q_for_a_nearby_reference() -> None:
    rng = np.random.default_rng(5)
    for q in rng.uniform(-2 * np.pi, 2 * np.pi, (500, 6)):
        q_near = q + rng.normal(0.0, 1e-4, 6)
        sol = inverse(forward(q), q_near)
        assert _pose_error(sol, forward(q)) <= POSE_TOL
        # q itself (not just mod 2 pi: the 2 pi shift towards q_near is applied)
        if abs(math.sin(q[2])) > 1e-3 and abs(math.sin(q[4])) > 1e-3:
            np.testing.assert_allclose(sol, q, atol=1e-8)
        else:  # near elbow / wrist singularities another branch may be as close
            assert np.linalg.norm(sol - q_near) <= np.linalg.norm(q - q_near) + 1e-9


def test_inverse_picks_the_2pi_equivalent_nearest_the_reference() -> None:
    q = np.array([0.5, -1.0, 1.2, -0.7, 1.0, 3.0])
    q_near = q.copy()
    q_near[5] = 3.0 - 2 * np.pi + 0.01  # joint 6 one turn down
    sol = inverse(forward(q), q_near)
    assert sol[5] == pytest.approx(3.0 - 2 * np.pi, abs=1e-9)
    np.testing.assert_allclose(sol[:5], q[:5], atol=1e-9)


def test_inverse_respects_joint_limits() -> None:
    limits = ((-np.pi, np.pi), (-np.pi, 0.0), (0.0, np.pi), (-np.pi, np.pi),
              (0.0, np.pi), (-np.pi, np.pi))  # fmt: skip
    arm = ArmModel("UR16e-limited", UR16E.chain, limits, UR16E.link_masses)
    q = np.array([0.3, -1.2, 1.4, -0.5, 1.1, 0.7])
    T = forward(q)
    Q = inverse_all(T, arm)
    assert len(Q) < len(inverse_all(T))
    lo, hi = np.array(limits).T
    assert np.all((Q >= lo) & (Q <= hi))
    np.testing.assert_allclose(inverse(T, -q, arm), q, atol=1e-9)
    narrow = ((0.0, 0.1),) + limits[1:]
    with pytest.raises(NoSolutionError, match="joint limits"):
        inverse(T, q, ArmModel("narrow", UR16E.chain, narrow, UR16E.link_masses))


def _shoulder_singular_q(q2: float, q3: float, q1: float, q5: float, q6: float) -> np.ndarray:
    # wrist point at distance d4 from the base axis: a2 c2 + a3 c23 + d5 s234 = 0
    s234 = -(A2 * math.cos(q2) + A3 * math.cos(q2 + q3)) / D5
    q4 = math.asin(s234) - q2 - q3
    return np.array([q1, q2, q3, q4, q5, q6])


SINGULAR = {
    "wrist q5=0": np.array([0.4, -1.1, 1.3, -0.4, 0.0, 0.9]),
    "wrist q5=pi": np.array([-0.4, -2.1, -1.3, 0.4, np.pi, -0.9]),
    "wrist q5=1e-13": np.array([0.4, -1.1, 1.3, -0.4, 1e-13, 0.9]),
    "wrist q5=1e-8": np.array([0.4, -1.1, 1.3, -0.4, 1e-8, 0.9]),
    "elbow q3=0": np.array([1.0, -0.7, 0.0, 0.5, 1.2, -0.3]),
    "elbow q3=1e-10": np.array([1.0, -0.7, 1e-10, 0.5, 1.2, -0.3]),
    "shoulder": _shoulder_singular_q(-math.pi / 2, 0.3, 0.2, 0.9, 0.1),
    "shoulder+elbow+wrist": np.array([0.2, -math.pi / 2, 0.0, math.pi / 2, 0.0, 0.5]),
}


@pytest.mark.parametrize("name", list(SINGULAR))
def test_singular_poses_give_valid_solutions(name: str) -> None:
    q = SINGULAR[name]
    T = forward(q)
    if name.startswith("shoulder"):
        p05 = T[:3, 3] - 0.11655 * T[:3, 2]
        assert math.hypot(p05[0], p05[1]) == pytest.approx(D4, abs=1e-12)
    Q = inverse_all(T)
    assert np.all(np.isfinite(Q))
    for s in Q:
        assert _pose_error(s, T) <= POSE_TOL
    sol = inverse(T, q)
    assert np.all(np.isfinite(sol))
    assert _pose_error(sol, T) <= POSE_TOL
    np.testing.assert_allclose(sol, q, atol=1e-6)  # q_near = q keeps the free joint


@pytest.mark.parametrize("scale", [0.0, 1e-13, 1e-9, 1e-6])
def test_near_singular_sweep_never_fails(scale: float) -> None:
    # wrist (q5 ~ 0 or pi), elbow (q3 ~ 0) and both at once, exactly and nearly
    rng = np.random.default_rng(8)
    for i in range(300):
        q = rng.uniform(-np.pi, np.pi, 6)
        if i % 3 != 1:
            q[4] = rng.choice([0.0, np.pi]) + scale * rng.normal()
        if i % 3 != 0:
            q[2] = scale * rng.normal()
        T = forward(q)
        Q = inverse_all(T)
        assert np.all(np.isfinite(Q))
        assert max(_pose_error(s, T) for s in Q) <= POSE_TOL
        for q_near in (q, np.zeros(6)):
            assert _pose_error(inverse(T, q_near), T) <= POSE_TOL


def test_wrist_singular_and_stretched_moves_q6_into_reach() -> None:
    # q5 = 0 and q3 = 0: only one q4 + q6 split keeps the elbow target in reach, so the
    # free joint cannot stay at 0 (or at q_near's value)
    q = np.array([0.3, -0.9, 0.0, 0.4, 0.0, 1.0])
    T = forward(q)
    for q6_free in (0.0, 2.0):
        Q = inverse_all(T, q6_free=q6_free)
        assert max(_pose_error(s, T) for s in Q) <= POSE_TOL
    np.testing.assert_allclose(inverse(T, q), q, atol=1e-6)


def test_wrist_singularity_keeps_q6_of_the_reference() -> None:
    q = np.array([0.4, -1.1, 1.3, -0.4, 0.0, 0.9])
    q_near = q + np.array([0.0, 0.0, 0.0, 0.3, 0.0, -0.2])
    sol = inverse(forward(q), q_near)
    assert sol[5] == pytest.approx(q_near[5])
    assert _pose_error(sol, forward(q)) <= POSE_TOL
    Q = inverse_all(forward(q), q6_free=0.25)
    wrist_singular = np.abs(np.sin(Q[:, 4])) < 1e-9  # only on q's shoulder branch
    assert wrist_singular.any()
    assert Q[wrist_singular, 5] == pytest.approx(0.25)


@pytest.mark.parametrize(
    "xyz",
    [(2.0, 0.0, 0.0), (0.0, 0.0, 1.2), (0.0, 0.0, 0.5), (0.05, 0.05, 0.3)],
    ids=["far", "above reach", "wrist on the base axis", "inside the shoulder"],
)
def test_unreachable_raises(xyz: tuple[float, float, float]) -> None:
    T = np.eye(4)
    T[:3, 3] = xyz
    with pytest.raises(NoSolutionError, match="no IK solution"):
        inverse_all(T)
    with pytest.raises(NoSolutionError):
        inverse(T, np.zeros(6))
    assert not is_reachable(T)


def test_slightly_non_orthonormal_rotation_is_projected() -> None:
    q = np.array([0.3, -1.2, 1.4, -0.5, 1.1, 0.7])
    T = forward(q)
    T[:3, :3] *= 1.0 + 1e-7
    Q = inverse_all(T)
    assert any(_same_angles(s, q, 1e-6) for s in Q)


@pytest.mark.parametrize(
    ("pose", "match"),
    [
        (np.eye(3), r"shape \(4, 4\)"),
        (np.full((4, 4), np.nan), "NaN"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "not a rotation"),
        (np.diag([2.0, 1.0, 1.0, 1.0]), "not a rotation"),
    ],
)
def test_inverse_rejects_bad_poses(pose: np.ndarray, match: str) -> None:
    with pytest.raises(InputError, match=match):
        inverse_all(pose)


def test_inverse_rejects_bad_reference() -> None:
    with pytest.raises(InputError, match="q_near"):
        inverse(forward(np.zeros(6)), np.zeros(5))


def test_non_ur_structure_is_refused() -> None:
    c = UR16E.chain
    chain = DHChain(c.a, (0.0,) * 6, c.d, c.theta_offset)
    arm = ArmModel("planar", chain, UR16E.joint_limits, UR16E.link_masses)
    with pytest.raises(InputError, match="UR DH structure"):
        inverse_all(forward(np.zeros(6)), arm)


def test_theta_offsets_are_handled() -> None:
    c = UR16E.chain
    off = (0.0, -math.pi / 2, 0.0, -math.pi / 2, 0.0, 0.0)  # the ROS URDF zero pose
    arm = ArmModel("UR16e-offset", DHChain(c.a, c.alpha, c.d, off), UR16E.joint_limits,
                   UR16E.link_masses)  # fmt: skip
    rng = np.random.default_rng(6)
    for q in rng.uniform(-np.pi, np.pi, (100, 6)):
        T = forward(q, arm)
        assert any(_same_angles(s, q) for s in inverse_all(T, arm))
        np.testing.assert_allclose(inverse(T, q + 1e-5, arm), q, atol=1e-6)


# The < 100 us target of inverse_all is measured by benchmarks/bench_ik.py (a printed
# figure), not asserted in a timed test.
