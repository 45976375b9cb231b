"""Open an ONNX model with onnxruntime (imported here, lazily) and read what it says about
itself: the input size, the output shapes and the class names.

Class names come from, in this order: the ``class_names`` argument, the ``names`` entry
Ultralytics writes into the ONNX metadata (``"{0: 'can', 1: 'box'}"``), a sidecar file
next to the model (``MODEL.names``: one name a line; or ``MODEL.json`` with a ``names``
or ``classes`` list or ``{index: name}`` mapping, e.g. the model card ``lightgrasp train``
writes). Without any, classes are named by their index.

Execution providers: ``providers=None`` chooses them automatically (TensorRT, CUDA,
CPU, as installed; ``$LIGHTGRASP_PROVIDERS`` overrides:
:mod:`~lightgrasp.perception.models.providers`); ``ModelInfo.providers`` records the
ones the session runs on, first the one that takes the nodes it can run.
"""

from __future__ import annotations

import ast
import json
import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lightgrasp.errors import InputError, ModelNotInstalledError

log = logging.getLogger(__name__)

#: onnxruntime's session option: pool threads stop spinning when a run returns.
SPIN_STOP = "session.force_spinning_stop"

#: Where the shipped models live and how to get them (for error messages).
HOW_TO_GET = (
    "train and export them with `lightgrasp train` (see models/README.md), or point "
    "--models (or $LIGHTGRASP_MODELS) at a directory of YOLO11 / YOLOv8 ONNX exports"
)


class ModelFormatError(InputError):
    """An ONNX file does not have the layout its adapter expects; the message says what
    was expected and what the file has."""


@dataclass(frozen=True)
class ModelInfo:
    """What an ONNX model declares. Shapes hold None for dynamic dimensions."""

    path: Path
    input_name: str
    input_shape: tuple[int | None, ...]
    input_size: tuple[int, int]  # (H, W) the adapter feeds
    output_names: tuple[str, ...]
    output_shapes: tuple[tuple[int | None, ...], ...]
    class_names: tuple[str, ...]
    task: str | None
    metadata: dict[str, str] = field(default_factory=dict, compare=False)
    # the execution providers the session runs on, in onnxruntime's order of preference
    providers: tuple[str, ...] = ()


def require_file(path: str | Path, role: str) -> Path:
    p = Path(path)
    if not p.is_file():
        raise ModelNotInstalledError(f"{role} model not found: {p}; {HOW_TO_GET}")
    return p


def _shape(dims: Sequence[Any]) -> tuple[int | None, ...]:
    return tuple(int(d) if isinstance(d, int) and d > 0 else None for d in dims)


def _names_from_metadata(text: str) -> tuple[str, ...] | None:
    try:
        value = ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return None
    return _names_from_value(value)


def _names_from_value(value: Any) -> tuple[str, ...] | None:
    if isinstance(value, dict):
        try:
            items = sorted((int(k), str(v)) for k, v in value.items())
        except (TypeError, ValueError):
            return None
        if [k for k, _ in items] != list(range(len(items))):
            return None
        return tuple(v for _, v in items)
    if isinstance(value, (list, tuple)):
        return tuple(str(v) for v in value)
    return None


def sidecar_names(path: Path) -> tuple[str, ...] | None:
    txt = path.with_suffix(".names")
    if txt.is_file():
        names = [ln.strip() for ln in txt.read_text().splitlines() if ln.strip()]
        return tuple(names) or None
    js = path.with_suffix(".json")
    if js.is_file():
        try:
            data = json.loads(js.read_text())
        except json.JSONDecodeError as exc:
            raise ModelFormatError(f"class-name sidecar {js} is not valid JSON: {exc}") from exc
        if isinstance(data, dict):
            for key in ("names", "classes"):
                if key in data:
                    found = _names_from_value(data[key])
                    if found is None:
                        raise ModelFormatError(f"{js}: {key!r} must be a list or {{i: name}}")
                    return found
    return None


def imgsz_from_metadata(meta: Mapping[str, str]) -> tuple[int, int] | None:
    """(H, W) from an Ultralytics export's ``imgsz`` metadata (``640`` or ``[h, w]``);
    None when it is missing or malformed."""
    try:
        imgsz = ast.literal_eval(meta.get("imgsz", ""))
    except (ValueError, SyntaxError):
        return None
    if isinstance(imgsz, int):
        return imgsz, imgsz
    if isinstance(imgsz, list | tuple) and len(imgsz) == 2:
        return int(imgsz[0]), int(imgsz[1])
    return None


def _input_size(shape: tuple[int | None, ...], meta: dict[str, str], path: Path) -> tuple[int, int]:
    if shape[2] is not None and shape[3] is not None:
        return int(shape[2]), int(shape[3])
    size = imgsz_from_metadata(meta)
    if size is not None:
        return size
    raise ModelFormatError(
        f"{path}: the input size is dynamic {shape} and the metadata has no imgsz; "
        "pass input_size=(H, W)"
    )


