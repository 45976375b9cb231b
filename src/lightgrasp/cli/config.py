"""``lightgrasp config``: the configs' JSON Schemas and a validity check of a YAML file.

Examples:
  lightgrasp config schema                  # rewrite docs/schemas/*.json
  lightgrasp config schema --check          # exit 1 when a committed schema is stale
  lightgrasp config check configs/robot.yaml
  lightgrasp config check my-site.yaml --kind world
"""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path
from typing import Any

from lightgrasp.errors import InputError

# file stem -> (module, model of the whole file, loader function)
KINDS: dict[str, tuple[str, str, str]] = {
    "robot": ("lightgrasp.config.robot", "RobotConfig", "load_robot_config"),
    "task": ("lightgrasp.config.task", "TaskConfig", "load_task_config"),
    "world": ("lightgrasp.config.world", "WorldConfig", "load_world_config"),
    "items": ("lightgrasp.config.items", "CatalogueFile", "load_item_catalogue"),
    "robot-real": ("lightgrasp.config.hardware", "HardwareConfig", "load_hardware_config"),
    "dataset": ("lightgrasp.data.config", "DatasetConfig", "load_dataset_config"),
}
SCHEMA_DIR = Path(__file__).resolve().parents[3] / "docs" / "schemas"


def register(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "config",
        help="JSON Schemas of the configs; check a config file",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = p.add_subparsers(dest="config_command", metavar="ACTION", required=True)
    s = sub.add_parser("schema", help="write the JSON Schemas (docs/schemas/NAME.json)")
    s.add_argument("--out", type=Path, default=None, help="folder (default: docs/schemas)")
    s.add_argument("--check", action="store_true", help="compare only; exit 1 when stale")
    s.set_defaults(func=run_schema)
    c = sub.add_parser("check", help="validate a config YAML; exit 2 naming the bad key")
    c.add_argument("file", type=Path)
    c.add_argument("--kind", choices=sorted(KINDS), default=None, help="default: the file name")
    c.set_defaults(func=run_check)


def schema_texts() -> dict[str, str]:
    """File name -> the generated schema text, for every config kind."""
    from lightgrasp.config.schema import schema_text

    out = {}
    for name, (module, model, _) in KINDS.items():
        out[f"{name}.json"] = schema_text(getattr(importlib.import_module(module), model), name)
    return out


def run_schema(args: argparse.Namespace) -> int:
    folder = args.out or SCHEMA_DIR
    stale = []
    for fname, text in schema_texts().items():
        path = folder / fname
        if path.is_file() and path.read_text(encoding="utf-8") == text:
            continue
        stale.append(path)
        if not args.check:
            folder.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
    verb = "stale" if args.check else "wrote"
    for path in stale:
        print(f"{verb}: {path}")
    if not stale:
        print(f"up to date: {folder}")
    return 1 if args.check and stale else 0


def run_check(args: argparse.Namespace) -> int:
    kind = args.kind or args.file.stem
    if kind not in KINDS:
        raise InputError(f"cannot tell the kind of {args.file}: pass --kind ({', '.join(KINDS)})")
    module, _, loader = KINDS[kind]
    getattr(importlib.import_module(module), loader)(args.file)
    print(f"ok: {args.file} ({kind})")
    return 0
