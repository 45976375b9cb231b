"""Train YOLO11n models on a lightgrasp dataset, export ONNX, write the model card.

Ultralytics (and torch) are imported lazily, inside :func:`import_ultralytics`: only the
``train`` extra has them. Models are built from the architecture YAML (``yolo11n.yaml``
/ ``yolo11n-seg.yaml``, ``pretrained=False``: no weights are downloaded) and trained on
the CPU with ``plots=False, amp=False``.

Resuming: Ultralytics writes ``<project>/<name>/weights/last.pt`` after every epoch; a
callback copies it (atomically) to ``<checkpoint_dir>/<name>_last.pt`` together with
``results.csv``, so a later session can resume even when the run folder is gone:
``resume=True`` continues from the last finished epoch with the optimizer state.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lightgrasp.errors import InputError, LightgraspError

MODEL_YAMLS = {
    "det": "yolo11n.yaml",
    "seg": "yolo11n-seg.yaml",
    "seg-items": "yolo11n-seg.yaml",
    "seg-crops": "yolo11n-seg.yaml",
    "det-objects": "yolo11n.yaml",
    # the paper's segmenter size: FastSAM-s is a YOLOv8s-seg (the `paper` pipeline)
    "seg-paper": "yolov8s-seg.yaml",
}
"""Model kind -> Ultralytics architecture YAML."""
DETECTORS = ("det", "det-objects")
SEGMENTERS = ("seg", "seg-crops", "seg-paper")
"""Class-agnostic segmenters (one class "object"), scored by their box-prompted masks."""
LABEL_SETS = {"seg-paper": "seg"}
"""Model kind -> the dataset's label set, where it is not the kind's own name."""


def label_set(model: str) -> str:
    """The label set (``DIR/<label set>/data.yaml``) model kind ``model`` trains on."""
    return LABEL_SETS.get(model, model)


def architecture_name(model: str) -> str:
    """``YOLO11n`` / ``YOLOv8s``: the family and size of the kind's architecture YAML."""
    stem = MODEL_YAMLS[model].split("-")[0].removesuffix(".yaml")  # yolo11n, yolov8s
    return stem[:-1].upper().replace("YOLOV", "YOLOv") + stem[-1]


DEFAULT_PROJECT = Path("runs") / "train"
"""Where training runs go unless ``--project`` says otherwise (relative to the cwd)."""
CAMERA_SIZE = (672, 376)  # ZED 2i WVGA (width, height)
TRAIN_EXTRA_HINT = (
    "install the train extra: pip install 'lightgrasp[train]' (ultralytics, onnx, onnxslim), "
    "or run it with the Python of a separate training venv: PYTHONPATH=src "
    "VENV/bin/python -m lightgrasp.cli.main train ..."
)


CARD_PATHS = ("weights", "data_yaml", "onnx", "started_from", "seeded_from")
"""Record keys holding paths; the model card writes them relative."""


class TrainExtraMissingError(LightgraspError):
    """Ultralytics (the ``train`` extra) is not installed."""


def import_ultralytics() -> Any:
    """The ``ultralytics`` module, or :class:`TrainExtraMissingError`."""
    import importlib

    try:
        return importlib.import_module("ultralytics")
    except ImportError as exc:
        raise TrainExtraMissingError(
            f"ultralytics is not importable ({exc}): {TRAIN_EXTRA_HINT}"
        ) from None


