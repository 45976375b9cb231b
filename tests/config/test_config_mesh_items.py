"""``shape: mesh`` parts in the catalogue: paths relative to the catalogue file, the keys
a mesh part takes and refuses, and the one-colliding-mesh rule (no trimesh needed)."""

from __future__ import annotations

from pathlib import Path

import pytest

from lightgrasp.config.items import item_catalogue_from_dict, load_item_catalogue
from lightgrasp.errors import ConfigError

REPO = Path(__file__).resolve().parents[2]


def _cat(part: dict, extra_parts: tuple[dict, ...] = ()) -> dict:
    return {"items": {"thing": {"level": 1, "mass_g": 100, "parts": [part, *extra_parts]}}}


def test_mesh_path_is_relative_to_the_catalogue_file(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "a.stl").write_text("solid a\nendsolid a\n")
    yaml_file = tmp_path / "cat.yaml"
    yaml_file.write_text(
        "items:\n  thing:\n    level: 1\n    mass_g: 100\n    parts:\n"
        "      - {shape: mesh, mesh: meshes/a.stl, scale: 0.001, collision: hulls}\n"
    )
    part = load_item_catalogue(yaml_file).get("thing").parts[0]
    assert part.shape == "mesh" and part.size == ()
    assert part.mesh is not None
    assert Path(part.mesh.path) == tmp_path / "meshes" / "a.stl"
    assert part.mesh.scale == 0.001 and part.mesh.collision == "hulls"
    assert part.collide and part.label is None


def test_the_shipped_mesh_catalogue_points_at_the_shipped_meshes():
    cat = load_item_catalogue(REPO / "configs" / "mesh-items.yaml")
    for item in cat.items:
        (part,) = item.parts
        assert part.mesh is not None and Path(part.mesh.path).is_file()
        assert Path(part.mesh.path).parent == REPO / "assets" / "meshes"


@pytest.mark.parametrize(
    ("part", "extra", "message"),
    [
        ({"shape": "mesh"}, (), "a mesh part needs a mesh file"),
        ({"shape": "mesh", "mesh": "nope.obj"}, (), "mesh file not found"),
        ({"shape": "mesh", "mesh": "x.ply"}, (), "expected an .obj, .stl, .xml file"),
        ({"shape": "mesh", "mesh": "a.stl", "size_mm": [1, 2, 3]}, (), "expected 0 values, got 3"),
        ({"shape": "mesh", "mesh": "a.stl", "scale": 0}, (), "scale"),
        ({"shape": "mesh", "mesh": "a.stl", "collision": "vhacd"}, (), "collision"),
        (
            {"shape": "mesh", "mesh": "a.stl", "label": {"pattern": "plain"}},
            (),
            "keeps its own texture",
        ),
        ({"shape": "box", "size_mm": [1, 2, 3], "scale": 2.0}, (), "only a mesh part"),
        ({"shape": "box", "size_mm": [1, 2, 3], "mesh": "a.stl"}, (), "only a mesh part"),
        (
            {"shape": "mesh", "mesh": "a.stl"},
            ({"shape": "box", "size_mm": [1, 2, 3]},),
            "must be the only colliding part",
        ),
    ],
)
def test_bad_mesh_parts_name_the_key(tmp_path, part, extra, message):
    (tmp_path / "a.stl").write_text("solid a\nendsolid a\n")
    with pytest.raises(ConfigError, match=message):
        item_catalogue_from_dict(_cat(part, extra), source="cat.yaml", base_dir=tmp_path)


def test_a_visual_primitive_beside_a_mesh_is_allowed(tmp_path):
    (tmp_path / "a.stl").write_text("solid a\nendsolid a\n")
    box = {"shape": "box", "size_mm": [1, 2, 3], "visual_only": True}
    cat = item_catalogue_from_dict(
        _cat({"shape": "mesh", "mesh": "a.stl"}, (box,)), base_dir=tmp_path
    )
    assert [p.shape for p in cat.get("thing").collision_parts] == ["mesh"]
