"""``lightgrasp dataset prelabel | export | import``: the real-data path (docs/realdata.md).

    lightgrasp dataset prelabel DIR [--models M] [--confidence 0.5]
    lightgrasp dataset export DIR --format coco|yolo [--tool cvat|labelstudio] [--out OUT]
    lightgrasp dataset import DIR FILE [--out DATASET] [--split auto|train|val|test]

DIR is a recording (``lightgrasp hw record``). ``prelabel`` writes
``DIR/annotations/prelabels.json`` (the shipped detector + crop segmenter); ``export``
writes those labels for the annotation tool; ``import`` reads what the tool exported
after the person's corrections and writes a dataset folder (``source: real``) that
``lightgrasp train`` and ``lightgrasp evaluate`` take as they take rendered ones.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from lightgrasp.errors import InputError


def register_realdata(sub: Any) -> None:
    """Add the three subcommands to ``lightgrasp dataset``."""
    from lightgrasp.pipelines import PRECISION_MODES

    p = sub.add_parser("prelabel", help="pre-label recorded frames with the shipped models",
                       description="Run the detector + crop segmenter (onnxruntime) on every "
                       "frame of a recording and write DIR/annotations/prelabels.json (boxes, "
                       "masks, scores) for a person to correct.")  # fmt: skip
    p.add_argument("rd_dir", metavar="DIR", type=Path, help="recording folder (hw record)")
    p.add_argument("--models", dest="rd_models", type=Path, default=None, help="model folder")
    p.add_argument("--precision", dest="rd_precision", choices=PRECISION_MODES, default=None)
    p.add_argument("--confidence", dest="rd_conf", type=float, default=0.5,
                   help="keep detections at or above this score (0.5)")  # fmt: skip
    p.add_argument("--threads", dest="rd_threads", type=int, default=2)
    p.set_defaults(func=run_prelabel)
    e = sub.add_parser("export", help="write a recording's labels for CVAT / Label Studio",
                       description="Write the pre-labels (or empty labels) of a recording as "
                       "COCO or YOLO files in the flavour of CVAT or Label Studio.")  # fmt: skip
    e.add_argument("rd_dir", metavar="DIR", type=Path, help="recording folder")
    e.add_argument("--format", dest="rd_format", choices=("coco", "yolo"), required=True)
    e.add_argument("--tool", dest="rd_tool", choices=("cvat", "labelstudio"), default="cvat")
    e.add_argument("--out", dest="rd_out", type=Path, default=None,
                   help="export folder (default DIR/export/<tool>-<format>)")  # fmt: skip
    e.add_argument("--masks", dest="rd_masks", choices=("polygon", "rle"), default="polygon",
                   help="CVAT COCO masks: editable polygons or exact RLE (polygon)")  # fmt: skip
    e.add_argument("--image-prefix", dest="rd_prefix", default=None,
                   help="Label Studio data.image prefix (/data/local-files/?d=)")  # fmt: skip
    e.add_argument("--items-config", dest="rd_items", default=None, help="item catalogue YAML")
    e.set_defaults(func=run_export)
    _register_import(sub)


def _register_import(sub: Any) -> None:
    from lightgrasp.data.annotations.todataset import SPLIT_CHOICES

    i = sub.add_parser("import", help="turn a tool's corrected export into a dataset folder",
                       description="Read a CVAT / Label Studio export (COCO json, Label Studio "
                       "json, YOLO folder or zip) of a recording's frames and write them as a "
                       "dataset folder (images, instances, meta source real, det / seg / "
                       "seg-items / seg-crops labels).")  # fmt: skip
    i.add_argument("rd_dir", metavar="DIR", type=Path, help="recording folder")
    i.add_argument("rd_file", metavar="FILE", type=Path, help="the tool's export")
    i.add_argument("--out", dest="rd_out", type=Path, default=None,
                   help="dataset folder (default DIR/dataset)")  # fmt: skip
    i.add_argument("--split", dest="rd_split", choices=SPLIT_CHOICES, default="auto")
    i.add_argument("--skip-unknown", dest="rd_skip", action="store_true",
                   help="drop objects whose class is not in the catalogue")  # fmt: skip
    i.add_argument("--use-predictions", dest="rd_preds", action="store_true",
                   help="Label Studio: a task's prediction if nobody annotated it")  # fmt: skip
    i.add_argument("--items-config", dest="rd_items", default=None, help="item catalogue YAML")
    i.set_defaults(func=run_import)


def _recording(path: Path) -> Path:
    if not path.is_dir():
        raise InputError(f"{path} is not a recording folder (lightgrasp hw record --out)")
    return path


def run_prelabel(args: argparse.Namespace) -> int:
    from lightgrasp.bench.progress import progress_bar
    from lightgrasp.config import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.data.annotations.files import recording_frames, write_prelabels
    from lightgrasp.data.annotations.prelabel import prelabel
    from lightgrasp.perception.pipeline import PerceptionPipeline
    from lightgrasp.perception.settings import pipeline_config

    folder = _recording(args.rd_dir)
    if not 0.0 < args.rd_conf <= 1.0:
        raise InputError(f"--confidence must be in (0, 1], got {args.rd_conf}")
    n = len(recording_frames(folder))
    cfg = pipeline_config(load_task_config(), load_robot_config(), pipeline="two-stage-crop",
                          models_dir=args.rd_models, threads=args.rd_threads,
                          precision=args.rd_precision)  # fmt: skip
    pipe = PerceptionPipeline.from_config(cfg)
    with progress_bar(n, "prelabel") as bar:
        aset = prelabel(folder, pipe, confidence=args.rd_conf, on_frame=lambda i, k: bar.advance())
    path = write_prelabels(folder, aset)
    masks = sum(a.mask is not None for i in aset.images for a in i.annotations)
    print(f"pre-labelled {len(aset.images)} frames: {aset.objects} objects, {masks} with a "
          f"mask -> {path}")  # fmt: skip
    return 0


def run_export(args: argparse.Namespace) -> int:
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.data.annotations.files import PRELABELS, export_labels, load_prelabels
    from lightgrasp.data.annotations.model import AnnotationSet

    folder = _recording(args.rd_dir)
    catalogue = tuple(load_item_catalogue(args.rd_items).names())
    pre = load_prelabels(folder, catalogue)
    # every catalogue class, so that the person can label what the detector does not know
    aset = AnnotationSet(
        pre.images, pre.classes + tuple(c for c in catalogue if c not in pre.classes)
    )
    if not (folder / PRELABELS).is_file():
        print(f"no {PRELABELS} in {folder}: exporting the frames with no labels")
    out = args.rd_out or folder / "export" / f"{args.rd_tool}-{args.rd_format}"
    files = export_labels(folder, aset, out, fmt=args.rd_format, tool=args.rd_tool,
                          masks=args.rd_masks, image_prefix=args.rd_prefix)  # fmt: skip
    print(f"exported {len(aset.images)} frames, {aset.objects} objects for {args.rd_tool} "
          f"({args.rd_format}) to {out}")  # fmt: skip
    print("import into the tool: " + ", ".join(str(f) for f in files[:3]))
    return 0


def run_import(args: argparse.Namespace) -> int:
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.data.annotations.files import read_labels
    from lightgrasp.data.annotations.todataset import ImportOptions, import_dataset

    folder = _recording(args.rd_dir)
    got = read_labels(args.rd_file, folder, use_predictions=args.rd_preds)
    out = args.rd_out or folder / "dataset"
    opts = ImportOptions(
        recording=folder, out=out, classes=tuple(load_item_catalogue(args.rd_items).names()),
        split=args.rd_split, skip_unknown=args.rd_skip, label_file=args.rd_file.name,
        label_kind=got.kind,
    )  # fmt: skip
    counts = import_dataset(got.labels, opts)
    if got.skipped:
        print(f"{len(got.skipped)} frames nobody annotated were left out: {got.skipped[:5]}")
    parts = ", ".join(f"{s} {c['frames']} frames / {c['labels']} labels" for s, c in counts.items())
    print(f"imported {got.kind} labels of {len(got.labels.images)} frames into {out}: {parts}")
    print(f"train with: lightgrasp train --data {out} --model det ... (docs/realdata.md)")
    return 0
