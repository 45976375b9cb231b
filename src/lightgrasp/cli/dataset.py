"""``lightgrasp dataset``: render a labelled training set from the simulator.

    lightgrasp dataset --out DIR --split train|val|test|all --num N --seed S
                       [--workers K | --ray [ADDRESS]] [--shard k/n] [--imgsz WxH]
                       [--config YAML]
    lightgrasp dataset merge DIR SRC [SRC ...]
    lightgrasp dataset crops DIR [--per-frame 2] [--size 256x256]
    lightgrasp dataset prelabel | export | import ...   (real frames: cli/realdata.py)

Writes the Ultralytics YOLO layout described in docs/dataset.md (shared images, the
``det``, ``seg`` and ``seg-items`` label sets with their ``data.yaml``, instance maps,
per-frame metadata, a contact sheet). Frames already written are skipped, so a run can
be interrupted and restarted; ``--shard k/n`` renders only the k-th of n slices of the
frame indices so that several machines can share the work (``merge`` joins them).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from lightgrasp.cli.executor_args import add_executor_args, executor_from_args
from lightgrasp.errors import InputError

EPILOG = """\
--split all renders N train frames and --num-val / --num-test frames of val and test
(default N // 6 each). Frame seeds: split and index are folded into the seed, so the
splits never share a scene; the same seed gives the same image bytes.
examples:
  lightgrasp dataset --out datasets/grocery --split all --num 1800 --workers 2
  lightgrasp dataset --out out/part2 --split train --num 1800 --shard 2/3
  lightgrasp dataset merge datasets/grocery out/part2"""


def register(subparsers: Any) -> None:
    """Add the ``dataset`` command (see :mod:`lightgrasp.cli.main`)."""
    p = subparsers.add_parser(
        "dataset",
        help="render a labelled YOLO dataset (detection + segmentation) from the simulator",
        description="Render frames of the benchmark world with domain randomisation and "
        "write Ultralytics YOLO detection and segmentation labels.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", help="dataset folder (created; existing frames are kept)")
    p.add_argument("--split", choices=("train", "val", "test", "all"), default=None)
    p.add_argument("--num", type=int, help="number of frames of the split (train for 'all')")
    p.add_argument("--num-val", type=int, default=None, help="val frames with --split all")
    p.add_argument("--num-test", type=int, default=None, help="test frames with --split all")
    p.add_argument("--seed", type=int, default=0, help="dataset seed (default 0)")
    p.add_argument("--workers", type=int, default=1, help="render processes (default 1)")
    p.add_argument("--shard", default=None, help="render only slice k of n: k/n (1-based)")
    p.add_argument("--imgsz", default=None, help="saved image size WxH (default: the camera's)")
    p.add_argument("--config", default=None, help="dataset YAML (default configs/dataset.yaml)")
    p.add_argument("--save-depth", action="store_true", help="also save noisy depth (.npy)")
    p.add_argument("--no-sheet", action="store_true", help="do not write the contact sheet")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--robot-config", default=None, help="robot YAML")
    p.add_argument("--world-config", default=None, help="world YAML")
    p.add_argument("--task-config", default=None, help="task YAML")
    p.add_argument("--items-config", default=None, help="item catalogue YAML")
    p.add_argument(
        "--random-items",
        type=int,
        default=0,
        metavar="N",
        help="render procedural products instead of the catalogue: a new catalogue of N "
        "items (`lightgrasp items random`) every --random-block frames",
    )
    p.add_argument(
        "--random-block", type=int, default=50, help="frames per procedural catalogue (50)"
    )
    p.add_argument(
        "--families",
        default=None,
        help="comma-separated procedural families to draw (default all; e.g. hold some out)",
    )
    add_executor_args(p, workers=False)
    p.set_defaults(func=run)
    sub = p.add_subparsers(dest="dataset_command", metavar="SUBCOMMAND")
    _register_merge(sub)
    _register_crops(sub)
    from lightgrasp.cli.realdata import register_realdata

    register_realdata(sub)  # prelabel, export, import (docs/realdata.md)


def _register_merge(sub: Any) -> None:
    """``dataset merge DIR SRC...``."""
    m = sub.add_parser(
        "merge",
        help="copy the frames of other dataset folders (shards) into one",
        description="Copy frames of SRC dataset folders into DIR (identical files are "
        "skipped, different files with one name are an error) and rewrite the data.yaml "
        "files and the summary.",
    )
    m.add_argument("dest", help="dataset folder to merge into (created)")
    m.add_argument("sources", nargs="+", help="dataset folders to copy from")
    m.add_argument("--items-config", dest="merge_items_config", default=None)
    m.set_defaults(func=run_merge)


def _register_crops(sub: Any) -> None:
    """``dataset crops DIR``."""
    c = sub.add_parser(
        "crops",
        help="cut box-prompt crops (the seg-crops label set) out of a rendered dataset",
        description="Cut crops around jittered item boxes, as the two-stage-crop pipeline "
        "does at run time, with polygons of every item inside: the training set of the "
        "crop segmenter (DIR/seg-crops). No rendering; existing crops are kept.",
    )
    c.add_argument("data", help="dataset folder written by `lightgrasp dataset`")
    c.add_argument(
        "--split", dest="crop_split", choices=("train", "val", "test", "all"), default="all"
    )
    c.add_argument("--per-frame", type=int, default=2, help="crops per frame (default 2)")
    c.add_argument(
        "--size", default="256x256", help="minimum crop HxW = the segmenter input (default 256x256)"
    )
    c.add_argument("--margin", type=float, default=0.25, help="box margin (default 0.25)")
    c.add_argument(
        "--box-jitter",
        type=float,
        default=0.05,
        help="detector-like box noise, x box size per side (default 0.05)",
    )
    c.add_argument("--crop-seed", type=int, default=0, help="crop seed (default 0)")
    c.add_argument("--quiet", dest="crop_quiet", action="store_true")
    c.set_defaults(func=run_crops)


def _split_sizes(args: argparse.Namespace) -> list[tuple[str, int]]:
    if args.num is None:
        raise InputError("--num is required (number of frames)")
    if args.num < 1:
        raise InputError(f"--num must be at least 1, got {args.num}")
    if args.split != "all":
        if args.num_val is not None or args.num_test is not None:
            raise InputError("--num-val / --num-test only go with --split all")
        return [(args.split, args.num)]
    default = max(1, args.num // 6)
    sizes = [
        ("train", args.num),
        ("val", args.num_val or default),
        ("test", args.num_test or default),
    ]
    for name, n in sizes:
        if n < 1:
            raise InputError(f"--num-{name} must be at least 1, got {n}")
    return sizes


def run(args: argparse.Namespace) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")
    from lightgrasp.data.generate import GenerateOptions, generate, parse_size
    from lightgrasp.data.seeds import parse_shard

    if args.out is None or args.split is None:
        raise InputError("--out and --split are required (or use: lightgrasp dataset merge)")
    sizes = _split_sizes(args)
    executor = executor_from_args(args)
    shard = parse_shard(args.shard)
    out_size = parse_size(args.imgsz)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} exists and is not a folder")
    opts_list = [
        GenerateOptions(
            out=out,
            split=split,
            num=num,
            seed=args.seed,
            workers=args.workers,
            shard=shard,
            out_size=out_size,
            config_path=args.config,
            robot_config=args.robot_config,
            world_config=args.world_config,
            task_config=args.task_config,
            items_config=args.items_config,
            save_depth=args.save_depth,
            executor=executor,
            random_items=args.random_items,
            random_block=args.random_block,
            families=_families(args.families),
        )
        for split, num in sizes
    ]
    for opts in opts_list:
        stats = generate(opts, show_progress=not args.quiet)
        per = stats["s_per_frame_wall"]
        print(
            f"{opts.split} {stats['shard']}: {stats['frames_rendered']} frames rendered, "
            f"{stats['frames_skipped']} already there, {stats['labels']} labels, "
            f"{stats['wall_s']:.1f} s" + (f" ({per:.3f} s/frame)" if per else "")
        )
    if not args.no_sheet:
        _sheet(out, sizes[0][0], args)
    print(
        f"data.yaml: {out / 'det' / 'data.yaml'}, {out / 'seg' / 'data.yaml'}, "
        f"{out / 'seg-items' / 'data.yaml'}"
    )
    return 0


def _families(text: str | None) -> tuple[str, ...] | None:
    if text is None:
        return None
    from lightgrasp.config.random_items import check_families

    return check_families(text.split(","))


def _sheet(out: Path, split: str, args: argparse.Namespace) -> None:
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.data.config import load_dataset_config
    from lightgrasp.data.sheet import contact_sheet, write_contact_sheet

    cfg = load_dataset_config(args.config).sheet
    names = ("object",) if args.random_items else load_item_catalogue(args.items_config).names()
    sheet = contact_sheet(
        out, split, names, columns=cfg.columns, rows=cfg.rows, thumb_width=cfg.thumb_width
    )
    path = write_contact_sheet(out / "contact_sheet.png", sheet)
    print(f"contact sheet: {path}")


def run_merge(args: argparse.Namespace) -> int:
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.data.generate import merge

    names = load_item_catalogue(args.merge_items_config).names()
    dest = Path(args.dest)
    if any(Path(s).resolve() == dest.resolve() for s in args.sources):
        raise InputError("merge: a source is the destination itself")
    counts = merge(dest, [Path(s) for s in args.sources], names)
    print(
        f"merged into {dest}: train {counts['train']}, val {counts['val']}, test "
        f"{counts['test']} frames ({counts['files_copied']} files copied)"
    )
    return 0


def run_crops(args: argparse.Namespace) -> int:
    from lightgrasp.cli.train import parse_hw
    from lightgrasp.data.crops import CropOptions, make_crops, splits_arg

    data = Path(args.data)
    if not (data / "images").is_dir():
        raise InputError(f"{data}: no images/ folder (render it with `lightgrasp dataset`)")
    size = parse_hw(args.size, "--size") or (256, 256)
    opts = CropOptions(
        data=data,
        splits=splits_arg(args.crop_split),
        per_frame=args.per_frame,
        margin=args.margin,
        min_size=size,
        box_jitter=args.box_jitter,
        seed=args.crop_seed,
    )
    out = make_crops(opts, show_progress=not args.crop_quiet)
    for split, c in out["counts"].items():
        print(
            f"{split}: {c['crops']} crops of {c['frames']} frames ({c['written']} written, "
            f"{c['kept']} already there), {c['labels']} polygons"
        )
    print(f"data.yaml: {data / 'seg-crops' / 'data.yaml'}")
    return 0
