"""Width-aware grasp planning from a mask, planar depth and the camera pose.

Candidates, in order of preference (the first feasible one wins):

- upright: a front grasp (horizontal approach ``approach_upright``) at the centroid
  (``"centroid"``), then shifted along the vertical primary axis, nearest first
  (``"shifted_along_axis"``: a neck or body below a wide head); then from above, closing
  across the narrow horizontal dimension (``"rotated_90"``: a 100 x 58 mm box), shifted
  along the other horizontal axis or on a rim segment (``"top"``: a pouch's top seam,
  the rim of a roll of tape). Top grasps need the top face in view.
- lying: from above closing across the narrow horizontal axis at the centroid
  (``"centroid"``), shifted along the long axis (``"shifted_along_axis"``), closing
  along the long axis (``"rotated_90"``), rim segments (``"top"``).

Widths come from the mask's 3-D points in a slab of finger width around the grasp line;
a width fits when ``width <= stroke_max - 2 * clearance``. Each fitting candidate's
finger clearance boxes (the paper's enhanced bounding box, plus the pre-grasp path) are
checked against the ``obstacles`` mask: in 3-D where it has depth, in the image where it
has none. No feasible candidate -> :class:`~lightgrasp.errors.NoGraspError` with the
reasons. The TCP is the centre between the pads, the fingertips half a pad length ahead
of it (the one pad model of ``grasp_geometry``, used by every check).
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from lightgrasp.config.robot import GripperConfig
from lightgrasp.errors import NoGraspError
from lightgrasp.geometry import (
    CameraIntrinsics,
    make_transform,
    matrix_to_pose,
)
from lightgrasp.perception import grasp_geometry as gg
from lightgrasp.perception import grasp_inputs as gi
from lightgrasp.perception.grasp_search import Candidate, Evaluation, GraspSearch, Setup
from lightgrasp.perception.points import (
    ObjectPoints,
)
from lightgrasp.perception.pose2d import ObjectPose2D, estimate_pose
from lightgrasp.perception.posture import (
    PostureResult,
    horizontal_axes,
)


@dataclass(frozen=True, eq=False)
class Grasp:
    """A planned grasp in the arm base frame (metres, unit vectors, degrees for rolls)."""

    tcp2base: np.ndarray  # (4, 4) TCP (centre between the pads) pose at the grasp
    pregrasp_tcp2base: np.ndarray  # (4, 4) backed off along the approach
    command: np.ndarray  # (6,) UR pose [x, y, z, rx, ry, rz] of tcp2base
    pregrasp_command: np.ndarray  # (6,)
    opening_width_m: float  # open to this before the approach (width + 2 clearance, capped)
    object_width_m: float  # measured across the fingers
    approach: np.ndarray  # (3,) direction the TCP moves to reach the object (tool z)
    closing: np.ndarray  # (3,) direction the fingers close along (tool x)
    posture: str  # "upright" | "lying"
    strategy: str  # "centroid" | "shifted_along_axis" | "rotated_90" | "top"
    grasp_pixel: tuple[float, float]  # image point of P_grasp_base
    P_grasp_base: np.ndarray  # (3,) visible surface point at the grasp (front or top)
    roll_2d_deg: float  # the paper's roll from the 2-D PCA angle
    roll_3d_deg: float | None  # the same from the 3-D points (None: axis undetermined)
    roll_deg: float  # the roll used
    roll_source: str  # "3d" | "2d" | "prior"
    pose2d: ObjectPose2D
    posture_result: PostureResult | None  # None when the posture was given
    finger_boxes_base: np.ndarray  # (2, 8, 3) corners of the fingers' clearance boxes
    finger_boxes_px: np.ndarray | None  # (2, 8, 2) projected, None if behind the camera
    rejected: tuple[str, ...] = ()  # candidates tried before this one, with reasons
    notes: tuple[str, ...] = ()

    @property
    def from_above(self) -> bool:
        """True for a top grasp: the approach points down (more than 60 deg below level)."""
        return bool(self.approach[2] < -0.5)


def _rolls(
    pose2d: ObjectPose2D,
    posture: str,
    P: np.ndarray,
    approach: np.ndarray,
    cam2base: np.ndarray,
    major: np.ndarray,
    elong: float,
) -> tuple[float, float | None, float, str, np.ndarray, float]:
    """(roll_2d, roll_3d, roll used, source, long horizontal axis, its elongation)."""
    r2 = gg.roll_2d_deg(pose2d, posture)
    l1, l2 = pose2d.eigenvalues
    ok_2d = l1 >= gg.MIN_RATIO_2D * max(l2, 1e-12)
    if posture == "upright":
        if elong < gg.MIN_RATIO_2D:  # roundish footprint: axes across / along the view
            major = gg.long_axis_from_2d(0.0, cam2base)
        r3 = gg.upright_roll_3d(P, approach)
        if r3 is not None:
            return r2, r3, r3, "3d", major, elong
        return r2, None, (r2 if ok_2d else 0.0), ("2d" if ok_2d else "prior"), major, elong
    if elong >= gg.MIN_ELONGATION_3D:
        r3 = gg.roll_of_long_axis(major, cam2base)
        return r2, r3, r3, "3d", major, elong
    if ok_2d:
        return r2, None, r2, "2d", gg.long_axis_from_2d(pose2d.angle_deg, cam2base), elong
    return r2, None, 0.0, "prior", gg.long_axis_from_2d(0.0, cam2base), elong


def _flipped(R: np.ndarray) -> np.ndarray:
    """The same grasp turned 180 degrees about the approach (the wrist camera on the
    other side); identical for the fingers, different for the camera's clearance."""
    return R @ np.diag([-1.0, -1.0, 1.0])


