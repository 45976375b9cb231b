"""One bare forward of the same ONNX files in onnxruntime (CPU provider) and OpenVINO
(CPU), 2 threads each, interleaved, on one fixed random input per model.

Run: ``python benchmarks/bench_openvino_vs_onnxruntime.py [ROUNDS] [MODEL:HxW ...]``
(default 20 rounds over the default pipeline's FP32 and INT8 files at their run-time
sizes). Needs ``pip install openvino``. Prints the medians and the largest output
difference between the two runtimes relative to the output's range (a sanity check that
both run the same graph). With the default models it then times the dynamic-shape
detector as the pipeline feeds it, its input size changing from call to call (board,
near crops: 192x320, 160x224, 224x288, 128x192 in turn): OpenVINO FP32 with one dynamic
compiled model against onnxruntime's FP32 and INT8 sessions. Figures: docs/perception.md,
INT8.
"""

from __future__ import annotations

import sys
import time
from functools import partial
from pathlib import Path

import numpy as np

MODELS = Path(__file__).resolve().parents[1] / "models"
DEFAULT = [
    f"{MODELS / name}.onnx:{size}"
    for name, size in (
        ("yolo11n_grocery_det", "192x320"),
        ("yolo11n_grocery_det_int8", "192x320"),
        ("yolo11n_grocery_seg_crops", "224x224"),
        ("yolo11n_grocery_seg_crops_int8", "224x224"),
        ("yolo11n_grocery_det", "384x672"),
        ("yolo11n_grocery_det_int8", "384x672"),
    )
]


def _ort(path: str) -> tuple[object, str]:
    import onnxruntime as ort

    from lightgrasp.perception.models.session import session_options

    o = session_options(ort, 2)  # as the pipelines open theirs (the pools stop spinning)
    s = ort.InferenceSession(path, o, providers=["CPUExecutionProvider"])
    return s, s.get_inputs()[0].name


def _ov(core: object, path: str, h: int, w: int) -> tuple[object, object]:
    m = core.read_model(path)  # type: ignore[attr-defined]
    m.reshape({m.inputs[0].any_name: [1, 3, h, w]})
    cfg = {"INFERENCE_NUM_THREADS": 2, "PERFORMANCE_HINT": "LATENCY", "NUM_STREAMS": 1}
    c = core.compile_model(m, "CPU", cfg)  # type: ignore[attr-defined]
    return c.create_infer_request(), c.outputs[0]


def _time(fn: object) -> float:
    t0 = time.perf_counter()
    fn()  # type: ignore[operator]
    return time.perf_counter() - t0


def main(rounds: int, specs: list[str]) -> None:
    import onnxruntime as ort
    import openvino as ov

    core = ov.Core()
    for spec in specs:
        path, hw = spec.rsplit(":", 1)
        h, w = (int(v) for v in hw.split("x"))
        x = np.random.default_rng(0).random((1, 3, h, w), dtype=np.float32)
        sess, name = _ort(path)
        req, out = _ov(core, path, h, w)
        a = sess.run(None, {name: x})[0]  # type: ignore[attr-defined]
        b = req.infer({0: x})[out]  # type: ignore[attr-defined]
        err = float(np.abs(a - b).max() / (np.abs(a).max() + 1e-9))
        run_ort = partial(sess.run, None, {name: x})  # type: ignore[attr-defined]
        run_ov = partial(req.infer, {0: x})  # type: ignore[attr-defined]
        for _ in range(3):
            run_ort(), run_ov()
        t_ort, t_ov = [], []
        for _ in range(rounds):
            t_ort.append(_time(run_ort))
            t_ov.append(_time(run_ov))
        print(
            f"{Path(path).name} {h}x{w}: onnxruntime {1e3 * np.median(t_ort):.1f} ms, "
            f"openvino {1e3 * np.median(t_ov):.1f} ms, max rel. output diff {err:.2e}",
            flush=True,
        )
    if specs == DEFAULT:
        _alternating_shapes(core, rounds)
    print("onnxruntime", ort.__version__, "openvino", ov.__version__)


SHAPES = ((192, 320), (160, 224), (224, 288), (128, 192))


def _alternating_shapes(core: object, rounds: int) -> None:
    cfg = {"INFERENCE_NUM_THREADS": 2, "PERFORMANCE_HINT": "LATENCY", "NUM_STREAMS": 1}
    fp32, int8 = (str(MODELS / f"yolo11n_grocery_det{s}.onnx") for s in ("", "_int8"))
    ov_model = core.compile_model(core.read_model(fp32), "CPU", cfg)  # type: ignore[attr-defined]
    req = ov_model.create_infer_request()
    runs = {"openvino fp32": lambda x: req.infer({0: x})}
    for label, path in (("onnxruntime fp32", fp32), ("onnxruntime int8", int8)):
        sess, name = _ort(path)
        runs[label] = partial(lambda x, s, n: s.run(None, {n: x}), s=sess, n=name)  # type: ignore[attr-defined]
    rng = np.random.default_rng(0)
    xs = [rng.random((1, 3, h, w), dtype=np.float32) for h, w in SHAPES]
    times: dict[str, list[float]] = {k: [] for k in runs}
    for n in range(rounds + 1):  # the first round warms every shape up, untimed
        for x in xs:
            for k, fn in runs.items():
                t = _time(partial(fn, x))
                if n:
                    times[k].append(t)
    cells = ", ".join(f"{k} {1e3 * np.median(v):.1f} ms" for k, v in times.items())
    print(f"detector, input size changing every call ({len(SHAPES)} sizes): {cells}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 20, sys.argv[2:] or DEFAULT)
