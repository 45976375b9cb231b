"""``lightgrasp bench``: the Level 1-3 pick-and-pack benchmark in simulation."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from lightgrasp.cli.executor_args import add_executor_args, executor_from_args
from lightgrasp.cli.sweep import register_sweep
from lightgrasp.errors import InputError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "bench",
        help="run the Level 1-3 pick-and-pack benchmark in simulation",
        description="Run the paper's grocery benchmark (section 2.5) in the MuJoCo "
        "simulation: each trial re-arranges the shelf from the seed and the robot clears "
        "it; success is decided from the simulator's state. Writes results.json, "
        "results.md, results.csv, a plot and annotated grasp images to --out.",
    )
    _add_trial_args(p)
    _add_perception_args(p)
    _add_items_and_out_args(p)
    _add_configs_and_modes_args(p)
    add_executor_args(p)
    p.set_defaults(func=run)
    register_sweep(p)


def _add_trial_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--level", default="1", help="1, 2, 3 or all (default: 1)")
    p.add_argument("--trials", type=int, default=5, help="trials per level (default: 5)")
    p.add_argument("--seed", type=int, default=0, help="base seed (default: 0)")


def _add_perception_args(p: argparse.ArgumentParser) -> None:
    from lightgrasp.pipelines import PIPELINES, PRECISION_MODES

    p.add_argument(
        "--perception",
        default=None,
        choices=("oracle", "model"),
        help="model: the shipped ONNX detector + segmenter on the rendered frames "
        "(default); oracle: ground-truth masks from the simulator's segmentation render "
        "(the default of --faults)",
    )
    p.add_argument(
        "--pipeline",
        default=None,
        choices=PIPELINES,
        help="--perception model: which pipeline (default: task config perception.pipeline)",
    )
    p.add_argument(
        "--models", type=Path, default=None, help="directory of the ONNX models (default models/)"
    )
    p.add_argument(
        "--precision", choices=PRECISION_MODES, default=None,
        help="model files: fp32, int8 (`lightgrasp quantize`; docs/perception.md) or auto "
        "(each model's faster file here, timed once); "
        "default: task config perception.precision",
    )  # fmt: skip


def _add_items_and_out_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--items", default=None, help="comma-separated subset of the level's items (default: all)"
    )
    p.add_argument(
        "--target",
        default=None,
        metavar="leftmost|rightmost|nearest|NAME",
        help="what each attempt picks: an item by NAME (as --items NAME), or by position "
        "with --clear-shelf (left: world +y, the robot's left as it faces the shelf)",
    )
    p.add_argument(
        "--clear-shelf",
        action="store_true",
        help="each trial picks the --target object (default leftmost) again and again "
        "until no object is seen or after (items + 2) attempts; the simulator says which "
        "item each attempt moved; figures: delivered items / items on the shelf",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("runs/bench"),
        help="output directory (default: runs/bench)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue an interrupted run in --out with the same seed",
    )


def _add_configs_and_modes_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--power-watts",
        type=float,
        default=None,
        help="declared power draw for CSR when the machine exposes none",
    )
    p.add_argument("--config", type=Path, default=None, help="robot YAML (default: shipped)")
    p.add_argument("--task-config", type=Path, default=None, help="task YAML")
    p.add_argument("--world", type=Path, default=None, help="world / site YAML")
    p.add_argument("--catalogue", type=Path, default=None, help="items YAML")
    p.add_argument(
        "--random-items",
        type=int,
        default=None,
        metavar="N",
        help="benchmark N procedural products drawn from --seed (lightgrasp items random) "
        "instead of the catalogue; the catalogue is written to OUT/items.yaml",
    )
    p.add_argument(
        "--faults",
        default=None,
        metavar="all|NAME,...",
        help="run the fault campaign instead: each injected fault on each level "
        "must end in its expected outcome (writes faults.json / faults.md)",
    )
    p.add_argument(
        "--save-frames",
        default="none",
        choices=("none", "failed", "all"),
        help="write each failed (or every) attempt's near view to OUT/frames/: replay "
        "files (RGB, depth .npy, labels), camera JSON, masks (replayable with lightgrasp "
        "detect or as a replay camera); default none",
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def parse_levels(text: str) -> tuple[int, ...]:
    if text == "all":
        return (1, 2, 3)
    try:
        levels = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise InputError(f"--level must be 1, 2, 3, a comma list or all, got {text!r}") from None
    bad = [lv for lv in levels if lv not in (1, 2, 3)]
    if bad or not levels:
        raise InputError(f"--level must be 1, 2, 3, a comma list or all, got {text!r}")
    return levels


def run(args: argparse.Namespace) -> int:
    levels = parse_levels(args.level)
    if args.trials < 1:
        raise InputError(f"--trials must be >= 1, got {args.trials}")
    if args.seed < 0:
        raise InputError(f"--seed must be >= 0, got {args.seed}")
    if args.power_watts is not None and not args.power_watts > 0:
        raise InputError(f"--power-watts must be > 0, got {args.power_watts}")
    robot_cfg, task_cfg, world_cfg, catalogue = _load_configs(args)
    items = _item_subset(args, catalogue, levels)
    clear_target = _clear_shelf_target(args)
    if args.target is not None and clear_target is None:
        items = _named_target(args, catalogue, levels)
    executor = executor_from_args(args)
    if args.faults is not None:
        if executor.ray or executor.workers != 1:
            raise InputError("--faults runs serially: drop --workers / --ray")
        return _run_faults(args, levels, robot_cfg, task_cfg, world_cfg, catalogue)
    if args.perception is None:
        args.perception = "model"
    if args.perception == "model":
        _check_pipeline_for_target(args, clear_target)
    if args.perception == "model":  # check the model files before building anything
        _require_models(args, task_cfg)
    from lightgrasp.bench.runner import BenchOptions, run_benchmark

    opts = BenchOptions(
        levels=levels,
        trials=args.trials,
        seed=args.seed,
        perception=args.perception,
        out_dir=args.out,
        resume=args.resume,
        power_watts=args.power_watts,
        items=items,
        show_progress=not args.no_progress and not args.json,
        pipeline=args.pipeline,
        models_dir=args.models,
        save_frames=args.save_frames,
        executor=executor,
        clear_shelf_target=clear_target,
    )
    data = run_benchmark(
        opts, robot_cfg=robot_cfg, task_cfg=task_cfg, world_cfg=world_cfg, catalogue=catalogue
    )
    _write_families(args.out, levels, show=not args.json)
    summary = data.get("summary", {})
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        _print_summary(data, args.out)
    return 0


def _load_configs(args: argparse.Namespace) -> tuple[Any, Any, Any, Any]:
    """Robot, task (with --precision), world and item catalogue (or --random-items)."""
    from dataclasses import replace

    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.config.world import load_world_config

    robot_cfg = load_robot_config(args.config)
    task_cfg = load_task_config(args.task_config)
    if args.precision is not None:
        perception = replace(task_cfg.perception, precision=args.precision)
        task_cfg = replace(task_cfg, perception=perception)
    world_cfg = load_world_config(args.world)
    catalogue = load_item_catalogue(args.catalogue)
    if args.random_items is not None:
        catalogue = _random_catalogue(args, world_cfg)
    return robot_cfg, task_cfg, world_cfg, catalogue


def _item_subset(
    args: argparse.Namespace, catalogue: Any, levels: tuple[int, ...]
) -> tuple[str, ...] | None:
    """--items: the named items (each in the catalogue), with exactly one --level."""
    if not args.items:
        return None
    items = tuple(s.strip() for s in args.items.split(",") if s.strip())
    for name in items:
        catalogue.get(name)  # unknown names -> InputError
    if len(levels) != 1:
        raise InputError("--items needs exactly one --level")
    return items


def _clear_shelf_target(args: argparse.Namespace) -> str | None:
    """--clear-shelf: its positional target (default leftmost); else None. A named
    --target with --clear-shelf, or a positional one without it, is an InputError."""
    from lightgrasp.task.targets import TARGET_RULES, target_rule

    rules = ", ".join(TARGET_RULES)
    if not args.clear_shelf:
        if args.target is not None and target_rule(args.target) is not None:
            raise InputError(
                f"--target {args.target} picks by position: add --clear-shelf (bench clears "
                "the shelf that way), or name an item"
            )
        return None
    target = args.target or "leftmost"
    if target_rule(target) is None:
        raise InputError(
            f"--clear-shelf picks by position: --target must be one of {rules}, "
            f"not the item name {target!r}"
        )
    if args.items:
        raise InputError("--clear-shelf clears the whole shelf: drop --items")
    if args.faults is not None:
        raise InputError("--clear-shelf does not combine with --faults")
    return target


def _named_target(
    args: argparse.Namespace, catalogue: Any, levels: tuple[int, ...]
) -> tuple[str, ...]:
    """--target NAME: the item, as --items NAME (one level)."""
    from lightgrasp.task.targets import TARGET_RULES

    if args.items:
        raise InputError("give either --target NAME or --items, not both")
    if args.target not in catalogue.names():
        raise InputError(
            f"unknown target {args.target!r}: expected {', '.join(TARGET_RULES)} (with "
            "--clear-shelf) or an item of the catalogue"
        )
    if len(levels) != 1:
        raise InputError("--target NAME needs exactly one --level")
    return (args.target,)


def _check_pipeline_for_target(args: argparse.Namespace, clear_target: str | None) -> None:
    """Positional targets: the object pipeline by default, any promptable one allowed;
    a named target cannot use the object pipeline (it knows no names)."""
    from lightgrasp.pipelines import OBJECTS_PIPELINE, check_pipeline

    if clear_target is not None:
        args.pipeline = args.pipeline or OBJECTS_PIPELINE
        if not check_pipeline(args.pipeline).promptable:
            raise InputError(
                f"--clear-shelf: the {args.pipeline} pipeline cannot segment each object "
                f"(not promptable); use {OBJECTS_PIPELINE}"
            )
    elif args.pipeline == OBJECTS_PIPELINE:
        raise InputError(
            f"the {OBJECTS_PIPELINE} pipeline has one class, 'object': use it with "
            "--clear-shelf (picking by position), not for named items"
        )


def _require_models(args: argparse.Namespace, task_cfg: Any) -> None:
    """The pipeline's model files are installed, or a clear ModelNotInstalledError."""
    from lightgrasp.errors import ModelNotInstalledError
    from lightgrasp.perception.models.files import require_models

    try:
        require_models(
            args.pipeline or task_cfg.perception.pipeline,
            args.models,
            precision=task_cfg.perception.precision,
        )
    except ModelNotInstalledError as exc:
        from lightgrasp.pipelines import MODEL_FILES, OBJECTS_PIPELINE

        if args.pipeline == OBJECTS_PIPELINE:
            raise ModelNotInstalledError(
                f"--clear-shelf --perception model needs the one-class object detector "
                f"{MODEL_FILES['object-detector']} (and its INT8 file for --precision "
                f"int8): {exc}; or use --pipeline two-stage-crop (the item detector, every "
                "detection an object) or --perception oracle"
            ) from None
        raise ModelNotInstalledError(
            f"--perception model: no perception model is installed: {exc}; "
            "or use --perception oracle"
        ) from None


