"""Arm kinematics (pure numpy): DH chains, UR forward and closed-form inverse
kinematics, the robot's fixed frame chain and the TCP work envelope.

``forward(q)`` is ``flange2base`` in the UR controller's base frame (standard DH);
compose frames as ``a2c = b2c @ a2b`` (see docs/DESIGN.md).
"""

from lightgrasp.kinematics.arm import (
    UR16E,
    ArmModel,
    arm_from_config,
    forward,
    forward_all,
    forward_batch,
)
from lightgrasp.kinematics.dh import (
    DHChain,
    check_joints,
    dh_forward,
    dh_forward_all,
    modified_from_standard,
)
from lightgrasp.kinematics.envelope import check_envelope, within_envelope
from lightgrasp.kinematics.errors import NoSolutionError, OutOfEnvelopeError
from lightgrasp.kinematics.frames import (
    arm_base2world,
    camera2base,
    camera2world,
    flange2base_for_tcp,
    flange2tcp,
    mobile2arm_base,
    mobile2world,
    points_camera_to_base,
    points_camera_to_world,
    tcp2base,
    tool2camera,
)
from lightgrasp.kinematics.ik import (
    POSE_TOL,
    elbow_up,
    inverse,
    inverse_all,
    is_reachable,
    wrap_to_pi,
)

__all__ = [
    "POSE_TOL",
    "UR16E",
    "ArmModel",
    "DHChain",
    "NoSolutionError",
    "OutOfEnvelopeError",
    "arm_base2world",
    "arm_from_config",
    "camera2base",
    "camera2world",
    "check_envelope",
    "check_joints",
    "dh_forward",
    "dh_forward_all",
    "elbow_up",
    "flange2base_for_tcp",
    "flange2tcp",
    "forward",
    "forward_all",
    "forward_batch",
    "inverse",
    "inverse_all",
    "is_reachable",
    "mobile2arm_base",
    "mobile2world",
    "modified_from_standard",
    "points_camera_to_base",
    "points_camera_to_world",
    "tcp2base",
    "tool2camera",
    "within_envelope",
    "wrap_to_pi",
]
