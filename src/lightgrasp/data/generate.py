"""Generate a dataset split (or a shard of it) over worker processes, resumably.

Frames whose meta file exists are skipped, so an interrupted run continues where it
stopped, and shards rendered elsewhere can be copied in (see
:mod:`lightgrasp.data.layout`). Each frame is a job of :mod:`lightgrasp.bench.executor`:
``workers > 1`` starts that many processes (``spawn``), an ``executor`` with Ray sends
the frames to a Ray cluster; every process has its own
:class:`~lightgrasp.data.render.FrameRenderer` and the driver writes the frames as they
come back. The frames do not depend on which process renders them.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from lightgrasp.bench.executor import (
    ExecutorSpec,
    Job,
    drop_worker_cached,
    run_jobs,
    worker_cached,
)
from lightgrasp.data.config import load_dataset_config
from lightgrasp.data.layout import (
    TASKS,
    count_frames,
    frame_done,
    link_all_images,
    prepare_root,
    read_summary,
    write_data_yamls,
    write_frame,
    write_summary,
)
from lightgrasp.data.seeds import SPLITS, Shard, check_count, check_seed, check_split
from lightgrasp.errors import InputError
from lightgrasp.io import portable_path


@dataclass(frozen=True)
class GenerateOptions:
    out: Path
    split: str
    num: int
    seed: int = 0
    workers: int = 1
    shard: Shard = Shard(1, 1)
    out_size: tuple[int, int] | None = None
    config_path: str | None = None
    robot_config: str | None = None
    world_config: str | None = None
    task_config: str | None = None
    items_config: str | None = None
    save_depth: bool = False
    executor: ExecutorSpec | None = None  # default: ``workers`` local processes
    random_items: int = 0  # > 0: a new procedural catalogue of this size every block
    random_block: int = 50  # frames per procedural catalogue
    families: tuple[str, ...] | None = None  # procedural families to draw (None: all)

    def executor_spec(self) -> ExecutorSpec:
        return self.executor or ExecutorSpec(workers=self.workers)

    def __post_init__(self) -> None:
        check_split(self.split)
        check_count(self.num)
        check_seed(self.seed)
        if (
            isinstance(self.workers, bool)
            or not isinstance(self.workers, int)
            or not (1 <= self.workers <= 64)
        ):
            raise InputError(f"workers must be an integer in [1, 64], got {self.workers!r}")
        self._check_random()
        if self.out_size is not None:
            w, h = self.out_size
            if not (32 <= w <= 4096 and 32 <= h <= 4096):
                raise InputError(f"image size must be within 32..4096 pixels, got {w}x{h}")

    def _check_random(self) -> None:
        for name, lo, hi in (("random_items", 0, 200), ("random_block", 1, 100_000)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise InputError(f"{name} must be an integer in [{lo}, {hi}], got {v!r}")
        if self.random_items and self.items_config is not None:
            raise InputError("--random-items and --items-config exclude each other")
        if self.families is not None and not self.random_items:
            raise InputError("--families needs --random-items")
        if self.families is not None:
            from lightgrasp.config.random_items import check_families

            check_families(self.families)


def catalogue_seed(seed: int, split: str, block: int) -> int:
    """The procedural catalogue seed of one block of frames: disjoint per dataset seed and
    split, and far above the benchmark's ``--random-items`` seeds (a dataset never
    renders a benchmark catalogue)."""
    return CATALOGUE_SEED_OFFSET + (3 * seed + SPLITS.index(split)) * 100_000 + block


#: Procedural catalogue seeds of datasets start here (benchmark seeds are far below).
CATALOGUE_SEED_OFFSET = 50_000_000


def parse_size(text: str | None) -> tuple[int, int] | None:
    """``"672x376"`` -> (672, 376); ``None`` -> None (the camera's size)."""
    if text is None:
        return None
    parts = str(text).lower().split("x")
    try:
        if len(parts) != 2:
            raise ValueError
        return (int(parts[0]), int(parts[1]))
    except ValueError:
        raise InputError(f"--imgsz must be WIDTHxHEIGHT (e.g. 672x376), got {text!r}") from None


# ---------------------------------------------------------------------- jobs
def _block_seed(opts: GenerateOptions, index: int) -> int | None:
    if not opts.random_items:
        return None
    return catalogue_seed(opts.seed, opts.split, index // opts.random_block)


def _catalogue(opts: GenerateOptions, index: int) -> Any:
    """The catalogue frame ``index`` is rendered with: the configured one, or the
    procedural catalogue of its block."""
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.config.random_items import random_catalogue

    block_seed = _block_seed(opts, index)
    if block_seed is None:
        return load_item_catalogue(opts.items_config)
    return random_catalogue(block_seed, opts.random_items, families=opts.families).catalogue


def _renderer_key(opts: GenerateOptions, index: int = 0) -> tuple[Any, ...]:
    """What a renderer depends on (not the split, count, workers or shard)."""
    return (
        "frame-renderer",
        opts.random_items,
        _block_seed(opts, index),
        opts.config_path,
        opts.robot_config,
        opts.world_config,
        opts.task_config,
        opts.items_config,
        opts.out_size,
        opts.save_depth,
    )


def _make_renderer(opts: GenerateOptions, index: int) -> Any:
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.data.render import FrameRenderer

    return FrameRenderer(
        load_dataset_config(opts.config_path),
        robot_cfg=load_robot_config(opts.robot_config),
        world_cfg=load_world_config(opts.world_config),
        task_cfg=load_task_config(opts.task_config),
        catalogue=_catalogue(opts, index),
        out_size=opts.out_size,
        with_depth=opts.save_depth,
    )


def render_frame(job: tuple[GenerateOptions, int]) -> tuple[Any, float]:
    """The job of one frame: render it with this process's renderer; returns the sample
    (written by the driver, so Ray nodes need no shared disk) and the seconds taken."""
    opts, index = job
    key = _renderer_key(opts, index)
    if opts.random_items:
        # one block's renderer at a time: drop the previous block's
        drop_worker_cached(lambda k: isinstance(k, tuple) and k[:2] == key[:2] and k != key)
    renderer = worker_cached(key, lambda: _make_renderer(opts, index), _close)
    t0 = time.perf_counter()
    sample = renderer.render(opts.split, index, opts.seed)
    seed = _block_seed(opts, index)
    if seed is not None:
        sample = replace(sample, meta=dict(sample.meta, catalogue_seed=seed))
    return sample, time.perf_counter() - t0


def _close(renderer: Any) -> None:
    renderer.close()


def _results(opts: GenerateOptions, todo: list[int]) -> Iterator[tuple[int, int, float]]:
    """Render ``todo`` on ``opts``' executor; write each frame as it comes back."""
    cfg = load_dataset_config(opts.config_path)
    jobs = [Job(key=(i,), fn=render_frame, arg=(opts, i)) for i in todo]
    for job, (sample, dt) in run_jobs(jobs, opts.executor_spec()):
        write_frame(opts.out, sample, fmt=cfg.image_format, quality=cfg.jpeg_quality)
        yield job.key[0], len(sample.labels), dt


# ---------------------------------------------------------------------- driver
def _run_stats(
    opts: GenerateOptions,
    n_requested: int,
    n_todo: int,
    labels: int,
    wall: float,
    per_frame: list[float],
) -> dict[str, Any]:
    """One run's entry in ``dataset.json``."""
    return {
        "split": opts.split,
        "shard": str(opts.shard),
        "frames_requested": n_requested,
        "frames_rendered": n_todo,
        "frames_skipped": n_requested - n_todo,
        "labels": labels,
        "wall_s": round(wall, 2),
        "workers": opts.workers,
        "executor": opts.executor_spec().describe(),
        "s_per_frame_wall": round(wall / n_todo, 4) if n_todo else None,
        "s_per_frame_process": round(sum(per_frame) / len(per_frame), 4) if per_frame else None,
        "random_items": opts.random_items,
        "random_block": opts.random_block if opts.random_items else None,
        "families": list(opts.families) if opts.families else None,
    }


def generate(opts: GenerateOptions, *, show_progress: bool = True) -> dict[str, Any]:
    """Render the missing frames of ``opts.shard`` of ``opts.split``; update the
    ``data.yaml`` files and ``dataset.json``; returns the run's statistics."""
    from lightgrasp.bench.progress import progress_bar

    cfg = load_dataset_config(opts.config_path)  # validate before starting processes
    class_names = _class_names(opts)
    prepare_root(opts.out)
    summary = read_summary(opts.out)
    if summary.get("seed", opts.seed) != opts.seed:
        raise InputError(
            f"{opts.out} holds frames of seed {summary['seed']}, not {opts.seed}: "
            "use another --out or the same --seed"
        )
    indices = opts.shard.indices(opts.num)
    todo = [i for i in indices if not frame_done(opts.out, opts.split, i)]
    t0 = time.perf_counter()
    labels = 0
    per_frame: list[float] = []
    with progress_bar(
        len(todo), f"dataset {opts.split} {opts.shard}", enabled=show_progress
    ) as bar:
        for index, n, dt in _results(opts, todo):
            labels += n
            per_frame.append(dt)
            bar.advance(status=f"frame {index}: {n} labels")
    wall = time.perf_counter() - t0
    write_data_yamls(opts.out, class_names)
    counts = count_frames(opts.out)
    stats = _run_stats(opts, len(indices), len(todo), labels, wall, per_frame)
    runs = list(summary.get("runs", []))
    runs.append(stats)
    summary.update(
        {
            "seed": opts.seed,
            "classes": list(class_names),
            "config": portable_path(cfg.source),
            "image_format": cfg.image_format,
            "size": list(opts.out_size) if opts.out_size else None,
            "requested": dict(summary.get("requested", {}), **{opts.split: opts.num}),
            "frames": counts,
            "runs": runs[-50:],
        }
    )
    write_summary(opts.out, summary)
    return stats


def _class_names(opts: GenerateOptions) -> tuple[str, ...]:
    """The det / seg-items class names; a procedural dataset has no fixed names (each block
    its own catalogue), so its class-aware label sets name the one class "object"."""
    from lightgrasp.config.items import load_item_catalogue

    return ("object",) if opts.random_items else load_item_catalogue(opts.items_config).names()


def merge(dest: Path, sources: Iterable[Path], class_names: tuple[str, ...]) -> dict[str, int]:
    """Copy the frames of ``sources`` (dataset folders, e.g. shards made elsewhere) into
    ``dest``; identical files are skipped, a name clash with different bytes is an
    error. Rewrites the ``data.yaml`` files; returns the frame counts."""
    import filecmp
    import shutil

    prepare_root(dest)
    dest_seed = read_summary(dest).get("seed")
    copied = 0
    for src in sources:
        src = Path(src)
        if not (src / "meta").is_dir():
            raise InputError(f"{src} is not a lightgrasp dataset (no meta/ folder)")
        seed = read_summary(src).get("seed")
        if dest_seed is not None and seed is not None and seed != dest_seed:
            raise InputError(f"{src} was made with seed {seed}, {dest} with seed {dest_seed}")
        dest_seed = dest_seed if dest_seed is not None else seed
        for sub in (
            "images",
            "instances",
            "depth",
            *(f"{t}/labels" for t in TASKS),
            "meta",
        ):  # meta last: the completion markers
            base = src / sub
            if not base.is_dir():
                continue
            for f in sorted(base.rglob("*")):
                if not f.is_file() or f.name.startswith("."):
                    continue
                target = dest / sub / f.relative_to(base)
                if target.exists():
                    if not filecmp.cmp(f, target, shallow=False):
                        raise InputError(f"{target} exists with different content than {f}")
                    continue
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(f, target)
                copied += 1
    link_all_images(dest)
    write_data_yamls(dest, class_names)
    counts = count_frames(dest)
    summary = read_summary(dest)
    summary.update({"seed": dest_seed, "classes": list(class_names), "frames": counts})
    write_summary(dest, summary)
    counts["files_copied"] = copied
    return counts


def splits_for(split: str) -> tuple[str, ...]:
    """``all`` -> every split; otherwise the one split."""
    return SPLITS if split == "all" else (check_split(split),)
