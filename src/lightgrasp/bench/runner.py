"""The Level 1-3 benchmark in simulation (paper section 2.5).

Each trial builds a fresh simulated world with the shelf arranged from the trial seed,
then the real task clears the shelf item by item (the operator's order: left to
right). Success is decided from the simulator's state (``world.delivered``), never from
the task's own belief. Results are rewritten atomically after every attempt, so an
interrupted run leaves valid files.
"""

from __future__ import annotations

import dataclasses
import json
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lightgrasp.bench.frames import SAVE_FRAMES, save_attempt_frames, write_png
from lightgrasp.bench.progress import progress_bar
from lightgrasp.bench.records import AttemptRecord, BenchMeta, now_iso
from lightgrasp.bench.report import load_results, write_results
from lightgrasp.bench.simtask import build_sim_task
from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.task import TaskConfig
from lightgrasp.errors import InputError
from lightgrasp.task import OraclePerceiver, write_jsonl
from lightgrasp.task.pick import AttemptResult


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


def trial_seed(seed: int, level: int, trial: int) -> int:
    """The scene seed of one trial: distinct per level and trial, stable across runs."""
    return int(seed) * 1000 + int(level) * 100 + int(trial)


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


def _model_facts(perceiver: Any) -> dict[str, Any]:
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


def _record(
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
    from lightgrasp.bench.hardware import PowerMeter, hardware_report, resolve_power
    from lightgrasp.sim import make_scene

    if opts.save_frames not in SAVE_FRAMES:
        raise InputError(
            f"save_frames must be one of {', '.join(SAVE_FRAMES)}: {opts.save_frames!r}"
        )
    perceiver = make_sim_perceiver(
        opts.perception, task_cfg, pipeline=opts.pipeline, models_dir=opts.models_dir
    )
    out = opts.out_dir
    out.mkdir(parents=True, exist_ok=True)
    (out / "logs").mkdir(exist_ok=True)
    records: list[AttemptRecord] = []
    done: set[tuple[int, int, str]] = set()
    results_path = out / "results.json"
    if opts.resume and results_path.is_file():
        records, old_meta = load_results(results_path)
        if old_meta.seed != opts.seed or old_meta.perception != opts.perception:
            raise InputError(
                f"--resume: {results_path} was made with seed {old_meta.seed} and perception "
                f"{old_meta.perception}, not {opts.seed} / {opts.perception}"
            )
        done = {(r.level, r.trial, r.item) for r in records}
    meta = BenchMeta(
        command=shlex.join(["lightgrasp", *(argv if argv is not None else sys.argv[1:])]),
        perception=opts.perception,
        seed=opts.seed,
        levels=opts.levels,
        trials=opts.trials,
        started=now_iso(),
        hardware=hardware_report(),
        power_watts=opts.power_watts,
        extra=_model_facts(perceiver),
    )
    masses = {item.name: item.mass_kg * 1000.0 for item in catalogue.items}

    plan: list[tuple[int, int, Any]] = []
    for level in opts.levels:
        for trial in range(1, opts.trials + 1):
            seed = trial_seed(opts.seed, level, trial)
            scene = make_scene(level, seed, catalogue, world_cfg, items=opts.items)
            plan.append((level, trial, scene))
    total = sum(len(s.items) for _, _, s in plan)
    # Power over the whole run where the machine exposes it (RAPL / nvidia-smi), else the
    # declared --power-watts; the source is stated in the results.
    meter = PowerMeter()
    with meter, progress_bar(total, "benchmark", enabled=opts.show_progress) as bar:
        for level, trial, scene in plan:
            order = [p.name for p in scene.items]  # left to right
            todo = [n for n in order if (level, trial, n) not in done]
            if not todo:
                bar.advance(len(order))
                continue
            if len(todo) != len(order):
                # a partially finished trial is re-run from its start: same seed, same scene
                records = [r for r in records if (r.level, r.trial) != (level, trial)]
            sim = build_sim_task(
                robot_cfg, task_cfg, world_cfg, catalogue, scene, perceiver=perceiver
            )
            world, task, log = sim.world, sim.task, sim.log
            for name in order:
                t0, s0 = time.perf_counter(), world.sim_time
                res = task.run_item(name)
                wall, motion = time.perf_counter() - t0, world.sim_time - s0
                ann = _save_annotation(out, level, name, res) if trial == 1 else None
                rec = _record(level, trial, scene.seed, res, world, wall, motion, ann)
                if opts.save_frames == "all" or (opts.save_frames == "failed" and not rec.success):
                    save_attempt_frames(
                        out / "frames" / f"level{level}_trial{trial}_{name}",
                        res,
                        {"outcome": rec.outcome, "reason": rec.failure_reason, "seed": scene.seed},
                    )
                records.append(rec)
                bar.update(f"L{level} t{trial} {name}: {rec.outcome}")
                bar.advance()
                write_results(out, records, meta, item_masses_g=masses, plots=False)
            write_jsonl(out / "logs" / f"level{level}_trial{trial}.jsonl", log.events)
            sim.close()  # frees the renderers' GL contexts
    watts, source = resolve_power(meter, opts.power_watts)
    meta = dataclasses.replace(meta, finished=now_iso(), power_watts=watts, power_source=source)
    paths = write_results(out, records, meta, item_masses_g=masses, plots=True)
    data = json.loads(Path(paths["json"]).read_text())
    return data
