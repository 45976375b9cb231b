"""Strict YAML reading: every key is known, every value has the right type and range.

:class:`ConfigReader` wraps one mapping and the dotted path that led to it, so every
error names the exact key (``arm.dh.a[2]``). Readers must consume every key; call
:meth:`ConfigReader.done` to reject the unknown ones.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from lightgrasp.errors import ConfigError


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping from ``path``; ConfigError on a missing file or bad YAML."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"config file not found: {p}")
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ConfigError(f"{p}: invalid YAML: {str(exc).splitlines()[0]}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{p}: not a UTF-8 text file") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{p}: top level must be a mapping, got {type(data).__name__}")
    return data


class ConfigReader:
    """Typed access to one YAML mapping; errors name the dotted key."""

    def __init__(self, data: Any, path: str = "", source: str = "config") -> None:
        if not isinstance(data, Mapping):
            where = path or "top level"
            raise ConfigError(f"{source}: {where} must be a mapping, got {type(data).__name__}")
        self._data = dict(data)
        self._path = path
        self._source = source
        self._used: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self._path}.{name}" if self._path else name

    def error(self, name: str, msg: str) -> ConfigError:
        return ConfigError(f"{self._source}: {self.key(name)}: {msg}")

    def has(self, name: str) -> bool:
        return name in self._data

    def raw(self, name: str, default: Any = ...) -> Any:
        if name not in self._data:
            if default is ...:
                raise self.error(name, "missing required key")
            return default
        self._used.add(name)
        return self._data[name]

    def section(self, name: str, *, optional: bool = False) -> ConfigReader:
        value = self.raw(name, {} if optional else ...)
        return ConfigReader(value, self.key(name), self._source)

    def number(
        self,
        name: str,
        default: Any = ...,
        *,
        lo: float | None = None,
        hi: float | None = None,
    ) -> float:
        return self._check_number(name, self.raw(name, default), lo, hi)

    def integer(
        self, name: str, default: Any = ..., *, lo: int | None = None, hi: int | None = None
    ) -> int:
        v = self.raw(name, default)
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(name, f"expected an integer, got {v!r}")
        self._check_range(name, v, lo, hi)
        return int(v)

    def string(self, name: str, default: Any = ..., *, choices: Sequence[str] | None = None) -> str:
        v = self.raw(name, default)
        if not isinstance(v, str):
            raise self.error(name, f"expected a string, got {v!r}")
        if choices is not None and v not in choices:
            raise self.error(name, f"expected one of {list(choices)}, got {v!r}")
        return v

    def boolean(self, name: str, default: Any = ...) -> bool:
        v = self.raw(name, default)
        if not isinstance(v, bool):
            raise self.error(name, f"expected true or false, got {v!r}")
        return v

    def numbers(
        self,
        name: str,
        default: Any = ...,
        *,
        length: int | None = None,
        lo: float | None = None,
        hi: float | None = None,
    ) -> tuple[float, ...]:
        v = self.raw(name, default)
        if not isinstance(v, list | tuple):
            raise self.error(name, f"expected a list of numbers, got {v!r}")
        if length is not None and len(v) != length:
            raise self.error(name, f"expected {length} values, got {len(v)}")
        return tuple(self._check_number(f"{name}[{i}]", x, lo, hi) for i, x in enumerate(v))

    def interval(
        self, name: str, default: Any = ..., *, lo: float | None = None, hi: float | None = None
    ) -> tuple[float, float]:
        a, b = self.numbers(name, default, length=2, lo=lo, hi=hi)
        if a > b:
            raise self.error(name, f"interval must be [min, max] with min <= max, got [{a}, {b}]")
        return (a, b)

    def done(self) -> None:
        """Reject keys that were never read."""
        unknown = sorted(set(self._data) - self._used)
        if unknown:
            raise self.error(unknown[0], f"unknown key (known: {sorted(self._used)})")

    def _check_number(self, name: str, v: Any, lo: float | None, hi: float | None) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self.error(name, f"expected a number, got {v!r}")
        f = float(v)
        if f != f or f in (float("inf"), float("-inf")):
            raise self.error(name, f"expected a finite number, got {v!r}")
        self._check_range(name, f, lo, hi)
        return f

    def _check_range(self, name: str, v: float, lo: float | None, hi: float | None) -> None:
        if lo is not None and v < lo:
            raise self.error(name, f"value {v} is below the minimum {lo}")
        if hi is not None and v > hi:
            raise self.error(name, f"value {v} is above the maximum {hi}")
