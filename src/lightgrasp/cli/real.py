"""``lightgrasp pick`` and ``lightgrasp pack``: the task on the real robot (or a dry run).

The run itself (devices from ``configs/robot-real.yaml``, the dry run, the perceivers)
lives in :mod:`lightgrasp.task.real`; this module is its command line.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from lightgrasp.errors import InputError
from lightgrasp.task.outcomes import Outcome
from lightgrasp.task.pick import AttemptResult
from lightgrasp.task.real import (
    build_run,
    confirm,
    enable,
    halt,
    plan_lines,
    prepare,
    read_order,
    result_summary,
    run_item,
)
from lightgrasp.task.targets import TARGET_RULES, target_rule

TARGET_NOTE = "left = world +y, the robot's left as it faces the shelf"


def register(sub: argparse._SubParsersAction) -> None:
    for name, what in (("pick", "one item"), ("pack", "an order of items")):
        p = sub.add_parser(
            name,
            help=f"pick and place {what} on the real robot (--dry-run: print, do not move)",
            description=f"Run the pick-and-place task for {what} on the hardware named by "
            "--config. --dry-run prints every command (UR moveJ / moveL with poses and "
            "joints, Robotiq SET lines, MiR missions) over a replay camera and moves nothing.",
        )
        p.add_argument("--config", type=Path, default=None, help="hardware YAML "
                       "(default: configs/robot-real.yaml)")  # fmt: skip
        if name == "pick":
            what_ = p.add_mutually_exclusive_group(required=True)
            what_.add_argument("--item", help="item name (configs/items.yaml)")
            what_.add_argument(
                "--target",
                metavar="leftmost|rightmost|nearest|NAME",
                help="pick by position: the leftmost / rightmost object on the grasp "
                "board (left: as the robot faces the shelf), or the nearest one; a NAME "
                "is --item NAME",
            )
        else:
            p.add_argument(
                "--order", type=Path, required=True, help="YAML / JSON list of items, or one a line"
            )
        p.add_argument("--dry-run", action="store_true", help="plan and print, move nothing")
        p.add_argument("--yes", action="store_true", help="do not ask for the typed 'yes' "
                       "before the robot moves (the plan is still printed)")  # fmt: skip
        p.add_argument("--replay", type=Path, default=None, help="replay folder for the camera")
        p.add_argument(
            "--perception",
            choices=("auto", "model", "mask_files"),
            default=None,
            help="override perception.kind of the hardware YAML",
        )
        p.add_argument("--log", type=Path, default=None, help="write the event log (JSON lines)")
        p.add_argument("--json", action="store_true", help="print the results as JSON "
                       "(commands then go to stderr)")  # fmt: skip
        p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lightgrasp.task import write_jsonl

    items = _pick_items(args)
    rule = target_rule(items[0]) if args.command == "pick" else None
    stream = sys.stderr if args.json else sys.stdout
    session = build_run(
        args.config,
        dry_run=args.dry_run,
        replay=args.replay,
        stream=stream,
        perception=args.perception,
        objects=rule is not None,
    )
    _check_names(args, items, session.catalogue)
    if rule is not None:
        print(f"plan: target: the {rule} object on the grasp board ({TARGET_NOTE})",
              file=stream, flush=True)  # fmt: skip
    results: list[AttemptResult] = []
    try:
        if not args.dry_run:
            for line in plan_lines(session):
                print(f"plan: {line}", file=stream, flush=True)
            if not args.yes and not confirm("type 'yes' to enable the robot: ", stream=stream):
                print("not confirmed: nothing was sent to the robot", file=stream, flush=True)
                return 1
            enable(session)
        try:
            prepare(session)
            for item in items:
                res = run_item(session, item)
                results.append(res)
                if session.task.halted is not None:
                    break
        except KeyboardInterrupt:
            halt(session, "operator interrupt (Ctrl-C)", source="cli")
            raise
    finally:
        session.close()
        if args.log is not None:
            write_jsonl(args.log, session.log.events)
    summaries = [result_summary(r) for r in results]
    if args.json:
        print(json.dumps({"dry_run": args.dry_run, "results": summaries}, indent=2))
    else:
        n = len(session.printer.lines)
        print(f"{'dry run: ' if args.dry_run else ''}{n} commands; " + "; ".join(
            f"{s['item']}: {s['outcome']}" for s in summaries))  # fmt: skip
    return 0 if results and all(r.outcome is Outcome.DELIVERED for r in results) else 1


def _pick_items(args: argparse.Namespace) -> list[str]:
    """``pick``: the item (``--item``, or ``--target NAME``) or the positional target;
    ``pack``: the order file's items (names only)."""
    if args.command != "pick":
        items = read_order(args.order)
        bad = [i for i in items if target_rule(i) is not None]
        if bad:
            raise InputError(f"an order names items, not positions: {', '.join(bad)}")
        return items
    target = args.item if args.item is not None else args.target
    if args.item is not None and target_rule(target) is not None:
        raise InputError(f"--item {target}: a position is --target {target}")
    return [target]


def _check_names(args: argparse.Namespace, items: list[str], catalogue: object) -> None:
    """Unknown names -> InputError before anything moves (``--target``: say the choices)."""
    for item in items:
        if target_rule(item) is not None:
            continue
        if getattr(args, "target", None) is not None and item not in catalogue.names():  # type: ignore[attr-defined]
            raise InputError(
                f"unknown target {item!r}: expected {', '.join(TARGET_RULES)} or an item "
                "of the catalogue"
            )
        catalogue.get(item)  # type: ignore[attr-defined]
