"""``lightgrasp perf``: how long the perception path takes, per stage, on rendered frames.

Frames: for levels 1-3 (scene seed ``--seed``), the far view from the start pose and the
task's aligned near view of up to three items, rendered with ``lightgrasp.sim`` in a
child process (so MuJoCo's memory is not in the measured RSS) and cached in
``~/.cache/lightgrasp/perf`` (``$XDG_CACHE_HOME``) keyed by seed. The frames are cycled
until ``--frames`` timed runs (after ``--warmup`` untimed ones).

Views detect as the task's do. Near views: in a crop around the box where the item's
far-view points project after the base motion. Far views: once where the grasp board's
space (``configs/world.yaml``, up to ``perception.far_search_height_m``) projects, at
the zoom pass's scale; the whole frame (+ the zoom pass on a miss) only when that
finds nothing. ``expected box``: either projection, timed. ``--no-crop``: every view on
the whole frame with the zoom pass when the item is missed (the old path). Each run
says which detector passes it paid for (board, board+full(+zoom), crop, crop+full,
full, full+zoom); the table and the JSON give their counts and medians, per view.

Stages: preprocess (letterbox + blob, both models), detector and segmenter (the forward
passes), postprocess (decode, NMS, masks), prompt (box-prompt choice + mask check),
contours + PCA (``estimate_pose``), depth + transforms (the mask's 3-D points in the
base frame, as the task's detection does), grasp planning (``plan_grasp``). When the
models find nothing (untrained or random weights) the segmenter is prompted with the
ground-truth box and the pose stages use the ground-truth mask, so every stage is timed;
the JSON says how often that happened.

Printed beside the figures: each model's file and precision (``--precision auto``: the
one this machine runs faster), the CPU's family / model and instruction sets, how much
of the spread the machine made (the CPU time stolen by the hypervisor during the runs,
the load average, the same frame's p90 / median) and the targets (median <= 60
ms, p90 <= 1.3x the median, <= 10 ms outside the networks, RSS <= 400 MB; docs/perception.md).
"""

from __future__ import annotations

import argparse
import gc
import json
import resource
import time
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.bench.cpu_noise import cpu_times, load_1min, repeat_spread, steal_pct
from lightgrasp.cli.perf_frames import far_estimates, frames_from, load_frames
from lightgrasp.errors import InputError, NoGraspError, PerceptionError

STAGES = (
    "expected box",
    "preprocess",
    "detector",
    "segmenter",
    "postprocess",
    "prompt",
    "fallback",
    "contours + PCA",
    "depth + transforms",
    "grasp planning",
)
NETWORK = ("detector", "segmenter")
#: The targets for the default pipeline on a 2-core x86 (docs/perception.md, Speed).
TARGETS_MS = {"total": 60.0, "non_network": 10.0}
TARGET_TAIL = 1.3  # total p90 / total median
TARGET_RSS_MB = 400.0


