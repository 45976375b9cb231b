"""Which of the planner's grasps the arm is sent to: q-near over symmetric equivalents.

:func:`choose_grasp` takes the groups of :func:`lightgrasp.perception.grasp_options.
plan_grasp_options` (each group one grasp and its half-turn twin, in order of
preference) and the current joints. In each group it solves the pre-grasp and grasp
poses near the current joints (the UR controller's q-near rule) and keeps the variant
with the smallest joint distance; a group whose best variant is outside the envelope,
has no IK solution or needs a joint jump beyond ``max_joint_jump`` is re-planned with
the next group. When none is left the attempt is ``unreachable``: a planning limit is
not a sensor fault and must not halt the robot.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from lightgrasp.config.robot import EnvelopeConfig
from lightgrasp.geometry import invert
from lightgrasp.kinematics import ArmModel, NoSolutionError, check_envelope, inverse
from lightgrasp.perception import Grasp
from lightgrasp.task.outcomes import Outcome, TaskFault


@dataclass(frozen=True, eq=False)
class GraspChoice:
    """The grasp to send, its joint solutions and what was tried before it."""

    grasp: Grasp
    q_pre: np.ndarray  # (6,) pre-grasp joints, solved near the current joints
    q_grasp: np.ndarray  # (6,) grasp joints, solved near q_pre
    jump_rad: float  # largest single-joint change over the two moves
    group: int  # index of the chosen group (0: the planner's first choice)
    twin: bool  # the half-turn equivalent of the group's first grasp
    tried: tuple[str, ...]  # why earlier variants were not used


def _solve(
    grasp: Grasp, q_now: np.ndarray, flange2tcp: np.ndarray, model: ArmModel, env: EnvelopeConfig
) -> tuple[np.ndarray, np.ndarray, float]:
    """(q_pre, q_grasp, largest joint jump); raises NoSolutionError (envelope, IK)."""
    for pose in (grasp.pregrasp_tcp2base, grasp.tcp2base):
        check_envelope(pose[:3, 3], env)
    to_flange = invert(flange2tcp)  # tcp2base @ to_flange = flange2base, as PickAndPlace._ik
    q_pre = inverse(grasp.pregrasp_tcp2base @ to_flange, q_now, model)
    q_grasp = inverse(grasp.tcp2base @ to_flange, q_pre, model)
    jump = max(float(np.max(np.abs(q_pre - q_now))), float(np.max(np.abs(q_grasp - q_pre))))
    return q_pre, q_grasp, jump


def choose_grasp(
    groups: Iterable[Sequence[Grasp]],
    q_now: np.ndarray,
    *,
    model: ArmModel,
    flange2tcp: np.ndarray,
    envelope: EnvelopeConfig,
    max_joint_jump: float,
) -> GraspChoice:
    """The first group's variant nearest ``q_now`` that is reachable within
    ``max_joint_jump`` (see the module doc); else :class:`TaskFault` ``unreachable``.

    ``q_now`` must already be checked (finite, six joints): bad joint readings are a
    sensor fault the caller reports as such."""
    q_now = np.asarray(q_now, dtype=float)
    tried: list[str] = []
    for gi, group in enumerate(groups):
        best: tuple[float, int, np.ndarray, np.ndarray, float] | None = None
        for vi, grasp in enumerate(group):
            name = f"{grasp.strategy}{' (half turn)' if vi else ''}"
            try:
                q_pre, q_grasp, jump = _solve(grasp, q_now, flange2tcp, model, envelope)
            except NoSolutionError as exc:
                tried.append(f"{name}: {exc}")
                continue
            dist = float(np.linalg.norm(q_pre - q_now))
            if best is None or dist < best[0]:
                best = (dist, vi, q_pre, q_grasp, jump)
        if best is None:
            continue
        _dist, vi, q_pre, q_grasp, jump = best
        if jump > max_joint_jump:
            tried.append(
                f"{group[vi].strategy}: nearest solution needs a {np.degrees(jump):.0f} deg "
                f"joint move (limit {np.degrees(max_joint_jump):.0f} deg)"
            )
            continue
        return GraspChoice(group[vi], q_pre, q_grasp, jump, gi, vi > 0, tuple(tried))
    raise TaskFault(
        Outcome.UNREACHABLE, "no possible solutions for any planned grasp: " + "; ".join(tried)
    )
