"""``precision: auto``: each model's faster file on this machine, measured once, remembered.

INT8 (``NAME_int8.onnx``, ``lightgrasp quantize``) beats its FP32 original only where the
CPU has fast 8-bit dot products: on a Zen-3 EPYC (AVX2, no VNNI) the default path ran
29 ms INT8 against 34 ms FP32, on a Zen-1 EPYC 78-80 ms INT8 against 74.6 ms FP32
(docs/perception.md). Both files passed the accuracy bar (docs/perception.md, INT8), so
the choice is about speed alone, and the machine decides it:

    path = faster_file(fp32_path, int8_path, threads=2)   # one of the two

Measurement: both sessions open on the providers a pipeline would use, ``WARMUP``
untimed forward passes each, then ``REPS`` timed passes alternating between the two on
one fixed input at each model's own input size; the lower median wins. INT8 is kept
only when it is at least ``MIN_GAIN`` faster (a near tie keeps the unquantized file).
The choice is stored in ``~/.cache/lightgrasp/precision.json`` (``$XDG_CACHE_HOME``;
``$LIGHTGRASP_PRECISION_CACHE`` names another file) under a key of the CPU (model name,
family and model numbers, the instruction sets that matter: :mod:`lightgrasp.cpuinfo`),
onnxruntime's version, the threads, the providers and both files' contents, so a new
machine, runtime or model measures again.
A lock file makes concurrent processes (``bench --workers``) measure one at a time:
the second reads the first one's answer.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import platform
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.cpuinfo import this_cpu
from lightgrasp.io import atomic_write_text, sha256_file, user_cache_dir

log = logging.getLogger(__name__)

WARMUP = 3
REPS = 15
#: INT8 must be at least this much faster (median over median) to be chosen.
MIN_GAIN = 0.03
#: Bumped when the way of measuring changes (session options, input): old entries lapse.
METHOD = "2"


@dataclass(frozen=True)
class Choice:
    """What was measured: the chosen ``precision`` and each file's median (ms)."""

    precision: str
    fp32_ms: float
    int8_ms: float
    cpu: str
    measured_at: str


def faster_file(fp32: Path, int8: Path, *, threads: int = 2, cache: Path | None = None) -> Path:
    """``int8`` when it runs at least :data:`MIN_GAIN` faster than ``fp32`` here, else
    ``fp32``; measured on the first call for this machine and these files, then cached."""
    return int8 if choose(fp32, int8, threads=threads, cache=cache).precision == "int8" else fp32


def choose(fp32: Path, int8: Path, *, threads: int = 2, cache: Path | None = None) -> Choice:
    """The cached :class:`Choice` for this machine and files, measuring it when absent.
    A cache that cannot be written (a read-only home on a robot's service account) only
    costs the measurement again next time: the choice is made all the same."""
    path = cache or cache_file()
    key = cache_key(fp32, int8, threads)
    try:
        with _locked(path):
            known = _read(path)
            if key in known:
                return Choice(**known[key])
            choice = _measure(fp32, int8, threads)
            known[key] = asdict(choice)
            atomic_write_text(path, json.dumps(known, indent=1, sort_keys=True) + "\n")
    except OSError as exc:
        log.warning("precision auto: cache %s not usable (%s); measuring without it", path, exc)
        choice = _measure(fp32, int8, threads)
    log.info(
        "precision auto for %s: %s (FP32 %.2f ms, INT8 %.2f ms on %s)",
        fp32.name, choice.precision, choice.fp32_ms, choice.int8_ms, choice.cpu,
    )  # fmt: skip
    return choice


def _measure(fp32: Path, int8: Path, threads: int) -> Choice:
    fp32_ms, int8_ms = time_pair(fp32, int8, threads=threads)
    gain = 1.0 - int8_ms / fp32_ms if fp32_ms > 0 else 0.0
    return Choice(
        "int8" if gain >= MIN_GAIN else "fp32",
        round(fp32_ms, 3),
        round(int8_ms, 3),
        cpu_name(),
        time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    )


def time_pair(fp32: Path, int8: Path, *, threads: int = 2) -> tuple[float, float]:
    """Median forward time (ms) of each file, interleaved, on one fixed input."""
    from lightgrasp.perception.models.session import open_session

    runs = []
    for p in (fp32, int8):
        sess, info = open_session(p, role="precision auto", threads=threads)
        h, w = info.input_size
        x = np.random.default_rng(0).random((1, 3, h, w), dtype=np.float32)
        runs.append((sess, {info.input_name: x}))
    for sess, feed in runs:
        for _ in range(WARMUP):
            sess.run(None, feed)
    times: list[list[float]] = [[], []]
    for _ in range(REPS):
        for k, (sess, feed) in enumerate(runs):
            t0 = time.perf_counter()
            sess.run(None, feed)
            times[k].append((time.perf_counter() - t0) * 1000.0)
    return float(np.median(times[0])), float(np.median(times[1]))


def cache_file() -> Path:
    env = os.environ.get("LIGHTGRASP_PRECISION_CACHE")
    if env:
        return Path(env)
    return user_cache_dir("precision.json")


def cache_key(fp32: Path, int8: Path, threads: int) -> str:
    """What the timing depends on, hashed: CPU, runtime, threads, providers, files."""
    import onnxruntime as ort

    from lightgrasp.perception.models.providers import choose_providers

    cpu = this_cpu()
    parts = [METHOD, cpu_name(cpu), ",".join(cpu["isa"]), ort.__version__, str(int(threads)),
             ",".join(choose_providers(None)), sha256_file(fp32), sha256_file(int8)]  # fmt: skip
    return hashlib.sha256("|".join(parts).encode()).hexdigest()[:24]


def cpu_name(cpu: dict[str, Any] | None = None) -> str:
    """The CPU's model name and, on x86, its vendor, family, model and stepping
    (``cpu``: :func:`lightgrasp.cpuinfo.this_cpu`, read when not given)."""
    cpu = cpu or this_cpu()
    name = cpu["model"] or platform.processor() or platform.machine()
    return f"{name} ({cpu['id']})" if cpu["id"] else name


def _read(path: Path) -> dict[str, Any]:
    """The cache's entries; an unreadable or malformed file counts as empty."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict):
        return {}
    fields = set(Choice.__dataclass_fields__)
    return {k: v for k, v in data.items() if isinstance(v, dict) and set(v) == fields}


@contextmanager
def _locked(path: Path) -> Iterator[None]:
    """An exclusive lock on ``path``'s ``.lock`` file (none where fcntl is absent)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        import fcntl
    except ImportError:  # not POSIX: no cross-process lock, the write is still atomic
        yield
        return
    with open(path.with_name(path.name + ".lock"), "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)
