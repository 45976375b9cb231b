"""``lightgrasp train``: train a YOLO11n detector / segmenter on a lightgrasp dataset.

    lightgrasp train --data DIR --model det|seg|seg-items --imgsz 320 --epochs E
                     --out models/NAME [--resume] [--fresh]

Needs the ``train`` extra (ultralytics, torch, onnx, onnxslim), imported only when the
command runs; without it the command exits with status 2. To keep torch out of the
runtime environment, the extra can live in a separate venv (VENV):

    PYTHONPATH=src VENV/bin/python -m lightgrasp.cli.main train ...

Writes the run under ``--project`` (default ``runs/train/NAME`` in the working
directory), copies the latest
``last.pt`` to ``models/checkpoints/NAME_last.pt`` after every epoch, then exports
``NAME.onnx`` and writes the model card ``NAME.md`` / ``NAME.json`` with the test-split
metrics.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import Any

from lightgrasp.errors import InputError

EPILOG = """\
--model det trains the 16-class detector on DIR/det, seg the class-agnostic segmenter
(one class "object") on DIR/seg, seg-items the one-stage 16-class segmenter on
DIR/seg-items, seg-paper a YOLOv8s-seg (the paper's FastSAM-s size, for the `paper`
pipeline) on DIR/seg. --resume continues the run from its last finished epoch (from the
run folder, or from models/checkpoints/NAME_last.pt when the run folder is gone); a finished
run is only re-exported and re-evaluated. --weights starts a new run from a checkpoint
(e.g. to train longer). --threads: torch threads (1 is fastest on a shared 2-core
machine, see docs/dataset.md).
example:
  nice -n 19 env PYTHONPATH=src VENV/bin/python -m lightgrasp.cli.main train \\
      --data datasets/grocery --model det --imgsz 320 --epochs 15 \\
      --out models/yolo11n_grocery_det --resume"""


def register(subparsers: Any) -> None:
    """Add the ``train`` command (see :mod:`lightgrasp.cli.main`)."""
    p = subparsers.add_parser(
        "train",
        help="train a YOLO11n detector or segmenter on a dataset, export ONNX (extra 'train')",
        description="Train YOLO11n / YOLO11n-seg from the architecture YAML on the CPU, "
        "export ONNX and write a model card with the test-split metrics.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--data", required=True, action="append",
        help="dataset folder (or a data.yaml); repeat it to train on several together, "
        "e.g. rendered + real (docs/realdata.md)",
    )  # fmt: skip
    p.add_argument(
        "--model", required=True, help="what to train (below)",
        choices=("det", "seg", "seg-items", "seg-crops", "det-objects", "seg-paper"),
    )  # fmt: skip
    p.add_argument("--imgsz", type=int, default=320, help="training image size (default 320)")
    p.add_argument("--epochs", type=int, default=15, help="epochs (default 15)")
    p.add_argument("--out", required=True, help="model path without extension, e.g. models/x")
    p.add_argument("--resume", action="store_true", help="continue the run from its checkpoint")
    p.add_argument("--fresh", action="store_true", help="start again over an existing run")
    p.add_argument("--weights", default=None, help="start a new run from these weights (.pt)")
    p.add_argument(
        "--init-weights",
        default=None,
        help="new run of the architecture, seeded with the matching tensors of this .pt "
        "(e.g. a segmenter from the detector)",
    )
    p.add_argument(
        "--run-name",
        default=None,
        help="training run name (run folder, checkpoints); default: the --out file name. "
        "Lets a run export to another model name, e.g. a second schedule to the shipped file",
    )
    p.add_argument("--batch", type=int, default=16)
    p.add_argument("--workers", type=int, default=0, help="data loader workers (default 0)")
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    p.add_argument(
        "--project",
        default=None,
        help="runs folder (default runs/train, relative to the working directory)",
    )
    p.add_argument("--checkpoint-dir", default=None, help="default: <out folder>/checkpoints")
    p.add_argument(
        "--export-imgsz",
        default=None,
        help="ONNX input HxW (default: the 672x376 letterbox of --imgsz)",
    )
    p.add_argument("--opset", type=int, default=12, help="ONNX opset (12-17, default 12)")
    p.add_argument("--patience", type=int, default=100)
    p.add_argument("--seed", type=int, default=0, help="training seed")
    p.add_argument("--no-train", action="store_true", help="only export and evaluate")
    p.add_argument("--no-export", action="store_true")
    p.add_argument("--no-eval", action="store_true")
    p.set_defaults(func=run)


def parse_hw(text: str | None, flag: str = "--export-imgsz") -> tuple[int, int] | None:
    """``HEIGHTxWIDTH`` -> (h, w); None stays None; else InputError naming ``flag``."""
    if text is None:
        return None
    parts = text.lower().split("x")
    try:
        if len(parts) != 2:
            raise ValueError
        return (int(parts[0]), int(parts[1]))
    except ValueError:
        raise InputError(f"{flag} must be HEIGHTxWIDTH (e.g. 192x320), got {text!r}") from None


def run(args: argparse.Namespace) -> int:
    from lightgrasp.data.training import DEFAULT_PROJECT, TrainOptions, train_model

    data = _data_arg(args)
    opts = TrainOptions(
        data=data,
        model=args.model,
        imgsz=args.imgsz,
        epochs=args.epochs,
        out=Path(args.out),
        resume=args.resume,
        fresh=args.fresh,
        batch=args.batch,
        workers=args.workers,
        threads=args.threads,
        project=Path(args.project) if args.project else DEFAULT_PROJECT,
        checkpoint_dir=Path(args.checkpoint_dir) if args.checkpoint_dir else None,
        export_imgsz=parse_hw(args.export_imgsz),
        opset=args.opset,
        weights=Path(args.weights) if args.weights else None,
        run_name=args.run_name,
        init_weights=Path(args.init_weights) if args.init_weights else None,
        patience=args.patience,
        seed=args.seed,
        train=not args.no_train,
        export=not args.no_export,
        evaluate=not args.no_eval,
        command="lightgrasp " + shlex.join(sys.argv[1:] if _from_cli() else _argv(args)),
    )
    for flag, path in (("--weights", opts.weights), ("--init-weights", opts.init_weights)):
        if path is not None and not path.is_file():
            raise InputError(f"{flag} {path} does not exist")
    record = train_model(opts)
    test = record.get("test", {})
    print(
        f"{opts.name}: epochs {record.get('epochs_done', '?')}/{opts.epochs}; "
        + (
            f"onnx {record['onnx']} ({record['onnx_bytes'] / 1e6:.1f} MB, input "
            f"{'x'.join(map(str, record['onnx_input']))}); "
            if "onnx" in record
            else ""
        )
        + (
            f"test mAP50 {test['box_map50']:.3f}, mAP50-95 {test['box_map50_95']:.3f}"
            if test
            else "not evaluated"
        )
    )
    print(f"model card: {opts.stem.with_suffix('.md')}")
    return 0


def _data_arg(args: argparse.Namespace) -> Path:
    """``--data``: one folder / data.yaml, or several folders -> a combined data.yaml in
    the runs folder (:func:`lightgrasp.data.sources.combined_data_yaml`)."""
    from lightgrasp.data.sources import combined_data_yaml
    from lightgrasp.data.training import DEFAULT_PROJECT, label_set
    from lightgrasp.io import atomic_write_text

    paths = [Path(d) for d in args.data]
    for d in paths:
        if not d.exists():
            raise InputError(f"--data {d} does not exist")
    if len(paths) == 1:
        return paths[0]
    if any(not d.is_dir() for d in paths):
        raise InputError("several --data must all be dataset folders")
    labels = label_set(args.model)
    name = args.run_name or Path(args.out).with_suffix("").name
    project = Path(args.project) if args.project else DEFAULT_PROJECT
    dest = project / f"{name}_{labels}_data.yaml"
    return atomic_write_text(dest, combined_data_yaml(paths, labels))


def _from_cli() -> bool:
    return len(sys.argv) > 1 and "train" in sys.argv[1:]


def _argv(args: argparse.Namespace) -> list[str]:
    out = [
        "train",
        *[v for d in args.data for v in ("--data", str(d))],
        "--model",
        args.model,
        "--imgsz",
        str(args.imgsz),
        "--epochs",
        str(args.epochs),
        "--out",
        str(args.out),
    ]
    for flag, key in (
        ("--weights", "weights"),
        ("--init-weights", "init_weights"),
        ("--run-name", "run_name"),
    ):
        if getattr(args, key, None):
            out += [flag, str(getattr(args, key))]
    if args.resume:
        out.append("--resume")
    return out
