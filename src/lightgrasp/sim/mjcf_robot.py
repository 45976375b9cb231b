"""MJCF of the mobile manipulator: MiR100-sized base, UR16e from the DH table, a
2F-85-like parallel gripper and the ZED 2i stereo pair on the flange.

Body frames follow the kinematics exactly:

- ``mobile_base``: planar joints (slide x, slide y, hinge z), so its frame is
  ``mobile2world(BasePose(x, y, yaw))``;
- ``arm_base``: ``mobile2arm_base`` from the robot config;
- ``link{i}`` (i = 1..6): DH frame i-1 turned by joint i about its z axis; the next
  body sits at ``Tz(d_i) Tx(a_i) Rx(alpha_i)``, so ``flange`` is DH frame 6 and
  ``flange`` in ``arm_base`` equals ``kinematics.forward(q)``;
- cameras ``cam_left`` / ``cam_right`` at ``tool2camera(side)`` converted to MuJoCo's
  camera convention (looking along -z, y up): ``R_mj = R_cv @ diag(1, -1, -1)``.

Collision classes (contype / conaffinity bits): 1 static world, 2 items, 4 robot. The
robot does not collide with itself; the base does not touch the floor (no z joint).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.geometry import rot_x, rot_z
from lightgrasp.kinematics import mobile2arm_base, tool2camera
from lightgrasp.sim.shapes import quat_from_matrix

# Visual look: UR light grey-blue links, dark joint caps, MiR grey with a yellow stripe.
_LINK_RGBA = "0.72 0.77 0.81 1"
_CAP_RGBA = "0.17 0.23 0.29 1"
_ROBOT = 'contype="4" conaffinity="3"'
_BASE = 'contype="4" conaffinity="2"'
_VISUAL = 'contype="0" conaffinity="0" group="1"'

# Per DH link: tube radius, joint-housing radius and half-length (metres).
_TUBE_R = (0.075, 0.060, 0.046, 0.045, 0.045, 0.040)
_CAP_R = (0.075, 0.078, 0.062, 0.050, 0.050, 0.045)
_CAP_HALF = (0.06, 0.085, 0.065, 0.055, 0.055, 0.035)
# Joint armature (reflected rotor inertia, kg m^2) and controller gains.
_ARMATURE = (2.0, 2.0, 1.0, 0.3, 0.3, 0.3)
ARM_KP = (12000.0, 12000.0, 6000.0, 1500.0, 1500.0, 1500.0)
ARM_KV = (600.0, 600.0, 300.0, 60.0, 60.0, 60.0)
# Mobile base: mass, gains (x, y, yaw).
BASE_MASS = 70.0
BASE_KP = (2.0e5, 2.0e5, 2.0e4)
BASE_KV = (9.0e3, 9.0e3, 9.0e2)
# Gripper: finger stroke per side (m), tendon gain, finger damping.
FINGER_TRAVEL = 0.0425
GRIP_KP = 6000.0
FINGER_DAMPING = 25.0
PAD_FRICTION = "1.0 0.01 0.0001"
PAD_SOLVER = 'solref="0.004 1" solimp="0.95 0.99 0.001"'  # stiff pad contact
PAD_HALF = (0.005, 0.011, 0.019)  # pad half sizes: closing x, across y, along z


@dataclass(frozen=True)
class GripperGeometry:
    tcp_z: float  # TCP along the tool z (m)
    palm_bottom_z: float  # the palm ends (and the finger links start) here


def _fmt(v: np.ndarray | tuple[float, ...]) -> str:
    return " ".join(f"{float(x):.10g}" for x in v)


def _quat(R: np.ndarray) -> str:
    return _fmt(quat_from_matrix(R))


def _box_inertia(m: float, half: np.ndarray) -> np.ndarray:
    h2 = (2.0 * np.maximum(half, 0.01)) ** 2
    return m / 12.0 * np.array([h2[1] + h2[2], h2[0] + h2[2], h2[0] + h2[1]])


def _link_xml(i: int, cfg: RobotConfig, child: str) -> str:
    """Body ``link{i+1}`` (0-based i) with its geoms, joint, inertia and child."""
    arm = cfg.arm
    a, d = arm.dh_a[i], arm.dh_d[i]
    r, rc, hc = _TUBE_R[i], _CAP_R[i], _CAP_HALF[i]
    geoms = [
        f'<geom name="link{i + 1}_cap" type="cylinder" size="{rc} {hc}" '
        f'rgba="{_CAP_RGBA}" {_ROBOT}/>'
    ]
    pts = [np.zeros(3)]
    if abs(d) > 1e-9:
        geoms.append(
            f'<geom name="link{i + 1}_d" type="capsule" fromto="0 0 0 0 0 {d:.10g}" '
            f'size="{r}" rgba="{_LINK_RGBA}" {_ROBOT}/>'
        )
        pts.append(np.array([0.0, 0.0, d]))
    if abs(a) > 1e-9:
        geoms.append(
            f'<geom name="link{i + 1}_a" type="capsule" fromto="0 0 {d:.10g} {a:.10g} 0 '
            f'{d:.10g}" size="{r}" rgba="{_LINK_RGBA}" {_ROBOT}/>'
        )
        geoms.append(
            f'<geom name="link{i + 1}_cap2" type="cylinder" size="{rc * 0.95} {hc}" '
            f'pos="{a:.10g} 0 {d:.10g}" rgba="{_CAP_RGBA}" {_VISUAL}/>'
        )
        pts.append(np.array([a, 0.0, d]))
    P = np.array(pts)
    com = 0.5 * (P.min(0) + P.max(0))
    half = 0.5 * (P.max(0) - P.min(0)) + r
    inertia = _box_inertia(arm.link_masses_kg[i], half)
    # Joint i+1 rotates this body about its z; DH offset turns the body frame.
    off = arm.dh_theta_offset[i]
    lo, hi = arm.joint_limits[i]
    return (
        f'<body name="link{i + 1}" quat="{_quat(rot_z(off))}" gravcomp="1">'
        f'<inertial pos="{_fmt(com)}" mass="{arm.link_masses_kg[i]}" '
        f'diaginertia="{_fmt(inertia)}"/>'
        f'<joint name="j{i + 1}" type="hinge" axis="0 0 1" range="{lo} {hi}" '
        f'armature="{_ARMATURE[i]}" damping="2"/>'
        + "".join(geoms)
        + f'<body name="link{i + 1}_end" pos="{_fmt(_dh_pos(cfg, i))}" '
        f'quat="{_quat(rot_x(arm.dh_alpha[i]))}">{child}</body></body>'
    )


def _dh_pos(cfg: RobotConfig, i: int) -> np.ndarray:
    # Tz(d) Tx(a) Rx(alpha): the translation is (a, 0, d) in the turned frame.
    return np.array([cfg.arm.dh_a[i], 0.0, cfg.arm.dh_d[i]])


def _camera_xml(cfg: RobotConfig) -> str:
    out = []
    mids = []
    for side in ("left", "right"):
        cam2tool = tool2camera(cfg, side)
        R_mj = cam2tool[:3, :3] @ np.diag([1.0, -1.0, -1.0])
        out.append(
            f'<camera name="cam_{side}" pos="{_fmt(cam2tool[:3, 3])}" quat="{_quat(R_mj)}" '
            f'fovy="{cfg.camera.fovy_deg}"/>'
        )
        mids.append(cam2tool)
    # ZED 2i housing (175 x 30 x 32 mm) just behind the lenses, plus a mount bracket.
    left = mids[0]
    centre = left[:3, 3] + left[:3, :3] @ np.array([cfg.camera.baseline_m / 2, 0.0, -0.018])
    out.append(
        f'<geom name="zed_housing" type="box" size="0.0875 0.016 0.015" '
        f'pos="{_fmt(centre)}" quat="{_quat(left[:3, :3])}" rgba="0.12 0.12 0.13 1" '
        f"{_ROBOT}/>"
    )
    bracket = 0.5 * (centre + np.array([centre[0], 0.0, 0.0]))
    out.append(
        f'<geom name="zed_bracket" type="box" size="0.02 {abs(centre[1]) / 2:.6g} 0.01" '
        f'pos="{_fmt(bracket)}" rgba="0.3 0.3 0.32 1" {_VISUAL}/>'
    )
    return "".join(out)


def gripper_geometry(cfg: RobotConfig) -> GripperGeometry:
    tcp_z = cfg.frames.flange2tcp_xyz[2]
    return GripperGeometry(tcp_z=tcp_z, palm_bottom_z=tcp_z - 0.055)


def _finger_xml(name: str, sign: float, g: GripperGeometry) -> str:
    px, py, pz = PAD_HALF
    pad_c = (sign * px, 0.0, g.tcp_z)
    link_bot = g.tcp_z - pz
    link_c_z = 0.5 * (g.palm_bottom_z + link_bot)
    link_half_z = 0.5 * (link_bot - g.palm_bottom_z)
    link_c = (sign * (px + 0.004), 0.0, link_c_z)
    return (
        f'<body name="{name}" gravcomp="1">'
        f'<inertial pos="{_fmt(link_c)}" mass="0.05" diaginertia="2e-5 2e-5 1e-5"/>'
        f'<joint name="{name}" type="slide" axis="{sign:g} 0 0" range="0 {FINGER_TRAVEL}" '
        f'damping="{FINGER_DAMPING}" armature="0.05" solreflimit="0.004 1"/>'
        f'<geom name="{name}_link" type="box" size="0.008 {py + 0.002} {link_half_z:.6g}" '
        f'pos="{_fmt(link_c)}" rgba="0.2 0.2 0.22 1" {_ROBOT}/>'
        f'<geom name="{name}_pad" type="box" size="{px} {py} {pz}" pos="{_fmt(pad_c)}" '
        f'rgba="0.08 0.08 0.08 1" friction="{PAD_FRICTION}" condim="4" {PAD_SOLVER} '
        f"{_ROBOT}/>"
        "</body>"
    )


def _gripper_xml(cfg: RobotConfig) -> str:
    g = gripper_geometry(cfg)
    palm_half_z = 0.5 * (g.palm_bottom_z - 0.015)
    return (
        '<body name="gripper" gravcomp="1">'
        '<inertial pos="0 0 0.06" mass="0.825" diaginertia="0.0025 0.0025 0.0012"/>'
        '<geom name="gripper_coupling" type="cylinder" size="0.0375 0.0075" pos="0 0 0.0075" '
        f'rgba="0.15 0.15 0.15 1" {_ROBOT}/>'
        f'<geom name="gripper_palm" type="box" size="0.046 0.032 {palm_half_z:.6g}" '
        f'pos="0 0 {0.015 + palm_half_z:.6g}" rgba="0.25 0.25 0.27 1" {_ROBOT}/>'
        + _finger_xml("finger_a", 1.0, g)
        + _finger_xml("finger_b", -1.0, g)
        + "</body>"
    )


def _base_xml(cfg: RobotConfig, arm_xml: str) -> str:
    m2a = mobile2arm_base(cfg)
    return (
        '<body name="mobile_base">'
        f'<inertial pos="0 0 0.15" mass="{BASE_MASS}" diaginertia="2.5 5.2 6.6"/>'
        '<joint name="base_x" type="slide" axis="1 0 0" damping="10"/>'
        '<joint name="base_y" type="slide" axis="0 1 0" damping="10"/>'
        '<joint name="base_yaw" type="hinge" axis="0 0 1" damping="5"/>'
        f'<geom name="base_chassis" type="box" size="0.445 0.29 0.135" pos="0 0 0.165" '
        f'rgba="0.78 0.79 0.8 1" {_BASE}/>'
        f'<geom name="base_top" type="box" size="0.44 0.285 0.005" pos="0 0 0.305" '
        f'rgba="0.3 0.3 0.32 1" {_VISUAL}/>'
        f'<geom name="base_stripe" type="box" size="0.447 0.292 0.012" pos="0 0 0.22" '
        f'rgba="0.95 0.75 0.1 1" {_VISUAL}/>'
        f'<geom name="arm_pedestal" type="cylinder" size="0.09 0.01" '
        f'pos="{_fmt(m2a[:3, 3] - [0, 0, 0.01])}" rgba="0.25 0.25 0.27 1" {_VISUAL}/>'
        + "".join(
            f'<geom name="wheel{k}" type="cylinder" size="0.06 0.02" pos="{x} {y} 0.06" '
            f'euler="1.5707963 0 0" rgba="0.1 0.1 0.1 1" {_VISUAL}/>'
            for k, (x, y) in enumerate([(0.3, 0.27), (0.3, -0.27), (-0.3, 0.27), (-0.3, -0.27)])
        )
        + f'<body name="arm_base" pos="{_fmt(m2a[:3, 3])}" quat="{_quat(m2a[:3, :3])}">'
        + arm_xml
        + "</body></body>"
    )


def robot_body_xml(cfg: RobotConfig) -> str:
    """The ``mobile_base`` body tree (worldbody content)."""
    flange = (
        '<body name="flange">'
        '<site name="flange" size="0.005" rgba="1 0 0 0"/>'
        f'<site name="tcp" pos="{_fmt(cfg.frames.flange2tcp_xyz)}" size="0.004" '
        'rgba="1 0 0 0"/>' + _camera_xml(cfg) + _gripper_xml(cfg) + "</body>"
    )
    inner = flange
    for i in reversed(range(6)):
        inner = _link_xml(i, cfg, inner)
    return _base_xml(cfg, inner)


def robot_actuators_xml() -> str:
    """Position + velocity servos on the arm and base joints, the gripper tendon servo."""
    out = []
    for i in range(6):
        out.append(f'<position name="arm_p{i + 1}" joint="j{i + 1}" kp="{ARM_KP[i]}"/>')
        out.append(f'<velocity name="arm_v{i + 1}" joint="j{i + 1}" kv="{ARM_KV[i]}"/>')
    for k, j in enumerate(("base_x", "base_y", "base_yaw")):
        out.append(f'<position name="{j}_p" joint="{j}" kp="{BASE_KP[k]}"/>')
        out.append(f'<velocity name="{j}_v" joint="{j}" kv="{BASE_KV[k]}"/>')
    out.append(
        f'<position name="grip" tendon="grip" kp="{GRIP_KP}" forcelimited="true" '
        'forcerange="-40 40"/>'
    )
    return "<actuator>" + "".join(out) + "</actuator>"


def robot_extras_xml() -> str:
    """Gripper tendon (mean finger opening) and the finger coupling equality."""
    return (
        '<tendon><fixed name="grip"><joint joint="finger_a" coef="0.5"/>'
        '<joint joint="finger_b" coef="0.5"/></fixed></tendon>'
        '<equality><joint joint1="finger_a" joint2="finger_b" polycoef="0 1 0 0 0" '
        'solref="0.005 1"/></equality>'
        '<contact><exclude body1="mobile_base" body2="link1"/></contact>'
    )


__all__ = [
    "ARM_KP",
    "ARM_KV",
    "FINGER_TRAVEL",
    "GripperGeometry",
    "gripper_geometry",
    "robot_actuators_xml",
    "robot_body_xml",
    "robot_extras_xml",
]
