"""INT8 models by onnxruntime's static quantization, calibrated on rendered frames.

    report = quantize_model("detector", data=Path("datasets/grocery"), split="val")

What it does, with onnxruntime's own tools only (``onnxruntime.quantization``):

1. ``onnx.version_converter`` to opset 13 (per-channel Q/DQ nodes need it; the exports
   are opset 12), then ``quant_pre_process`` (symbolic shape inference + graph
   optimisation);
2. a calibration reader over frames of a TRAIN or VAL split, preprocessed exactly as the
   runtime adapters do: the letterboxed whole frame at each input size the model runs at
   (the detector: its own 192x320 and the 384x672 zoom pass), or, for the box-prompted
   crop segmenter, the letterboxed crop around each labelled item's true box
   (:func:`~lightgrasp.perception.models.prompt.crop_region` with the pipeline's margin
   and zoom);
3. ``quantize_static`` in QDQ format, per-channel INT8 weights, UINT8 activations, with
   the box/score decode after the head's last convolutions left in FP32
   (``nodes_to_exclude``: the DFL, the anchor arithmetic and the final Concat, which
   mixes pixel coordinates with scores in [0, 1] and cannot share one INT8 scale) and,
   by default (``exclude="decode+ends"``, chosen on the val split), the first
   convolution and the last one of each head branch too.

The INT8 file is written beside the FP32 one as ``NAME_int8.onnx`` (the suffix of
``lightgrasp.pipelines.PRECISIONS["int8"]``) with the FP32 file's metadata (class names,
input size). Whether it is kept is decided by measuring it (``lightgrasp evaluate
--precision int8``); see docs/perception.md.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.errors import InputError, ModelNotInstalledError

__all__ = [
    "CALIBRATION_SPLITS",
    "METHODS",
    "QUANTIZABLE",
    "QuantizeReport",
    "calibration_blobs",
    "decode_nodes",
    "int8_name",
    "quantize_model",
]

#: Model (a key of ``lightgrasp.pipelines.MODEL_FILES``) -> how its input is calibrated.
QUANTIZABLE = {
    "detector": "frames",
    "object-detector": "frames",
    "crop-segmenter": "crops",
    "object-segmenter": "crops",
    "segmenter": "frames",
    "one-stage": "frames",
}
#: Never calibrate on the test split: it is where the INT8 file is measured.
CALIBRATION_SPLITS = ("train", "val")
#: Calibration: min / max over all inputs, their moving average, or histogram ones (these
#: keep every intermediate output in memory: a few frames only).
METHODS = ("minmax", "minmax-avg", "percentile", "entropy")
#: Which operators get INT8 inputs: every one onnxruntime can quantize, or convolutions
#: only (SiLU, Concat, Resize, MaxPool stay FP32 between them).
OPS = ("all", "conv")
#: The detector's zoom pass (PipelineConfig.zoom_size): a dynamic model is calibrated at
#: its own size and at this one.
ZOOM_SIZE = (384, 672)


@dataclass(frozen=True)
class QuantizeReport:
    model: str
    source: Path
    output: Path
    calibration_inputs: int
    input_sizes: tuple[tuple[int, int], ...]
    excluded_nodes: tuple[str, ...]
    method: str
    ops: str
    exclude: str
    preprocessed: bool
    size_bytes: int

    def as_dict(self) -> dict[str, Any]:
        return {
            "model": self.model,
            "source": self.source.name,
            "output": self.output.name,
            "calibration_inputs": self.calibration_inputs,
            "input_sizes": [list(s) for s in self.input_sizes],
            "excluded_nodes": len(self.excluded_nodes),
            "method": self.method,
            "ops": self.ops,
            "exclude": self.exclude,
            "preprocessed": self.preprocessed,
            "size_mb": round(self.size_bytes / 1e6, 2),
        }


def int8_name(name: str) -> str:
    from lightgrasp.pipelines import model_file_name

    return model_file_name(name, "int8")


def _frame_sizes(info: Any) -> list[tuple[int, int]]:
    sizes = [(int(info.input_size[0]), int(info.input_size[1]))]
    if info.input_shape[2] is None and ZOOM_SIZE not in sizes:
        sizes.append(ZOOM_SIZE)
    return sizes


def calibration_blobs(
    kind: str,
    data: Path,
    split: str,
    sizes: Sequence[tuple[int, int]],
    *,
    frames: int,
    max_inputs: int = 400,
    margin: float = 0.25,
    max_zoom: float = 2.0,
) -> Iterator[np.ndarray]:
    """(1, 3, H, W) float32 inputs, as the adapters feed the model: whole frames
    letterboxed at each of ``sizes`` (``kind`` "frames") or crops around each labelled
    item's true box letterboxed at ``sizes[0]`` ("crops"); at most ``max_inputs``."""
    from lightgrasp.data.evaluate import frame_stems, gt_boxes, load_frame
    from lightgrasp.perception.models.letterbox import letterbox, to_blob
    from lightgrasp.perception.models.prompt import crop_region

    if split not in CALIBRATION_SPLITS:
        raise InputError(f"calibrate on one of {CALIBRATION_SPLITS}, not {split!r}")
    n = 0
    for stem in frame_stems(data, split, frames):
        rgb, inst, meta = load_frame(data, split, stem)
        if kind == "frames":
            regions: list[Any] = [None]
        else:
            h, w = sizes[0]
            boxes, _ = gt_boxes(inst, meta)
            regions = [
                crop_region(b, rgb.shape[:2], margin=margin,
                            min_size=(int(h / max_zoom), int(w / max_zoom)))
                for b in boxes
            ]  # fmt: skip
        for region in regions:
            for size in sizes if kind == "frames" else sizes[:1]:
                yield to_blob(letterbox(rgb, size, region=region)[0])
                n += 1
                if n >= max_inputs:
                    return


