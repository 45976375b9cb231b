"""Several feasible grasps of one object, with the gripper's symmetric equivalents.

A parallel two-finger grasp is the same grasp after a half turn about the approach
axis (tool z): the fingers swap, the wrist (and the wrist camera) turn 180 degrees.
The arm may reach one of the two with a small joint move and the other only with a
180-degree turn of joint 6, so the task picks between them by the joint distance from
the current joints (q-near, see :mod:`lightgrasp.task.grasp_choice`). Each equivalent
is evaluated like any candidate (finger, body and wrist-camera clearance against the
object's and its neighbours' measured points) before it is offered.

:func:`plan_grasp_options` returns groups in the planner's order of preference: the
first feasible candidate with its half-turn twin, then the first feasible candidate of
each further grasp orientation (a lying item's grasp along its long axis, a rim), so a
grasp that cannot be reached is re-planned with the next one.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

import numpy as np

from lightgrasp.errors import NoGraspError
from lightgrasp.geometry import CameraIntrinsics
from lightgrasp.perception.grasp import Grasp, GraspProblem, build_grasp, prepare_grasp_problem
from lightgrasp.perception.grasp_search import Candidate, Evaluation

HALF_TURN = np.diag([-1.0, -1.0, 1.0])
"""A half turn about the tool z axis: ``R_twin = R @ HALF_TURN``."""
TWIN_NOTE = "symmetric equivalent: the grasp turned 180 deg about the approach"


def half_turn(c: Candidate) -> Candidate:
    """The same candidate turned 180 degrees about its approach axis.

    The frame's W and S axes change sign, so the slab centre, its offset and a rim
    segment's W range change sign too: the fingers close on the same points."""
    seg = None if c.segment is None else (-c.segment[1], -c.segment[0])
    return dataclasses.replace(c, R=c.R @ HALF_TURN, s=-c.s, offset=-c.offset, segment=seg)


def _orientation_key(R: np.ndarray) -> tuple[float, ...]:
    """The same for a frame and its half-turn twin: approach and closing axis up to sign."""
    x = R[:, 0]
    i = int(np.argmax(np.abs(x)))
    x = x if x[i] >= 0 else -x
    return tuple(np.round(np.concatenate([R[:, 2], x]), 3))


def _twin(problem: GraspProblem, ev: Evaluation) -> Grasp | None:
    """The half-turn equivalent of a feasible evaluation, when it is feasible too.

    Only for grasps from above: turned about a horizontal approach, the wrist camera
    would hang below the gripper, into the board the item stands on."""
    if ev.candidate.kind != "top":
        return None
    twin = problem.search.evaluate(half_turn(ev.candidate))
    return build_grasp(problem, twin, notes=(TWIN_NOTE,)) if twin.ok else None


class GraspOptions:
    """The groups of :func:`plan_grasp_options`: the first is planned at once, the
    others only when iterated past it (a reachable first grasp costs no extra search)."""

    def __init__(self, first: tuple[Grasp, ...], rest: Iterator[tuple[Grasp, ...]]) -> None:
        self.first = first
        self._rest = rest
        self._planned: list[tuple[Grasp, ...]] = [first]

    @property
    def planned(self) -> int:
        """How many groups have been planned so far (later ones are planned on demand)."""
        return len(self._planned)

    def __iter__(self) -> Iterator[tuple[Grasp, ...]]:
        i = 0
        while True:
            if i < len(self._planned):
                yield self._planned[i]
                i += 1
                continue
            nxt = next(self._rest, None)
            if nxt is None:
                return
            self._planned.append(nxt)


def plan_grasp_options(
    mask: np.ndarray,
    depth: np.ndarray,
    intrinsics: CameraIntrinsics,
    cam2base: np.ndarray,
    *,
    max_groups: int = 3,
    **kwargs: Any,
) -> GraspOptions:
    """Feasible grasps in groups of symmetric equivalents (see the module doc).

    ``kwargs`` are those of :func:`lightgrasp.perception.grasp.prepare_grasp_problem`.
    The first group's first grasp is :func:`plan_grasp`'s; later groups are searched
    lazily. Raises :class:`NoGraspError` when no candidate fits (as :func:`plan_grasp`)."""
    problem = prepare_grasp_problem(mask, depth, intrinsics, cam2base, **kwargs)
    groups = _groups(problem, max_groups)
    first = next(groups, None)
    if first is None:
        rejected = [ev.reason for ev in problem.search.evaluations if not ev.ok]
        raise NoGraspError(
            f"no feasible grasp for the {problem.posture} object: "
            + "; ".join(problem.search.summary(rejected))
        )
    return GraspOptions(first, groups)


def _groups(problem: GraspProblem, max_groups: int) -> Iterator[tuple[Grasp, ...]]:
    search = problem.search
    seen: set[tuple[float, ...]] = set()
    n = 0
    for cand in problem.candidates():
        key = _orientation_key(cand.R)
        if key in seen:
            continue  # this orientation has its grasp already: no need to score more
        ev = search.evaluate(cand)
        if not ev.ok:
            continue
        seen.add(key)
        twin = _twin(problem, ev)
        first = build_grasp(problem, ev)
        yield (first,) if twin is None else (first, twin)
        n += 1
        if n >= max_groups:
            return
