"""YAML configuration loaded into frozen pydantic models, in one place.

Everything else in lightgrasp takes explicit arguments; only this package reads YAML.
"""

from lightgrasp.config.loader import load_yaml, validate
from lightgrasp.config.robot import (
    ArmConfig,
    CameraConfig,
    EnvelopeConfig,
    FramesConfig,
    GripperConfig,
    RobotConfig,
    SpeedsConfig,
    default_robot_config_path,
    load_robot_config,
    robot_config_from_dict,
)

__all__ = [
    "ArmConfig",
    "CameraConfig",
    "EnvelopeConfig",
    "FramesConfig",
    "GripperConfig",
    "RobotConfig",
    "SpeedsConfig",
    "default_robot_config_path",
    "load_robot_config",
    "load_yaml",
    "robot_config_from_dict",
    "validate",
]
