"""Strict YAML reading into the config models; errors name the file and the key.

:func:`load_yaml` reads a mapping; :func:`validate` turns it into a config model
(a pydantic dataclass, see :mod:`lightgrasp.config.types`) and translates pydantic's
errors into one :class:`~lightgrasp.errors.ConfigError` line such as
``configs/robot.yaml: speeds.linear_m_s: value 9.0 is above the maximum 3.0``.
"""

from __future__ import annotations

import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import TypeAdapter, ValidationError
from pydantic.json_schema import SkipJsonSchema

from lightgrasp.config.types import FieldError
from lightgrasp.errors import ConfigError

_T = TypeVar("_T")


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


_ADAPTERS: dict[Any, TypeAdapter[Any]] = {}


def adapter(cls: type[_T]) -> TypeAdapter[_T]:
    """The (cached) pydantic validator of a config model."""
    if cls not in _ADAPTERS:
        _ADAPTERS[cls] = TypeAdapter(cls)
    return _ADAPTERS[cls]


def validate(cls: type[_T], data: Any, *, source: str, context: Any = None) -> _T:
    """``data`` as a ``cls`` instance; ConfigError naming ``source`` and the first bad key."""
    try:
        return adapter(cls).validate_python(data, context=context)
    except ValidationError as exc:
        raise config_error(cls, exc, source) from None


def config_error(cls: type, exc: ValidationError, source: str) -> ConfigError:
    """The first error of ``exc`` as ``"source: dotted.key[i]: message"``."""
    key, msg = describe(cls, exc)
    return ConfigError(f"{source}: {key}: {msg}" if key else f"{source}: {msg}")


def describe(cls: type, exc: ValidationError) -> tuple[str, str]:
    """The first error of ``exc`` as (dotted key, message in lightgrasp's words)."""
    err = exc.errors(include_url=False)[0]
    loc = list(err["loc"])
    inner = (err.get("ctx") or {}).get("error")
    if isinstance(inner, FieldError):
        loc.append(inner.key)
    if err["type"] in ("unexpected_keyword_argument", "extra_forbidden"):
        known = _known_keys(cls, loc[:-1])
        msg = f"unknown key (known: {known})" if known else "unknown key"
    else:
        msg = _message(err)
    return dotted(loc), msg


def dotted(loc: list[Any]) -> str:
    """``["arm", "dh", "a", 5]`` -> ``"arm.dh.a[5]"``."""
    out = ""
    for part in loc:
        if part == "[key]":  # a bad mapping key: the key itself is the last part
            continue
        if isinstance(part, int):
            out += f"[{part}]"
        elif out:
            out += f".{part}"
        else:
            out = str(part)
    return out


def _message(err: Any) -> str:
    kind, v, ctx = err["type"], err.get("input"), err.get("ctx") or {}
    if kind == "missing":
        return "missing required key"
    if kind in ("greater_than_equal", "greater_than"):
        bound = ctx.get("ge", ctx.get("gt"))
        return f"value {_num(v, bound)} is below the minimum {bound}"
    if kind in ("less_than_equal", "less_than"):
        bound = ctx.get("le", ctx.get("lt"))
        return f"value {_num(v, bound)} is above the maximum {bound}"
    if kind == "literal_error":
        return f"expected one of {ctx.get('expected')}, got {v!r}"
    if kind == "value_error":
        return str(err["msg"]).removeprefix("Value error, ")
    simple = {
        "float_type": "expected a number",
        "finite_number": "expected a finite number",
        "int_type": "expected an integer",
        "string_type": "expected a string",
        "string_too_short": "expected a non-empty string",
        "bool_type": "expected true or false",
        "tuple_type": "expected a list",
        "dataclass_type": "must be a mapping",
        "dict_type": "must be a mapping",
    }
    if kind in simple:
        return f"{simple[kind]}, got {v!r}"
    if kind == "too_short":
        return f"expected at least {ctx.get('min_length')} values, got {ctx.get('actual_length')}"
    if kind == "too_long":
        return f"expected at most {ctx.get('max_length')} values, got {ctx.get('actual_length')}"
    return str(err["msg"])


def _num(v: Any, bound: Any) -> Any:
    """Show an int input to a float field as a float (``-1`` -> ``-1.0``)."""
    if isinstance(bound, float) and isinstance(v, int) and not isinstance(v, bool):
        return float(v)
    return v


def _known_keys(cls: Any, loc: list[Any]) -> list[str]:
    """The YAML keys of the model reached from ``cls`` along ``loc`` ([] if none)."""
    node: Any = cls
    for part in loc:
        node = _unwrap(node)
        fields = getattr(node, "__pydantic_fields__", None)
        if fields is not None and isinstance(part, str):
            match = [f for n, f in fields.items() if part in (n, f.validation_alias)]
            if not match:
                return []
            node = match[0].annotation
        else:  # a dict value or a tuple item
            args = typing.get_args(node)
            node = args[-1] if args else None
    node = _unwrap(node)
    fields = getattr(node, "__pydantic_fields__", None) or {}
    return sorted(
        f.validation_alias or n
        for n, f in fields.items()
        if f.init is not False and not any(isinstance(m, SkipJsonSchema) for m in f.metadata)
    )


def _unwrap(t: Any) -> Any:
    """Strip Annotated / Optional down to the model or container type."""
    while True:
        if typing.get_origin(t) is typing.Annotated:
            t = typing.get_args(t)[0]
        elif isinstance(t, types.UnionType) or typing.get_origin(t) is typing.Union:
            t = next(a for a in typing.get_args(t) if a is not type(None))
        else:
            return t
