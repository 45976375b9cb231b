"""``hw record``'s recorder: replay frames with q, flange2base = FK(q), cam2base; reads
only, never moves; a moving arm is flagged."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.config import load_robot_config
from lightgrasp.errors import InputError
from lightgrasp.hardware.recorder import (
    RecordOptions,
    ReplayJoints,
    next_index,
    parse_sides,
    record_frames,
)
from lightgrasp.hardware.replay import ReplayCamera, load_replay_records
from lightgrasp.kinematics import arm_from_config, forward

FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "replay"


class _ReadOnlyArm:
    """Joints that drift by ``step`` per reading; any motion command fails the test."""

    live = True  # a real arm: read before and after each grab

    def __init__(self, q: np.ndarray, step: float = 0.0) -> None:
        self.q, self.step, self.reads = np.asarray(q, float), step, 0

    def joint_positions(self) -> np.ndarray:
        self.reads += 1
        return self.q + self.step * self.reads

    def __getattr__(self, name: str):  # move_j, move_l, stop...
        raise AssertionError(f"the recorder called {name}")


def test_records_replay_frames_with_the_camera_pose_from_fk(tmp_path: Path) -> None:
    model = arm_from_config(load_robot_config().arm)
    cam = ReplayCamera(FIXTURE)
    sleeps: list[float] = []
    opts = RecordOptions(frames=3, every_s=0.5)
    got = record_frames(cam, ReplayJoints(cam), model, tmp_path, opts, sleep=sleeps.append)
    assert len(got) == 3 and sleeps == [0.5, 0.5]
    assert not any(f.moving for f in got)  # a replay's joints change between frames only
    recs = load_replay_records(tmp_path)
    assert [r.stem for r in recs] == [f"rec_{k:06d}_left" for k in range(3)]
    for r, src in zip(recs, cam.captured, strict=True):
        meta = json.loads((tmp_path / f"{r.stem}.json").read_text())
        flange2base = np.asarray(meta["flange2base"])
        assert np.allclose(flange2base, forward(np.asarray(r.q), model), atol=1e-9)
        assert np.allclose(r.cam2base, flange2base @ r.cam2flange, atol=1e-9)
        assert np.allclose(r.cam2flange, src.cam2flange) and r.q == pytest.approx(src.q)
    assert next_index(tmp_path, "rec") == 3


def test_a_moving_arm_is_flagged_and_nothing_is_commanded(tmp_path: Path) -> None:
    model = arm_from_config(load_robot_config().arm)
    cam = ReplayCamera(FIXTURE)
    arm = _ReadOnlyArm(cam.records[0].q, step=0.01)
    (rec,) = record_frames(cam, arm, model, tmp_path, RecordOptions(frames=1), sleep=lambda s: None)
    assert rec.moving and rec.arm_moved_rad == pytest.approx(0.01)
    meta = json.loads(rec.path.read_text())
    assert meta["extra"]["arm_moved_rad"] == pytest.approx(0.01) and arm.reads == 2
    still = _ReadOnlyArm(cam.records[0].q)
    (rec2,) = record_frames(
        cam, still, model, tmp_path, RecordOptions(frames=1), sleep=lambda s: None
    )
    assert not rec2.moving and rec2.path.name == "rec_000001_left.json"  # numbering goes on


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"frames": 0}, "--frames"),
        ({"every_s": -1.0}, "--every"),
        ({"sides": ("up",)}, "sides"),
        ({"prefix": "a/b"}, "prefix"),
    ],
)
def test_bad_options(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        RecordOptions(**kwargs)
    with pytest.raises(InputError, match="--side"):
        parse_sides("top")
    assert parse_sides("both") == ("left", "right")