def _both_sides(
    make: Callable[[np.ndarray], Iterable[Candidate]], R: np.ndarray, flip: bool
) -> Iterator[Candidate]:
    """Candidates of ``R`` interleaved with those of its flipped twin (when ``flip``)."""
    if not flip:
        yield from make(R)
        return
    for pair in itertools.zip_longest(make(R), make(_flipped(R))):
        yield from (c for c in pair if c is not None)


def _candidates(
    search: GraspSearch,
    posture: str,
    approach: np.ndarray,
    roll: float,
    long_axis: np.ndarray,
) -> Iterator[Candidate]:
    """The candidates in order of preference (see the module doc), generated lazily.

    Top grasps are tried with the wrist camera on either side when a camera box is
    checked (one side may be free of neighbours)."""
    across = gg.cross(gg.UP, long_axis)
    flip = search.setup.cam_box is not None
    if posture == "upright":
        yield from search.along_axis(
            gg.front_frame(approach, roll), "front", "centroid", "shifted_along_axis"
        )
        if search.setup.top_visible:
            R = gg.top_frame(search.narrow_horizontal(long_axis, across))
            yield from _both_sides(
                lambda F: search.along_axis(F, "top", "rotated_90", "top"), R, flip
            )
            yield from _both_sides(lambda F: search.rims(F, "top"), R, flip)
    else:
        R = gg.top_frame(across)
        yield from _both_sides(
            lambda F: search.along_axis(F, "top", "centroid", "shifted_along_axis"), R, flip
        )
        R90 = gg.top_frame(long_axis)
        yield from _both_sides(
            lambda F: search.along_axis(F, "top", "rotated_90", "rotated_90", shifts=False),
            R90,
            flip,
        )
        yield from _both_sides(lambda F: search.rims(F, "top"), R, flip)
        yield from _both_sides(lambda F: search.rims(F, "top"), R90, flip)


@dataclass(frozen=True, eq=False)
class GraspProblem:
    """One object's grasp search, ready to run: :func:`prepare_grasp_problem` builds it,
    :func:`plan_grasp` takes its first feasible candidate and
    :func:`lightgrasp.perception.grasp_options.plan_grasp_options` several."""

    search: GraspSearch
    posture: str
    approach: np.ndarray
    roll: float
    long_axis: np.ndarray
    roll_2d: float
    roll_3d: float | None
    roll_source: str
    pose2d: ObjectPose2D
    posture_result: PostureResult | None
    notes: tuple[str, ...]
    intrinsics: CameraIntrinsics
    cam2base: np.ndarray
    pregrasp_distance: float

    def candidates(self) -> Iterator[Candidate]:
        return _candidates(self.search, self.posture, self.approach, self.roll, self.long_axis)


