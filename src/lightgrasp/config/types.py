"""Field types shared by every config model (pydantic v2 dataclasses).

Each config field is declared once: its type says the kind (``Num``, ``Int``, ``Str``,
``Bool``, a ``Literal`` of choices, a tuple of numbers), ``Field(ge=, le=,
description=)`` the range and meaning, the default is the YAML default. The same
declaration gives validation, attribute access and the JSON Schema.

Numbers, integers, strings and booleans are strict (YAML ``"1.5"`` is not a number,
``67.0`` is not an integer, ``1`` is not ``true``); lists become tuples.
:class:`Items` bounds every number of a tuple and checks its length with an error that
says what was expected.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import typing
from collections.abc import Callable
from typing import Annotated, Any, TypeVar

from pydantic import (
    AfterValidator,
    BeforeValidator,
    ConfigDict,
    Field,
    Strict,
    ValidationError,
    WithJsonSchema,
)
from pydantic import dataclasses as pyd
from pydantic_core import core_schema

from lightgrasp.errors import ConfigError, InputError

Num = Annotated[float, Strict(), Field(allow_inf_nan=False)]
Int = Annotated[int, Strict()]
Str = Annotated[str, Strict()]
Bool = Annotated[bool, Strict()]
RGBA = tuple[float, float, float, float]

CONFIG = ConfigDict(extra="forbid", validate_by_name=True, validate_by_alias=True)
_T = TypeVar("_T")


@typing.dataclass_transform(kw_only_default=True, frozen_default=True)
def config_model(cls: type[_T]) -> type[_T]:
    """A frozen, keyword-only pydantic dataclass that rejects unknown keys; built in
    code (``Model(...)``, ``dataclasses.replace``) a bad value raises ConfigError."""
    model = pyd.dataclass(frozen=True, kw_only=True, config=CONFIG)(cls)
    return typing.cast(type[_T], typed_errors(model, ConfigError))


def typed_errors(model: Any, error: type[Exception]) -> Any:
    """Make ``model(...)`` raise ``error("Model.key: message")`` instead of pydantic's
    ValidationError (validation from YAML goes through :func:`loader.validate`)."""
    init: Callable[..., None] = model.__init__  # type: ignore[misc]

    @functools.wraps(init)
    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        try:
            init(self, *args, **kwargs)
        except ValidationError as exc:
            from lightgrasp.config.loader import describe

            key, msg = describe(model, exc)
            raise error(f"{model.__name__}.{key}: {msg}") from None

    model.__init__ = __init__
    return model


class FieldError(ValueError):
    """A cross-field check failed on ``key`` (relative to the model that raised it)."""

    def __init__(self, key: str, msg: str) -> None:
        super().__init__(msg)
        self.key = key


@dataclasses.dataclass(frozen=True)
class Items:
    """Bounds for every number of a tuple field; fixed-length tuples check their length.

    ``Annotated[tuple[Num, Num, Num], Items(-1.0, 1.0)]``: each value in [-1, 1], three
    of them. The bounds land in the item schemas, so errors name the index
    (``dh.a[5]``) and the JSON Schema carries them.
    """

    ge: float | None = None
    le: float | None = None

    def __get_pydantic_core_schema__(self, source: Any, handler: Callable[[Any], Any]) -> Any:
        schema = handler(source)
        node = schema
        while node["type"] != "tuple":
            node = node["schema"]
        bounds = {k: v for k, v in (("ge", self.ge), ("le", self.le)) if v is not None}
        node["items_schema"] = [
            dict(s, **bounds) if s["type"] in ("float", "int") else s for s in node["items_schema"]
        ]
        if "variadic_item_index" in node:
            return schema
        return core_schema.no_info_before_validator_function(
            _length_check(len(node["items_schema"])), schema
        )


def _length_check(n: int) -> Callable[[Any], Any]:
    def check(v: Any) -> Any:
        if not isinstance(v, list | tuple):
            raise ValueError(f"expected a list of {n} values, got {v!r}")
        if len(v) != n:
            raise ValueError(f"expected {n} values, got {len(v)}")
        return v

    return check


def _ordered(v: tuple[float, float]) -> tuple[float, float]:
    if v[0] > v[1]:
        raise ValueError(f"interval must be [min, max] with min <= max, got {list(v)}")
    return v


Pair = Annotated[tuple[Num, Num], AfterValidator(_ordered)]
"""An interval ``[min, max]``; bound it with ``Items(lo, hi)``."""


def parse_color(v: Any, error: Callable[[str], Exception] | None = None) -> RGBA:
    """``"#rrggbb"``, ``"#rrggbbaa"`` or 3-4 numbers in [0, 1] -> RGBA floats."""

    def fail(msg: str) -> Exception:
        return error(msg) if error is not None else InputError(msg)

    if isinstance(v, str):
        s = v.lstrip("#")
        if len(s) not in (6, 8) or any(c not in "0123456789abcdefABCDEF" for c in s):
            raise fail(f"expected a colour '#rrggbb', got {v!r}")
        vals = [int(s[i : i + 2], 16) / 255.0 for i in range(0, len(s), 2)]
    elif isinstance(v, list | tuple) and len(v) in (3, 4):
        if not all(isinstance(x, int | float) and not isinstance(x, bool) for x in v):
            raise fail(f"expected colour numbers in [0, 1], got {v!r}")
        vals = [float(x) for x in v]
        if not all(0.0 <= x <= 1.0 and math.isfinite(x) for x in vals):
            raise fail(f"colour values must be in [0, 1], got {v!r}")
    else:
        raise fail(f"expected a colour '#rrggbb' or [r, g, b(, a)], got {v!r}")
    if len(vals) == 3:
        vals.append(1.0)
    return (vals[0], vals[1], vals[2], vals[3])


_COLOR_SCHEMA = {
    "anyOf": [
        {"type": "string", "pattern": "^#?([0-9a-fA-F]{6}|[0-9a-fA-F]{8})$"},
        {
            "type": "array",
            "items": {"type": "number", "minimum": 0, "maximum": 1},
            "minItems": 3,
            "maxItems": 4,
        },
    ]
}

Color = Annotated[
    tuple[float, float, float, float],
    BeforeValidator(lambda v: parse_color(v, ValueError)),
    WithJsonSchema(_COLOR_SCHEMA),
]
"""A colour: ``"#rrggbb"``, ``"#rrggbbaa"`` or 3-4 numbers in [0, 1]; held as RGBA."""


def radians(values: tuple[float, ...]) -> tuple[float, ...]:
    """Degrees -> radians, element-wise (the YAML's ``_deg`` keys)."""
    return tuple(math.radians(v) for v in values)


def triple(v: tuple[float, ...]) -> tuple[float, float, float]:
    """A 3-tuple for the type checker (the model checked the length)."""
    return (v[0], v[1], v[2])
