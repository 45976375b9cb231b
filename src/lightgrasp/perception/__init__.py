"""Perception math: mask -> 2-D PCA pose -> posture -> width-aware grasp (pure numpy /
OpenCV, no models, no I/O). Models (detector, segmenter) enter through adapters elsewhere.

    pose = estimate_pose(mask)
    posture = classify_posture(mask, depth, intrinsics, cam2base)
    grasp = plan_grasp(mask, depth, intrinsics, cam2base, gripper=robot.gripper)
    image = draw_pose(rgb, pose, grasp=grasp)
"""

from lightgrasp.perception.annotate import draw_pose
from lightgrasp.perception.grasp import Grasp, plan_grasp
from lightgrasp.perception.points import ObjectPoints, object_points
from lightgrasp.perception.pose2d import ObjectPose2D, RotatedRect, check_mask, estimate_pose
from lightgrasp.perception.posture import PostureResult, classify_posture

__all__ = [
    "Grasp",
    "ObjectPoints",
    "ObjectPose2D",
    "PostureResult",
    "RotatedRect",
    "check_mask",
    "classify_posture",
    "draw_pose",
    "estimate_pose",
    "object_points",
    "plan_grasp",
]
