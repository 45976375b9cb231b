"""Arm models (standard DH + joint limits + link masses) and forward kinematics.

``forward(q)`` is ``flange2base``: the standard DH frame 6 in the arm base frame, which
is the UR controller's base and flange frame (``getActualTCPPose`` with a zero TCP).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lightgrasp.config.robot import ArmConfig
from lightgrasp.errors import InputError
from lightgrasp.kinematics.dh import DHChain, chain_product, check_joints, link_transforms

_HALF_PI = math.pi / 2.0


@dataclass(frozen=True)
class ArmModel:
    """A 6-joint arm: standard DH chain, joint limits (6, 2) in radians, masses in kg."""

    name: str
    chain: DHChain
    joint_limits: tuple[tuple[float, float], ...]
    link_masses: tuple[float, ...]
    _limits: np.ndarray = field(init=False, repr=False, compare=False)
    _covers_circle: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.chain.convention != "standard" or self.chain.n_joints != 6:
            raise InputError(
                f"arm {self.name!r}: expected a 6-joint standard DH chain, got "
                f"{self.chain.n_joints} joints ({self.chain.convention})"
            )
        limits = np.asarray(self.joint_limits, dtype=float)
        if limits.shape != (6, 2) or not np.all(np.isfinite(limits)):
            raise InputError(f"arm {self.name!r}: joint_limits must be 6 finite (min, max) pairs")
        if np.any(limits[:, 0] >= limits[:, 1]):
            raise InputError(f"arm {self.name!r}: every joint limit needs min < max")
        masses = tuple(float(m) for m in self.link_masses)
        if len(masses) != 6 or not all(math.isfinite(m) and m >= 0.0 for m in masses):
            raise InputError(f"arm {self.name!r}: link_masses must be 6 values >= 0 kg")
        object.__setattr__(self, "joint_limits", tuple(map(tuple, limits.tolist())))
        object.__setattr__(self, "link_masses", masses)
        object.__setattr__(self, "_limits", limits)
        covers = bool(np.all(limits[:, 0] <= -math.pi) and np.all(limits[:, 1] >= math.pi))
        object.__setattr__(self, "_covers_circle", covers)

    @property
    def covers_circle(self) -> bool:
        """Whether every joint's limits contain [-pi, pi] (any wrapped angle fits)."""
        return self._covers_circle

    @property
    def limits_array(self) -> np.ndarray:
        """Joint limits as a (6, 2) array [min, max] in radians (a copy)."""
        return self._limits.copy()


UR16E = ArmModel(
    name="UR16e",
    chain=DHChain(
        a=(0.0, -0.4784, -0.36, 0.0, 0.0, 0.0),
        alpha=(_HALF_PI, 0.0, 0.0, _HALF_PI, -_HALF_PI, 0.0),
        d=(0.1807, 0.0, 0.0, 0.17415, 0.11985, 0.11655),
        theta_offset=(0.0,) * 6,
    ),
    joint_limits=((-2.0 * math.pi, 2.0 * math.pi),) * 6,
    link_masses=(7.369, 10.450, 4.321, 2.180, 2.033, 0.907),
)
"""The UR16e (Universal Robots' published DH table, +-360 deg on every joint)."""


def arm_from_config(arm_cfg: ArmConfig) -> ArmModel:
    """Build the :class:`ArmModel` described by ``robot_cfg.arm``."""
    chain = DHChain(
        a=arm_cfg.dh_a,
        alpha=arm_cfg.dh_alpha,
        d=arm_cfg.dh_d,
        theta_offset=arm_cfg.dh_theta_offset,
    )
    return ArmModel(arm_cfg.model, chain, arm_cfg.joint_limits, arm_cfg.link_masses_kg)


def forward(q: np.ndarray, arm: ArmModel = UR16E) -> np.ndarray:
    """``flange2base`` (4, 4) for joint angles ``q`` (6,) in radians."""
    return chain_product(link_transforms(arm.chain, check_joints(q)))


def forward_all(q: np.ndarray, arm: ArmModel = UR16E) -> np.ndarray:
    """``frame_i2base`` for the DH frames i = 0..6 (frame 0 = arm base): (7, 4, 4)."""
    links = link_transforms(arm.chain, check_joints(q))
    out = np.empty((7, 4, 4))
    out[0] = np.eye(4)
    for i in range(6):
        out[i + 1] = out[i] @ links[i]
    return out


def forward_batch(Q: np.ndarray, arm: ArmModel = UR16E) -> np.ndarray:
    """Vectorised :func:`forward`: joint arrays (N, 6) -> flange2base (N, 4, 4)."""
    Q = np.asarray(Q, dtype=float)
    if Q.ndim != 2 or Q.shape[1] != 6:
        raise InputError(f"joint array must have shape (N, 6), got {Q.shape}")
    if not np.all(np.isfinite(Q)):
        raise InputError("joint array contains NaN or inf")
    return chain_product(link_transforms(arm.chain, Q))
