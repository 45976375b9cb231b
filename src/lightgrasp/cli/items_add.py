"""``lightgrasp items add``: a mesh product into a catalogue, after checking it.

The entry is validated with the rest of the catalogue, the mesh loaded (convex
decomposition, mass properties), then :func:`lightgrasp.sim.item_check.check_item`
renders it, drops it on the grasp board in each of its poses and applies its level's
rules. Only then is the entry appended to the YAML text (every other byte kept:
comments, order, layout). Any failure: one line, exit 2, the file untouched.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import Any

from lightgrasp.errors import InputError

HEADER = (
    "# lightgrasp item catalogue written by `lightgrasp items add` (format: configs/items.yaml;\n"
    "# mesh paths are relative to this file).\n"
)


def register(isub: argparse._SubParsersAction) -> None:
    a = isub.add_parser(
        "add",
        help="add a mesh product (OBJ / STL / MuJoCo XML) to a catalogue",
        description="Check that the mesh loads, renders, rests stably on the grasp board "
        "and fits its level's shelf / gripper rules, then write the catalogue entry "
        "(docs/items.md, 'Your own products as meshes').",
    )
    a.add_argument("name", help="catalogue key (an identifier, e.g. juice_carton)")
    a.add_argument("--mesh", type=Path, required=True, help="OBJ (+ MTL, texture), STL or XML")
    a.add_argument("--mass-g", type=float, required=True, help="the product's mass (g)")
    a.add_argument("--level", type=int, required=True, help="benchmark level 1-3")
    a.add_argument("--scale", type=float, default=1.0, help="coordinate scale (mm: 0.001)")
    a.add_argument("--catalogue", type=Path, default=None, help="YAML (default: shipped)")
    a.add_argument("--poses", default=None, help="upright,lying (default: by level)")
    a.add_argument("--display-name", default="", help="default: the name with spaces")
    a.add_argument("--friction", type=float, default=0.6, help="sliding friction (0.6)")
    a.add_argument(
        "--collision", choices=("auto", "coacd", "hulls"), default="auto", help="decomposition"
    )
    a.add_argument("--world", type=Path, default=None, help="world YAML (the shelf)")
    a.add_argument("--robot", type=Path, default=None, help="robot YAML (the gripper)")
    a.add_argument("--dry-run", action="store_true", help="check only, write nothing")
    a.set_defaults(func=run_add)


def _entry(args: argparse.Namespace, mesh_rel: str) -> dict[str, Any]:
    if args.poses is None:
        poses = ["upright", "lying"] if args.level == 2 else ["upright"]
    else:
        poses = [p.strip() for p in args.poses.split(",") if p.strip()]
    part: dict[str, Any] = {"shape": "mesh", "mesh": mesh_rel}
    if args.scale != 1.0:
        part["scale"] = args.scale
    if args.collision != "auto":
        part["collision"] = args.collision
    entry: dict[str, Any] = {"level": args.level}
    if args.display_name:
        entry["display_name"] = args.display_name
    entry |= {
        "mass_g": args.mass_g,
        "mass_source": "given to lightgrasp items add",
        "friction": args.friction,
        "poses": poses,
        "parts": [part],
    }
    return entry


def _mesh_relpath(mesh: Path, catalogue: Path) -> str:
    if not mesh.is_file():
        raise InputError(f"--mesh: file not found: {mesh}")
    return Path(os.path.relpath(mesh.resolve(), catalogue.resolve().parent)).as_posix()


def _read(catalogue: Path) -> tuple[str, dict[str, Any]]:
    """The catalogue's text and its parsed mapping (a new header when absent)."""
    import yaml

    if not catalogue.exists():
        return HEADER + "items:\n", {"items": {}}
    try:
        text = catalogue.read_text(encoding="utf-8")
        data = yaml.safe_load(text)
    except (yaml.YAMLError, OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read {catalogue}: {str(exc).splitlines()[0]}") from None
    if not isinstance(data, dict) or not isinstance(data.get("items"), dict):
        raise InputError(f"{catalogue}: expected a mapping with an 'items' mapping")
    return text, data


def _yaml_value(v: Any) -> str:
    if isinstance(v, str):
        return json.dumps(v)  # JSON strings are YAML strings
    if isinstance(v, float):
        text = f"{v:.10g}"  # PyYAML reads 1e-05 as a string: spell exponents out
        return text if "e" not in text else f"{v:.15f}".rstrip("0")
    if isinstance(v, list):
        return "[" + ", ".join(_yaml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_yaml_value(x)}" for k, x in v.items()) + "}"
    return str(v)


