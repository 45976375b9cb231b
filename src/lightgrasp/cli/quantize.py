"""``lightgrasp quantize``: INT8 models by onnxruntime's static quantization.

    lightgrasp quantize --data DIR [--split val] [--model detector ...] [--frames N]
                        [--method minmax] [--ops all|conv] [--exclude decode+ends]
                        [--models DIR] [--out FILE.onnx] [--json]

Calibrates on frames of a TRAIN or VAL split of a rendered dataset (``lightgrasp
dataset``), preprocessed as the runtime adapters do (letterboxed frames at each input
size; crops around the true boxes for the crop segmenter), and writes ``NAME_int8.onnx``
beside the FP32 model (QDQ, per-channel INT8 weights, the head's decode in FP32). Then
measure it on the TEST split: ``lightgrasp evaluate --data DIR --boxes --precision int8``
(detector) and ``lightgrasp evaluate --data DIR --precision int8`` (segmenter). See
docs/perception.md (INT8) for the accuracy bar and the measured figures.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from lightgrasp.errors import InputError

#: The default pipeline's models (``two-stage-crop``).
DEFAULT_MODELS = ("detector", "crop-segmenter")


def register(subparsers: Any) -> None:
    from lightgrasp.data.quantize import CALIBRATION_SPLITS, EXCLUDES, METHODS, OPS, QUANTIZABLE

    p = subparsers.add_parser(
        "quantize",
        help="INT8 ONNX models by onnxruntime static quantization, calibrated on a split",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--data", required=True, type=Path, help="dataset folder")
    p.add_argument("--split", choices=CALIBRATION_SPLITS, default="val", help="default val")
    p.add_argument(
        "--model", action="append", choices=QUANTIZABLE, default=None,
        help=f"model(s) to quantize (repeatable; default {', '.join(DEFAULT_MODELS)})",
    )  # fmt: skip
    p.add_argument("--frames", type=int, default=60, help="calibration frames (default 60)")
    p.add_argument(
        "--max-inputs", type=int, default=400, help="calibration inputs at most (default 400)"
    )
    p.add_argument("--method", choices=METHODS, default="minmax", help="calibration (minmax)")
    p.add_argument("--ops", choices=OPS, default="all", help="operators quantized (all)")
    p.add_argument(
        "--exclude", choices=EXCLUDES, default="decode+ends", help="kept FP32 (decode+ends)"
    )
    p.add_argument("--models", type=Path, default=None, help="directory of the ONNX models")
    p.add_argument("--out", type=Path, default=None, help="output file (one --model only)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lightgrasp.data.quantize import quantize_model

    if not args.data.is_dir():
        raise InputError(f"--data {args.data} is not a folder")
    models = args.model or list(DEFAULT_MODELS)
    if args.out is not None and len(models) != 1:
        raise InputError("--out needs exactly one --model")
    reports = []
    for model in models:
        r = quantize_model(
            model, data=args.data, split=args.split, models_dir=args.models,
            frames=args.frames, max_inputs=args.max_inputs, method=args.method,
            exclude=args.exclude, ops=args.ops, output=args.out,
        )  # fmt: skip
        reports.append(r.as_dict() | {"output_path": str(r.output)})
        if not args.json:
            d = reports[-1]
            print(
                f"{model}: {d['source']} -> {r.output} ({d['size_mb']} MB), "
                f"{d['calibration_inputs']} calibration inputs from {args.split}, "
                f"{d['method']}, ops {d['ops']}, {d['excluded_nodes']} nodes FP32"
            )
    if args.json:
        print(json.dumps(reports, indent=2))
    return 0
