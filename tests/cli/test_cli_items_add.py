"""``lightgrasp items add``: a checked mesh entry appended with the file's text kept,
and every refusal as one line with exit code 2 and the catalogue untouched."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import pytest

pytest.importorskip("trimesh")

from lightgrasp.cli.main import main  # noqa: E402
from lightgrasp.config.items import load_item_catalogue  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
CARTON = REPO / "assets" / "meshes" / "carton.obj"
POUCH = REPO / "assets" / "meshes" / "pouch.obj"


@pytest.fixture(autouse=True)
def _mesh_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("LIGHTGRASP_CACHE", str(tmp_path_factory.getbasetemp() / "lgcache"))
    monkeypatch.setenv("MUJOCO_GL", "egl")


@pytest.fixture
def catalogue(tmp_path) -> Path:
    """A copy of the shipped catalogue (comments and all) in a folder of its own."""
    out = tmp_path / "cat" / "items.yaml"
    out.parent.mkdir()
    shutil.copy(REPO / "configs" / "items.yaml", out)
    return out


def _add(name: str, mesh: Path, cat: Path, *extra: str) -> int:
    argv = ["items", "add", name, "--mesh", str(mesh), "--catalogue", str(cat)]
    return main(argv + ["--mass-g", "230", "--level", "1", "--scale", "0.001", *extra])


def test_items_add_appends_a_checked_entry_and_keeps_the_file(catalogue, capsys):
    before = catalogue.read_text()
    assert _add("juice_carton", CARTON, catalogue) == 0
    out = capsys.readouterr().out
    assert "45 x 65 x 150 mm" in out and "upright: settled" in out and "written to" in out
    after = catalogue.read_text()
    assert after.startswith(before)  # comments, order and layout of the file kept
    assert 'mesh: "/' not in after  # written relative to the catalogue's folder
    cat = load_item_catalogue(catalogue)
    item = cat.get("juice_carton")
    assert item.level == 1 and item.mass_g == 230 and item.poses == ("upright",)
    assert Path(item.parts[0].mesh.path) == CARTON
    assert len(cat.items) == len(load_item_catalogue().items) + 1


def test_items_add_creates_a_new_catalogue_with_a_relative_path(tmp_path, capsys):
    (tmp_path / "meshes").mkdir()
    for ext in ("obj", "mtl", "png"):
        shutil.copy(CARTON.with_suffix(f".{ext}"), tmp_path / "meshes")
    cat = tmp_path / "mine.yaml"
    assert _add("juice_carton", tmp_path / "meshes" / "carton.obj", cat, "--dry-run") == 0
    assert not cat.exists()
    assert _add("juice_carton", tmp_path / "meshes" / "carton.obj", cat) == 0
    text = cat.read_text()
    assert text.startswith("# lightgrasp item catalogue")
    assert 'mesh: "meshes/carton.obj", scale: 0.001' in text
    assert load_item_catalogue(cat).names() == ("juice_carton",)


def _cone(tmp_path: Path) -> Path:
    import trimesh

    cone = trimesh.creation.cone(radius=30.0, height=100.0, sections=48)  # millimetres
    cone.apply_transform(trimesh.transformations.rotation_matrix(math.pi, (1, 0, 0)))
    path = tmp_path / "cone.stl"
    cone.export(path)
    return path


@pytest.mark.parametrize(
    ("name", "mesh", "extra", "message"),
    [
        ("carton", "missing.obj", (), "--mesh: file not found"),
        ("water_bottle", "carton", (), "already has an item 'water_bottle'"),
        ("no-dash", "carton", (), "NAME must be an identifier"),
        ("carton", "carton", ("--mass-g", "0"), "mass_g"),
        ("carton", "carton", ("--level", "12"), "level"),
        ("carton", "carton", ("--scale", "-1"), "scale"),
        ("carton", "carton", ("--poses", "upright,upright"), "distinct poses"),
        ("carton", "carton", ("--poses", "upright,lying"), "level 1 items stand upright"),
        ("wide", "pouch", ("--scale", "1"), "across the face, the gripper takes 72"),
        ("tall", "carton", ("--scale", "0.0065"), "975 mm tall, the shelf leaves 900"),
        ("cone", "cone", (), "not stable on the board"),
    ],
)
def test_items_add_refusals_are_one_line_exit_2(
    catalogue, tmp_path, capsys, name, mesh, extra, message
):
    meshes = {"carton": CARTON, "pouch": POUCH, "cone": _cone(tmp_path) if mesh == "cone" else None}
    before = catalogue.read_text()
    assert _add(name, meshes.get(mesh) or tmp_path / mesh, catalogue, *extra) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1, err
    assert catalogue.read_text() == before
