"""The task's sensing steps as functions of explicit devices and configs: capture a frame
(left sensor, then the right one), detect an item and locate it in 3-D, plan and check
the grasp. The state machine (:mod:`lightgrasp.task.pick`) calls them."""

from __future__ import annotations

import time

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.task import TaskConfig
from lightgrasp.errors import DepthError, NoGraspError
from lightgrasp.geometry import invert, transform_points
from lightgrasp.hardware.protocols import Camera, CameraUnavailableError
from lightgrasp.perception import Grasp, estimate_pose, object_points
from lightgrasp.perception.far_crop import project_space
from lightgrasp.perception.grasp_options import GraspOptions, plan_grasp_options
from lightgrasp.perception.near_crop import project_box
from lightgrasp.task.attempt import Capture, Detection
from lightgrasp.task.events import EventLog
from lightgrasp.task.gate import GatedArm
from lightgrasp.task.outcomes import Outcome, TaskFault, ValueRangeError
from lightgrasp.task.perceivers import ItemNotFoundError, ItemObservation, Perceiver
from lightgrasp.task.targets import BoardRegion


def capture(camera: Camera, arm: GatedArm, primary: str, log: EventLog) -> Capture:
    """Fallback 1: the ``primary`` sensor first, then the other; neither -> camera_fault."""
    sides = [primary, "right" if primary == "left" else "left"]
    for side in sides:
        if not camera.available(side):  # type: ignore[arg-type]
            log.add("camera", side=side, available=False)
            continue
        try:
            frame = camera.capture(side)  # type: ignore[arg-type]
        except CameraUnavailableError as exc:
            log.add("camera", side=side, available=False, error=str(exc))
            continue
        if side != primary:
            log.add("fallback", what="camera", used=side)
        return Capture(frame, arm.flange_pose() @ frame.cam2flange, side)
    raise TaskFault(Outcome.CAMERA_FAULT, "no camera sensor available: maintenance required")


def detect(
    cap: Capture,
    item: str,
    *,
    perceiver: Perceiver,
    task_cfg: TaskConfig,
    robot_cfg: RobotConfig,
    arm2world: np.ndarray,
    log: EventLog,
    coarse: bool = False,
    prior: Detection | None = None,
    space: BoardRegion | None = None,
) -> Detection:
    """One detection on ``cap``; ``coarse`` (the far view) uses ``far_detector_confidence``.
    ``prior`` (the far detection, for the near view): the perceiver is told where its
    points now project (:func:`expected_box`). ``space`` (the far view: the grasp
    board's space, world frame): the perceiver is told where it projects
    (:func:`search_box`). :class:`ItemNotFoundError` below the threshold,
    :class:`DepthError` with too few valid depth pixels (``motion.min_depth_pixels``)."""
    frame = cap.frame
    t0 = time.perf_counter()
    p = task_cfg.perception
    threshold = p.far_detector_confidence if coarse else p.detector_confidence
    box = None if prior is None else expected_box(prior, cap, arm2world)
    search = None if space is None or box is not None else search_box(space, cap, arm2world)
    obs = perceiver.observe(
        frame,
        item,
        min_confidence=threshold if threshold != p.detector_confidence else None,
        expected_box=box,
        search_box=search,
    )
    if obs.confidence < threshold:
        raise ItemNotFoundError(
            f"{item} detected with confidence {obs.confidence:.2f} < {threshold:.2f}"
        )
    det = locate(cap, obs, item, robot_cfg=robot_cfg, task_cfg=task_cfg, arm2world=arm2world)
    det.time_s = dt = time.perf_counter() - t0
    log.add(
        "detection",
        item=item,
        side=frame.side,
        pixels=int(obs.mask.sum()),
        confidence=obs.confidence,
        box=obs.box_xyxy,
        P_base=det.P_base,
        P_world=det.P_world,
        time_s=dt,
        expected_box=box,
        search_box=search,
        detect_region=obs.detect_region,
        passes=list(obs.passes),
    )
    return det


