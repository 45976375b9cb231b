"""The dry run: the real task over the dry-run devices and the recorded replay frames
plans and prints the whole pick (UR moveJ / moveL, Robotiq SET lines, MiR missions)."""

from __future__ import annotations

import io

import numpy as np
import pytest

from lightgrasp.errors import PerceptionError
from lightgrasp.geometry import pose_to_matrix
from lightgrasp.task import ItemNotFoundError, State
from lightgrasp.task.real import MaskFilePerceiver, build_run, prepare, run_item


@pytest.fixture
def dry():
    out = io.StringIO()
    run = build_run(None, dry_run=True, perception="mask_files", stream=out)
    yield run, out
    run.close()


def test_dry_run_pick_prints_every_command(dry) -> None:
    run, out = dry
    assert isinstance(run.task.perceiver, MaskFilePerceiver)
    prepare(run)
    res = run_item(run, "soup_can")
    assert res.outcome.value == "delivered", res.reason
    assert res.states[0] == State.DETECT_FAR.value and res.states[-1] == State.DONE.value
    arm = run.printer.of("arm")
    assert arm[0].startswith("rtde_c.setTcp([0, 0, 0, 0, 0, 0])")
    moves = [a for a in arm if a.startswith(("rtde_c.moveJ", "rtde_c.moveL"))]
    assert len(moves) >= 8 and any("moveL" in m for m in moves)
    assert all("# flange ->" in m or "# q ->" in m for m in moves)  # poses and joints
    grip = run.printer.of("gripper")
    assert grip[0].startswith("SET ACT 0 ATR 0") and grip[1].startswith("SET ACT 1")
    assert any("FOR 0 GTO 1" in g for g in grip)
    assert any("close with 26.96 N" in g for g in grip)  # 337 g x 80 N/kg
    base = run.printer.of("base")
    assert len(base) >= 3 and all(b.startswith("POST mission_queue") for b in base)
    text = out.getvalue()
    for state in ("detect_far", "align_base", "detect_near", "approach", "place", "done"):
        assert f"-- {state}" in text
    # the grasp printed is the one the task planned, sent as a UR pose
    assert res.grasp is not None
    cmd = np.asarray(res.grasp.command)
    np.testing.assert_allclose(pose_to_matrix(cmd), res.grasp.tcp2base, atol=1e-9)


def test_dry_run_moves_nothing_real(dry) -> None:
    run, _ = dry
    from lightgrasp.hardware.dryrun import DryRunBase, DryRunGripper, PlanningRTDE

    assert isinstance(run.devices.arm._c, PlanningRTDE)
    assert isinstance(run.devices.gripper, DryRunGripper)
    assert isinstance(run.devices.base, DryRunBase)


def test_item_not_in_the_frames_is_absent(dry) -> None:
    run, _ = dry
    prepare(run)
    res = run_item(run, "honey")
    assert res.outcome.value == "item_absent"


def test_mask_file_perceiver_reads_the_labels(dry) -> None:
    run, _ = dry
    cam = run.devices.camera
    frame = cam.capture("left")
    p = MaskFilePerceiver(cam, min_pixels=50)
    obs = p.observe(frame, "soup_can")
    assert obs.mask.sum() > 50 and not (obs.mask & obs.obstacles).any()
    assert obs.obstacles.any()
    with pytest.raises(ItemNotFoundError):
        p.observe(frame, "honey")
    from dataclasses import replace

    bare = replace(cam.record_for(frame), labels_file=None)
    cam._by_key[(frame.side, frame.timestamp_s)] = bare
    with pytest.raises(PerceptionError, match="ships no labels"):
        p.observe(frame, "soup_can")


def test_fixed_base_for_an_arm_without_a_mobile_base() -> None:
    from lightgrasp.hardware.factory import FixedBase
    from lightgrasp.hardware.protocols import BasePose, MobileBase

    base = FixedBase(BasePose(0.5, 0.0, 0.0))
    assert isinstance(base, MobileBase)
    assert base.move_to(BasePose(0.5, 0.0, 0.0)).completed
    res = base.move_to(BasePose(1.0, 0.0, 0.0))
    assert (res.completed, res.reason) == (False, "no_mobile_base")
    assert base.pose() == BasePose(0.5, 0.0, 0.0)
