"""Two onnxruntime sessions alternated, as the pipeline runs them: pool threads that stop
spinning when a run returns (the project's sessions) against pools left spinning
(onnxruntime's default) and no spinning at all.

Run: ``PYTHONPATH=src python benchmarks/bench_spinning.py [--rounds 3] [--reps 150]
[--threads 2] [--precision int8]``. Each rep: the detector at 192x320, a few
milliseconds of NumPy work (the postprocess and prompt stages stand-in), the crop
segmenter at 224x224, NumPy work again. The three modes run in turn, ``--rounds``
times, so a change of machine load falls on all of them. Prints each mode's medians and
p90s (ms) and the steal time the machine reported while it ran (/proc/stat).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from lightgrasp.bench.cpu_noise import cpu_times, steal_pct
from lightgrasp.perception.models.files import require_models
from lightgrasp.perception.models.session import SPIN_STOP, session_options

MODES = ("stop after run", "spin (default)", "no spinning")


def _options(ort: Any, mode: str, threads: int) -> Any:
    opts = session_options(ort, threads)  # spinning stops after each run
    if mode == "spin (default)":
        opts.add_session_config_entry(SPIN_STOP, "0")
    elif mode == "no spinning":
        opts.add_session_config_entry("session.intra_op.allow_spinning", "0")
    return opts


def _numpy_work(rng: np.random.Generator) -> None:
    np.sort(rng.random(50_000))


def run_mode(mode: str, paths: dict[str, Any], threads: int, reps: int) -> dict[str, Any]:
    import onnxruntime as ort

    sessions = []
    for role, hw in (("detector", (192, 320)), ("segmenter", (224, 224))):
        s = ort.InferenceSession(
            str(paths[role]), _options(ort, mode, threads), providers=["CPUExecutionProvider"]
        )
        x = np.random.default_rng(0).random((1, 3, *hw), dtype=np.float32)
        sessions.append((s, {s.get_inputs()[0].name: x}))
    rng = np.random.default_rng(1)
    for _ in range(10):
        for s, feed in sessions:
            s.run(None, feed)
    t: dict[str, list[float]] = {"detector": [], "segmenter": [], "numpy": [], "total": []}
    before = cpu_times()
    for _ in range(reps):
        t0 = time.perf_counter()
        sessions[0][0].run(None, sessions[0][1])
        t1 = time.perf_counter()
        _numpy_work(rng)
        t2 = time.perf_counter()
        sessions[1][0].run(None, sessions[1][1])
        t3 = time.perf_counter()
        _numpy_work(rng)
        t4 = time.perf_counter()
        for k, v in (("detector", t1 - t0), ("segmenter", t3 - t2),
                     ("numpy", t2 - t1 + t4 - t3), ("total", t4 - t0)):  # fmt: skip
            t[k].append(v * 1000.0)
    out: dict[str, Any] = {
        k: (float(np.median(v)), float(np.percentile(v, 90))) for k, v in t.items()
    }
    out["steal_pct"] = steal_pct(before, cpu_times())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--reps", type=int, default=150)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--precision", choices=("fp32", "int8"), default="int8")
    a = ap.parse_args()
    from lightgrasp.bench.hardware import hardware_report

    paths = require_models("two-stage-crop", precision=a.precision)
    print(f"CPU {hardware_report()['cpu_model']}; {a.precision}, {a.threads} threads")
    for r in range(a.rounds):
        for mode in MODES:
            o = run_mode(mode, paths, a.threads, a.reps)
            cells = "  ".join(f"{k} {o[k][0]:.2f}/{o[k][1]:.2f}" for k in
                              ("detector", "segmenter", "numpy", "total"))  # fmt: skip
            print(f"round {r + 1}  {mode:15s} {cells}  steal {o['steal_pct']}%")


if __name__ == "__main__":
    main()