def _random_catalogue(args: argparse.Namespace, world_cfg):  # noqa: ANN202
    """--random-items: a procedural catalogue from --seed, written to OUT/items.yaml.

    Drawn for all three levels whatever --level selects, so one seed is one catalogue."""
    from lightgrasp.config.random_items import random_catalogue
    from lightgrasp.io import atomic_write_text

    if args.catalogue is not None or args.items:
        raise InputError("--random-items draws its own catalogue: drop --catalogue / --items")
    if args.faults is not None:
        raise InputError("--random-items does not combine with --faults")
    row = world_cfg.shelf.row
    rc = random_catalogue(
        args.seed, args.random_items, row_length_m=row.length, min_gap_m=row.min_gap
    )
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "items.yaml", rc.yaml_text())
    return rc.catalogue


def _write_families(out: Path, levels: tuple[int, ...], *, show: bool) -> None:
    """families.json / families.md from the run's results.json (see bench.families)."""
    from lightgrasp.bench.families import families_markdown, write_families
    from lightgrasp.bench.report import load_results

    records, meta = load_results(out / "results.json")
    clear = meta.extra.get("clear_shelf")
    if clear is not None:  # delivered items / items on the shelf, per family
        from lightgrasp.bench.clear_summary import write_clear_shelf

        text = write_clear_shelf(out, records, clear)
        if show:
            print(text, end="")
        return
    summary = write_families(out, records, levels)
    if show:
        print(families_markdown(summary, levels).split("\n", 2)[2], end="")


