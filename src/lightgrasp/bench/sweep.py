"""Benchmark sweeps: a grid of catalogues x pipelines x seeds x levels, one combined table.

A **cell** is one (catalogue, pipeline, seed, level); a **job** is one trial of a cell
(:class:`~lightgrasp.bench.trial.TrialJob`), run by :mod:`lightgrasp.bench.executor`
serially, on local workers or on Ray. After every finished job the combined results
(``sweep.json``, ``sweep.md``, ``sweep.csv``; ``sweep.png`` at the end) are rewritten
atomically, always in grid order, so any backend and any number of interruptions
(``resume``) end with the same attempts as one serial run. Per-trial logs and images go
to ``OUT/cells/<cell>/``. See docs/scale.md.
"""

from __future__ import annotations

import json
import shlex
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lightgrasp.bench.executor import ExecutorSpec, Job, run_jobs
from lightgrasp.bench.progress import progress_bar
from lightgrasp.bench.records import AttemptRecord, now_iso
from lightgrasp.bench.trial import TrialJob, TrialResult, TrialSetup, run_trial, trial_seed
from lightgrasp.errors import InputError
from lightgrasp.io import atomic_write_bytes

SCHEMA = "lightgrasp.sweep/1"
ORACLE = "oracle"  # the pipeline name that means ground-truth perception
DEFAULT_CATALOGUE = "default"  # the shipped configs/items.yaml
MAX_CELLS = 100_000


@dataclass(frozen=True)
class SweepGrid:
    """The grid: every combination of the four axes, ``trials`` trials per cell."""

    seeds: tuple[int, ...]
    levels: tuple[int, ...]
    pipelines: tuple[str, ...] = (ORACLE,)
    catalogues: tuple[str, ...] = (DEFAULT_CATALOGUE,)
    trials: int = 1
    items: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        for name in ("seeds", "levels", "pipelines", "catalogues"):
            values = getattr(self, name)
            if not values:
                raise InputError(f"sweep grid: {name} must not be empty")
            if len(set(values)) != len(values):
                raise InputError(f"sweep grid: {name} has duplicates: {list(values)}")
        if any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in self.seeds):
            raise InputError(f"sweep grid: seeds must be integers >= 0, got {list(self.seeds)}")
        if any(lv not in (1, 2, 3) for lv in self.levels):
            raise InputError(f"sweep grid: levels must be 1, 2 or 3, got {list(self.levels)}")
        if isinstance(self.trials, bool) or not isinstance(self.trials, int) or self.trials < 1:
            raise InputError(f"sweep grid: trials must be an integer >= 1, got {self.trials!r}")
        if self.items is not None and len(self.levels) != 1:
            raise InputError("sweep grid: items needs exactly one level")
        if len(self.cells()) > MAX_CELLS:
            raise InputError(f"sweep grid: more than {MAX_CELLS} cells")

    def cells(self) -> list[tuple[str, str, int, int]]:
        """(catalogue, pipeline, seed, level) in grid order."""
        return [
            (c, p, s, lv)
            for c in self.catalogues
            for p in self.pipelines
            for s in self.seeds
            for lv in self.levels
        ]

    def to_dict(self) -> dict[str, Any]:
        return {
            "seeds": list(self.seeds),
            "levels": list(self.levels),
            "pipelines": list(self.pipelines),
            "catalogues": list(self.catalogues),
            "trials": self.trials,
            "items": None if self.items is None else list(self.items),
        }


@dataclass(frozen=True)
class SweepConfigs:
    """The configs shared by every cell (the catalogue varies per cell)."""

    robot_cfg: Any
    task_cfg: Any
    world_cfg: Any
    models_dir: Path | None = None
    catalogues: Mapping[str, Any] = field(default_factory=dict)  # label -> ItemCatalogue


def cell_id(cell: tuple[str, str, int, int]) -> str:
    """A file-system-safe name of a cell: ``default_oracle_seed3_level1``."""
    cat, pipe, seed, level = cell
    label = Path(cat).stem if cat != DEFAULT_CATALOGUE else cat
    safe = "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in f"{label}_{pipe}")
    return f"{safe}_seed{seed}_level{level}"


def _setup(cell: tuple[str, str, int, int], grid: SweepGrid, cfg: SweepConfigs) -> TrialSetup:
    cat, pipe, _, _ = cell
    return TrialSetup(
        robot_cfg=cfg.robot_cfg,
        task_cfg=cfg.task_cfg,
        world_cfg=cfg.world_cfg,
        catalogue=cfg.catalogues[cat],
        perception="oracle" if pipe == ORACLE else "model",
        pipeline=None if pipe == ORACLE else pipe,
        models_dir=cfg.models_dir,
        items=grid.items,
    )