def register(subparsers: Any) -> None:
    from lightgrasp.pipelines import DEFAULT_PIPELINE, PIPELINES, PRECISION_MODES

    p = subparsers.add_parser(
        "perf",
        help="time the perception path per stage on rendered frames",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--frames", type=int, default=50, help="timed runs (default 50, >= 1)")
    p.add_argument("--warmup", type=int, default=3, help="untimed runs first (default 3)")
    p.add_argument(
        "--pipeline",
        choices=PIPELINES,
        default=DEFAULT_PIPELINE,
        help=f"a registered pipeline (default {DEFAULT_PIPELINE}; docs/perception.md)",
    )
    p.add_argument("--models", type=Path, help="directory of the ONNX models")
    p.add_argument(
        "--precision", choices=PRECISION_MODES, default=None,
        help="model files: fp32, int8 (`lightgrasp quantize`; docs/perception.md) or auto "
        "(each model's faster file here, timed once and cached) "
        "(default: the task config's perception.precision)",
    )  # fmt: skip
    p.add_argument("--threads", type=int, default=2, help="onnxruntime threads (default 2)")
    p.add_argument("--seed", type=int, default=0, help="scene seed of the frames")
    p.add_argument("--cache", type=Path, help="frame cache directory")
    p.add_argument(
        "--no-crop", action="store_true",
        help="every view on the whole frame, + the zoom pass on a miss (no expected box "
        "from the far view, no board crop)",
    )  # fmt: skip
    p.add_argument(
        "--compare", metavar="A,B",
        help="time these pipelines on the same frames in one process, interleaved, and "
        "print each one's medians over the last one's (e.g. paper,two-stage-crop)",
    )  # fmt: skip
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def _stats(values: list[float]) -> dict[str, float]:
    v = np.asarray(values) * 1000.0
    return {
        "median_ms": round(float(np.median(v)), 3),
        "p90_ms": round(float(np.percentile(v, 90)), 3),
        "mean_ms": round(float(v.mean()), 3),
    }


def _hints(
    fr: dict[str, Any], space: Any
) -> tuple[tuple[float, ...] | None, tuple[float, ...] | None, float]:
    """The near view's expected box from the far estimate and the far view's search box
    (where the board's ``space`` projects; None without one), timed."""
    from lightgrasp.geometry import invert
    from lightgrasp.perception.far_crop import project_space
    from lightgrasp.perception.near_crop import project_box

    t0 = time.perf_counter()
    if "far_P_base" in fr:
        box = project_box(fr["far_P_base"], fr["cam2base"], fr["K"])
        return box, None, time.perf_counter() - t0
    if space is None or fr["far_index"] >= 0 or "arm2world" not in fr:
        return None, None, 0.0
    world2cam = invert(fr["cam2base"]) @ invert(fr["arm2world"])
    search = project_space(space.lo, space.hi, world2cam, fr["K"])
    return None, search, time.perf_counter() - t0


def _time_frame(
    pipe: Any, fr: dict[str, Any], robot: Any, space: Any = None
) -> tuple[dict[str, float], dict]:
    from lightgrasp.perception import estimate_pose, object_points, plan_grasp
    from lightgrasp.perception.grasp_geometry import column_medians

    gt_mask = fr["gt"] == fr["gt_target"]
    box, search, t_box = _hints(fr, space)
    res = pipe.run(fr["rgb"], fr["item"], depth=fr["depth"], expected_box=box,
                   search_box=search)  # fmt: skip
    t = dict(res.timings_s)
    t["expected box"] = t_box
    used = {
        "detected": res.target is not None,
        "model_mask": res.mask is not None,
        "passes": "+".join(res.passes),
    }
    target_box = None if res.target is None else tuple(res.detections.xyxy[res.target])
    if res.target is None and pipe.promptable and gt_mask.any():
        ys, xs = np.nonzero(gt_mask)
        box = target_box = (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1)
        seg = pipe.segment(fr["rgb"], box, depth=fr["depth"])
        for k, v in seg.timings_s.items():
            t[k] = t.get(k, 0.0) + v
        used["model_mask"] = seg.mask is not None
        res = seg
    mask = res.mask if res.mask is not None else gt_mask
    obstacles = res.obstacles if res.mask is not None else (fr["gt"] > 0) & ~gt_mask
    lo, hi = robot.camera.depth_range_m
    t0 = time.perf_counter()
    pose = estimate_pose(mask)
    t1 = time.perf_counter()
    pts = object_points(pose, fr["depth"], fr["K"], fr["cam2base"], min_depth=lo, max_depth=hi)
    if len(pts):
        column_medians(pts.P_base)  # the item's centre, as the task's detection
    t2 = time.perf_counter()
    try:
        plan_grasp(
            mask,
            fr["depth"],
            fr["K"],
            fr["cam2base"],
            gripper=robot.gripper,
            obstacles=obstacles,
            pose2d=pose,
            points=pts,  # as the task does: one object_points per frame
            min_depth=lo,
            max_depth=hi,
            box_xyxy=target_box,
        )
        used["grasp"] = True
    except (NoGraspError, PerceptionError):
        used["grasp"] = False
    t3 = time.perf_counter()
    t.pop("total", None)
    t.update({"contours + PCA": t1 - t0, "depth + transforms": t2 - t1, "grasp planning": t3 - t2})
    return t, used


def measure(args: argparse.Namespace) -> dict[str, Any]:
    """``--pipeline``'s figures; with ``--compare``, each named pipeline's and their ratio."""
    if args.frames < 1 or args.warmup < 0 or args.threads < 1:
        raise InputError("--frames and --threads must be >= 1, --warmup >= 0")
    names = _compare_names(args.compare) if args.compare else [args.pipeline]
    pipes, cfgs, robot = _open_pipelines(args, names)
    frames = frames_from(load_frames(args.seed, args.cache))
    space = None if args.no_crop else _board_space()
    jobs = [_Job(n, pipes[n], *_job_frames(pipes[n], frames, robot, space)) for n in names]
    # the models, sessions and frames are long-lived: out of the collector's scans, so a
    # collection during a timed run walks only what the run itself allocates
    gc.collect()
    gc.freeze()
    load, before = load_1min(), cpu_times()
    try:
        _time_frames(jobs, robot, args.warmup, args.frames)
    finally:
        gc.unfreeze()
    noise = {"steal_pct": steal_pct(before, cpu_times()), "load_1min": load}
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    results = [_summary(j, cfgs[j.name], args, frames, rss_mb, noise) for j in jobs]
    if not args.compare:
        return results[0]
    return {"compare": names, "pipelines": results, "ratios": _ratios(results),
            "frames": args.frames, "machine": results[0]["machine"]}  # fmt: skip


def _compare_names(text: str) -> list[str]:
    """``--compare A,B[,...]``: two or more distinct registered pipelines."""
    from lightgrasp.pipelines import check_pipeline

    names = [n.strip() for n in text.split(",") if n.strip()]
    if len(names) < 2 or len(set(names)) != len(names):
        raise InputError(f"--compare needs two or more distinct pipelines A,B, got {text!r}")
    for n in names:
        check_pipeline(n)
    return names


def _open_pipelines(
    args: argparse.Namespace, names: list[str]
) -> tuple[dict[str, Any], dict[str, Any], Any]:
    """Each pipeline (its models opened once) and its config; the robot config."""
    from lightgrasp.config import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.perception.pipeline import PerceptionPipeline
    from lightgrasp.perception.settings import pipeline_config

    robot, task = load_robot_config(), load_task_config()
    cfgs = {
        n: pipeline_config(
            task,
            robot,
            pipeline=n,
            models_dir=args.models,
            threads=args.threads,
            precision=args.precision,
        )  # fmt: skip
        for n in names
    }
    return {n: PerceptionPipeline.from_config(c) for n, c in cfgs.items()}, cfgs, robot


class _Job:
    """One pipeline's timed runs: its own copy of the frames (its own far estimates) and
    what its runs measured."""

    def __init__(
        self, name: str, pipe: Any, frames: list[dict[str, Any]], space: Any, far_gt: int
    ) -> None:
        self.name, self.pipe, self.frames, self.space, self.far_gt = (
            name, pipe, frames, space, far_gt,
        )  # fmt: skip
        self.per: dict[str, list[float]] = {}
        self.totals: list[float] = []
        self.non_net: list[float] = []
        self.runs: list[dict[str, Any]] = []
        self.counts = {"detected": 0, "model_mask": 0, "grasp": 0}

    def add(self, i: int, t: dict[str, float], used: dict[str, Any]) -> None:
        for k in STAGES:
            self.per.setdefault(k, []).append(t.get(k, 0.0))
        self.totals.append(sum(t.values()))
        self.non_net.append(sum(v for k, v in t.items() if k not in NETWORK))
        for k in self.counts:
            self.counts[k] += int(bool(used.get(k)))
        fr = self.frames[i]
        view = "near" if fr["far_index"] >= 0 else "far"
        ms = round(self.totals[-1] * 1000.0, 3)
        self.runs.append({"frame": i, "item": fr["item"], "view": view,
                          "passes": used["passes"], "view_passes": f"{view} {used['passes']}",
                          "total_ms": ms})  # fmt: skip


def _job_frames(
    pipe: Any, frames: list[dict[str, Any]], robot: Any, space: Any
) -> tuple[list[dict[str, Any]], Any, int]:
    """The pipeline's copy of the frames with its far estimates (none for a pipeline
    that never crops, or with ``--no-crop``), the board space it detects in, and how many
    far views needed the ground truth."""
    from lightgrasp.config.task import load_task_config

    own = [dict(fr) for fr in frames]
    if space is None or not pipe.crops:
        return own, None, 0
    far_conf = load_task_config().perception.far_detector_confidence
    return own, space, far_estimates(pipe, own, robot, far_conf, space)


def _time_frames(jobs: list[_Job], robot: Any, warmup: int, n_runs: int) -> None:
    """``n_runs`` timed runs of every job after ``warmup`` untimed ones (the frames
    cycle), interleaved: run n times frame n with each pipeline in turn, so a change of
    machine load falls on all of them alike."""
    for n in range(warmup + n_runs):
        for job in jobs:
            i = n % len(job.frames)
            t, used = _time_frame(job.pipe, job.frames[i], robot, job.space)
            if n >= warmup:
                job.add(i, t, used)


def _summary(
    job: _Job,
    cfg: Any,
    args: argparse.Namespace,
    frames: list[dict[str, Any]],
    rss_mb: float,
    noise: dict[str, Any],
) -> dict[str, Any]:
    from importlib import metadata

    from lightgrasp.bench.hardware import hardware_report

    stages = {k: _stats(v) for k, v in job.per.items() if any(v)}
    total, rest = _stats(job.totals), _stats(job.non_net)
    return {
        "pipeline": job.name,
        "precision": cfg.precision,
        "frames": args.frames,
        "distinct_frames": len(frames),
        "image_size": [int(frames[0]["rgb"].shape[1]), int(frames[0]["rgb"].shape[0])],
        "threads": args.threads,
        "onnxruntime": metadata.version("onnxruntime"),
        "models": _model_facts(job.pipe),
        "stages": stages,
        "total": total,
        "non_network": rest,
        "peak_rss_mb": round(rss_mb, 1),  # the process's: every pipeline of a --compare
        "counts": job.counts | {"far_estimate_from_ground_truth": job.far_gt},
        "passes": _group(job.runs, "passes"),
        "views": _group(job.runs, "view"),
        "view_passes": _group(job.runs, "view_passes"),
        "board_crop": job.space is not None,
        "runs": job.runs,
        "targets": _targets(total, rest, rss_mb),
        # how much of the spread the machine made (lightgrasp.bench.cpu_noise)
        "machine_noise": noise
        | {
            "repeat_p90_over_median": repeat_spread(
                [r["frame"] for r in job.runs], [r["total_ms"] for r in job.runs]
            )
        },
        "machine": hardware_report(),
    }


def _ratios(results: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Each pipeline's medians over the last one's (``paper,two-stage-crop``: how many
    times the paper's configuration costs ours)."""
    ref = results[-1]

    def over(r: dict[str, Any], key: str) -> float:
        a, b = r[key]["median_ms"], ref[key]["median_ms"]
        return round(a / b, 2) if b > 0 else float("nan")

    out = {}
    for r in results[:-1]:
        nets = {k: r["stages"].get(k, {"median_ms": 0.0})["median_ms"] for k in NETWORK}
        ref_nets = {k: ref["stages"].get(k, {"median_ms": 0.0})["median_ms"] for k in NETWORK}
        net = sum(nets.values()) / max(sum(ref_nets.values()), 1e-9)
        out[f"{r['pipeline']} / {ref['pipeline']}"] = {
            "total_median": over(r, "total"),
            "total_p90": round(r["total"]["p90_ms"] / ref["total"]["p90_ms"], 2),
            "networks_median": round(net, 2),
            "non_network_median": over(r, "non_network"),
        }
    return out


def _board_space() -> Any:
    """The grasp board's space the task's far view detects in (None: the task config
    turns it off)."""
    from lightgrasp.config.task import load_task_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.task.site import site_from_world

    site = site_from_world(load_world_config())
    return site.far_space(load_task_config().perception.far_search_height_m)


def _group(runs: list[dict[str, Any]], key: str) -> dict[str, Any]:
    """The runs by ``key`` (passes or view): how many, and their total times."""
    out: dict[str, Any] = {}
    for name in sorted({r[key] for r in runs}):
        ms = [r["total_ms"] / 1000.0 for r in runs if r[key] == name]
        out[name] = {"runs": len(ms), **_stats(ms)}
    return out


def _model_facts(pipe: Any) -> dict[str, Any]:
    """File, size, input size and class count of each network the pipeline holds."""
    models = {}
    for role in ("detector", "segmenter", "one_stage"):
        m = getattr(pipe, role)
        if m is not None:
            p = Path(m.info.path)
            models[role] = {
                "path": str(p),
                "size_mb": round(p.stat().st_size / 1e6, 2),
                "input_hw": list(m.input_size),
                "classes": len(m.class_names),
                "providers": list(m.info.providers),  # the first runs what it can
                # `lightgrasp quantize` marks its files; anything else runs as exported
                "precision": m.info.metadata.get("precision", "fp32"),
            }
    return models


def _targets(total: dict[str, Any], rest: dict[str, Any], rss_mb: float) -> dict[str, Any]:
    """Each target (an upper bound) with whether this run met it."""
    tail = total["p90_ms"] / total["median_ms"] if total["median_ms"] > 0 else float("inf")
    return {
        "total_median_ms": [TARGETS_MS["total"], total["median_ms"] <= TARGETS_MS["total"]],
        "total_p90_over_median": [TARGET_TAIL, tail <= TARGET_TAIL],
        "non_network_median_ms": [
            TARGETS_MS["non_network"],
            rest["median_ms"] <= TARGETS_MS["non_network"],
        ],
        "peak_rss_mb": [TARGET_RSS_MB, rss_mb <= TARGET_RSS_MB],
    }


def _print_table(r: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    m = r["machine"]
    title = (
        f"lightgrasp perf: {r['pipeline']}, {r['frames']} runs over "
        f"{r['distinct_frames']} frames {r['image_size'][0]}x{r['image_size'][1]}"
    )
    table = Table(title=title)
    for col in ("stage", "median (ms)", "p90 (ms)", "mean (ms)"):
        table.add_column(col, justify="left" if col == "stage" else "right")
    rows = [
        *r["stages"].items(),
        ("[b]outside the networks[/b]", r["non_network"]),
        ("[b]total[/b]", r["total"]),
    ]
    for name, s in rows:
        table.add_row(name, f"{s['median_ms']:.2f}", f"{s['p90_ms']:.2f}", f"{s['mean_ms']:.2f}")
    con = Console()
    con.print(table)
    c = r["counts"]
    con.print(
        f"peak RSS {r['peak_rss_mb']:.0f} MB; onnxruntime {r['onnxruntime']}, "
        f"{r['threads']} threads; CPU {m['cpu_model']} ({m['cpu_id'] or 'id unknown'}; "
        f"{', '.join(m['cpu_isa']) or 'no AVX2'}; {m['cpu_logical_cores']} logical cores, "
        f"affinity {m['cpu_affinity']})"
    )
    con.print(
        f"item detected in {c['detected']}/{r['frames']} runs, model mask in "
        f"{c['model_mask']}/{r['frames']} (else the ground-truth box / mask stood in), "
        f"grasp found in {c['grasp']}/{r['frames']}"
    )
    for role, info in r["models"].items():
        on = ", ".join(info["providers"])
        con.print(
            f"{role}: {info['path']} ({info['precision']}, {info['size_mb']} MB, input "
            f"{info['input_hw']}) on {on}"
        )
    con.print(_groups_table(r))
    n = r["machine_noise"]
    tail = f"{r['total']['p90_ms'] / max(r['total']['median_ms'], 1e-9):.2f}"
    con.print(
        f"machine noise: steal {_or_dash(n['steal_pct'], '%')} of the CPU time, load "
        f"{_or_dash(n['load_1min'])} at the start; the same frame's p90 / median "
        f"{_or_dash(n['repeat_p90_over_median'], 'x')} (all runs: {tail}x)"
    )
    ok = ", ".join(f"{k} <= {v[0]:g}: {'yes' if v[1] else 'NO'}" for k, v in r["targets"].items())
    con.print(f"targets: {ok}")


def _or_dash(v: float | None, unit: str = "") -> str:
    return "-" if v is None else f"{v:g}{unit}"


def _groups_table(r: dict[str, Any]) -> Any:
    """Runs by view and by the detector passes they paid for, with their totals."""
    from rich.table import Table

    table = Table(title="total per run, by view and by detector passes")
    for col in ("runs of", "runs", "median (ms)", "p90 (ms)"):
        table.add_column(col, justify="left" if col == "runs of" else "right")
    groups = (("view", r["views"]), ("passes", r["passes"]), ("", r["view_passes"]))
    for label, group in groups:
        for name, s in group.items():
            table.add_row(f"{label} {name}".strip(), str(s["runs"]), f"{s['median_ms']:.2f}",
                          f"{s['p90_ms']:.2f}")  # fmt: skip
    return table


def _print_compare(r: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    con = Console()
    for one in r["pipelines"]:
        _print_table(one)
    table = Table(title=f"lightgrasp perf --compare, {r['frames']} runs each, interleaved")
    for col in ("pipeline", "total median (ms)", "total p90 (ms)", "networks (ms)",
                "outside the networks (ms)", "inputs"):  # fmt: skip
        table.add_column(col, justify="left" if col in ("pipeline", "inputs") else "right")
    for one in r["pipelines"]:
        nets = sum(one["stages"].get(k, {"median_ms": 0.0})["median_ms"] for k in NETWORK)
        inputs = ", ".join(
            f"{role} {'x'.join(map(str, m['input_hw']))}" for role, m in one["models"].items()
        )
        table.add_row(one["pipeline"], f"{one['total']['median_ms']:.1f}",
                      f"{one['total']['p90_ms']:.1f}", f"{nets:.1f}",
                      f"{one['non_network']['median_ms']:.1f}", inputs)  # fmt: skip
    con.print(table)
    for pair, q in r["ratios"].items():
        con.print(
            f"[b]{pair}[/b]: total median {q['total_median']:.2f}x, p90 {q['total_p90']:.2f}x, "
            f"networks {q['networks_median']:.2f}x, outside the networks "
            f"{q['non_network_median']:.2f}x"
        )


def run(args: argparse.Namespace) -> int:
    result = measure(args)
    if args.json:
        print(json.dumps(result, indent=2))
    elif "compare" in result:
        _print_compare(result)
    else:
        _print_table(result)
    return 0