def _print_summary(data: dict, out: Path) -> None:
    from rich.console import Console
    from rich.table import Table

    from lightgrasp.bench.report import format_interval, format_success

    table = Table(title="lightgrasp benchmark")
    for col in ("level", "item", "success", "95% CI", "mean exec time (ms)", "failures"):
        table.add_column(col)
    for lv, level in sorted(data.get("levels", {}).items()):
        for name, item in level.get("items", {}).items():
            s = item.get("summary", {})
            t = s.get("exec_time_s", {}).get("mean")
            fails = ", ".join(f"{k} x{v}" for k, v in s.get("failure_reasons", {}).items())
            table.add_row(
                str(lv),
                name,
                format_success(s.get("successes", 0), s.get("attempts", 0), interval=False),
                format_interval(s.get("success_ci95")),
                "-" if t is None else f"{t * 1000:.1f}",
                fails,
            )
        ls = level.get("summary", {})
        rate = format_success(ls.get("successes", 0), ls.get("attempts", 0), interval=False)
        table.add_row(str(lv), "[b]all[/b]", rate, format_interval(ls.get("success_ci95")), "", "")
    Console().print(table)
    print(f"results written to {out}/results.json, results.md, results.csv")


def _run_faults(args, levels, robot_cfg, task_cfg, world_cfg, catalogue) -> int:
    from rich.console import Console
    from rich.table import Table

    from lightgrasp.bench.faults import parse_faults, run_fault_campaign

    faults = parse_faults(args.faults)
    if args.perception not in (None, "oracle"):
        raise InputError("--faults runs with --perception oracle")
    args.perception = "oracle"
    results = run_fault_campaign(
        faults,
        levels=levels,
        seed=args.seed,
        out_dir=args.out,
        robot_cfg=robot_cfg,
        task_cfg=task_cfg,
        world_cfg=world_cfg,
        catalogue=catalogue,
        show_progress=not args.no_progress and not args.json,
    )
    ok = all(r.matched for r in results)
    if args.json:
        print(json.dumps([r.to_dict() for r in results], indent=2))
    else:
        table = Table(title="lightgrasp fault campaign")
        for col in ("level", "fault", "expected", "observed", "ok", "cmds", "outside env."):
            table.add_column(col)
        for r in results:
            table.add_row(
                str(r.level),
                r.fault,
                r.expected,
                r.observed,
                "yes" if r.matched else "[red]NO[/red]",
                f"{r.commands_accepted}/{r.commands_refused}",
                str(r.outside_envelope),
            )
        Console().print(table)
        print(
            f"{sum(r.matched for r in results)}/{len(results)} faults matched; "
            f"results in {args.out}/faults.json and faults.md"
        )
    return 0 if ok else 1