def decode_nodes(model: Any) -> list[str]:
    """Names of the nodes of the YOLO head's decode (an ``onnx.ModelProto``): every node
    of the module that makes ``output0`` except its convolution branches (``cv2`` box,
    ``cv3`` class, ``cv4`` mask-coefficient, ``proto``): DFL softmax/conv, anchors, the
    sigmoid over the scores and the final Concat."""
    producer = {o: n for n in model.graph.node for o in n.output}
    out0 = model.graph.output[0].name
    if out0 not in producer or not producer[out0].name.startswith("/model."):
        return []
    head = "/".join(producer[out0].name.split("/")[:2]) + "/"
    branches = tuple(f"{head}{b}" for b in ("cv2", "cv3", "cv4", "proto"))
    return [
        n.name
        for n in model.graph.node
        if n.name.startswith(head) and not n.name.startswith(branches)
    ]


def head_output_nodes(model: Any) -> list[str]:
    """The first convolution and the last convolution of each head branch
    (``/model.23/cv3.0/cv3.0.2/Conv``): the layers whose INT8 error reaches the input
    and the boxes and scores most directly."""
    convs = [n.name for n in model.graph.node if n.op_type == "Conv"]
    decode = decode_nodes(model)
    head = decode[0].split("/")[1] if decode else None
    last = [
        n for n in convs
        if (p := n.split("/")) and len(p) == 5 and p[1] == head
        and p[2].startswith(("cv2", "cv3", "cv4")) and p[3].endswith(".2") and p[4] == "Conv"
    ]  # fmt: skip
    return convs[:1] + last


#: What stays FP32: nothing, the decode (default), or the decode and the convolutions
#: nearest the input and the outputs.
EXCLUDES = ("none", "decode", "decode+ends")


def excluded_nodes(model: Any, exclude: str) -> list[str]:
    if exclude not in EXCLUDES:
        raise InputError(f"exclude must be one of {EXCLUDES}, got {exclude!r}")
    if exclude == "none":
        return []
    nodes = decode_nodes(model)
    return nodes + head_output_nodes(model) if exclude == "decode+ends" else nodes


def _calibration(q: Any, method: str) -> Any:
    c = q.CalibrationMethod
    return {"percentile": c.Percentile, "entropy": c.Entropy}.get(method, c.MinMax)


def _extra_options(method: str) -> dict[str, Any]:
    if method.startswith("minmax"):  # bounded memory: ranges merged every 32 inputs
        return {"CalibMaxIntermediateOutputs": 32, "CalibMovingAverage": method == "minmax-avg"}
    return {}


class _Reader:
    """onnxruntime's CalibrationDataReader protocol (``get_next``) over a list of blobs."""

    def __init__(self, input_name: str, blobs: list[np.ndarray]) -> None:
        self._it = iter([{input_name: b} for b in blobs])

    def get_next(self) -> dict[str, np.ndarray] | None:
        return next(self._it, None)

    def rewind(self) -> None:  # pragma: no cover - not used by static quantization
        raise NotImplementedError


def _ort_quantization() -> Any:
    try:
        import onnx  # noqa: F401
        from onnxruntime import quantization
    except ImportError as exc:
        raise ModelNotInstalledError(
            "quantization needs onnx and onnxruntime: pip install 'lightgrasp[quantize]'"
        ) from exc
    return quantization


#: Per-channel QuantizeLinear / DequantizeLinear (their ``axis``) need opset 13.
MIN_OPSET = 13