def letterbox_shape(
    imgsz: int, size: tuple[int, int] = CAMERA_SIZE, stride: int = 32
) -> tuple[int, int]:
    """(height, width) of the ONNX input for square training size ``imgsz``: the camera
    frame letterboxed to ``imgsz`` on its long side, the short side padded to ``stride``
    (672x376 at 320 -> (192, 320); at 672 -> (384, 672))."""
    w, h = size
    scale = imgsz / max(w, h)
    sw, sh = round(w * scale), round(h * scale)
    pad = lambda v: int(-(-v // stride) * stride)  # noqa: E731
    return (pad(sh), pad(sw))


@dataclass(frozen=True)
class TrainOptions:
    data: Path
    model: str
    imgsz: int
    epochs: int
    out: Path  # model stem: <out>.onnx, <out>.md, <out>.json
    resume: bool = False
    fresh: bool = False
    batch: int = 16
    workers: int = 0
    threads: int = 1
    project: Path = DEFAULT_PROJECT
    checkpoint_dir: Path | None = None
    export_imgsz: tuple[int, int] | None = None
    opset: int = 12
    dynamic: bool | None = None  # dynamic H, W in the ONNX; None: the detector only
    weights: Path | None = None
    run_name: str | None = None  # the run folder / checkpoint name; default: the --out name
    init_weights: Path | None = None  # a new run of the architecture YAML, seeded from these
    patience: int = 100
    seed: int = 0
    train: bool = True
    export: bool = True
    evaluate: bool = True
    command: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.model not in MODEL_YAMLS:
            raise InputError(f"--model must be one of {', '.join(MODEL_YAMLS)}, got {self.model!r}")
        if not (32 <= self.imgsz <= 1280 and self.imgsz % 32 == 0):
            raise InputError(f"--imgsz must be a multiple of 32 in [32, 1280], got {self.imgsz}")
        if not 1 <= self.epochs <= 10000:
            raise InputError(f"--epochs must be in [1, 10000], got {self.epochs}")
        if not 1 <= self.batch <= 1024:
            raise InputError(f"--batch must be in [1, 1024], got {self.batch}")
        if not 0 <= self.workers <= 8:
            raise InputError(f"--workers must be in [0, 8], got {self.workers}")
        if not 1 <= self.threads <= 64:
            raise InputError(f"--threads must be in [1, 64], got {self.threads}")
        if not 12 <= self.opset <= 17:
            raise InputError(f"--opset must be in [12, 17], got {self.opset}")
        if self.resume and self.fresh:
            raise InputError("--resume and --fresh exclude each other")
        if self.resume and self.weights is not None:
            raise InputError("--resume continues the run's own checkpoint: drop --weights")
        if self.init_weights is not None and (self.resume or self.weights is not None):
            raise InputError("--init-weights starts a new run: drop --resume / --weights")
        if self.export_imgsz is not None:
            h, w = self.export_imgsz
            if not (h % 32 == 0 and w % 32 == 0 and 32 <= h <= 1280 and 32 <= w <= 1280):
                raise InputError(f"--export-imgsz must be HxW multiples of 32, got {h}x{w}")
        if self.run_name is not None and (
            not self.run_name or any(c in self.run_name for c in "/\\") or self.run_name[0] == "."
        ):
            raise InputError(f"--run-name must be a plain folder name, got {self.run_name!r}")
        if self.out.suffix not in ("", ".onnx"):
            raise InputError(
                f"--out is the model path without extension (or .onnx), got {self.out}"
            )

    @property
    def name(self) -> str:
        """The training run's name (run folder, checkpoint files)."""
        return self.run_name or self.out.with_suffix("").name

    @property
    def stem(self) -> Path:
        return self.out.with_suffix("")

    @property
    def run_dir(self) -> Path:
        return self.project / self.name

    @property
    def ckpt_dir(self) -> Path:
        return (
            self.checkpoint_dir
            if self.checkpoint_dir is not None
            else self.stem.parent / "checkpoints"
        )

    @property
    def onnx_dynamic(self) -> bool:
        """The detector is exported with a dynamic H x W so the runtime can run a second,
        larger pass on far views (``PipelineConfig.zoom_size``); its default size (the
        metadata ``imgsz``) stays the training letterbox."""
        return self.model in DETECTORS if self.dynamic is None else bool(self.dynamic)

    @property
    def onnx_shape(self) -> tuple[int, int]:
        if self.export_imgsz is not None:
            return self.export_imgsz
        if self.model == "seg-crops":  # crops are about square: the square training size
            return (self.imgsz, self.imgsz)
        return letterbox_shape(self.imgsz)


def resolve_data_yaml(data: Path, model: str) -> Path:
    """``--data``: a data.yaml, or a dataset folder holding ``<label set>/data.yaml``."""
    if data.is_file():
        if data.suffix not in (".yaml", ".yml"):
            raise InputError(f"--data {data}: expected a data.yaml or a dataset folder")
        return data
    for cand in (data / label_set(model) / "data.yaml", data / "data.yaml"):
        if cand.is_file():
            return cand
    raise InputError(
        f"--data {data}: no {label_set(model)}/data.yaml there (make one with `lightgrasp dataset`)"
    )


def dataset_summary(data_yaml: Path) -> dict[str, Any]:
    """The generator's dataset.json beside the label set (empty when absent); for a
    combined data.yaml the folders' summaries added up (:mod:`lightgrasp.data.sources`)."""
    from lightgrasp.data.sources import data_roots, merged_summary

    if len(roots := data_roots(data_yaml)) > 1:
        return merged_summary(roots)
    for p in (data_yaml.parent.parent / "dataset.json", data_yaml.parent / "dataset.json"):
        if p.is_file():
            try:
                return json.loads(p.read_text(encoding="utf-8"))
            except (OSError, json.JSONDecodeError):
                return {}
    return {}


def _copy_atomic(src: Path, dst: Path) -> None:
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmp = dst.with_name(f".{dst.name}.tmp")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


SLIM_KEY = "lightgrasp_slim_optimizer"


def slim_checkpoint(src: Path, dst: Path) -> Path:
    """Copy an Ultralytics ``last.pt`` with its optimizer moments stored as bfloat16.

    YOLO11n's AdamW state is 21 MB of float32; bfloat16 halves it (16 MB in all, small
    enough to commit) and keeps float32's exponent range, so the tiny second moments do
    not underflow as they would in float16. :func:`restore_checkpoint` undoes it."""
    import torch

    ckpt = torch.load(src, map_location="cpu", weights_only=False)
    opt = ckpt.get("optimizer")
    if isinstance(opt, dict) and "state" in opt:
        for state in opt["state"].values():
            for k, v in state.items():
                if torch.is_tensor(v) and v.is_floating_point() and v.numel() > 1:
                    state[k] = v.to(torch.bfloat16)
        ckpt[SLIM_KEY] = True
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmp = dst.with_name(f".{dst.name}.tmp")
    torch.save(ckpt, tmp)
    os.replace(tmp, dst)
    return dst


def restore_checkpoint(src: Path, dst: Path) -> Path:
    """Inverse of :func:`slim_checkpoint` (a plain checkpoint is copied as is)."""
    import torch

    ckpt = torch.load(src, map_location="cpu", weights_only=False)
    if not ckpt.pop(SLIM_KEY, False):
        _copy_atomic(src, dst)
        return dst
    for state in ckpt["optimizer"]["state"].values():
        for k, v in state.items():
            if torch.is_tensor(v) and v.dtype == torch.bfloat16:
                state[k] = v.to(torch.float32)
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmp = dst.with_name(f".{dst.name}.tmp")
    torch.save(ckpt, tmp)
    os.replace(tmp, dst)
    return dst


def _checkpoint_callback(opts: TrainOptions) -> Any:
    def on_model_save(trainer: Any) -> None:
        last = Path(trainer.last)
        if last.is_file():
            slim_checkpoint(last, opts.ckpt_dir / f"{opts.name}_last.pt")
        csv = Path(trainer.save_dir) / "results.csv"
        if csv.is_file():
            _copy_atomic(csv, opts.ckpt_dir / f"{opts.name}_results.csv")

    return on_model_save


def checkpoint_progress(path: Path) -> tuple[int, int]:
    """(epochs done, epochs planned) of an Ultralytics checkpoint; a finished, stripped
    one reports (planned, planned)."""
    import torch

    ckpt = torch.load(path, map_location="cpu", weights_only=False)
    planned = int((ckpt.get("train_args") or {}).get("epochs", 0))
    epoch = int(ckpt.get("epoch", -1))
    return (planned, planned) if epoch < 0 else (epoch + 1, planned)


def _set_threads(threads: int) -> None:
    import torch

    torch.set_num_threads(threads)
    # Ultralytics' select_device() resets torch's threads to its NUM_THREADS
    # (cpu_count - 1 = 1 on two cores); make it use ours.
    import ultralytics.utils.torch_utils as tu

    tu.NUM_THREADS = threads


def train_model(opts: TrainOptions) -> dict[str, Any]:
    """Train (or resume), export and evaluate; returns what the model card records."""
    ul = import_ultralytics()
    data_yaml = resolve_data_yaml(opts.data, opts.model)
    _set_threads(opts.threads)
    last = opts.run_dir / "weights" / "last.pt"
    t0 = time.perf_counter()
    trained = False
    if opts.train:
        trained = _resume_run(ul, opts, last) if opts.resume else _new_run(ul, opts, data_yaml)
    train_s = time.perf_counter() - t0
    best = opts.run_dir / "weights" / "best.pt"
    weights = best if best.is_file() else last
    if not weights.is_file():
        raise InputError(f"no trained weights in {opts.run_dir / 'weights'}")
    record: dict[str, Any] = {
        "name": opts.name,
        "model": opts.model,
        "architecture": MODEL_YAMLS[opts.model],
        "weights": str(weights),
        "data_yaml": str(data_yaml),
        "train_imgsz": opts.imgsz,
        "train_seconds_this_call": round(train_s, 1) if trained else 0.0,
    }
    record.update(_run_facts(opts.run_dir))
    if opts.export:
        record.update(export_onnx(ul, weights, opts))
    if opts.evaluate:
        _evaluate_into(record, ul, weights, data_yaml, opts)
    write_model_card(opts, record, dataset_summary(data_yaml))
    return record


def _resume_run(ul: Any, opts: TrainOptions, last: Path) -> bool:
    """Continue the run from ``last`` (restored from the checkpoint folder when a later
    session lost the run folder); True when it trained (False: it had finished)."""
    saved = opts.ckpt_dir / f"{opts.name}_last.pt"
    if not last.is_file() and saved.is_file():
        restore_checkpoint(saved, last)  # a later session: the run folder is gone
        csv = opts.ckpt_dir / f"{opts.name}_results.csv"
        if csv.is_file() and not (opts.run_dir / "results.csv").is_file():
            _copy_atomic(csv, opts.run_dir / "results.csv")
    if not last.is_file():
        raise InputError(f"--resume: no checkpoint at {last} or {saved}")
    done, planned = checkpoint_progress(last)
    if done >= planned:  # finished: only export and evaluate again
        return False
    model = ul.YOLO(str(last))
    model.add_callback("on_model_save", _checkpoint_callback(opts))
    model.train(resume=True, workers=opts.workers, device="cpu", plots=False)
    return True


def _new_run(ul: Any, opts: TrainOptions, data_yaml: Path) -> bool:
    """Start a run from the architecture YAML (or ``opts.weights``); always True."""
    if (opts.run_dir / "weights" / "last.pt").is_file() and not opts.fresh:
        raise InputError(
            f"{opts.run_dir} already holds a run: pass --resume to continue it or "
            "--fresh to start again"
        )
    start = str(opts.weights) if opts.weights is not None else MODEL_YAMLS[opts.model]
    model = ul.YOLO(start)
    model.add_callback("on_model_save", _checkpoint_callback(opts))
    model.train(
        data=str(data_yaml),
        imgsz=opts.imgsz,
        epochs=opts.epochs,
        batch=opts.batch,
        workers=opts.workers,
        device="cpu",
        pretrained=_pretrained_arg(opts),
        plots=False,
        amp=False,
        project=str(opts.project.resolve()),
        name=opts.name,
        exist_ok=True,
        seed=opts.seed,
        deterministic=True,
        patience=opts.patience,
        warmup_epochs=min(3.0, max(opts.epochs / 10, 0.5)),
        close_mosaic=min(10, max(opts.epochs // 5, 1)),
        verbose=True,
        **opts.extra,
    )
    return True


def _evaluate_into(
    record: dict[str, Any], ul: Any, weights: Path, data_yaml: Path, opts: TrainOptions
) -> None:
    """The test split's mAPs and, for exported models, the onnxruntime measurements."""
    record["test"] = evaluate(ul, weights, data_yaml, opts)
    if opts.export and opts.model in SEGMENTERS:
        record["runtime_mask_iou"] = runtime_mask_iou(Path(record["onnx"]), data_yaml, opts)
    if opts.export and opts.model == "det":
        record["runtime_boxes"] = runtime_boxes(Path(record["onnx"]), data_yaml, opts)
    if opts.export:  # rendered / real apart (lightgrasp.data.sources)
        from lightgrasp.data.sources import per_source_accuracy

        onnx, n = Path(record["onnx"]), opts.threads
        record["per_source"] = per_source_accuracy(opts.model, onnx, data_yaml, threads=n)


def _pretrained_arg(opts: TrainOptions) -> str | bool:
    """Ultralytics' ``pretrained`` for a new run.

    --init-weights: the path (Ultralytics copies every tensor whose name and shape match:
    backbone, neck, box branch). --weights: True, or Ultralytics 8.4 rebuilds the model
    from its YAML and silently drops the loaded weights (``pretrained=False`` means "from
    scratch" there). Neither: False, a model from the architecture YAML."""
    if opts.init_weights is not None:
        return str(opts.init_weights)
    return opts.weights is not None


def _run_facts(run_dir: Path) -> dict[str, Any]:
    """Epochs done and the last validation metrics, from the run's results.csv."""
    import csv

    p = run_dir / "results.csv"
    if not p.is_file():
        return {}
    with open(p, newline="", encoding="utf-8") as f:
        rows = [{k.strip(): v.strip() for k, v in r.items()} for r in csv.DictReader(f)]
    if not rows:
        return {}
    last = rows[-1]
    facts: dict[str, Any] = {"epochs_done": int(float(last.get("epoch", len(rows))))}
    facts["train_time_s"] = float(last["time"]) if last.get("time") else None
    facts["val_last"] = {k: float(v) for k, v in last.items() if k.startswith("metrics/") and v}
    facts.update(_run_start(run_dir))
    return facts


def _run_start(run_dir: Path) -> dict[str, str]:
    """What the run started from, from Ultralytics' ``args.yaml``: ``started_from`` (the
    weights of a ``--weights`` run), ``seeded_from`` (``--init-weights``); neither: the
    architecture YAML."""
    import yaml

    p = run_dir / "args.yaml"
    try:
        args = yaml.safe_load(p.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError):
        return {}
    out: dict[str, str] = {}
    # a resumed run's args.yaml names its own last.pt as the model (the start is lost)
    if str(args.get("model", "")).endswith(".pt") and not args.get("resume"):
        out["started_from"] = str(args["model"])
    if isinstance(args.get("pretrained"), str):
        out["seeded_from"] = str(args["pretrained"])
    return out


def export_onnx(ul: Any, weights: Path, opts: TrainOptions) -> dict[str, Any]:
    """ONNX export (static shape, onnxslim) copied to ``<out>.onnx``."""
    h, w = opts.onnx_shape
    model = ul.YOLO(str(weights))
    produced = Path(
        model.export(
            format="onnx",
            imgsz=[h, w],
            opset=opts.opset,
            simplify=True,
            dynamic=opts.onnx_dynamic,
            half=False,
            device="cpu",
        )
    )
    dst = opts.stem.with_suffix(".onnx")
    _copy_atomic(produced, dst)
    digest = hashlib.sha256(dst.read_bytes()).hexdigest()
    return {
        "onnx": str(dst),
        "onnx_input": [1, 3, h, w],
        "onnx_dynamic": opts.onnx_dynamic,
        "onnx_opset": opts.opset,
        "onnx_bytes": dst.stat().st_size,
        "onnx_sha256": digest,
    }


def evaluate(ul: Any, weights: Path, data_yaml: Path, opts: TrainOptions) -> dict[str, Any]:
    """mAP50 and mAP50-95 on the test split (boxes; masks too for segmenters)."""
    model = ul.YOLO(str(weights))
    metrics = model.val(
        data=str(data_yaml),
        split="test",
        imgsz=opts.imgsz,
        batch=opts.batch,
        workers=opts.workers,
        device="cpu",
        plots=False,
        project=str(opts.project.resolve()),
        name=f"{opts.name}_test",
        exist_ok=True,
        verbose=False,
    )
    out: dict[str, float | int | None] = {
        "box_map50": float(metrics.box.map50),
        "box_map50_95": float(metrics.box.map),
    }
    if getattr(metrics, "seg", None) is not None and opts.model not in DETECTORS:
        out.update(
            {"mask_map50": float(metrics.seg.map50), "mask_map50_95": float(metrics.seg.map)}
        )
    out["images"] = int(getattr(metrics, "seen", 0) or 0) or None
    return out


def runtime_mask_iou(onnx: Path, data_yaml: Path, opts: TrainOptions) -> dict[str, Any]:
    """The exported segmenter through the runtime pipeline (onnxruntime), prompted with
    the true boxes of the dataset's test frames, against the exact instance masks."""
    from lightgrasp.data.evaluate import evaluate_masks
    from lightgrasp.perception.models.yolo import YoloSegmenter
    from lightgrasp.perception.pipeline import PerceptionPipeline
    from lightgrasp.perception.stages import CropPrompt, FullFramePrompt

    root = data_yaml.parent.parent  # DIR/<label set>/data.yaml -> DIR
    if not (root / "instances" / "test").is_dir():
        return {}
    name = "two-stage-crop" if opts.model == "seg-crops" else "two-stage-full"
    seg = YoloSegmenter(onnx, confidence=0.6, agnostic=True, threads=opts.threads)
    masks = CropPrompt(seg) if opts.model == "seg-crops" else FullFramePrompt(seg)
    pipe = PerceptionPipeline(name, masks=masks, models={"segmenter": seg}, detect_role=None)
    summary, _ = evaluate_masks(pipe, root, "test", "gt")
    return dict(summary, pipeline=name)


def runtime_boxes(onnx: Path, data_yaml: Path, opts: TrainOptions) -> dict[str, Any]:
    """The exported detector through onnxruntime on the test split: box mAP at its own
    size, at the zoom size and both merged (:func:`lightgrasp.data.evaluate.evaluate_boxes`)."""
    from lightgrasp.data.evaluate import evaluate_boxes

    root = data_yaml.parent.parent
    if not (root / "instances" / "test").is_dir():
        return {}
    return evaluate_boxes(onnx, root, "test", threads=opts.threads)


def _names(data_yaml: Path) -> list[str]:
    import yaml

    data = yaml.safe_load(data_yaml.read_text(encoding="utf-8")) or {}
    names = data.get("names", {})
    if isinstance(names, dict):
        return [str(names[k]) for k in sorted(names)]
    return [str(n) for n in names]


def write_model_card(opts: TrainOptions, record: dict[str, Any], summary: dict[str, Any]) -> Path:
    """``<out>.md`` (for people) and ``<out>.json`` (for programs); paths in them are
    relative (:func:`~lightgrasp.io.portable_path`), never this machine's."""
    from lightgrasp.io import atomic_write_text

    names = _names(Path(record["data_yaml"]))
    record = _card_record(opts, record, summary, names)
    atomic_write_text(opts.stem.with_suffix(".json"), json.dumps(record, indent=2) + "\n")
    lines = [
        *_card_intro(opts, record),
        *_card_table(opts, record, summary, names),
        *_card_runtime_rows(record),
        *_card_outro(opts, record),
    ]
    return atomic_write_text(opts.stem.with_suffix(".md"), "\n".join(lines))


def _card_record(
    opts: TrainOptions, record: dict[str, Any], summary: dict[str, Any], names: list[str]
) -> dict[str, Any]:
    """The training record with the classes, the dataset summary and portable paths."""
    from lightgrasp.io import portable_path

    config = (summary or {}).get("config")
    record = dict(
        record,
        classes=names,
        dataset=summary
        and {
            "seed": summary.get("seed"),
            "frames": summary.get("frames"),
            "image_format": summary.get("image_format"),
            "config": portable_path(config) if config else config,
        },
    )
    for key in CARD_PATHS:
        if record.get(key):
            record[key] = portable_path(record[key])
    record["command"] = opts.command
    return record


def _card_origin(opts: TrainOptions, record: dict[str, Any]) -> str:
    if record.get("started_from"):
        return (
            f"continued from the weights `{record['started_from']}` (a new run: its own "
            "learning-rate schedule; no pretrained weights from elsewhere)"
        )
    return (
        f"trained from the architecture YAML `{MODEL_YAMLS[opts.model]}` "
        "(no pretrained weights)"
        + (f", seeded from `{record['seeded_from']}`" if record.get("seeded_from") else "")
    )


def _card_intro(opts: TrainOptions, record: dict[str, Any]) -> list[str]:
    """The title, the model's one-paragraph description and the table header."""
    kind = {
        "det": "detector over the item classes",
        "det-objects": "class-agnostic detector (one class, `object`: every product on "
        "the shelf, named or not)",
        "seg": "class-agnostic segmenter (one class, plays FastSAM's role)",
        "seg-items": "one-stage segmenter over the item classes (detection + mask)",
        "seg-crops": "class-agnostic crop segmenter (one class, FastSAM's role in the "
        "two-stage-crop pipeline), trained on box-prompt crops",
        "seg-paper": "class-agnostic whole-frame segmenter of FastSAM-s's size (the "
        "`paper` pipeline: segment everything, then the box prompt)",
    }[opts.model]
    return [
        f"# {opts.stem.name}",
        "",
        f"{architecture_name(opts.model)} {kind}, {_card_origin(opts, record)}, on frames "
        "rendered by `lightgrasp dataset` (docs/dataset.md)"
        + (" and real frames (docs/realdata.md)" if "real" in record.get("per_source", {}) else "")
        + ". Ultralytics is AGPL-3.0 and says trained weights are too."
        + (f" Training run: `{opts.name}`." if opts.name != opts.stem.name else ""),
        "",
        "| | |",
        "|---|---|",
    ]


def _card_table(
    opts: TrainOptions, record: dict[str, Any], summary: dict[str, Any], names: list[str]
) -> list[str]:
    """The table rows from the file down to the test mAPs."""
    h, w = opts.onnx_shape
    frames = (summary or {}).get("frames", {})
    test = record.get("test", {})

    def metric(key: str) -> str:
        v = test.get(key)
        return "not measured" if v is None else f"{v:.3f}"

    lines = [
        f"| file | `{Path(record.get('onnx', opts.stem.with_suffix('.onnx'))).name}`"
        + (
            f" ({record['onnx_bytes'] / 1e6:.1f} MB, sha256 `{record['onnx_sha256'][:16]}...`)"
            if "onnx_bytes" in record
            else " (not exported)"
        )
        + " |",
        f"| input | 1x3x{h}x{w} float32 RGB in [0, 1], letterboxed (pad 114), "
        + ("dynamic H x W (default size in the metadata), " if opts.onnx_dynamic else "static, ")
        + f"opset {opts.opset} |",
        (
            f"| training size | {opts.imgsz} (square mosaics) on crops of the frames "
            "(`lightgrasp dataset crops`: box + 25 % margin, at least the input size) |"
            if opts.model == "seg-crops"
            else f"| training size | {opts.imgsz} (square mosaics); the 672x376 camera frame "
            f"letterboxes to {w}x{round(376 * w / 672)} |"
        ),
        f"| classes ({len(names)}) | {', '.join(f'{k} {n}' for k, n in enumerate(names))} |",
        f"| training data | seed {summary.get('seed', '?')}: train {frames.get('train', '?')}, "
        f"val {frames.get('val', '?')}, test {frames.get('test', '?')} frames |",
        f"| epochs | {record.get('epochs_done', '?')} of {opts.epochs} |",
        *(
            [f"| initialised from | `{opts.init_weights}` (tensors matching by name and shape) |"]
            if opts.init_weights is not None
            else []
        ),
        f"| test mAP50 (box) | {metric('box_map50')} |",
        f"| test mAP50-95 (box) | {metric('box_map50_95')} |",
    ]
    if opts.model not in DETECTORS:
        lines += [
            f"| test mAP50 (mask) | {metric('mask_map50')} |",
            f"| test mAP50-95 (mask) | {metric('mask_map50_95')} |",
        ]
    return lines


def _card_runtime_rows(record: dict[str, Any]) -> list[str]:
    """The onnxruntime measurements: box mAP per scale and the mask IoU."""
    lines = []
    boxes = record.get("runtime_boxes") or {}
    for key, what in (
        ("native", "one pass at the input size"),
        ("zoom", "one pass at 384x672"),
        ("two-scale", "both passes, NMS-merged"),
    ):
        if key in boxes:
            lines.append(
                f"| runtime test mAP50 / mAP50-95 (ONNX, {what}) | "
                f"{boxes[key]['map50']:.3f} / {boxes[key]['map50_95']:.3f} |"
            )
    for source, r in (record.get("per_source") or {}).items():
        lines.append(_source_row(source, r))
    runtime = record.get("runtime_mask_iou")
    if runtime:
        lines.append(
            f"| runtime mask IoU (ONNX, {runtime.get('pipeline')}, true-box prompts, test "
            f"split, exact instance masks) | median {runtime['iou_median']:.3f}, "
            f"p10 {runtime['iou_p10']:.3f}, {runtime['at_least_0.9']:.0%} of "
            f"{runtime['items']} items >= 0.9 |"
        )
    return lines


def _source_row(source: str, r: dict[str, Any]) -> str:
    """One model card row of the per-source test accuracy (onnxruntime)."""
    if "native" in r:
        what = f"box mAP50 {r['native']['map50']:.3f}, mAP50-95 {r['native']['map50_95']:.3f}"
    else:
        what = f"true-box mask IoU median {r.get('iou_median', 0):.3f} of {r['items']} items"
    return f"| runtime test accuracy, {source} frames ({r.get('frames', '?')}) | {what} |"


def _card_outro(opts: TrainOptions, record: dict[str, Any]) -> list[str]:
    """The training time row, the command that reproduces the model and the metric note."""
    return [
        f"| training time | {record.get('train_time_s') or '?'} s "
        f"(CPU, {opts.threads} torch thread(s)) |",
        "",
        "Reproduce (after generating the dataset, see `scripts/train_models.sh`):",
        "",
        "```",
        opts.command or "(command not recorded)",
        "```",
        "",
        'Metrics: `model.val(split="test")` at the training size on the held-out test split '
        "(frame seeds disjoint from train and val).",
        "",
    ]
