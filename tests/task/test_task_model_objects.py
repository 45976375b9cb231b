"""``ModelPerceiver.observe_all``: every detection as an object with its mask, on the
shipped models (the 16-class detector standing in for the one-class object detector
under the ``two-stage-crop-objects`` pipeline's file name)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest

from lightgrasp.config.task import load_task_config
from lightgrasp.geometry import CameraIntrinsics
from lightgrasp.hardware.protocols import Frame
from lightgrasp.pipelines import MODEL_FILES, OBJECTS_PIPELINE
from lightgrasp.task.model_perceiver import ModelPerceiver
from lightgrasp.task.perceivers import OBJECT

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def perceiver(tmp_path_factory: pytest.TempPathFactory) -> ModelPerceiver:
    d = tmp_path_factory.mktemp("objects")
    models = ROOT / "models"
    shutil.copy(models / MODEL_FILES["detector"], d / MODEL_FILES["object-detector"])
    shutil.copy(models / MODEL_FILES["crop-segmenter"], d / MODEL_FILES["crop-segmenter"])
    return ModelPerceiver.from_task_config(
        load_task_config(), pipeline=OBJECTS_PIPELINE, models_dir=d, precision="fp32", threads=1
    )


def _frame(view: str) -> Frame:
    s = ROOT / "samples"
    rgb = cv2.cvtColor(cv2.imread(str(s / f"sim_{view}_rgb.png")), cv2.COLOR_BGR2RGB)
    depth = np.load(s / f"sim_{view}_depth.npy").astype(np.float32)
    cam = json.loads((s / f"sim_{view}_camera.json").read_text())
    return Frame(rgb, depth, CameraIntrinsics(**cam["intrinsics"]), np.eye(4), "left", 0.0)


@pytest.mark.parametrize(("view", "far", "count"), [("far", True, 6), ("near", False, 5)])
def test_observe_all_sees_every_object(perceiver, view: str, far: bool, count: int) -> None:
    """The far sample (Level 1, seed 0) holds six items; the near view shows five."""
    obs = perceiver.observe_all(_frame(view), min_confidence=0.5, far=far)
    assert len(obs) == count
    assert {o.name for o in obs} == {OBJECT}
    assert all(o.confidence >= 0.5 and o.mask.sum() > 100 for o in obs)
    for i, o in enumerate(obs):
        assert not (o.mask & o.obstacles).any()
        others = [p.mask for j, p in enumerate(obs) if j != i]
        assert all(o.obstacles[m].mean() > 0.9 for m in others)  # the others are obstacles
        x1, y1, x2, y2 = o.box_xyxy
        ys, xs = np.nonzero(o.mask)
        assert x1 - 8 <= xs.min() and xs.max() <= x2 + 8 and y1 - 8 <= ys.min() <= y2 + 8
