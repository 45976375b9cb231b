"""JSON Schemas of the config models, for editors and for ``docs/schemas/``.

The schema is pydantic's validation schema of the model (the YAML keys, types, ranges,
defaults and descriptions declared once in the model), with a ``$schema`` and ``$id``.
"""

from __future__ import annotations

import json
from typing import Any

from lightgrasp.config.loader import adapter

DRAFT = "https://json-schema.org/draft/2020-12/schema"


def json_schema(cls: type, name: str) -> dict[str, Any]:
    """The JSON Schema of a config model; ``name`` is the file stem (``robot``)."""
    body = adapter(cls).json_schema(mode="validation")
    return {"$schema": DRAFT, "$id": f"{name}.json", **body}


def schema_text(cls: type, name: str) -> str:
    """:func:`json_schema` as the committed text (2-space JSON, trailing newline)."""
    return json.dumps(json_schema(cls, name), indent=2, ensure_ascii=False) + "\n"
