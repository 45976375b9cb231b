"""``lightgrasp items``: procedural catalogues of unseen grocery products (``random``)
and mesh products of your own (``add``, :mod:`lightgrasp.cli.items_add`)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lightgrasp.cli.items_add import register as register_add
from lightgrasp.errors import InputError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "items",
        help="procedural item catalogues (products nobody tuned for)",
        description="Draw catalogues of grocery-like products in the configs/items.yaml "
        "format (families, retail sizes and masses, levels: docs/items.md).",
    )
    isub = p.add_subparsers(dest="items_command", metavar="SUBCOMMAND")
    r = isub.add_parser(
        "random",
        help="draw a random catalogue",
        description="Draw COUNT products from SEED, spread over the levels in the paper's "
        "6 : 5 : 5 proportions; every level's items fit the shelf row. The YAML works "
        "with bench --catalogue and dataset --items-config.",
    )
    r.add_argument("--seed", type=int, default=0, help="catalogue seed (default 0)")
    r.add_argument("--count", type=int, default=16, help="number of items (default 16)")
    r.add_argument("--level", default="all", help="1, 2, 3, a comma list or all (default all)")
    r.add_argument("--out", type=Path, default=None, help="write the YAML here (default: stdout)")
    r.add_argument("--world", type=Path, default=None, help="world YAML: the shelf row length")
    r.add_argument("--json", action="store_true", help="print a JSON summary instead of YAML")
    r.set_defaults(func=run_random)
    register_add(isub)
    p.set_defaults(func=lambda args: _usage(p))


def _usage(p: argparse.ArgumentParser) -> int:
    p.print_help()
    return 2


def run_random(args: argparse.Namespace) -> int:
    from lightgrasp.cli.bench import parse_levels
    from lightgrasp.config.random_items import random_catalogue
    from lightgrasp.config.world import load_world_config

    if args.seed < 0:
        raise InputError(f"--seed must be >= 0, got {args.seed}")
    levels = parse_levels(args.level)
    row = load_world_config(args.world).shelf.row
    rc = random_catalogue(
        args.seed, args.count, levels=levels, row_length_m=row.length, min_gap_m=row.min_gap
    )
    text = rc.yaml_text()
    if args.out is not None:
        from lightgrasp.io import atomic_write_text

        args.out.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out, text)
    if args.json:
        rows = [
            {
                "name": i.name,
                "family": rc.families[i.name],
                "kind": i.display_name,
                "level": i.level,
                "mass_g": round(i.mass_kg * 1000.0, 1),
                "poses": list(i.poses),
            }
            for i in rc.catalogue.items
        ]
        print(json.dumps({"seed": rc.seed, "items": rows}, indent=2))
    elif args.out is None:
        print(text, end="")
    else:
        print(f"{len(rc.catalogue.items)} items (seed {rc.seed}) written to {args.out}")
    return 0