def _appended(text: str, data: dict[str, Any], name: str, entry: dict[str, Any]) -> str:
    """The file's text with the entry appended to the ``items`` mapping, every other
    byte (comments, order, layout) unchanged; InputError when the file's layout does
    not allow a plain append (``items`` not the last, block-style mapping)."""
    import yaml

    lines = ["", "  # added by lightgrasp items add", f"  {name}:"]
    for key, v in entry.items():
        if key == "parts":
            lines.append("    parts:")
            lines += [f"      - {_yaml_value(p)}" for p in v]
        else:
            lines.append(f"    {key}: {_yaml_value(v)}")
    out = text + ("" if text.endswith("\n") else "\n") + "\n".join(lines) + "\n"
    expected = {**data, "items": {**data["items"], name: entry}}
    try:
        ok = yaml.safe_load(out) == expected
    except yaml.YAMLError:
        ok = False
    if not ok:
        raise InputError("cannot append to the catalogue: its items mapping must be the last "
                         "block-style mapping of the file; add the entry by hand")  # fmt: skip
    return out


def run_add(args: argparse.Namespace) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported
    from lightgrasp.config.items import default_items_path, item_catalogue_from_dict
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.world import load_world_config

    catalogue = args.catalogue if args.catalogue is not None else default_items_path()
    if not args.name.isidentifier():
        raise InputError(f"NAME must be an identifier (letters, digits, _), got {args.name!r}")
    entry = _entry(args, _mesh_relpath(args.mesh, catalogue))
    text, data = _read(catalogue)
    if args.name in data["items"]:
        raise InputError(f"{catalogue} already has an item {args.name!r}")
    new_text = _appended(text, data, args.name, entry)
    full = {**data, "items": {**data["items"], args.name: entry}}
    cat = item_catalogue_from_dict(full, source=str(catalogue), base_dir=catalogue.resolve().parent)
    item = cat.get(args.name)
    robot_cfg, world_cfg = load_robot_config(args.robot), load_world_config(args.world)
    report = _check(item, cat, robot_cfg, world_cfg)
    if args.dry_run:
        print(f"{args.name}: all checks passed (dry run, {catalogue} not written)")
        return 0
    from lightgrasp.io import atomic_write_text

    catalogue.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(catalogue, new_text)
    print(f"{args.name} written to {catalogue} ({report})")
    return 0


def _check(item: Any, cat: Any, robot_cfg: Any, world_cfg: Any) -> str:
    """Run the checks; print what was measured; InputError listing every problem."""
    from lightgrasp.sim.item_check import check_item
    from lightgrasp.sim.meshes import load_mesh

    part = next(p for p in item.parts if p.mesh is not None)
    mesh = load_mesh(part.mesh)
    ext = " x ".join(f"{1000.0 * v:.0f}" for v in mesh.extent)
    print(
        f"{item.name}: {ext} mm, {mesh.volume * 1e6:.0f} cm3 ({mesh.mass_from}), "
        f"{len(mesh.hulls)} convex pieces ({mesh.collision}), texture: "
        f"{'yes' if mesh.texture_png else 'no'}"
    )
    result = check_item(item, cat, robot_cfg, world_cfg)
    for r in result.rests:
        print(f"  {r.pose}: settled {r.drift_mm:.1f} mm / {r.tilt_deg:.1f} deg from its pose")
    print(f"  mask in the robot camera: {result.mask_pixels} px")
    if not result.ok:
        raise InputError(f"{item.name} not added: " + "; ".join(result.problems))
    return f"level {item.level}, {len(item.poses)} pose(s), mask {result.mask_pixels} px"
