"""Which onnxruntime execution providers a session runs on.

Automatic by default: TensorRT, then CUDA, then the CPU, keeping only those the
installed onnxruntime offers (``onnxruntime.get_available_providers()``: the plain
``onnxruntime`` wheel has the CPU alone, ``onnxruntime-gpu`` adds CUDA and TensorRT).
onnxruntime places every node on the first provider of the list that can run it, the
rest on the next ones, so the CPU is always last. ``$LIGHTGRASP_PROVIDERS`` (a comma
list, e.g. ``CUDAExecutionProvider,CPUExecutionProvider``) or a ``providers`` argument
overrides the order; a name onnxruntime does not know, or one this install lacks, is a
:class:`ProviderError` naming it.

    choose_providers()                       # ('CPUExecutionProvider',) on a CPU wheel
    session_providers(choose_providers())   # what InferenceSession(providers=...) takes

TensorRT builds an engine per input shape the first time it sees it (seconds to
minutes); the engines are cached in ``~/.cache/lightgrasp/tensorrt``
(``$XDG_CACHE_HOME``), so only the first run of a shape pays.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from lightgrasp.errors import InputError
from lightgrasp.io import user_cache_dir

__all__ = [
    "CPU",
    "ENV_VAR",
    "PREFERENCE",
    "ProviderError",
    "choose_providers",
    "session_providers",
]

CPU = "CPUExecutionProvider"
CUDA = "CUDAExecutionProvider"
TENSORRT = "TensorrtExecutionProvider"
#: The automatic order, fastest first (only the available ones are used).
PREFERENCE = (TENSORRT, CUDA, CPU)
ENV_VAR = "LIGHTGRASP_PROVIDERS"


class ProviderError(InputError):
    """An execution provider that onnxruntime does not know or this install lacks."""


def _ort() -> Any:
    import onnxruntime

    return onnxruntime


def choose_providers(
    requested: Sequence[str] | None = None,
    *,
    available: Sequence[str] | None = None,
    known: Sequence[str] | None = None,
    environ: dict[str, str] | None = None,
) -> tuple[str, ...]:
    """The providers for a session, in order: ``requested`` if given, else
    ``$LIGHTGRASP_PROVIDERS`` if set, else :data:`PREFERENCE` filtered by ``available``
    (default: onnxruntime's available and known providers, ``os.environ``)."""
    env = os.environ if environ is None else environ
    avail = tuple(_ort().get_available_providers() if available is None else available)
    if requested is None and env.get(ENV_VAR, "").strip():
        requested = env[ENV_VAR].split(",")
        where = f"${ENV_VAR}"
    else:
        where = "providers"
    if requested is None:
        chosen = tuple(p for p in PREFERENCE if p in avail)
        return chosen if CPU in chosen else (*chosen, CPU)
    names = tuple(n.strip() for n in requested if n.strip())
    if not names:
        raise ProviderError(f"{where}: no provider named; available: {', '.join(avail)}")
    all_known = tuple(_ort().get_all_providers() if known is None else known)
    unknown = [n for n in names if n not in all_known]
    if unknown:
        raise ProviderError(
            f"{where}: unknown execution provider(s) {', '.join(unknown)}; "
            f"available here: {', '.join(avail)}"
        )
    missing = [n for n in names if n not in avail]
    if missing:
        raise ProviderError(
            f"{where}: {', '.join(missing)} not available in this onnxruntime install "
            f"(available: {', '.join(avail)}; CUDA / TensorRT need onnxruntime-gpu)"
        )
    return names


def tensorrt_cache_dir() -> Path:
    return user_cache_dir("tensorrt")


def session_providers(names: Sequence[str]) -> list[Any]:
    """``names`` as ``InferenceSession(providers=...)`` takes them: TensorRT with its
    engine cache, the others by name."""
    out: list[Any] = []
    for n in names:
        if n == TENSORRT:
            cache = tensorrt_cache_dir()
            cache.mkdir(parents=True, exist_ok=True)
            out.append((n, {"trt_engine_cache_enable": True,
                            "trt_engine_cache_path": str(cache)}))  # fmt: skip
        else:
            out.append(n)
    return out
