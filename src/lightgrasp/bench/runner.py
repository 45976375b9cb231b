"""The Level 1-3 benchmark in simulation (paper section 2.5).

Each trial (a job, :mod:`lightgrasp.bench.trial`) builds a fresh simulated world with
the shelf arranged from the trial seed, then the real task clears the shelf item by
item (the operator's order: left to right). Success is decided from the simulator's
state (``world.delivered``), never from the task's own belief. Trials run serially, on
local worker processes or on Ray (:mod:`lightgrasp.bench.executor`); results are
rewritten atomically after every finished trial, always in plan order (level, trial),
so an interrupted run leaves valid files and any backend writes the same records.
"""

from __future__ import annotations

import dataclasses
import json
import shlex
import sys
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lightgrasp.bench.executor import ExecutorSpec, Job, clear_worker_cache, run_jobs
from lightgrasp.bench.frames import SAVE_FRAMES
from lightgrasp.bench.progress import progress_bar
from lightgrasp.bench.records import AttemptRecord, BenchMeta, now_iso
from lightgrasp.bench.report import load_results, write_results
from lightgrasp.bench.trial import (
    TrialJob,
    TrialResult,
    TrialSetup,
    cached_perceiver,
    make_sim_perceiver,
    model_facts,
    run_trial,
    trial_seed,
)
from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.task import TaskConfig
from lightgrasp.errors import InputError
from lightgrasp.io import atomic_write_bytes
from lightgrasp.task import write_jsonl

__all__ = ["BenchOptions", "make_sim_perceiver", "run_benchmark", "trial_seed"]


@dataclass(frozen=True)
class BenchOptions:
    levels: tuple[int, ...]
    trials: int
    seed: int
    perception: str
    out_dir: Path
    resume: bool = False
    power_watts: float | None = None
    items: tuple[str, ...] | None = None
    show_progress: bool = True
    pipeline: str | None = None  # --perception model: overrides task.perception.pipeline
    models_dir: Path | None = None
    save_frames: str = "none"  # none | failed | all: the attempts' camera frames
    executor: ExecutorSpec = field(default_factory=ExecutorSpec)
    clear_shelf_target: str | None = None  # --clear-shelf: leftmost / rightmost / nearest


def write_trial_files(out: Path, result: TrialResult, level: int, trial: int) -> None:
    """A finished trial's images / frames and its event log, each written atomically."""
    for rel, data in result.files.items():
        atomic_write_bytes(out / rel, data)
    write_jsonl(out / "logs" / f"level{level}_trial{trial}.jsonl", result.events)


def ordered_records(
    plan: Iterable[tuple[int, int]], done: dict[tuple[int, int], tuple[AttemptRecord, ...]]
) -> list[AttemptRecord]:
    """The finished trials' records in plan order (the serial run's order)."""
    return [r for key in plan for r in done.get(key, ())]


def _resumed(opts: BenchOptions, out: Path) -> list[AttemptRecord]:
    results_path = out / "results.json"
    if not (opts.resume and results_path.is_file()):
        return []
    records, old_meta = load_results(results_path)
    if old_meta.seed != opts.seed or old_meta.perception != opts.perception:
        raise InputError(
            f"--resume: {results_path} was made with seed {old_meta.seed} and perception "
            f"{old_meta.perception}, not {opts.seed} / {opts.perception}"
        )
    old_target = old_meta.extra.get("clear_shelf", {}).get("target")
    if old_target != opts.clear_shelf_target:
        raise InputError(
            f"--resume: {results_path} was made with clear-shelf target {old_target}, "
            f"not {opts.clear_shelf_target}"
        )
    return records


def finished_trials(
    records: Iterable[AttemptRecord],
    orders: dict[tuple[int, int], list[str]],
    *,
    clear_shelf: bool = False,
) -> dict[tuple[int, int], tuple[AttemptRecord, ...]]:
    """Trials whose every item has a record (in scene order); partial trials are dropped:
    they are re-run from their start (same seed, same scene). ``clear_shelf``: a trial
    is finished when its last attempt says how the trial ended (``trial_end``)."""
    if clear_shelf:
        attempts: dict[tuple[int, int], list[AttemptRecord]] = {}
        for r in records:
            attempts.setdefault((r.level, r.trial), []).append(r)
        return {
            key: tuple(rs)
            for key, rs in attempts.items()
            if key in orders and "trial_end" in rs[-1].extra
        }
    by_trial: dict[tuple[int, int], dict[str, AttemptRecord]] = {}
    for r in records:
        by_trial.setdefault((r.level, r.trial), {})[r.item] = r
    return {
        key: tuple(got[n] for n in orders[key])
        for key, got in by_trial.items()
        if key in orders and set(got) == set(orders[key])
    }