def _upgrade_opset(src: Path, tmp: Path) -> Path:
    """The model at opset >= 13 (``onnx.version_converter``; the exports are opset 12)."""
    import onnx
    from onnx import version_converter

    m = onnx.load(str(src))
    opset = max((o.version for o in m.opset_import if o.domain in ("", "ai.onnx")), default=0)
    if opset >= MIN_OPSET:
        return src
    out = tmp / "opset13.onnx"
    onnx.save(version_converter.convert_version(m, MIN_OPSET), str(out))
    return out


def _preprocess(q: Any, src: Path, tmp: Path) -> tuple[Path, bool]:
    """``quant_pre_process`` into ``tmp``; the source itself if it fails."""
    out = tmp / "pre.onnx"
    try:
        q.quant_pre_process(str(src), str(out), auto_merge=True)
    except Exception:  # onnxruntime's shape inference raises bare Exceptions
        return src, False
    return out, True


def _copy_metadata(src: Path, dst: Path) -> None:
    import onnx

    source, target = onnx.load(str(src)), onnx.load(str(dst))
    have = {p.key for p in target.metadata_props}
    for p in source.metadata_props:
        if p.key not in have:
            target.metadata_props.add(key=p.key, value=p.value)
    target.metadata_props.add(key="precision", value="int8")
    onnx.save(target, str(dst))


def _check_options(
    model: str, method: str, ops: str, exclude: str, frames: int, max_inputs: int
) -> None:
    if model not in QUANTIZABLE:
        raise InputError(f"unknown model {model!r}: expected one of {', '.join(QUANTIZABLE)}")
    if method not in METHODS:
        raise InputError(f"unknown calibration method {method!r}: expected one of {METHODS}")
    if ops not in OPS:
        raise InputError(f"ops must be one of {OPS}, got {ops!r}")
    if exclude not in EXCLUDES:
        raise InputError(f"exclude must be one of {EXCLUDES}, got {exclude!r}")
    if frames < 1 or max_inputs < 1:
        raise InputError(f"frames and max_inputs must be >= 1, got {frames}, {max_inputs}")


def quantize_model(
    model: str,
    *,
    data: Path,
    split: str = "val",
    models_dir: Path | None = None,
    frames: int = 60,
    max_inputs: int = 400,
    method: str = "minmax",
    exclude: str = "decode+ends",
    ops: str = "all",
    preprocess: bool = True,
    output: Path | None = None,
) -> QuantizeReport:
    """Quantize ``model`` (a key of :data:`QUANTIZABLE`) to ``NAME_int8.onnx``."""
    from lightgrasp.perception.models.files import default_models_dir
    from lightgrasp.perception.models.session import open_session, require_file
    from lightgrasp.pipelines import MODEL_FILES

    _check_options(model, method, ops, exclude, frames, max_inputs)
    d = Path(models_dir) if models_dir is not None else default_models_dir()
    src = require_file(d / MODEL_FILES[model], model)
    dst = output or d / int8_name(MODEL_FILES[model])
    q = _ort_quantization()
    _, info = open_session(src, role=model, threads=1)
    sizes = _frame_sizes(info) if QUANTIZABLE[model] == "frames" else _frame_sizes(info)[:1]
    blobs = list(calibration_blobs(QUANTIZABLE[model], data, split, sizes, frames=frames,
                                   max_inputs=max_inputs))  # fmt: skip
    if not blobs:
        raise InputError(f"{data}/{split}: no calibration inputs for the {model}")
    import onnx

    with tempfile.TemporaryDirectory() as tmp:
        up = _upgrade_opset(src, Path(tmp))
        pre, ok = _preprocess(q, up, Path(tmp)) if preprocess else (up, False)
        excluded = excluded_nodes(onnx.load(str(pre)), exclude)
        q.quantize_static(
            str(pre), str(dst), _Reader(info.input_name, blobs),
            quant_format=q.QuantFormat.QDQ, per_channel=True,
            activation_type=q.QuantType.QUInt8, weight_type=q.QuantType.QInt8,
            nodes_to_exclude=excluded,
            op_types_to_quantize=["Conv"] if ops == "conv" else None,
            calibrate_method=_calibration(q, method),
            extra_options=_extra_options(method),
        )  # fmt: skip
    _copy_metadata(src, dst)
    return QuantizeReport(
        model=model, source=src, output=dst, calibration_inputs=len(blobs),
        input_sizes=tuple(sizes), excluded_nodes=tuple(excluded),
        method=method, ops=ops, exclude=exclude, preprocessed=ok,
        size_bytes=dst.stat().st_size,
    )  # fmt: skip
