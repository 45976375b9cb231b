"""Which CPU this is, from ``/proc/cpuinfo``, usable by every layer (it imports nothing of
the project).

"AMD EPYC" alone names several generations (a Zen-1 and a Zen-5 EPYC both print it
under KVM), and the speed of the networks depends on the instruction sets more than on
the name, so beside the model name a timing is reported with the vendor, family, model
and stepping numbers and the instruction sets that matter for convolutions:

    info = parse_cpuinfo(Path("/proc/cpuinfo").read_text())
    info["id"]    # 'AuthenticAMD family 26 model 2 stepping 1'
    info["isa"]   # ('avx2', 'fma', 'avx512f', 'avx512_vnni', ...)

x86 gives "model name", numbers and ``flags``; ARM boards often give only "processor"
lines plus "Hardware" / "Model" and ``Features``, so some values may be None.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

#: The instruction sets that decide how fast 8-bit and 32-bit convolutions run (x86 flags,
#: ARM features), in this order when present.
ISA_FLAGS = (
    "avx2", "fma", "avx512f", "avx512_vnni", "avx_vnni", "avx512_bf16", "amx_int8",
    "amx_bf16", "asimd", "asimddp", "i8mm", "sve",
)  # fmt: skip
# keys naming the CPU, best first (x86 "model" is a number: skipped)
_MODEL_KEYS = ("model name", "cpu model", "hardware", "model")
_ID_KEYS = ("vendor_id", "cpu family", "model", "stepping")


def parse_cpuinfo(text: str) -> dict[str, Any]:
    """Model name, logical and physical core counts, ``id`` (vendor, family, model and
    stepping; None without them) and ``isa`` (the :data:`ISA_FLAGS` of the first CPU)."""
    names: dict[str, str] = {}
    numbers: dict[str, str] = {}
    flags: set[str] | None = None
    logical = 0
    cores: set[tuple[str, str]] = set()
    physical_id = core_id = None
    for line in text.splitlines() + [""]:
        if not line.strip():
            if core_id is not None:
                cores.add((physical_id or "0", core_id))
            physical_id = core_id = None
            continue
        key, _, value = (part.strip() for part in line.partition(":"))
        key = key.lower()
        if key == "processor":
            logical += 1
        elif key == "physical id":
            physical_id = value
        elif key == "core id":
            core_id = value
        elif key in ("flags", "features") and flags is None:
            flags = set(value.split())
        if key in _ID_KEYS and value:
            numbers.setdefault(key, value)
        if key in _MODEL_KEYS and value and not value.isdigit():
            names.setdefault(key, value)
    return {
        "model": next((names[key] for key in _MODEL_KEYS if key in names), None),
        "logical": logical or None,
        "physical": len(cores) or None,
        "id": _cpu_id(numbers),
        "isa": tuple(f for f in ISA_FLAGS if f in (flags or set())),
    }


def _cpu_id(numbers: dict[str, str]) -> str | None:
    if "cpu family" not in numbers or not numbers.get("model", "").isdigit():
        return None
    parts = [numbers.get("vendor_id", ""), "family", numbers["cpu family"], "model",
             numbers["model"]]  # fmt: skip
    if "stepping" in numbers:
        parts += ["stepping", numbers["stepping"]]
    return " ".join(p for p in parts if p)


def this_cpu(path: str | Path = "/proc/cpuinfo") -> dict[str, Any]:
    """:func:`parse_cpuinfo` of this machine (empty values where the file is absent)."""
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError:
        text = ""
    return parse_cpuinfo(text)
