"""The task's grasp planning passes the detection box: a partial mask (the segmenter
missed the carton's sides) still opens the gripper wider than the carton."""

from __future__ import annotations

import numpy as np

from lightgrasp.config import load_robot_config
from lightgrasp.config.task import load_task_config
from lightgrasp.hardware.protocols import Frame
from lightgrasp.perception.synthetic import SHELF_TOP_Z, Box, shelf_scene
from lightgrasp.task import sensing
from lightgrasp.task.attempt import Detection
from lightgrasp.task.perceivers import ItemObservation, box_of
from lightgrasp.task.poses import wrist_camera_box

ROBOT = load_robot_config()
CARTON = Box((0.55, 0.0, SHELF_TOP_Z + 0.075), (0.045, 0.065, 0.150))


def _near(box_from_full: bool) -> Detection:
    s = shelf_scene([(1, CARTON)], target=CARTON.center)
    full = s.labels == 1
    cols = np.nonzero(full.any(axis=0))[0]
    cut = int(0.15 * (cols[-1] - cols[0] + 1))
    part = full.copy()
    part[:, : cols[0] + cut] = False
    part[:, cols[-1] - cut + 1 :] = False
    box = box_of(full if box_from_full else part)
    obs = ItemObservation("juice_carton", part, np.zeros_like(part), 0.9, box)
    h, w = part.shape
    frame = Frame(np.zeros((h, w, 3), np.uint8), s.depth, s.intrinsics, np.eye(4), "left", 0.0)
    return Detection(frame, obs, s.cam2base, np.array(CARTON.center), np.array(CARTON.center), 0.0)


def _first(near: Detection):
    options = sensing.plan(
        near, robot_cfg=ROBOT, task_cfg=load_task_config(), camera_box=wrist_camera_box(ROBOT)
    )
    return options.first[0]


def test_the_detection_box_sets_the_opening_of_a_partial_mask():
    narrow = _first(_near(box_from_full=False))
    wide = _first(_near(box_from_full=True))
    assert narrow.opening_width_m < 0.065 < wide.opening_width_m
    assert wide.object_width_m == narrow.object_width_m
