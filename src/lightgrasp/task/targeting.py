"""The detection step of a positional target (``leftmost``, ``rightmost``, ``nearest``).

Far view: every object the perceiver sees (``observe_all``), located in 3-D; those whose
centre lies outside the grasp board's region are ignored; the rule
(:func:`~lightgrasp.task.targets.choose_target`) picks one. Near view: the object whose
centre is nearest to the far estimate, within ``alignment.max_alignment_error_m``
(:func:`~lightgrasp.task.targets.reidentify`). Either way the result is an ordinary
:class:`~lightgrasp.task.attempt.Detection`: everything after the mask (pose, grasp,
IK, pick, place) is the named item's pipeline. No object -> :class:`ItemNotFoundError`
(the task's detection fallback: re-position, retry, then ``item_absent``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.task import TaskConfig
from lightgrasp.errors import DepthError, InputError
from lightgrasp.task.attempt import Capture, Detection
from lightgrasp.task.events import EventLog
from lightgrasp.task.perceivers import ItemNotFoundError, Perceiver, can_observe_all
from lightgrasp.task.sensing import locate
from lightgrasp.task.targets import BoardRegion, choose_target, reidentify


@dataclass(frozen=True)
class TargetContext:
    """What a positional detection needs besides the frame: the rule, the board, the
    heading that faces the shelf and, in the near view, the far estimate (world)."""

    rule: str
    board: BoardRegion
    shelf_yaw: float
    estimate_world: np.ndarray | None = None  # None: the far view (choose)
    skip_world: tuple[np.ndarray, ...] = ()  # far view: pass over objects near these


def detect_target(
    cap: Capture,
    ctx: TargetContext,
    *,
    perceiver: Perceiver,
    task_cfg: TaskConfig,
    robot_cfg: RobotConfig,
    arm2world: np.ndarray,
    log: EventLog,
) -> Detection:
    """The target's detection on ``cap`` (see the module docstring)."""
    if not can_observe_all(perceiver):
        raise InputError(
            f"perception {getattr(perceiver, 'name', perceiver)!r} cannot see objects by "
            f"position (no observe_all): target {ctx.rule!r} needs the oracle or a model"
        )
    t0 = time.perf_counter()
    far = ctx.estimate_world is None
    found = _located(cap, far, perceiver=perceiver, task_cfg=task_cfg, robot_cfg=robot_cfg,
                     arm2world=arm2world, log=log)  # fmt: skip
    P = np.array([d.P_world for d in found]).reshape(-1, 3)
    if far:
        on_board = _candidates(P, ctx, task_cfg.alignment.max_alignment_error_m)
        if len(on_board) == 0:
            raise ItemNotFoundError(
                f"no object on the grasp board ({len(found)} located, none on the board"
                + (f" but the {len(ctx.skip_world)} passed over)" if ctx.skip_world else ")")
            )
        k = int(on_board[choose_target(P[on_board], ctx.rule, shelf_yaw=ctx.shelf_yaw,
                                       robot_xy=arm2world[:2, 3].tolist())])  # fmt: skip
    else:
        k = _reidentified(P, ctx, task_cfg)
    det = found[k]
    det.time_s = time.perf_counter() - t0
    log.add(
        "objects",
        rule=ctx.rule,
        view="far" if far else "near",
        P_world=P,
        chosen=k,
        estimate=None if far else ctx.estimate_world,
    )
    log.add(
        "detection",
        item=ctx.rule,
        side=cap.frame.side,
        pixels=int(det.observation.mask.sum()),
        confidence=det.observation.confidence,
        P_base=det.P_base,
        P_world=det.P_world,
        time_s=det.time_s,
    )
    return det


def _candidates(P: np.ndarray, ctx: TargetContext, tol: float) -> np.ndarray:
    """Indices of the centres on the board and not within ``tol`` of a skipped one."""
    if len(P) == 0:
        return np.zeros(0, int)
    ok = ctx.board.contains(P)
    for S in ctx.skip_world:
        ok &= np.linalg.norm(P - np.asarray(S, float), axis=1) > tol
    return np.flatnonzero(ok)


def _reidentified(P: np.ndarray, ctx: TargetContext, task_cfg: TaskConfig) -> int:
    tol = task_cfg.alignment.max_alignment_error_m
    est = np.asarray(ctx.estimate_world, float)
    k = reidentify(est, P, tolerance_m=tol)
    if k is None:
        nearest = float(np.min(np.linalg.norm(P - est, axis=1))) if len(P) else float("inf")
        raise ItemNotFoundError(
            f"the {ctx.rule} object is not within {tol:.3f} m of its far estimate "
            f"({len(P)} objects located, nearest {nearest:.3f} m away)"
        )
    return k


def _located(
    cap: Capture,
    far: bool,
    *,
    perceiver: Perceiver,
    task_cfg: TaskConfig,
    robot_cfg: RobotConfig,
    arm2world: np.ndarray,
    log: EventLog,
) -> list[Detection]:
    """Every object above the view's threshold that has enough valid depth, in 3-D.
    Objects without enough depth are skipped (logged); when every object seen lacks
    depth, :class:`DepthError` (a sensor value fault)."""
    p = task_cfg.perception
    threshold = p.far_detector_confidence if far else p.detector_confidence
    observations = perceiver.observe_all(  # type: ignore[attr-defined]
        cap.frame, min_confidence=threshold if threshold != p.detector_confidence else None,
        far=far,
    )  # fmt: skip
    seen = [o for o in observations if o.confidence >= threshold]
    found, no_depth = [], []
    for i, obs in enumerate(seen):
        try:
            found.append(locate(cap, obs, f"object {i}", robot_cfg=robot_cfg,
                                task_cfg=task_cfg, arm2world=arm2world))  # fmt: skip
        except DepthError as exc:
            no_depth.append(str(exc))
    if no_depth:
        log.add("objects_without_depth", count=len(no_depth), reasons=no_depth)
    if seen and not found:
        raise DepthError(f"none of the {len(seen)} objects seen has valid depth")
    if not seen:
        raise ItemNotFoundError(f"no object seen above confidence {threshold:.2f}")
    return found