def plan_grasp(
    mask: np.ndarray,
    depth: np.ndarray,
    intrinsics: CameraIntrinsics,
    cam2base: np.ndarray,
    **kwargs: Any,
) -> Grasp:
    """Plan a grasp of the masked object (see the module doc for the strategy).

    Keyword arguments: those of :func:`prepare_grasp_problem`. Raises
    :class:`InputError` on bad inputs, :class:`DepthError` when the object has too little
    valid depth and :class:`NoGraspError` when no candidate fits.
    """
    problem = prepare_grasp_problem(mask, depth, intrinsics, cam2base, **kwargs)
    search = problem.search
    rejected: list[str] = []
    for cand in problem.candidates():
        ev = search.evaluate(cand)
        if ev.ok:
            return build_grasp(problem, ev)
        rejected.append(ev.reason)
    raise NoGraspError(
        f"no feasible grasp for the {problem.posture} object: "
        + "; ".join(search.summary(rejected))
    )


def prepare_grasp_problem(
    mask: np.ndarray,
    depth: np.ndarray,
    intrinsics: CameraIntrinsics,
    cam2base: np.ndarray,
    *,
    gripper: GripperConfig,
    obstacles: np.ndarray | None = None,
    posture: str | None = None,
    approach_upright: Sequence[float] = (1.0, 0.0, 0.0),
    pregrasp_distance: float = 0.10,
    min_depth: float = 0.1,
    max_depth: float = 20.0,
    pose2d: ObjectPose2D | None = None,
    posture_method: str = "depth",
    enhanced_distance_px: float = 20.0,
    search_step: float = 0.005,
    max_points: int = 2000,
    camera_box: tuple[np.ndarray, np.ndarray] | None = None,
    points: ObjectPoints | None = None,
    box_xyxy: Sequence[float] | None = None,
) -> GraspProblem:
    """The grasp search for the masked object (see the module doc for the strategy).

    ``obstacles``: bool / int mask of the other objects (same H x W). ``posture``: None
    classifies with ``posture_method``. ``points``: the object's points when the caller
    already has them, from :func:`object_points` with this ``pose2d`` (required then),
    depth, camera, depth range and ``max_points``; else they are computed here.
    ``box_xyxy``: the object's detection box (pixels): a front grasp opens to cover its
    width at the object's depth as well as the mask's, where the neighbours allow (a
    segmenter that misses part of the object must not put the fingers on its edges).
    """
    approach = gi.check_search_args(
        posture, approach_upright, pregrasp_distance, search_step, min_depth, max_depth,
        points is not None and pose2d is None,
    )  # fmt: skip
    if pose2d is None:
        pose2d = estimate_pose(mask, enhanced_distance_px=enhanced_distance_px)
    rng = (min_depth, max_depth)
    d, c2b, pts = gi.object_inputs(pose2d, depth, intrinsics, cam2base, points, max_points, rng)
    notes = list(pose2d.notes)
    posture_res: PostureResult | None = None
    major, _minor, elong = horizontal_axes(pts.P_base)
    if posture is None:
        posture_res = gi.classify(mask, d, intrinsics, c2b, pts, pose2d, major, posture_method, rng)
        posture = posture_res.posture
    P_c = gi.centre_point(d, pose2d, intrinsics, c2b, pts, rng, notes)
    rolls = _rolls(pose2d, posture, pts.P_base, approach, c2b, major, elong)
    ob_pts, ob_px = gi.obstacle_data(obstacles, d, intrinsics, c2b, min_depth, max_depth)
    setup = Setup.build(
        pts, P_c, gripper, ob_pts, ob_px, intrinsics, c2b, pregrasp_distance, search_step
    )
    setup = _with_boxes(setup, camera_box, box_xyxy, P_c)
    return _problem(
        GraspSearch(setup), posture, approach, rolls, pose2d, posture_res, notes,
        intrinsics, c2b, pregrasp_distance,
    )  # fmt: skip


