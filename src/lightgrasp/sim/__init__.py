"""The simulated benchmark world (MuJoCo, headless, CPU).

``make_scene`` places the items of a level on the grasp board from a seed (pure);
``SimWorld`` builds the MuJoCo model and exposes the robot's devices (``world.arm``,
``world.gripper``, ``world.base``, ``world.camera``) behind the hardware protocols plus
simulator-only ground truth. ``MUJOCO_GL`` defaults to ``egl`` (set before mujoco is
imported).
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from lightgrasp.sim.camera import DepthNoise, SimCamera  # noqa: E402
from lightgrasp.sim.devices import SimArm, SimBase, SimGripper  # noqa: E402
from lightgrasp.sim.scene import PlacedItem, SceneSpec, make_scene, pose_rotation  # noqa: E402
from lightgrasp.sim.world import ContactEvent, SimWorld  # noqa: E402

__all__ = [
    "ContactEvent",
    "DepthNoise",
    "PlacedItem",
    "SceneSpec",
    "SimArm",
    "SimBase",
    "SimCamera",
    "SimGripper",
    "SimWorld",
    "make_scene",
    "pose_rotation",
]
