"""One benchmark trial as a job: a fresh world arranged from the trial seed, cleared by
the real task item by item (left to right), judged by the simulator's state.

:func:`run_trial` depends only on its :class:`TrialJob` (configs, perception, level,
trial, base seed), so it gives the same attempts in any process or on any Ray node.
Images and frames are written to a private temporary folder and returned as bytes
(``TrialResult.files``, paths relative to the run's output folder): the driver writes
them, so a worker on another machine needs no shared disk and a killed worker leaves
no half-written file.
"""

from __future__ import annotations

import pickle
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeGuard

from lightgrasp.bench.executor import worker_cached
from lightgrasp.bench.frames import save_attempt_frames, write_png
from lightgrasp.bench.records import OUTCOMES, AttemptRecord, Outcome
from lightgrasp.config.items import ItemCatalogue
from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.task import TaskConfig
from lightgrasp.errors import InputError
from lightgrasp.task import OraclePerceiver
from lightgrasp.task.pick import AttemptResult


def trial_seed(seed: int, level: int, trial: int) -> int:
    """The scene seed of one trial: distinct per level and trial, stable across runs."""
    return int(seed) * 1000 + int(level) * 100 + int(trial)


@dataclass(frozen=True)
class TrialSetup:
    """Everything a trial needs besides its level, trial number and seed."""

    robot_cfg: RobotConfig
    task_cfg: TaskConfig
    world_cfg: Any
    catalogue: ItemCatalogue
    perception: str = "oracle"
    pipeline: str | None = None
    models_dir: Path | None = None
    items: tuple[str, ...] | None = None
    save_frames: str = "none"
    # bench --clear-shelf: every attempt picks this positional target (leftmost ...)
    # until the shelf looks empty (bench.clear_shelf); None: each item by name
    clear_shelf_target: str | None = None


@dataclass(frozen=True)
class TrialJob:
    setup: TrialSetup
    level: int
    trial: int
    seed: int  # the base seed; the scene seed is trial_seed(seed, level, trial)


@dataclass(frozen=True)
class TrialResult:
    records: tuple[AttemptRecord, ...]
    events: tuple[dict[str, Any], ...]
    files: dict[str, bytes] = field(default_factory=dict)


def make_sim_perceiver(
    name: str,
    task_cfg: TaskConfig,
    *,
    pipeline: str | None = None,
    models_dir: Path | None = None,
) -> Any:
    if name == "oracle":
        return OraclePerceiver(min_pixels=task_cfg.perception.min_mask_pixels)
    if name == "model":  # missing model files: ModelNotInstalledError naming the path
        from lightgrasp.task.model_perceiver import ModelPerceiver

        return ModelPerceiver.from_task_config(task_cfg, pipeline=pipeline, models_dir=models_dir)
    raise InputError(f"unknown perception {name!r}: expected oracle or model")


def cached_perceiver(setup: TrialSetup) -> Any:
    """This process's perceiver for ``setup`` (ONNX sessions are loaded once per worker)."""
    key = (
        "perceiver",
        setup.perception,
        setup.pipeline,
        str(setup.models_dir),
        pickle.dumps(setup.task_cfg),
    )
    return worker_cached(
        key,
        lambda: make_sim_perceiver(
            setup.perception,
            setup.task_cfg,
            pipeline=setup.pipeline,
            models_dir=setup.models_dir,
        ),
    )


def model_facts(perceiver: Any) -> dict[str, Any]:
    """Which pipeline and ONNX files a model perceiver runs (empty for the oracle)."""
    pipe = getattr(perceiver, "pipeline", None)
    if pipe is None:
        return {}
    from lightgrasp.io import sha256_file

    models = {}
    for role in ("detector", "segmenter", "one_stage"):
        m = getattr(pipe, role, None)
        path = getattr(m, "path", None)
        if path is not None:
            models[role] = {"file": Path(path).name, "sha256": sha256_file(path)[:16]}
    return {"pipeline": pipe.pipeline, "models": models}


def _is_outcome(name: str) -> TypeGuard[Outcome]:
    return name in OUTCOMES


def make_record(
    level: int,
    trial: int,
    seed: int,
    res: AttemptResult,
    world: Any,
    wall: float,
    motion: float,
    annotated: str | None,
) -> AttemptRecord:
    """The record of a named item's attempt: delivered when the simulator says so."""
    delivered = bool(world.delivered(res.item))
    outcome, reason = res.outcome.value, res.reason
    if outcome == "delivered" and not delivered:
        outcome = "dropped" if world.dropped(res.item) else "misplaced"
        reason = "the task reported delivery but the item is not resting in the delivery zone"
    judged = Judged(res.item, delivered, outcome, reason)
    return attempt_record(level, trial, seed, res, judged, wall, motion, annotated)


@dataclass(frozen=True)
class Judged:
    """What the simulator says an attempt did: the item, delivered or not, the outcome."""

    item: str
    delivered: bool
    outcome: str
    reason: str
    extra: dict[str, Any] = field(default_factory=dict)


