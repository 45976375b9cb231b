"""Clear the shelf (``bench --clear-shelf``): one trial repeats "pick the leftmost object"
(or another positional target) until the robot sees no object on the grasp board, it
halts, or after (items + 2) attempts. An object the far view chose but the attempt
could do nothing with (``unreachable``: no feasible grasp; ``item_absent``: not found
again in the near view; nothing moved) is passed over for the rest of the trial
(``task.skip_targets``), so one unpickable product does not use up the attempts of the
objects beside it.

The task never learns what it picked; the **simulator** decides what happened: before
each attempt every item's position is read from the world, afterwards the item that
moved (the one newly resting in the delivery zone, else the one displaced most, at
least :data:`MOVED_M`) is the attempt's item, and the attempt is delivered when that
item rests in the delivery zone (``world.delivered``, the named benchmark's judge). An
attempt that moved nothing is recorded under :data:`NOTHING`. The look that finds the
shelf empty ends the trial and is not an attempt; the last record's
``extra["trial_end"]`` says why the trial ended (:data:`TRIAL_ENDS`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from lightgrasp.bench.records import AttemptRecord
from lightgrasp.task.outcomes import Outcome
from lightgrasp.task.pick import AttemptResult, PickAndPlace

#: The record item of an attempt that moved no item.
NOTHING = "(nothing)"
#: An item whose position changed by more than this (m) was moved by the attempt.
MOVED_M = 0.01
#: Attempts per trial beyond the number of items on the shelf.
EXTRA_ATTEMPTS = 2
TRIAL_ENDS = ("shelf_empty", "only_passed_over_left", "halted", "max_attempts")


def max_attempts(n_items: int) -> int:
    return int(n_items) + EXTRA_ATTEMPTS


def saw_nothing(res: AttemptResult) -> bool:
    """The attempt ended in the far view finding no object (the shelf looks empty)."""
    return res.outcome is Outcome.ITEM_ABSENT and "align_base" not in res.states


def positions(world: Any) -> dict[str, np.ndarray]:
    return {n: world.item_pose(n)[0] for n in world.item_names()}


def moved_items(world: Any, before: dict[str, np.ndarray], delivered_before: set[str]) -> list[str]:
    """Items the attempt moved, the one it delivered first, then by displacement."""
    after = positions(world)
    shift = {n: float(np.linalg.norm(after[n] - p)) for n, p in before.items()}
    moved = sorted((n for n, d in shift.items() if d > MOVED_M), key=lambda n: -shift[n])
    newly = [n for n in moved if n not in delivered_before and world.delivered(n)]
    return newly + [n for n in moved if n not in newly]


def judged(res: AttemptResult, world: Any, moved: list[str]) -> tuple[str, bool, str, str]:
    """(item, delivered, outcome, reason) of an attempt, from the world's state."""
    item = moved[0] if moved else NOTHING
    delivered = item != NOTHING and bool(world.delivered(item))
    outcome, reason = res.outcome.value, res.reason
    if delivered:
        return item, True, "delivered", ""
    if outcome == "delivered":
        dropped = item != NOTHING and world.dropped(item)
        outcome = "dropped" if dropped else "misplaced"
        reason = "the task reported delivery but no item rests in the delivery zone"
    return item, False, outcome, reason


def _pass_over_if_stuck(task: PickAndPlace, res: AttemptResult, moved: list[str]) -> None:
    """An object the far view chose but the attempt could do nothing with (no feasible
    grasp: ``unreachable``; not found again in the near view: ``item_absent``; nothing
    moved) is passed over for the rest of the trial: the next "leftmost" is the next
    object, not the same one again. A grasp that slipped is tried again."""
    where = res.extra.get("target_world")  # set once the far view chose an object
    stuck = res.outcome in (Outcome.UNREACHABLE, Outcome.ITEM_ABSENT)
    if stuck and not moved and where is not None:
        task.skip_targets.append(np.asarray(where, float))


RecordFn = Callable[[AttemptResult, str, bool, str, str, dict[str, Any]], AttemptRecord]


def clear_shelf(
    task: PickAndPlace,
    world: Any,
    *,
    target: str,
    n_items: int,
    record: RecordFn,
) -> list[AttemptRecord]:
    """Run the attempts of one trial; ``record(res, item, delivered, outcome, reason,
    extra)`` makes each attempt's record (the caller adds times, images, frames)."""
    records: list[AttemptRecord] = []
    end = "max_attempts"
    for k in range(1, max_attempts(n_items) + 1):
        before = positions(world)
        delivered_before = {n for n in before if world.delivered(n)}
        res = task.run_item(target)
        moved = moved_items(world, before, delivered_before)
        if saw_nothing(res) and not moved:
            end = "only_passed_over_left" if task.skip_targets else "shelf_empty"
            break
        _pass_over_if_stuck(task, res, moved)
        item, ok, outcome, reason = judged(res, world, moved)
        extra = {"attempt": k, "target": target, "task_outcome": res.outcome.value,
                 "moved": moved}  # fmt: skip
        records.append(record(res, item, ok, outcome, reason, extra))
        if task.halted is not None:
            end = "halted"
            break
    if records:
        last = records[-1]
        records[-1] = dataclasses.replace(last, extra={**last.extra, "trial_end": end})
    return records
