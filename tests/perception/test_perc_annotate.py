"""draw_pose: the figure 5 / 6 annotation layers, colours and input handling."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.config import load_robot_config
from lightgrasp.errors import InputError
from lightgrasp.perception import draw_pose, estimate_pose, plan_grasp
from lightgrasp.perception.synthetic import SHELF_TOP_Z, Cylinder, shelf_scene

CAN = Cylinder((0.55, 0.0, SHELF_TOP_Z + 0.061), 0.033, 0.122)


@pytest.fixture(scope="module")
def planned():
    scene = shelf_scene([(1, CAN)], target=CAN.center)
    mask = scene.labels == 1
    grasp = plan_grasp(
        mask, scene.depth, scene.intrinsics, scene.cam2base, gripper=load_robot_config().gripper
    )
    return scene, grasp


def _px(img, p):
    return img[int(round(p[1])), int(round(p[0]))]


def test_layers_and_colours_bgr(planned):
    scene, grasp = planned
    pose = grasp.pose2d
    base = np.full((376, 672, 3), 90, np.uint8)
    out = draw_pose(base, pose, grasp=grasp, intrinsics=scene.intrinsics, cam2base=scene.cam2base)
    assert out.shape == base.shape and out.dtype == np.uint8
    assert np.all(base == 90)  # input untouched
    assert tuple(_px(out, pose.centroid)) == (255, 0, 0)  # blue centroid (BGR)
    assert tuple(_px(out, pose.enhanced_point)) == (0, 0, 255)  # red enhanced point
    c = pose.contour[len(pose.contour) // 3]
    assert tuple(out[c[1], c[0]]) == (0, 200, 0)  # green contour
    assert np.any(np.all(out == (0, 255, 255), axis=2))  # finger boxes (yellow)
    plain = draw_pose(base, pose)
    assert not np.any(np.all(plain == (0, 255, 255), axis=2))


def test_rgb_order_swaps_colours(planned):
    _, grasp = planned
    pose = grasp.pose2d
    out = draw_pose(np.zeros((376, 672, 3), np.uint8), pose, order="rgb")
    assert tuple(_px(out, pose.centroid)) == (0, 0, 255)  # blue in RGB
    assert tuple(_px(out, pose.enhanced_point)) == (255, 0, 0)  # red in RGB


def test_gray_float_and_rgba_inputs(planned):
    _, grasp = planned
    pose = grasp.pose2d
    for img in (
        np.zeros((376, 672), np.uint8),
        np.full((376, 672, 3), 0.5),
        np.zeros((376, 672, 4), np.uint8),
    ):
        out = draw_pose(img, pose, grasp=grasp)
        assert out.shape == (376, 672, 3) and out.dtype == np.uint8


@pytest.mark.parametrize(
    ("image", "match"),
    [
        (np.zeros((10, 10, 3), np.uint8), "does not match"),
        (np.zeros((376, 672, 2), np.uint8), "image must be"),
        (np.zeros((376, 672, 3), object), "dtype"),
    ],
)
def test_bad_images(image, match):
    m = np.zeros((376, 672), bool)
    m[100:200, 300:340] = True
    with pytest.raises(InputError, match=match):
        draw_pose(image, estimate_pose(m))


def test_bad_order():
    m = np.zeros((376, 672), bool)
    m[100:200, 300:340] = True
    with pytest.raises(InputError, match="order"):
        draw_pose(np.zeros((376, 672, 3), np.uint8), estimate_pose(m), order="hsv")