def locate(
    cap: Capture,
    obs: ItemObservation,
    what: str,
    *,
    robot_cfg: RobotConfig,
    task_cfg: TaskConfig,
    arm2world: np.ndarray,
) -> Detection:
    """``obs`` in 3-D: its PCA pose, its points and centre (the median of its points,
    arm base and world frames); :class:`DepthError` naming ``what`` with fewer than
    ``motion.min_depth_pixels`` valid depth pixels in the mask. ``time_s`` is left 0."""
    frame, cam2base = cap.frame, cap.cam2base
    lo, hi = robot_cfg.camera.depth_range_m
    pose2d = estimate_pose(obs.mask)
    pts = object_points(pose2d, frame.depth, frame.intrinsics, cam2base, min_depth=lo, max_depth=hi)
    if len(pts) < task_cfg.motion.min_depth_pixels:
        raise DepthError(f"{what}: only {len(pts)} valid depth pixels in its mask")
    P_base = np.median(pts.P_base, axis=0)
    P_world = transform_points(arm2world, P_base)
    return Detection(frame, obs, cam2base, P_base, P_world, 0.0, pose2d, pts, arm2world)


def expected_box(
    prior: Detection, cap: Capture, arm2world: np.ndarray
) -> tuple[float, float, float, float] | None:
    """Where the ``prior`` detection's 3-D points (taken with the base elsewhere) fall in
    ``cap``'s image, the arm base now at ``arm2world``; None without its points or when
    they miss the image."""
    if prior.points is None or prior.arm2world is None or not len(prior.points):
        return None
    prior2now = invert(arm2world) @ prior.arm2world  # arm base then -> world -> now
    P_now = transform_points(prior2now, prior.points.P_base)
    return project_box(P_now, cap.cam2base, cap.frame.intrinsics)


def search_box(
    space: BoardRegion, cap: Capture, arm2world: np.ndarray
) -> tuple[float, float, float, float] | None:
    """Where the world box ``space`` (the grasp board's space) lies in ``cap``'s image,
    the arm base at ``arm2world``; None when it misses the image."""
    world2cam = invert(cap.cam2base) @ invert(arm2world)
    return project_space(space.lo, space.hi, world2cam, cap.frame.intrinsics)


def plan(
    near: Detection,
    *,
    robot_cfg: RobotConfig,
    task_cfg: TaskConfig,
    camera_box: tuple[np.ndarray, np.ndarray],
) -> GraspOptions:
    """The width-aware grasps on the near detection, in order of preference, each with
    its half-turn twin (:func:`plan_grasp_options`); no feasible grasp -> unreachable."""
    f, obs = near.frame, near.observation
    lo, hi = robot_cfg.camera.depth_range_m
    try:
        return plan_grasp_options(
            obs.mask,
            f.depth,
            f.intrinsics,
            near.cam2base,
            gripper=robot_cfg.gripper,
            obstacles=obs.obstacles,
            approach_upright=(1.0, 0.0, 0.0),
            pregrasp_distance=task_cfg.motion.pregrasp_distance_m,
            min_depth=lo,
            max_depth=hi,
            camera_box=camera_box,
            pose2d=near.pose2d,
            points=near.points,
            box_xyxy=obs.box_xyxy,
        )
    except NoGraspError as exc:
        raise TaskFault(Outcome.UNREACHABLE, f"no feasible grasp: {exc.reason}") from exc


def check_grasp_values(near: Detection, grasp: Grasp, robot_cfg: RobotConfig) -> None:
    """Fallback 4's range checks on the grasp point (camera frame and base frame)."""
    P = np.asarray(grasp.P_grasp_base, float)
    if not np.all(np.isfinite(P)) or not np.all(np.isfinite(grasp.tcp2base)):
        raise ValueRangeError("grasp point is not finite")
    P_cam = transform_points(invert(near.cam2base), P)
    lo, hi = robot_cfg.camera.depth_range_m
    if not lo <= P_cam[2] <= hi:
        raise ValueRangeError(
            f"grasp point {P_cam[2]:.3f} m from the camera, outside its range {lo}-{hi} m"
        )