def plan_orders(grid: SweepGrid, cfg: SweepConfigs) -> dict[tuple[Any, ...], list[str]]:
    """Job key (catalogue, pipeline, seed, level, trial) -> the trial's items in order."""
    from lightgrasp.sim import make_scene

    orders: dict[tuple[Any, ...], list[str]] = {}
    for cat, pipe, seed, level in grid.cells():
        for trial in range(1, grid.trials + 1):
            scene = make_scene(
                level,
                trial_seed(seed, level, trial),
                cfg.catalogues[cat],
                cfg.world_cfg,
                items=grid.items,
            )
            orders[(cat, pipe, seed, level, trial)] = [p.name for p in scene.items]
    return orders


def _load_done(
    path: Path, grid: SweepGrid, orders: Mapping[tuple[Any, ...], list[str]]
) -> dict[tuple[Any, ...], tuple[AttemptRecord, ...]]:
    """Finished trials of an earlier run of the same grid in ``path`` (sweep.json)."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"{path} is not valid JSON: {exc}") from None
    if doc.get("schema") != SCHEMA:
        raise InputError(f"{path}: expected schema {SCHEMA!r}, got {doc.get('schema')!r}")
    if doc.get("grid") != grid.to_dict():
        raise InputError(f"--resume: {path} was made with another grid: {doc.get('grid')}")
    by_trial: dict[tuple[Any, ...], dict[str, AttemptRecord]] = {}
    for cell in doc.get("cells", []):
        head = (cell["catalogue"], cell["pipeline"], cell["seed"], cell["level"])
        for raw in cell.get("trials", []):
            rec = AttemptRecord.from_dict(raw)
            by_trial.setdefault((*head, rec.trial), {})[rec.item] = rec
    return {
        key: tuple(got[n] for n in orders[key])
        for key, got in by_trial.items()
        if key in orders and set(got) == set(orders[key])
    }


def _write_trial(out: Path, key: tuple[Any, ...], result: TrialResult) -> None:
    from lightgrasp.task import write_jsonl

    folder = out / "cells" / cell_id(key[:4])
    for rel, data in result.files.items():
        atomic_write_bytes(folder / rel, data)
    write_jsonl(folder / "logs" / f"level{key[3]}_trial{key[4]}.jsonl", result.events)


def run_sweep(
    grid: SweepGrid,
    cfg: SweepConfigs,
    out: Path,
    *,
    executor: ExecutorSpec | None = None,
    resume: bool = False,
    show_progress: bool = True,
    argv: Sequence[str] | None = None,
    job_fn: Any = run_trial,
) -> dict[str, Any]:
    """Run every missing trial of ``grid``; returns the sweep.json document.

    ``job_fn`` runs one :class:`TrialJob` (default :func:`run_trial`; a wrapper of it
    injects faults in tests)."""
    from lightgrasp.bench.hardware import hardware_report
    from lightgrasp.bench.sweep_report import sweep_document, write_sweep

    executor = executor or ExecutorSpec()
    missing = [c for c in grid.catalogues if c not in cfg.catalogues]
    if missing:
        raise InputError(f"sweep: no catalogue loaded for {missing}")
    out.mkdir(parents=True, exist_ok=True)
    orders = plan_orders(grid, cfg)
    plan = list(orders)
    path = out / "sweep.json"
    done = _load_done(path, grid, orders) if resume and path.is_file() else {}
    meta = {
        "command": shlex.join(["lightgrasp", *(argv if argv is not None else sys.argv[1:])]),
        "started": now_iso(),
        "finished": None,
        "executor": executor.describe(),
        "hardware": hardware_report(),  # of the driver's machine
    }
    setups = {cell: _setup(cell, grid, cfg) for cell in grid.cells()}
    jobs = [
        Job(key=k, fn=job_fn, arg=TrialJob(setups[k[:4]], k[3], k[4], k[2]))
        for k in plan
        if k not in done
    ]
    total = sum(len(v) for v in orders.values())
    with progress_bar(total, "sweep", enabled=show_progress) as bar:
        if done:
            bar.advance(sum(len(orders[k]) for k in done), status="resumed")
        for job, result in run_jobs(jobs, executor):
            _write_trial(out, job.key, result)
            done[job.key] = result.records
            write_sweep(out, sweep_document(grid, meta, plan, done), plot=False)
            bar.advance(len(result.records), status=f"{cell_id(job.key[:4])} t{job.key[4]}")
    meta["finished"] = now_iso()
    document = sweep_document(grid, meta, plan, done)
    write_sweep(out, document, plot=True)
    return document
