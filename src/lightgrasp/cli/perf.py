"""``lightgrasp perf``: how long the perception path takes, per stage, on rendered frames.

Frames: for levels 1-3 (scene seed ``--seed``), the far view from the start pose and the
task's aligned near view of up to three items, rendered with ``lightgrasp.sim`` in a
child process (so MuJoCo's memory is not in the measured RSS) and cached in
``~/.cache/lightgrasp/perf`` (``$XDG_CACHE_HOME``) keyed by seed. The frames are cycled
until ``--frames`` timed runs (after ``--warmup`` untimed ones).

Stages: preprocess (letterbox + blob, both models), detector and segmenter (the forward
passes), postprocess (decode, NMS, masks), prompt (box-prompt choice + mask check),
contours + PCA (``estimate_pose``), depth + transforms (the mask's 3-D points in the
base frame, as the task's detection does), grasp planning (``plan_grasp``). When the
models find nothing (untrained or random weights) the segmenter is prompted with the
ground-truth box and the pose stages use the ground-truth mask, so every stage is timed;
the JSON says how often that happened.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import time
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.errors import InputError, NoGraspError, PerceptionError

CACHE_VERSION = 1
STAGES = (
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
TARGETS_MS = {"total": 100.0, "non_network": 10.0}
TARGET_RSS_MB = 400.0


def register(subparsers: Any) -> None:
    from lightgrasp.pipelines import DEFAULT_PIPELINE, PIPELINES, PRECISIONS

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
        "--precision", choices=PRECISIONS, default=None,
        help="model files: fp32 or int8 (`lightgrasp quantize`; docs/perception.md) "
        "(default: the task config's perception.precision)",
    )  # fmt: skip
    p.add_argument("--threads", type=int, default=2, help="onnxruntime threads (default 2)")
    p.add_argument("--seed", type=int, default=0, help="scene seed of the frames")
    p.add_argument("--cache", type=Path, help="frame cache directory")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def cache_dir(override: Path | None = None) -> Path:
    if override is not None:
        return override
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "lightgrasp" / "perf"


def render_frames(path: Path, seed: int) -> None:
    """Render the perf frames and save them to ``path`` (.npz). Needs the sim extra."""
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.errors import LightgraspError
    from lightgrasp.kinematics import arm_from_config
    from lightgrasp.sim import SimWorld, make_scene
    from lightgrasp.task.geometry import aligned_near_view
    from lightgrasp.task.site import site_from_world

    rc, tc, wc, cat = (
        load_robot_config(),
        load_task_config(),
        load_world_config(),
        load_item_catalogue(),
    )
    site, arm_model = site_from_world(wc), arm_from_config(rc.arm)
    keys = ("rgb", "depth", "cam2base", "K", "item", "gt", "gt_target")
    out: dict[str, list[Any]] = {k: [] for k in keys}
    for level in (1, 2, 3):
        scene = make_scene(level, seed, cat, wc)
        with SimWorld(rc, wc, cat, scene, q_init=site.observe_q_array) as w:
            views: list[tuple[np.ndarray | None, str]] = [(None, n) for n in scene.names()[:1]]
            views += [(np.zeros(1), n) for n in scene.names()[:3]]
            for near, name in views:
                if near is not None:
                    lo, hi = w.item_bounds(name)
                    try:  # the task's aligned near view of the item
                        view = aligned_near_view(
                            0.5 * (lo + hi),
                            shelf_yaw=site.shelf_yaw,
                            alignment=tc.alignment,
                            robot_cfg=rc,
                            model=arm_model,
                            q_near=site.observe_q_array,
                            dy=0.0,
                        )
                    except LightgraspError:  # no near view of this item: skip it
                        continue
                    w.set_robot_pose(view.base, view.q)
                f = w.camera.capture("left")
                gt = f.ground_truth
                ids = [k for k, v in gt.names.items() if v == name] if gt else []
                k = f.intrinsics
                out["rgb"].append(f.rgb)
                out["depth"].append(f.depth.astype(np.float32))
                out["cam2base"].append(w.arm.flange_pose() @ f.cam2flange)
                out["K"].append([k.fx, k.fy, k.cx, k.cy, k.width, k.height])
                out["item"].append(name)
                out["gt"].append(gt.instance_ids if gt else np.zeros(f.depth.shape, np.int32))
                out["gt_target"].append(ids[0] if ids else -1)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, **{k: np.asarray(v) for k, v in out.items()})  # type: ignore[arg-type]
    tmp.replace(path)


def load_frames(seed: int, cache: Path | None = None) -> dict[str, np.ndarray]:
    path = cache_dir(cache) / f"frames-v{CACHE_VERSION}-seed{seed}.npz"
    if not path.is_file():
        import multiprocessing as mp

        try:
            import mujoco  # noqa: F401
        except ImportError as exc:
            raise InputError(
                "lightgrasp perf renders its frames with the sim extra "
                "(pip install 'lightgrasp[sim]')"
            ) from exc
        proc = mp.get_context("spawn").Process(target=render_frames, args=(path, seed))
        proc.start()
        proc.join()
        if proc.exitcode != 0 or not path.is_file():
            raise InputError(f"rendering the perf frames failed (exit {proc.exitcode})")
    with np.load(path, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}


def _stats(values: list[float]) -> dict[str, float]:
    v = np.asarray(values) * 1000.0
    return {
        "median_ms": round(float(np.median(v)), 3),
        "p90_ms": round(float(np.percentile(v, 90)), 3),
        "mean_ms": round(float(v.mean()), 3),
    }


def _time_frame(pipe: Any, fr: dict[str, Any], robot: Any) -> tuple[dict[str, float], dict]:
    from lightgrasp.perception import estimate_pose, object_points, plan_grasp

    gt_mask = fr["gt"] == fr["gt_target"]
    res = pipe.run(fr["rgb"], fr["item"], depth=fr["depth"])
    t = dict(res.timings_s)
    used = {"detected": res.target is not None, "model_mask": res.mask is not None}
    if res.target is None and pipe.promptable and gt_mask.any():
        ys, xs = np.nonzero(gt_mask)
        box = (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1)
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
        np.median(pts.P_base, axis=0)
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
        )
        used["grasp"] = True
    except (NoGraspError, PerceptionError):
        used["grasp"] = False
    t3 = time.perf_counter()
    t.pop("total", None)
    t.update({"contours + PCA": t1 - t0, "depth + transforms": t2 - t1, "grasp planning": t3 - t2})
    return t, used


def measure(args: argparse.Namespace) -> dict[str, Any]:
    from importlib import metadata

    from lightgrasp.bench.hardware import hardware_report
    from lightgrasp.config import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.perception.pipeline import PerceptionPipeline
    from lightgrasp.perception.settings import pipeline_config

    if args.frames < 1 or args.warmup < 0 or args.threads < 1:
        raise InputError("--frames and --threads must be >= 1, --warmup >= 0")
    robot = load_robot_config()
    cfg = pipeline_config(
        load_task_config(), robot, pipeline=args.pipeline, models_dir=args.models,
        threads=args.threads, precision=args.precision,
    )  # fmt: skip
    pipe = PerceptionPipeline.from_config(cfg)
    frames = _frames_from(load_frames(args.seed, args.cache))
    per, totals, non_net, counts = _time_frames(pipe, frames, robot, args.warmup, args.frames)
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    stages = {k: _stats(v) for k, v in per.items() if any(v)}
    total, rest = _stats(totals), _stats(non_net)
    return {
        "pipeline": args.pipeline,
        "precision": cfg.precision,
        "frames": args.frames,
        "distinct_frames": len(frames),
        "image_size": [int(frames[0]["rgb"].shape[1]), int(frames[0]["rgb"].shape[0])],
        "threads": args.threads,
        "onnxruntime": metadata.version("onnxruntime"),
        "models": _model_facts(pipe),
        "stages": stages,
        "total": total,
        "non_network": rest,
        "peak_rss_mb": round(rss_mb, 1),
        "counts": counts,
        "targets": _targets(total, rest, rss_mb),
        "machine": hardware_report(),
    }


def _frames_from(data: dict[str, Any]) -> list[dict[str, Any]]:
    """The cached arrays as one dict per frame, with its intrinsics as a value."""
    from lightgrasp.geometry import CameraIntrinsics

    frames = []
    for i in range(len(data["item"])):
        fx, fy, cx, cy, w, h = data["K"][i]
        K = CameraIntrinsics(fx=fx, fy=fy, cx=cx, cy=cy, width=int(w), height=int(h))
        keys = ("rgb", "depth", "cam2base", "gt", "gt_target")
        frames.append({k: data[k][i] for k in keys} | {"K": K, "item": str(data["item"][i])})
    return frames


def _time_frames(
    pipe: Any, frames: list[dict[str, Any]], robot: Any, warmup: int, runs: int
) -> tuple[dict[str, list[float]], list[float], list[float], dict[str, int]]:
    """Per-stage times, totals, non-network totals and use counts over ``runs`` frames
    after ``warmup`` untimed ones (the frames cycle)."""
    per: dict[str, list[float]] = {}
    totals, non_net = [], []
    counts = {"detected": 0, "model_mask": 0, "grasp": 0}
    for n in range(warmup + runs):
        t, used = _time_frame(pipe, frames[n % len(frames)], robot)
        if n < warmup:
            continue
        for k in STAGES:
            per.setdefault(k, []).append(t.get(k, 0.0))
        totals.append(sum(t.values()))
        non_net.append(sum(v for k, v in t.items() if k not in NETWORK))
        for k in counts:
            counts[k] += int(bool(used.get(k)))
    return per, totals, non_net, counts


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
            }
    return models


def _targets(total: dict[str, Any], rest: dict[str, Any], rss_mb: float) -> dict[str, Any]:
    """Each target with whether this run met it."""
    return {
        "total_median_ms": [TARGETS_MS["total"], total["median_ms"] < TARGETS_MS["total"]],
        "non_network_median_ms": [
            TARGETS_MS["non_network"],
            rest["median_ms"] < TARGETS_MS["non_network"],
        ],
        "peak_rss_mb": [TARGET_RSS_MB, rss_mb < TARGET_RSS_MB],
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
        f"{r['threads']} threads; CPU {m['cpu_model']} ({m['cpu_logical_cores']} logical "
        f"cores, affinity {m['cpu_affinity']})"
    )
    con.print(
        f"item detected in {c['detected']}/{r['frames']} runs, model mask in "
        f"{c['model_mask']}/{r['frames']} (else the ground-truth box / mask stood in), "
        f"grasp found in {c['grasp']}/{r['frames']}"
    )
    for role, info in r["models"].items():
        con.print(f"{role}: {info['path']} ({info['size_mb']} MB, input {info['input_hw']})")
    ok = ", ".join(f"{k} < {v[0]:g}: {'yes' if v[1] else 'NO'}" for k, v in r["targets"].items())
    con.print(f"targets: {ok}")


def run(args: argparse.Namespace) -> int:
    result = measure(args)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        _print_table(result)
    return 0