def _run_jobs(
    opts: BenchOptions,
    out: Path,
    jobs: list[Job],
    plan: list[tuple[int, int]],
    done: dict[tuple[int, int], tuple[AttemptRecord, ...]],
    orders: dict[tuple[int, int], list[str]],
    meta: BenchMeta,
    masses: dict[str, float],
    meter: Any,
    total: int,
) -> None:
    """Run the jobs; after each finished trial write its files and the results."""
    with meter, progress_bar(total, "benchmark", enabled=opts.show_progress) as bar:
        if done:
            bar.advance(sum(len(orders[k]) for k in done), status="resumed")
        for job, result in run_jobs(jobs, opts.executor):
            level, trial = job.key
            write_trial_files(out, result, level, trial)
            done[job.key] = result.records
            write_results(out, ordered_records(plan, done), meta, item_masses_g=masses, plots=False)
            fails = sum(not r.success for r in result.records)
            bar.advance(len(orders[job.key]), status=f"L{level} t{trial}: {fails} failed")


def run_benchmark(
    opts: BenchOptions,
    *,
    robot_cfg: RobotConfig,
    task_cfg: TaskConfig,
    world_cfg: Any,
    catalogue: Any,
    argv: list[str] | None = None,
) -> dict[str, Any]:
    """Run the benchmark; returns the summary dict written to ``results.json``."""
    from lightgrasp.bench.hardware import PowerMeter, resolve_power

    if opts.save_frames not in SAVE_FRAMES:
        raise InputError(
            f"save_frames must be one of {', '.join(SAVE_FRAMES)}: {opts.save_frames!r}"
        )
    setup = TrialSetup(
        robot_cfg=robot_cfg,
        task_cfg=task_cfg,
        world_cfg=world_cfg,
        catalogue=catalogue,
        perception=opts.perception,
        pipeline=opts.pipeline,
        models_dir=opts.models_dir,
        items=opts.items,
        save_frames=opts.save_frames,
        clear_shelf_target=opts.clear_shelf_target,
    )
    perceiver = cached_perceiver(setup)  # checks the models before any job starts
    out = opts.out_dir
    out.mkdir(parents=True, exist_ok=True)
    (out / "logs").mkdir(exist_ok=True)
    orders = _item_orders(opts, catalogue, world_cfg)
    meta = _bench_meta(opts, perceiver, argv, orders)
    masses = {item.name: item.mass_kg * 1000.0 for item in catalogue.items}
    plan = list(orders)
    clear = opts.clear_shelf_target is not None
    done = finished_trials(_resumed(opts, out), orders, clear_shelf=clear)
    jobs = [
        Job(key=key, fn=run_trial, arg=TrialJob(setup, key[0], key[1], opts.seed))
        for key in plan
        if key not in done
    ]
    total = sum(len(v) for v in orders.values())
    # Power over the whole run where the machine exposes it (RAPL / nvidia-smi), else the
    # declared --power-watts; the source is stated in the results (this machine only).
    meter = PowerMeter()
    try:
        _run_jobs(opts, out, jobs, plan, done, orders, meta, masses, meter, total)
    finally:
        clear_worker_cache()  # the perceiver made above for the meta facts
    watts, source = resolve_power(meter, opts.power_watts)
    meta = dataclasses.replace(meta, finished=now_iso(), power_watts=watts, power_source=source)
    paths = write_results(out, ordered_records(plan, done), meta, item_masses_g=masses, plots=True)
    data = json.loads(Path(paths["json"]).read_text())
    return data


def _bench_meta(
    opts: BenchOptions,
    perceiver: Any,
    argv: list[str] | None,
    orders: dict[tuple[int, int], list[str]],
) -> BenchMeta:
    """The run's facts as they are known before the first trial (with --clear-shelf the
    target and every trial's shelf: what the per-level figures divide by)."""
    from lightgrasp.bench.clear_summary import clear_shelf_meta
    from lightgrasp.bench.hardware import hardware_report

    extra = {**model_facts(perceiver), "executor": opts.executor.describe()}
    if opts.clear_shelf_target is not None:
        extra["clear_shelf"] = clear_shelf_meta(opts.clear_shelf_target, orders)

    return BenchMeta(
        command=shlex.join(["lightgrasp", *(argv if argv is not None else sys.argv[1:])]),
        perception=opts.perception,
        seed=opts.seed,
        levels=opts.levels,
        trials=opts.trials,
        started=now_iso(),
        hardware=hardware_report(),
        power_watts=opts.power_watts,
        extra=extra,
    )


def _item_orders(
    opts: BenchOptions, catalogue: Any, world_cfg: Any
) -> dict[tuple[int, int], list[str]]:
    """(level, trial) -> the names of its scene's items, in the order the task picks them."""
    from lightgrasp.sim import make_scene

    return {
        (lv, t): [
            p.name
            for p in make_scene(
                lv, trial_seed(opts.seed, lv, t), catalogue, world_cfg, items=opts.items
            ).items
        ]
        for lv in opts.levels
        for t in range(1, opts.trials + 1)
    }