def attempt_record(
    level: int,
    trial: int,
    seed: int,
    res: AttemptResult,
    judged: Judged,
    wall: float,
    motion: float,
    annotated: str | None,
) -> AttemptRecord:
    outcome = "delivered" if judged.delivered else judged.outcome
    if not _is_outcome(outcome):
        raise InputError(f"attempt outcome {outcome!r} is not one of {', '.join(OUTCOMES)}")
    return AttemptRecord(
        level=level,
        trial=trial,
        item=judged.item,
        seed=seed,
        success=judged.delivered,
        outcome=outcome,
        failure_reason="" if judged.delivered else judged.reason,
        exec_time_s=res.exec_time_s,
        perception_times_s=tuple(res.perception_times_s),
        motion_time_s=motion,
        wall_time_s=wall,
        strategy=res.grasp.strategy if res.grasp else "",
        posture=res.grasp.posture if res.grasp else "",
        grasp=_grasp_fields(res),
        camera_side=res.camera_side or "left",
        annotated_image=annotated,
        extra={"states": res.states, **judged.extra},
    )


def _grasp_fields(res: AttemptResult) -> dict[str, Any]:
    if res.grasp is None:
        return {}
    g = res.grasp
    return {
        "command": [float(x) for x in g.command],
        "object_width_m": float(g.object_width_m),
        "opening_width_m": float(g.opening_width_m),
        "roll_2d_deg": float(g.roll_2d_deg),
        "roll_3d_deg": None if g.roll_3d_deg is None else float(g.roll_3d_deg),
    }


def _save_annotation(out_dir: Path, level: int, item: str, res: AttemptResult) -> str | None:
    """The paper's figure 19/20 view: near frame with contour, PCA axes and grasp."""
    from lightgrasp.task.real import annotated_image

    img = annotated_image(res)
    if img is None:
        return None
    rel = Path("images") / f"level{level}_{item}.png"
    return str(rel) if write_png(out_dir / rel, img) else None


def run_trial(job: TrialJob) -> TrialResult:
    """Run one trial in a fresh world; the job function of every backend."""
    from lightgrasp.bench.simtask import build_sim_task
    from lightgrasp.sim import make_scene

    s, level, trial = job.setup, job.level, job.trial
    seed = trial_seed(job.seed, level, trial)
    scene = make_scene(level, seed, s.catalogue, s.world_cfg, items=s.items)
    perceiver = cached_perceiver(s)
    with tempfile.TemporaryDirectory(prefix="lightgrasp-trial-") as tmp:
        scratch = Path(tmp)
        sim = build_sim_task(
            s.robot_cfg, s.task_cfg, s.world_cfg, s.catalogue, scene, perceiver=perceiver
        )
        try:
            ctx = _TrialContext(s, level, trial, scene.seed, sim.world, scratch)
            if s.clear_shelf_target is not None:
                records = _clear_shelf_trial(ctx, sim.task, len(scene.items))
            else:
                records = [ctx.attempt(sim.task, p.name) for p in scene.items]  # left to right
            events = tuple(sim.log.events)
        finally:
            sim.close()  # frees the renderers' GL contexts
        files = {
            str(p.relative_to(scratch)): p.read_bytes()
            for p in sorted(scratch.rglob("*"))
            if p.is_file()
        }
    return TrialResult(tuple(records), events, files)


@dataclass(frozen=True)
class _TrialContext:
    """One trial's facts and its scratch folder: runs and records its attempts."""

    setup: TrialSetup
    level: int
    trial: int
    seed: int  # the scene seed
    world: Any
    scratch: Path

    def attempt(self, task: Any, name: str) -> AttemptRecord:
        """A named item's attempt, judged by the world."""
        t0, s0 = time.perf_counter(), self.world.sim_time
        res = task.run_item(name)
        wall, motion = time.perf_counter() - t0, self.world.sim_time - s0
        ann = self.annotation(name, res)
        rec = make_record(self.level, self.trial, self.seed, res, self.world, wall, motion, ann)
        self.frames(name, res, rec)
        return rec

    def annotation(self, name: str, res: AttemptResult) -> str | None:
        return _save_annotation(self.scratch, self.level, name, res) if self.trial == 1 else None

    def frames(self, name: str, res: AttemptResult, rec: AttemptRecord) -> None:
        mode = self.setup.save_frames
        if mode == "all" or (mode == "failed" and not rec.success):
            save_attempt_frames(
                self.scratch / "frames" / f"level{self.level}_trial{self.trial}_{name}",
                res,
                {"outcome": rec.outcome, "reason": rec.failure_reason, "seed": self.seed},
            )


def _clear_shelf_trial(ctx: _TrialContext, task: Any, n_items: int) -> list[AttemptRecord]:
    """bench --clear-shelf: the positional target until the shelf looks empty."""
    from lightgrasp.bench.clear_shelf import clear_shelf

    clock = {"t": time.perf_counter(), "s": ctx.world.sim_time}

    def record(res: AttemptResult, item: str, ok: bool, outcome: str, reason: str,
               extra: dict[str, Any]) -> AttemptRecord:  # fmt: skip
        wall, motion = time.perf_counter() - clock["t"], ctx.world.sim_time - clock["s"]
        k = int(extra["attempt"])
        ann = ctx.annotation(f"{k:02d}_{item}", res)
        judged = Judged(item, ok, outcome, reason, extra)
        rec = attempt_record(ctx.level, ctx.trial, ctx.seed, res, judged, wall, motion, ann)
        ctx.frames(f"{k:02d}_{item}", res, rec)
        clock["t"], clock["s"] = time.perf_counter(), ctx.world.sim_time
        return rec

    target = ctx.setup.clear_shelf_target
    assert target is not None
    return clear_shelf(task, ctx.world, target=target, n_items=n_items, record=record)
