"""``lightgrasp bench sweep``: a grid of benchmark runs -> one combined results table.

    lightgrasp bench sweep --seeds 0-9 --levels all --pipelines oracle,two-stage-crop
                           [--catalogues default,items-b.yaml] [--trials 5]
                           [--grid grid.yaml] [--workers N | --ray [ADDRESS]] [--resume]

The grid (seeds x levels x pipelines x catalogues) comes from the flags or a YAML file
with the same keys (flags win); see docs/scale.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from lightgrasp.cli.executor_args import add_executor_args, executor_from_args
from lightgrasp.errors import InputError

GRID_KEYS = ("seeds", "levels", "pipelines", "catalogues", "trials", "items")

EPILOG = """\
grid YAML (every key optional; flags override):
  seeds: 0-9            # or [0, 1, 5] or "0-4,10"
  levels: [1, 2]        # or all
  pipelines: [oracle, two-stage-crop]   # oracle = ground-truth masks
  catalogues: [default, configs/items-random.yaml]
  trials: 5
examples:
  lightgrasp bench sweep --seeds 100,101 --levels 1 --trials 2 --workers 2 --out runs/sw
  lightgrasp bench sweep --grid grid.yaml --ray 10.0.0.1:6379 --out runs/study"""


def register_sweep(bench: argparse.ArgumentParser) -> None:
    """Add ``sweep`` under the ``bench`` parser."""
    sub = bench.add_subparsers(dest="bench_command", metavar="SUBCOMMAND")
    p = sub.add_parser(
        "sweep",
        help="run a grid of seeds x levels x pipelines x catalogues; one combined table",
        description="Run every trial of a grid as an independent job (serially, on "
        "--workers local processes or on --ray), then write sweep.json / .md / .csv / .png "
        "with per-cell success rates, Wilson 95 % intervals and failures per item.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--grid", type=Path, default=None, metavar="YAML", help="grid YAML (keys as below)"
    )
    p.add_argument(
        "--seeds", default=None, metavar="S", help="base seeds: 0,1,2 or 0-9 (default 0)"
    )
    p.add_argument(
        "--levels", default=None, metavar="L", help="1, 2, 3, a comma list or all (default 1)"
    )
    p.add_argument(
        "--pipelines", default=None, metavar="P", help="oracle and/or model pipelines (oracle)"
    )
    p.add_argument(
        "--catalogues",
        default=None,
        metavar="YAML",
        help="items YAML paths, or default (the shipped one)",
    )
    p.add_argument(
        "--trials", dest="sweep_trials", type=int, default=None, metavar="N", help="per cell (1)"
    )
    p.add_argument(
        "--items", dest="sweep_items", default=None, metavar="A,B", help="item subset (one level)"
    )
    p.add_argument(
        "--out",
        dest="sweep_out",
        type=Path,
        default=Path("runs/sweep"),
        metavar="DIR",
        help="output folder (default runs/sweep)",
    )
    p.add_argument("--resume", dest="sweep_resume", action="store_true", help="skip done jobs")
    p.add_argument(
        "--models", dest="sweep_models", type=Path, default=None, metavar="DIR", help="ONNX dir"
    )
    p.add_argument(
        "--config", dest="sweep_config", type=Path, default=None, metavar="YAML", help="robot YAML"
    )
    p.add_argument("--task-config", dest="sweep_task", type=Path, default=None, metavar="YAML")
    p.add_argument("--world", dest="sweep_world", type=Path, default=None, metavar="YAML")
    p.add_argument("--no-progress", dest="sweep_quiet", action="store_true")
    add_executor_args(p)
    p.set_defaults(func=run)


def parse_seeds(value: Any) -> tuple[int, ...]:
    """``"0-3,7"`` / ``[0, 1]`` / ``5`` -> (0, 1, 2, 3, 7)."""
    if isinstance(value, int) and not isinstance(value, bool):
        value = [value]
    parts = value if isinstance(value, list) else str(value).split(",")
    seeds: list[int] = []
    try:
        for part in parts:
            if isinstance(part, str) and "-" in part.strip()[1:]:
                lo, hi = (int(x) for x in part.split("-", 1))
                if hi < lo:
                    raise ValueError
                seeds.extend(range(lo, hi + 1))
            elif isinstance(part, bool):
                raise ValueError
            else:
                seeds.append(int(part))
    except (TypeError, ValueError):
        raise InputError(f"seeds must be integers or ranges like 0-9, got {value!r}") from None
    return tuple(seeds)


def _names(value: Any, key: str) -> tuple[str, ...]:
    items = value if isinstance(value, list) else str(value).split(",")
    names = tuple(str(v).strip() for v in items if str(v).strip())
    if not names:
        raise InputError(f"{key} must name at least one value")
    return names


def _levels(value: Any) -> tuple[int, ...]:
    from lightgrasp.cli.bench import parse_levels

    if isinstance(value, list):
        value = ",".join(map(str, value))
    return parse_levels(str(value))


def grid_from_args(args: argparse.Namespace) -> Any:  # -> SweepGrid
    from lightgrasp.bench.sweep import SweepGrid
    from lightgrasp.config.loader import load_yaml

    raw: dict[str, Any] = {}
    if args.grid is not None:
        raw = load_yaml(args.grid) or {}
        unknown = sorted(set(raw) - set(GRID_KEYS))
        if unknown:
            raise InputError(f"{args.grid}: unknown keys {unknown}; expected {list(GRID_KEYS)}")
    flags = {
        "seeds": args.seeds,
        "levels": args.levels,
        "pipelines": args.pipelines,
        "catalogues": args.catalogues,
        "trials": args.sweep_trials,
        "items": args.sweep_items,
    }
    raw.update({k: v for k, v in flags.items() if v is not None})
    trials = raw.get("trials", 1)
    if isinstance(trials, bool) or not isinstance(trials, int):
        raise InputError(f"trials must be an integer, got {trials!r}")
    return SweepGrid(
        seeds=parse_seeds(raw.get("seeds", 0)),
        levels=_levels(raw.get("levels", 1)),
        pipelines=_names(raw.get("pipelines", "oracle"), "pipelines"),
        catalogues=_names(raw.get("catalogues", "default"), "catalogues"),
        trials=trials,
        items=_names(raw["items"], "items") if raw.get("items") else None,
    )


def _load_catalogues(grid: Any) -> dict[str, Any]:
    from lightgrasp.bench.sweep import DEFAULT_CATALOGUE
    from lightgrasp.config.items import load_item_catalogue

    cats = {}
    for name in grid.catalogues:
        cats[name] = load_item_catalogue(None if name == DEFAULT_CATALOGUE else Path(name))
        for item in grid.items or ():
            cats[name].get(item)  # unknown names -> InputError
    return cats


def _check_pipelines(grid: Any, models_dir: Path | None) -> None:
    from lightgrasp.bench.sweep import ORACLE
    from lightgrasp.perception.models.files import PIPELINES, require_models

    for pipe in grid.pipelines:
        if pipe == ORACLE:
            continue
        if pipe not in PIPELINES:
            choices = ", ".join(PIPELINES)
            raise InputError(f"unknown pipeline {pipe!r}: expected oracle or {choices}")
        require_models(pipe, models_dir)


def run(args: argparse.Namespace) -> int:
    from lightgrasp.bench.sweep import SweepConfigs, run_sweep
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.config.world import load_world_config

    grid = grid_from_args(args)
    executor = executor_from_args(args)
    _check_pipelines(grid, args.sweep_models)
    cfg = SweepConfigs(
        robot_cfg=load_robot_config(args.sweep_config),
        task_cfg=load_task_config(args.sweep_task),
        world_cfg=load_world_config(args.sweep_world),
        models_dir=args.sweep_models,
        catalogues=_load_catalogues(grid),
    )
    doc = run_sweep(
        grid,
        cfg,
        args.sweep_out,
        executor=executor,
        resume=args.sweep_resume,
        show_progress=not args.sweep_quiet,
    )
    _print(doc, args.sweep_out)
    return 0


def _print(doc: dict[str, Any], out: Path) -> None:
    from rich.console import Console
    from rich.table import Table

    from lightgrasp.bench.report import format_interval, format_success

    table = Table(title="lightgrasp sweep (pooled over seeds)")
    for col in ("catalogue", "pipeline", "level", "success", "95% CI", "failures by item"):
        table.add_column(col)
    for c in doc["pooled"]:
        fails = ", ".join(f"{k} x{v}" for k, v in c["failures_by_item"].items()) or "-"
        table.add_row(
            c["catalogue"],
            c["pipeline"],
            str(c["level"]),
            format_success(c["successes"], c["attempts"], interval=False),
            format_interval(c["success_ci95"]),
            fails,
        )
    Console().print(table)
    print(f"results written to {out}/sweep.json, sweep.md, sweep.csv, sweep.png")
