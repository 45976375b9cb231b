"""Clear the shelf: the world (never the task) says which item each attempt moved and
whether it was delivered; the trial ends when the shelf looks empty, on a halt or after
(items + 2) attempts; the figures are delivered items / items on the shelf."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.bench.clear_shelf import NOTHING, clear_shelf, judged, max_attempts, moved_items
from lightgrasp.bench.clear_summary import clear_shelf_meta, clear_shelf_summary
from lightgrasp.bench.records import AttemptRecord
from lightgrasp.bench.runner import finished_trials
from lightgrasp.task import Outcome
from lightgrasp.task.pick import AttemptResult


class FakeWorld:
    """Item positions and the delivery verdicts, set by the test."""

    def __init__(self, names: list[str]) -> None:
        self.pos = {n: np.array([2.1, 0.3 - 0.15 * i, 0.5]) for i, n in enumerate(names)}
        self.zone: set[str] = set()
        self.fell: set[str] = set()

    def item_names(self) -> tuple[str, ...]:
        return tuple(self.pos)

    def item_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        return self.pos[name].copy(), np.array([1.0, 0.0, 0.0, 0.0])

    def delivered(self, name: str) -> bool:
        return name in self.zone

    def dropped(self, name: str) -> bool:
        return name in self.fell


def _result(
    outcome: Outcome, states: tuple[str, ...] = ("detect_far", "align_base")
) -> AttemptResult:
    return AttemptResult(item="leftmost", outcome=outcome, states=list(states))


def test_the_item_moved_is_the_one_delivered_then_the_one_displaced_most() -> None:
    w = FakeWorld(["a", "b", "c"])
    before = {n: w.item_pose(n)[0] for n in w.item_names()}
    w.pos["a"] += [0.0, 0.0, 0.003]  # jostled, under MOVED_M
    w.pos["b"] += [0.05, 0.0, 0.0]
    w.pos["c"] = np.array([-1.34, 0.3, 0.47])
    w.zone.add("c")
    assert moved_items(w, before, set()) == ["c", "b"]
    assert judged(_result(Outcome.DELIVERED), w, ["c", "b"]) == ("c", True, "delivered", "")
    # the task believed it delivered, the world disagrees: the moved item, misplaced
    item, ok, outcome, _ = judged(_result(Outcome.DELIVERED), w, ["b"])
    assert (item, ok, outcome) == ("b", False, "misplaced")
    w.fell.add("b")
    assert judged(_result(Outcome.DELIVERED), w, ["b"])[2] == "dropped"
    assert judged(_result(Outcome.UNREACHABLE), w, [])[:3] == (NOTHING, False, "unreachable")


class FakeTask:
    """Delivers the leftmost item left on the fake shelf per attempt (``fails``: the
    attempt numbers that fail without moving anything)."""

    def __init__(
        self,
        world: FakeWorld,
        fails: tuple[int, ...] = (),
        halt_at: int = 0,
        unreachable: tuple[str, ...] = (),
    ) -> None:
        self.w, self.fails, self.halt_at, self.n = world, fails, halt_at, 0
        self.unreachable = unreachable
        self.halted: Outcome | None = None
        self.skip_targets: list[np.ndarray] = []
        self.absent_near = False  # the unreachable ones are not found in the near view

    def _passed_over(self, name: str) -> bool:
        return any(np.linalg.norm(self.w.pos[name] - p) < 0.05 for p in self.skip_targets)

    def run_item(self, target: str) -> AttemptResult:
        assert target == "leftmost"
        self.n += 1
        if self.halted is not None:
            return _result(self.halted, ())
        if self.n == self.halt_at:
            self.halted = Outcome.EMERGENCY_STOP
            return _result(Outcome.EMERGENCY_STOP)
        left = [n for n in self.w.pos if n not in self.w.zone and not self._passed_over(n)]
        if not left:
            return _result(Outcome.ITEM_ABSENT, ("detect_far", "recover"))
        if self.n in self.fails:
            return _result(Outcome.GRASP_FAILED)
        name = max(left, key=lambda n: self.w.pos[n][1])
        if name in self.unreachable:
            res = _result(Outcome.ITEM_ABSENT if self.absent_near else Outcome.UNREACHABLE)
            res.extra["target_world"] = self.w.pos[name].tolist()
            return res
        self.w.pos[name] = np.array([-1.34, 0.3, 0.47])
        self.w.zone.add(name)
        return _result(Outcome.DELIVERED)


def _record(res, item, ok, outcome, reason, extra) -> AttemptRecord:  # noqa: ANN001
    return AttemptRecord(level=1, trial=1, item=item, seed=0, success=ok, outcome=outcome,
                         failure_reason=reason, extra=extra)  # fmt: skip


def _run(task: FakeTask, world: FakeWorld) -> list[AttemptRecord]:
    n = len(world.pos)
    return clear_shelf(task, world, target="leftmost", n_items=n, record=_record)  # type: ignore[arg-type]


def test_a_trial_clears_left_to_right_until_the_shelf_looks_empty() -> None:
    w = FakeWorld(["a", "b", "c"])
    recs = _run(FakeTask(w, fails=(2,)), w)
    assert [(r.item, r.outcome) for r in recs] == [
        ("a", "delivered"), (NOTHING, "grasp_failed"), ("b", "delivered"), ("c", "delivered"),
    ]  # fmt: skip
    assert [r.extra["attempt"] for r in recs] == [1, 2, 3, 4]
    assert recs[-1].extra["trial_end"] == "shelf_empty"  # the 5th look saw nothing
    assert "trial_end" not in recs[0].extra


def test_a_trial_stops_at_a_halt_and_after_items_plus_two_attempts() -> None:
    w = FakeWorld(["a", "b", "c"])
    recs = _run(FakeTask(w, halt_at=2), w)
    assert [r.outcome for r in recs] == ["delivered", "emergency_stop"]
    assert recs[-1].extra["trial_end"] == "halted"
    w = FakeWorld(["a", "b"])
    recs = _run(FakeTask(w, fails=tuple(range(1, 10))), w)
    assert len(recs) == max_attempts(2) == 4
    assert recs[-1].extra["trial_end"] == "max_attempts"


def test_an_unreachable_object_is_passed_over_for_the_rest_of_the_trial() -> None:
    w = FakeWorld(["a", "b", "c"])
    task = FakeTask(w, unreachable=("a",))
    recs = _run(task, w)
    assert [(r.item, r.outcome) for r in recs] == [
        (NOTHING, "unreachable"), ("b", "delivered"), ("c", "delivered"),
    ]  # fmt: skip
    assert recs[-1].extra["trial_end"] == "only_passed_over_left"
    assert len(task.skip_targets) == 1
    # not found again in the near view: passed over as well
    w = FakeWorld(["a", "b"])
    task = FakeTask(w, unreachable=("a",))
    task.absent_near = True
    assert [r.outcome for r in _run(task, w)] == ["item_absent", "delivered"]
    # a slipped grasp is tried again (not passed over)
    w = FakeWorld(["a"])
    task = FakeTask(w, fails=(1,))
    assert [r.outcome for r in _run(task, w)] == ["grasp_failed", "delivered"]
    assert task.skip_targets == []


def _rec(level: int, trial: int, item: str, ok: bool, **extra: object) -> AttemptRecord:
    return AttemptRecord(level=level, trial=trial, item=item, seed=0, success=ok,
                         outcome="delivered" if ok else "grasp_failed", extra=extra)  # fmt: skip


def test_summary_counts_items_delivered_over_items_on_the_shelf() -> None:
    orders = {(1, 1): ["bottle_01", "box_02"], (1, 2): ["bottle_01", "box_02"], (2, 1): ["ring_03"]}
    meta = clear_shelf_meta("leftmost", orders)
    assert meta["shelves"] == {"1": {"1": ["bottle_01", "box_02"], "2": ["bottle_01", "box_02"]},
                               "2": {"1": ["ring_03"]}}  # fmt: skip
    records = [
        _rec(1, 1, "bottle_01", False),
        _rec(1, 1, "bottle_01", True),  # the second try: counted once
        _rec(1, 1, "box_02", True, trial_end="shelf_empty"),
        _rec(1, 2, NOTHING, False),
        _rec(1, 2, "box_02", True, trial_end="max_attempts"),
        _rec(2, 1, "ring_03", False, trial_end="halted"),
    ]
    s = clear_shelf_summary(records, meta)
    l1, l2 = s["levels"]["1"], s["levels"]["2"]
    assert (l1["delivered"], l1["on_shelf"], l1["attempts"]) == (3, 4, 5)
    assert l1["trial_ends"] == {"max_attempts": 1, "shelf_empty": 1}
    assert l1["families"]["bottle"] == pytest.approx(
        {"delivered": 1, "on_shelf": 2, "rate": 0.5, "ci95": l1["families"]["bottle"]["ci95"]}
    )
    assert (l2["delivered"], l2["on_shelf"]) == (0, 1)
    assert s["overall"]["delivered"] == 3 and s["overall"]["on_shelf"] == 5
    assert s["families"]["box"]["delivered"] == 2 and s["families"]["ring"]["rate"] == 0.0
    # resume: a trial is finished when its last record says how it ended
    done = finished_trials(records[:4], orders, clear_shelf=True)
    assert set(done) == {(1, 1)} and len(done[(1, 1)]) == 3


def test_clear_shelf_trial_in_simulation(configs, tmp_path: Path) -> None:
    """Two items, oracle perception, one trial: both delivered, left to right, as the
    simulator sees it; the results carry the clear-shelf figures."""
    from lightgrasp.bench.runner import BenchOptions, run_benchmark

    rc, tc, wc, cat = configs
    opts = BenchOptions(
        levels=(1,), trials=1, seed=7, perception="oracle", out_dir=tmp_path,
        items=("soup_can", "water_bottle"), show_progress=False, clear_shelf_target="leftmost",
    )  # fmt: skip
    data = run_benchmark(opts, robot_cfg=rc, task_cfg=tc, world_cfg=wc, catalogue=cat, argv=[])
    cs = data["clear_shelf"]
    assert cs["target"] == "leftmost"
    assert cs["levels"]["1"]["delivered"] == 2 and cs["levels"]["1"]["on_shelf"] == 2
    assert cs["levels"]["1"]["trial_ends"] == {"shelf_empty": 1}
    trials = [t for it in data["levels"]["1"]["items"].values() for t in it["trials"]]
    trials.sort(key=lambda t: t["extra"]["attempt"])
    assert [t["item"] for t in trials] == ["soup_can", "water_bottle"]  # left (+y) first
    assert all(t["extra"]["task_outcome"] == "delivered" for t in trials)
    assert data["meta"]["extra"]["clear_shelf"]["shelves"] == {
        "1": {"1": ["soup_can", "water_bottle"]}
    }
    assert "## Clear the shelf" in (tmp_path / "results.md").read_text()
    assert json.loads((tmp_path / "results.json").read_text())["clear_shelf"] == cs
