"""Frame chain (DESIGN.md "Frames") and the TCP work envelope."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from lightgrasp.config import EnvelopeConfig, RobotConfig, load_robot_config
from lightgrasp.errors import InputError
from lightgrasp.geometry import invert, make_transform, transform_points
from lightgrasp.kinematics import (
    NoSolutionError,
    OutOfEnvelopeError,
    arm_base2world,
    arm_from_config,
    camera2base,
    camera2world,
    check_envelope,
    flange2base_for_tcp,
    flange2tcp,
    forward,
    inverse,
    mobile2arm_base,
    mobile2world,
    points_camera_to_base,
    points_camera_to_world,
    tcp2base,
    tool2camera,
    within_envelope,
)


@dataclass(frozen=True)
class _Pose:
    x: float
    y: float
    yaw: float


@pytest.fixture(scope="module")
def cfg() -> RobotConfig:
    return load_robot_config()


def _upright_flange(x: float, y: float, z: float) -> np.ndarray:
    # tool z along base +x, tool y up, tool x = base +y (DESIGN.md "Upright grasp")
    R = np.column_stack([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    return make_transform(R, np.array([x, y, z]))


def test_arm_from_config_is_the_ur16e(cfg: RobotConfig) -> None:
    arm = arm_from_config(cfg.arm)
    q = np.array([0.1, -1.0, 1.5, -0.3, 0.7, 2.0])
    np.testing.assert_allclose(forward(q, arm), forward(q), atol=1e-15)
    assert arm.link_masses == (7.369, 10.450, 4.321, 2.180, 2.033, 0.907)
    assert np.allclose(arm.limits_array, [[-2 * np.pi, 2 * np.pi]] * 6)


def test_fixed_frames(cfg: RobotConfig) -> None:
    np.testing.assert_allclose(mobile2arm_base(cfg)[:3, 3], [0.085, 0.0, 0.310])
    np.testing.assert_allclose(flange2tcp(cfg)[:3, 3], [0.0, 0.0, 0.160])
    left, right = tool2camera(cfg, "left"), tool2camera(cfg, "right")
    np.testing.assert_allclose(left[:3, 3], [0.0635, 0.130, 0.030])
    # the right camera sits one baseline along the left camera's +x (= tool -x)
    np.testing.assert_allclose((invert(left) @ right)[:3, 3], [0.12, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(right[:3, 3], [0.0635 - 0.12, 0.130, 0.030], atol=1e-15)
    with pytest.raises(InputError, match="side"):
        tool2camera(cfg, "middle")  # type: ignore[arg-type]


def test_camera2world_is_the_documented_chain(cfg: RobotConfig) -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        pose = _Pose(*rng.uniform(-3, 3, 3))
        for side in ("left", "right"):
            expected = (
                mobile2world(pose) @ mobile2arm_base(cfg) @ forward(q) @ tool2camera(cfg, side)
            )
            np.testing.assert_allclose(camera2world(q, pose, cfg, side), expected, atol=1e-14)
        np.testing.assert_allclose(camera2base(q, cfg), forward(q) @ tool2camera(cfg), atol=1e-15)
        P_cam = rng.normal(size=(5, 3))
        np.testing.assert_allclose(
            points_camera_to_world(P_cam, q, (pose.x, pose.y, pose.yaw), cfg),
            transform_points(camera2world(q, pose, cfg), P_cam),
            atol=1e-14,
        )
        np.testing.assert_allclose(
            points_camera_to_base(P_cam[0], q, cfg, "right"),
            transform_points(camera2base(q, cfg, "right"), P_cam[0]),
            atol=1e-14,
        )


def test_left_camera_looks_forward_and_down_from_above(cfg: RobotConfig) -> None:
    flange2base = _upright_flange(0.6, 0.0, 0.3)
    q = inverse(flange2base, np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0]))
    cam2base = camera2base(q, cfg)
    pitch = math.radians(25.0)
    # optical axis (camera z) forward along base +x, tilted 25 deg down
    np.testing.assert_allclose(cam2base[:3, 2], [math.cos(pitch), 0.0, -math.sin(pitch)],
                               atol=1e-9)  # fmt: skip
    assert cam2base[2, 1] < 0.0  # image y (down) has a downward component
    assert cam2base[1, 0] == pytest.approx(-1.0)  # image x (right) = base -y
    # 13 cm above the flange, 6.35 cm to its left (base +y), 3 cm ahead
    np.testing.assert_allclose(cam2base[:3, 3] - flange2base[:3, 3], [0.030, 0.0635, 0.130],
                               atol=1e-9)  # fmt: skip


def test_mobile2world_accepts_poses_and_tuples() -> None:
    a = mobile2world(_Pose(1.0, 2.0, math.pi / 2))
    np.testing.assert_allclose(a, mobile2world((1.0, 2.0, math.pi / 2)))
    np.testing.assert_allclose(transform_points(a, np.array([1.0, 0.0, 0.0])), [1.0, 3.0, 0.0],
                               atol=1e-15)  # fmt: skip
    for bad in [(1.0, 2.0), "abc", (1.0, math.nan, 0.0), 3.0]:
        with pytest.raises(InputError, match="base pose"):
            mobile2world(bad)  # type: ignore[arg-type]


def test_arm_base2world_with_the_hardware_base_pose(cfg: RobotConfig) -> None:
    protocols = pytest.importorskip("lightgrasp.hardware.protocols")
    pose = protocols.BasePose(x=1.5, y=-0.5, yaw=math.pi)
    # facing world -x: the arm base sits 8.5 cm ahead of the centre, at smaller world x
    np.testing.assert_allclose(arm_base2world(pose, cfg)[:3, 3], [1.5 - 0.085, -0.5, 0.31],
                               atol=1e-12)  # fmt: skip


def test_tcp_round_trip(cfg: RobotConfig) -> None:
    q = np.array([0.2, -1.4, 1.6, -1.8, -1.57, 0.3])
    tcp = tcp2base(q, cfg)
    np.testing.assert_allclose(tcp[:3, 3], (forward(q) @ flange2tcp(cfg))[:3, 3])
    np.testing.assert_allclose(flange2base_for_tcp(tcp, cfg), forward(q), atol=1e-14)


ENV = EnvelopeConfig(x=(0.40, 0.75), y=(-0.30, 0.30), z=(-0.15, 0.60))


def test_envelope_accepts_inside_and_edges() -> None:
    check_envelope(np.array([0.5, 0.0, 0.2]), ENV)
    assert within_envelope(np.array([0.40, 0.30, -0.15]), ENV)


@pytest.mark.parametrize(
    ("P", "axis", "value"),
    [((0.3, 0.0, 0.2), "x", 0.3), ((0.5, -0.31, 0.2), "y", -0.31), ((0.5, 0.0, 0.8), "z", 0.8)],
)
def test_envelope_error_names_the_coordinate(P: tuple, axis: str, value: float) -> None:
    with pytest.raises(OutOfEnvelopeError) as info:
        check_envelope(np.array(P), ENV)
    err = info.value
    assert isinstance(err, NoSolutionError)
    assert "no possible solutions" in str(err)
    assert f"TCP {axis} = {value:.4f}" in str(err)
    assert (err.axis, err.value, err.limits) == (axis, pytest.approx(value), getattr(ENV, axis))
    assert not within_envelope(np.array(P), ENV)


def test_envelope_rejects_bad_points() -> None:
    with pytest.raises(InputError, match="3 finite"):
        check_envelope(np.array([0.5, np.nan, 0.0]), ENV)
    with pytest.raises(InputError, match="3 finite"):
        within_envelope(np.zeros(2), ENV)
