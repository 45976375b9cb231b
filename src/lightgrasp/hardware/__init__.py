"""Hardware interfaces (typing.Protocol) and real drivers.

The simulator (``lightgrasp.sim``) and the real drivers implement the same protocols;
the task code (``lightgrasp.task``) cannot tell which it drives. Drivers import their
third-party packages lazily: importing this package imports no driver library.
"""

from lightgrasp.hardware.protocols import (
    Arm,
    BasePose,
    Camera,
    CameraUnavailableError,
    Frame,
    Gripper,
    GripResult,
    GroundTruth,
    HardwareError,
    MobileBase,
    MotionResult,
)

__all__ = [
    "Arm",
    "BasePose",
    "Camera",
    "CameraUnavailableError",
    "Frame",
    "GripResult",
    "Gripper",
    "GroundTruth",
    "HardwareError",
    "MobileBase",
    "MotionResult",
]