def _with_boxes(
    setup: Setup,
    camera_box: tuple[np.ndarray, np.ndarray] | None,
    box_xyxy: Sequence[float] | None,
    P_c: np.ndarray,
) -> Setup:
    """``setup`` with the wrist camera's box and the detection box's width, when given."""
    if camera_box is not None:
        setup = dataclasses.replace(setup, cam_box=gg.check_box(camera_box, "camera_box"))
    if box_xyxy is not None:
        box_w = gi.box_width_at(box_xyxy, P_c, setup.base2cam, setup.intrinsics)
        setup = dataclasses.replace(setup, box_width=box_w)
    return setup


_Rolls = tuple[float, float | None, float, str, np.ndarray, float]


def _problem(
    search: GraspSearch,
    posture: str,
    approach: np.ndarray,
    rolls: _Rolls,
    pose2d: ObjectPose2D,
    posture_res: PostureResult | None,
    notes: list[str],
    intrinsics: CameraIntrinsics,
    cam2base: np.ndarray,
    pregrasp_distance: float,
) -> GraspProblem:
    """The :class:`GraspProblem` of a prepared search, with ``rolls`` from :func:`_rolls`."""
    r2, r3, roll, source, long_axis, _ = rolls
    return GraspProblem(
        search=search,
        posture=posture,
        approach=approach,
        roll=roll,
        long_axis=long_axis,
        roll_2d=r2,
        roll_3d=r3,
        roll_source=source,
        pose2d=pose2d,
        posture_result=posture_res,
        notes=tuple(notes),
        intrinsics=intrinsics,
        cam2base=cam2base,
        pregrasp_distance=pregrasp_distance,
    )


def build_grasp(problem: GraspProblem, chosen: Evaluation, *, notes: Sequence[str] = ()) -> Grasp:
    """The :class:`Grasp` of a feasible evaluation of ``problem``'s search."""
    search, setup = problem.search, problem.search.setup
    c2b, intrinsics, pose2d = problem.cam2base, problem.intrinsics, problem.pose2d
    pregrasp_distance = problem.pregrasp_distance
    rejected = [ev.reason for ev in search.evaluations if not ev.ok]
    R = chosen.candidate.R
    roll_src = problem.roll_source
    if chosen.candidate.kind == "top":
        roll_used = gg.roll_of_long_axis(R[:, 1], c2b)
    else:
        roll_used = problem.roll
    tcp2base = make_transform(t=chosen.tcp)
    tcp2base[:3, :3] = R  # a grasp frame, orthonormal by construction
    command = matrix_to_pose(tcp2base)  # checks it once
    pre = tcp2base.copy()
    pre[:3, 3] -= pregrasp_distance * R[:, 2]
    pads = gg.finger_boxes(  # the clearance boxes at the grasp, without the approach path
        chosen.opening,
        chosen.width,
        finger_width=setup.fw,
        finger_thickness=setup.ft,
        finger_depth=setup.fd,
        clearance=setup.clearance,
    )
    boxes = np.stack([gg.box_corners(lo, hi) @ R.T + chosen.tcp for lo, hi in pads])
    boxes_px = gg.project_boxes(boxes, intrinsics, setup.base2cam)
    uv = gg.project_boxes(np.tile(chosen.surface, (1, 8, 1)), intrinsics, setup.base2cam)
    grasp_px = (float(uv[0, 0, 0]), float(uv[0, 0, 1])) if uv is not None else pose2d.centroid
    return Grasp(
        tcp2base=tcp2base,
        pregrasp_tcp2base=pre,
        command=command,
        pregrasp_command=np.concatenate([pre[:3, 3], command[3:]]),  # the same rotation
        opening_width_m=chosen.opening,
        object_width_m=chosen.width,
        approach=R[:, 2].copy(),
        closing=R[:, 0].copy(),
        posture=problem.posture,
        strategy=chosen.candidate.strategy,
        grasp_pixel=grasp_px,
        P_grasp_base=chosen.surface,
        roll_2d_deg=problem.roll_2d,
        roll_3d_deg=problem.roll_3d,
        roll_deg=float(roll_used),
        roll_source=roll_src,
        pose2d=pose2d,
        posture_result=problem.posture_result,
        finger_boxes_base=boxes,
        finger_boxes_px=boxes_px,
        rejected=tuple(search.summary(rejected)),
        notes=tuple([*problem.notes, *chosen.notes, *notes]),
    )
