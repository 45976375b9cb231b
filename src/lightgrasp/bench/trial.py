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
from typing import Any

from lightgrasp.bench.executor import worker_cached
from lightgrasp.bench.frames import save_attempt_frames, write_png
from lightgrasp.bench.records import AttemptRecord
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
    delivered = bool(world.delivered(res.item))
    outcome = res.outcome.value
    reason = res.reason
    if outcome == "delivered" and not delivered:
        outcome = "dropped" if world.dropped(res.item) else "misplaced"
        reason = "the task reported delivery but the item is not resting in the delivery zone"
    grasp: dict[str, Any] = {}
    if res.grasp is not None:
        g = res.grasp
        grasp = {
            "command": [float(x) for x in g.command],
            "object_width_m": float(g.object_width_m),
            "opening_width_m": float(g.opening_width_m),
            "roll_2d_deg": float(g.roll_2d_deg),
            "roll_3d_deg": None if g.roll_3d_deg is None else float(g.roll_3d_deg),
        }
    return AttemptRecord(
        level=level,
        trial=trial,
        item=res.item,
        seed=seed,
        success=delivered,
        outcome=outcome if not delivered else "delivered",
        failure_reason="" if delivered else reason,
        exec_time_s=res.exec_time_s,
        perception_times_s=tuple(res.perception_times_s),
        motion_time_s=motion,
        wall_time_s=wall,
        strategy=res.grasp.strategy if res.grasp else "",
        posture=res.grasp.posture if res.grasp else "",
        grasp=grasp,
        camera_side=res.camera_side or "left",
        annotated_image=annotated,
        extra={"states": res.states},
    )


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
    records: list[AttemptRecord] = []
    with tempfile.TemporaryDirectory(prefix="lightgrasp-trial-") as tmp:
        scratch = Path(tmp)
        sim = build_sim_task(
            s.robot_cfg, s.task_cfg, s.world_cfg, s.catalogue, scene, perceiver=perceiver
        )
        try:
            world, task = sim.world, sim.task
            for name in (p.name for p in scene.items):  # left to right
                t0, s0 = time.perf_counter(), world.sim_time
                res = task.run_item(name)
                wall, motion = time.perf_counter() - t0, world.sim_time - s0
                ann = _save_annotation(scratch, level, name, res) if trial == 1 else None
                rec = make_record(level, trial, scene.seed, res, world, wall, motion, ann)
                if s.save_frames == "all" or (s.save_frames == "failed" and not rec.success):
                    save_attempt_frames(
                        scratch / "frames" / f"level{level}_trial{trial}_{name}",
                        res,
                        {"outcome": rec.outcome, "reason": rec.failure_reason, "seed": scene.seed},
                    )
                records.append(rec)
            events = tuple(sim.log.events)
        finally:
            sim.close()  # frees the renderers' GL contexts
        files = {
            str(p.relative_to(scratch)): p.read_bytes()
            for p in sorted(scratch.rglob("*"))
            if p.is_file()
        }
    return TrialResult(tuple(records), events, files)
