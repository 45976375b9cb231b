"""Inputs and results of the grasp search (see :mod:`lightgrasp.perception.grasp_search`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lightgrasp.config.robot import GripperConfig
from lightgrasp.geometry import CameraIntrinsics, invert_rigid
from lightgrasp.perception import grasp_geometry as gg
from lightgrasp.perception.points import ObjectPoints

MIN_SLAB_POINTS = 5
MIN_OBSTACLE_HITS = 3
HIDDEN_COS = 0.3  # |closing . view| above this: the far side is partly hidden
TOP_BAND_M = 0.005  # points this close to the top locate the object's middle (its crest)
MIN_CURVATURE = 5.0  # 1/m: a top profile z = a w^2 + ... with a < -this is a crest
MIN_PINCH_M = 0.004  # a top grasp must reach at least this far down the object
PAD_MARGIN_M = 0.006  # top grasps: fingertips this far below mid-height, pads this far in
SELF_MARGIN_M = 0.003  # the fingers' own volume, grown by this, must miss the object
RELEASE_MARGIN_M = 0.008  # front grasps: the fully opened fingers, grown by this (the
# finger links are thicker than the pads, the item may turn a few degrees in the hand),
# must miss the object: they open there at the place and back off along the approach
MAX_TAPER = 0.45  # |d(width/2)/dS| over the pads: steeper contacts squeeze the item out
PALM_DEPTH_M = 0.10  # gripper body length behind its front face, checked for collisions


def crest(w: np.ndarray, z: np.ndarray) -> float | None:
    """Where the top profile z(w) peaks: the vertex of a fitted parabola when the top is
    curved (a can lying, an egg), else the middle of w's range (a flat top seen whole)."""
    if w.size < 3:
        return None
    if w.size >= 6 and float(np.ptp(w)) > 1e-3:
        wc = w - w.mean()
        a, b, _ = np.polyfit(wc, z, 2)
        if a < -MIN_CURVATURE:
            v = float(-b / (2.0 * a) + w.mean())
            if w.min() - np.ptp(w) <= v <= w.max() + np.ptp(w):
                return v
    return 0.5 * float(w.min() + w.max())


@dataclass(frozen=True, eq=False)
class Setup:
    """Everything a search needs, computed once per plan."""

    P: np.ndarray  # (N, 3) object points, base frame
    P_c: np.ndarray  # centroid's 3-D point
    z_top: float
    z_bottom: float
    top_band: np.ndarray  # (N,) bool: points near the top
    top_visible: bool  # camera above the object's top: its top face is in view
    view_h: np.ndarray  # horizontal viewing direction (3,)
    fw: float
    ft: float
    fd: float
    clearance: float
    stroke: float
    ob_pts: np.ndarray  # (M, 3) obstacle points with depth
    ob_px: np.ndarray  # (K, 2) obstacle pixels without depth
    intrinsics: CameraIntrinsics
    cam2base: np.ndarray
    base2cam: np.ndarray  # its inverse, for projecting boxes
    sweep: float
    step: float
    palm_half_s: float = 0.032  # gripper body half extent across the closing direction
    palm_half_w: float = 0.046  # gripper body half extent along the closing direction
    palm_setback: float = 0.055
    support_margin: float = 0.006  # the gripper stays this far above the object's bottom
    # the detection box's width at the object's depth: front grasps open to cover it too
    # (a partial mask must not put the fingers on the object's edges); 0: no box
    box_width: float = 0.0
    # wrist camera as an axis-aligned box (lo, hi) in the TCP frame, checked like a finger
    cam_box: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def max_width(self) -> float:
        return self.stroke - 2.0 * self.clearance

    @property
    def tip_lead(self) -> float:
        """How far the fingertips lead the TCP along the approach (half a pad length,
        :func:`lightgrasp.perception.grasp_geometry.pad_span`)."""
        return gg.pad_span(self.fd)[1]

    @classmethod
    def build(
        cls,
        pts: ObjectPoints,
        P_c: np.ndarray,
        gripper: GripperConfig,
        ob_pts: np.ndarray,
        ob_px: np.ndarray,
        intrinsics: CameraIntrinsics,
        cam2base: np.ndarray,
        sweep: float,
        step: float,
    ) -> Setup:
        P = pts.P_base
        z_bottom, z_top = gg.quantiles(P[:, 2], (0.01, 0.99))
        view = P_c - pts.camera_base
        view_h = np.array([view[0], view[1], 0.0])
        view_h = view_h / np.linalg.norm(view_h) if np.linalg.norm(view_h) > 1e-9 else view_h
        return cls(
            P=P,
            P_c=P_c,
            z_top=z_top,
            z_bottom=z_bottom,
            top_band=P[:, 2] >= z_top - TOP_BAND_M,
            top_visible=bool(pts.camera_base[2] > z_top + 0.02),
            view_h=view_h,
            fw=gripper.finger_width_mm / 1000.0,
            ft=gripper.finger_thickness_mm / 1000.0,
            fd=gripper.finger_depth_mm / 1000.0,
            clearance=gripper.clearance_mm / 1000.0,
            stroke=gripper.stroke_mm[1] / 1000.0,
            ob_pts=ob_pts,
            ob_px=ob_px,
            intrinsics=intrinsics,
            cam2base=cam2base,
            base2cam=invert_rigid(cam2base),  # cam2base was checked by the planner
            sweep=sweep,
            step=step,
            palm_half_s=gripper.palm_height_mm / 2000.0,
            palm_half_w=gripper.palm_width_mm / 2000.0,
            palm_setback=gripper.palm_setback_mm / 1000.0,
        )


@dataclass(frozen=True, eq=False)
class Candidate:
    strategy: str
    R: np.ndarray  # grasp frame: columns closing, slab axis, approach
    kind: str  # "front" | "top"
    s: float  # slab centre along R[:, 1]
    offset: float  # s relative to the centroid (m), for messages
    segment: tuple[float, float] | None = None  # W range of a rim segment


@dataclass(frozen=True, eq=False)
class Evaluation:
    candidate: Candidate
    ok: bool
    reason: str = ""
    failure: str = ""  # "points" | "width" | "collision" | "self" | "flat" | ""
    width: float = float("nan")
    opening: float = float("nan")
    tcp: np.ndarray = field(default_factory=lambda: np.zeros(3))
    surface: np.ndarray = field(default_factory=lambda: np.zeros(3))
    boxes: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    notes: tuple[str, ...] = ()