def open_session(
    path: str | Path,
    *,
    role: str,
    threads: int = 2,
    class_names: Sequence[str] | None = None,
    input_size: tuple[int, int] | None = None,
    providers: Sequence[str] | None = None,
) -> tuple[Any, ModelInfo]:
    """(onnxruntime.InferenceSession, ModelInfo) for the model at ``path``.

    ``threads``: intra-op threads (inter-op 1, sequential execution). ``providers``:
    onnxruntime execution providers in order; None chooses them (see the module doc;
    :class:`~lightgrasp.perception.models.providers.ProviderError` for a bad name). Raises
    :class:`ModelNotInstalledError` for a missing file or onnxruntime, and
    :class:`ModelFormatError` for a file onnxruntime cannot load or whose input is not
    one (1, 3, H, W) float image.
    """
    p = require_file(path, role)
    sess = _load(p, role, threads, providers)
    inputs = sess.get_inputs()
    ishape = _image_input_shape(inputs, role, p)
    meta = dict(sess.get_modelmeta().custom_metadata_map)
    names = _class_names(class_names, meta, p)
    size = tuple(int(v) for v in input_size) if input_size else _input_size(ishape, meta, p)
    if ishape[2] is not None and (size[0], size[1]) != (ishape[2], ishape[3]):
        raise ModelFormatError(f"{role} model {p} has a fixed input {ishape}, not {size}")
    outputs = sess.get_outputs()
    info = ModelInfo(
        path=p,
        input_name=inputs[0].name,
        input_shape=ishape,
        input_size=(int(size[0]), int(size[1])),
        output_names=tuple(o.name for o in outputs),
        output_shapes=tuple(_shape(o.shape) for o in outputs),
        class_names=names or (),
        task=meta.get("task"),
        metadata=meta,
        providers=tuple(sess.get_providers()),
    )
    log.info("%s model %s runs on %s", role, p.name, ", ".join(info.providers))
    return sess, info


def _load(p: Path, role: str, threads: int, providers: Sequence[str] | None) -> Any:
    """An onnxruntime session of ``p``: ``threads`` intra-op, one inter-op, sequential."""
    try:
        import onnxruntime as ort
    except ImportError as exc:
        raise ModelNotInstalledError(
            "onnxruntime is not installed: pip install onnxruntime"
        ) from exc
    from lightgrasp.perception.models.providers import choose_providers, session_providers

    names = choose_providers(providers)
    opts = session_options(ort, threads)
    try:
        return ort.InferenceSession(str(p), sess_options=opts, providers=session_providers(names))
    except Exception as exc:  # onnxruntime raises its own Fail / InvalidGraph types
        raise ModelFormatError(f"{role} model {p} cannot be loaded by onnxruntime: {exc}") from exc


def session_options(ort: Any, threads: int) -> Any:
    """``threads`` intra-op threads, one inter-op, sequential; the pool threads spin
    between the operators of a run (low latency) but stop when the run returns."""
    if int(threads) < 1:
        raise InputError(f"threads must be >= 1, got {threads}")
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = int(threads)
    opts.inter_op_num_threads = 1
    opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    opts.log_severity_level = 3
    # A pipeline alternates two sessions and Python work: a pool still spinning after
    # its run takes one of two cores from the next (docs/perception.md "Thread
    # spinning": the two networks alternated 2.1x faster, p90 / median 1.1x).
    opts.add_session_config_entry(SPIN_STOP, "1")
    return opts


def _image_input_shape(inputs: Sequence[Any], role: str, p: Path) -> tuple[int | None, ...]:
    """The shape of the model's one input, checked to be a (1, 3, H, W) float image."""
    if len(inputs) != 1:
        raise ModelFormatError(
            f"{role} model {p}: expected one image input, got {[i.name for i in inputs]}"
        )
    ishape = _shape(inputs[0].shape)
    if len(ishape) != 4 or ishape[1] not in (3, None) or inputs[0].type != "tensor(float)":
        raise ModelFormatError(
            f"{role} model {p}: expected a (1, 3, H, W) float input, got {inputs[0].shape} "
            f"{inputs[0].type}"
        )
    return ishape


def _class_names(
    given: Sequence[str] | None, meta: dict[str, str], p: Path
) -> tuple[str, ...] | None:
    """Class names from ``given``, else the ONNX metadata, else a sidecar (see the
    module doc); None without any."""
    names: tuple[str, ...] | None = tuple(given) if given is not None else None
    if names is None and "names" in meta:
        names = _names_from_metadata(meta["names"])
    if names is None:
        names = sidecar_names(p)
    return names
