"""Mesh items in the simulator: volume and inertia against analytic solids (and against
MuJoCo's own body inertia), the collision pieces, the texture, the drop test that
refuses a cone on its tip and a mesh item in a rendered frame's instance map."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")

from lightgrasp.config.items import item_catalogue_from_dict, load_item_catalogue  # noqa: E402
from lightgrasp.config.shapes import MeshRef  # noqa: E402
from lightgrasp.errors import InputError  # noqa: E402
from lightgrasp.sim.meshes import load_mesh  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _mesh_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("LIGHTGRASP_CACHE", str(tmp_path_factory.getbasetemp() / "lgcache"))


def _stl(path: Path, mesh) -> Path:
    mesh.export(path)
    return path


def _item(path: Path, mass_g: float, **part) -> dict:
    return {"level": 1, "mass_g": mass_g, "parts": [{"shape": "mesh", "mesh": str(path), **part}]}


def test_box_volume_com_and_inertia_match_the_formulas(tmp_path):
    # 40 x 60 x 100 mm box written in millimetres, off-centre: the loader recentres it
    box = trimesh.creation.box((40.0, 60.0, 100.0))
    box.apply_translation((7.0, -3.0, 20.0))
    m = load_mesh(MeshRef(str(_stl(tmp_path / "box.stl", box)), 0.001, "hulls"))
    a, b, c, mass = 0.04, 0.06, 0.1, 0.3
    assert m.volume == pytest.approx(a * b * c, rel=1e-9)
    np.testing.assert_allclose(m.com, (0.0, 0.0, c / 2), atol=1e-12)
    np.testing.assert_allclose(m.vertices.min(0), (-a / 2, -b / 2, 0.0), atol=1e-12)
    expected = mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    np.testing.assert_allclose(m.inertia_for(mass), expected, rtol=1e-9, atol=1e-15)
    assert m.mass_from == "mesh" and m.collision == "hulls" and len(m.hulls) == 1


def test_cylinder_inertia_matches_the_formulas(tmp_path):
    r, h, mass = 0.033, 0.12, 0.4
    cyl = trimesh.creation.cylinder(radius=r, height=h, sections=256)
    m = load_mesh(MeshRef(str(_stl(tmp_path / "cyl.stl", cyl)), 1.0, "hulls"))
    assert m.volume == pytest.approx(math.pi * r * r * h, rel=1e-3)
    inertia = m.inertia_for(mass)
    assert inertia[2, 2] == pytest.approx(mass * r * r / 2.0, rel=1e-3)
    assert inertia[0, 0] == pytest.approx(mass * (3 * r * r + h * h) / 12.0, rel=1e-3)
    assert inertia[1, 1] == pytest.approx(inertia[0, 0], rel=1e-6)
    assert abs(inertia[0, 1]) < 1e-9 and abs(inertia[0, 2]) < 1e-9


def test_an_open_mesh_takes_its_mass_from_the_convex_pieces(tmp_path):
    box = trimesh.creation.box((0.05, 0.05, 0.05))
    box.update_faces(np.arange(len(box.faces)) >= 2)  # drop one side: not watertight
    m = load_mesh(MeshRef(str(_stl(tmp_path / "open.stl", box)), 1.0, "hulls"))
    assert m.mass_from == "hulls"
    assert m.volume == pytest.approx(0.05**3, rel=1e-6)


def test_bad_mesh_files_are_input_errors(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("this is not a mesh\n")
    with pytest.raises(InputError, match="cannot read mesh|no triangles"):
        load_mesh(MeshRef(str(bad), 1.0, "hulls"))
    flat = _stl(tmp_path / "flat.stl", trimesh.creation.box((0.05, 0.05, 0.05)))
    with pytest.raises(InputError, match="flat"):
        load_mesh(MeshRef(str(flat), 1e-5, "hulls"))


def test_the_shipped_test_meshes_keep_their_textures():
    for name in ("carton", "bottle", "pouch"):
        m = load_mesh(MeshRef(str(REPO / "assets" / "meshes" / f"{name}.obj"), 1.0, "hulls"))
        assert m.texture_png is not None and m.texture_png.startswith(b"\x89PNG")
        assert m.texcoords is not None and m.texcoords.shape == (len(m.vertices), 2)
        assert m.mass_from == "mesh"


def _world(catalogue, names, **kw):
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.sim import SimWorld, make_scene

    wc = load_world_config()
    scene = make_scene(1, 3, catalogue, wc, items=names)
    return SimWorld(load_robot_config(), wc, catalogue, scene, **kw)


def test_mujoco_body_inertia_is_the_mesh_inertia(tmp_path):
    box = _stl(tmp_path / "b.stl", trimesh.creation.box((0.04, 0.06, 0.1)))
    cat = item_catalogue_from_dict({"items": {"b": _item(box, 300.0, collision="hulls")}})
    with _world(cat, ["b"], settle_s=0.0) as w:
        bid = w.item_body["b"]
        assert w.model.body_mass[bid] == pytest.approx(0.3)
        expected = 0.3 / 12.0 * np.array([0.06**2 + 0.1**2, 0.04**2 + 0.1**2, 0.04**2 + 0.06**2])
        np.testing.assert_allclose(np.sort(w.model.body_inertia[bid]), np.sort(expected), rtol=1e-6)
        np.testing.assert_allclose(w.model.body_ipos[bid], (0, 0, 0.05), atol=1e-9)


def test_a_mesh_item_is_one_instance_in_the_frame_and_settles():
    cat = load_item_catalogue(REPO / "configs" / "mesh-items.yaml")
    with _world(cat, ["juice_carton", "aqua_bottle"]) as w:
        frame = w.camera.capture("left")
        names = frame.ground_truth.names
        ids = {v: k for k, v in names.items()}
        for name in ("juice_carton", "aqua_bottle"):
            assert np.count_nonzero(frame.ground_truth.instance_ids == ids[name]) > 200
            lo, hi = w.item_bounds(name)
            assert lo[2] == pytest.approx(w.world_cfg.shelf.grasp_board_top, abs=0.003)
        # collision pieces are never drawn: the visual mesh alone gives the mask
        hulls = [i for i in range(w.model.ngeom) if ":hull" in w.model.geom(i).name]
        assert hulls and all(w.model.geom_rgba[i, 3] == 0 for i in hulls)
        assert np.all(w.model.geom_group[hulls] == 3)


def test_the_drop_test_refuses_a_cone_on_its_tip_and_passes_a_carton(tmp_path):
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.sim.item_check import check_item

    cone = trimesh.creation.cone(radius=0.03, height=0.1, sections=48)
    cone.apply_transform(trimesh.transformations.rotation_matrix(math.pi, (1, 0, 0)))
    path = _stl(tmp_path / "cone.stl", cone)
    carton = REPO / "assets" / "meshes" / "carton.obj"
    data = {"items": {"cone": _item(path, 100.0), "carton": _item(carton, 230.0, scale=0.001)}}
    cat = item_catalogue_from_dict(data)
    rc, wc = load_robot_config(), load_world_config()
    bad = check_item(cat.get("cone"), cat, rc, wc)
    assert not bad.ok and any("not stable" in p for p in bad.problems)
    assert bad.rests[0].tilt_deg > 20.0
    good = check_item(cat.get("carton"), cat, rc, wc)
    assert good.ok, good.problems
    assert good.mask_pixels > 100 and good.rests[0].drift_mm < 2.0


def test_a_mujoco_xml_asset_reads_its_mesh_files_with_their_scale(tmp_path):
    (tmp_path / "m").mkdir()
    for ext in ("obj", "mtl", "png"):
        (tmp_path / "m" / f"carton.{ext}").write_bytes(
            (REPO / "assets" / "meshes" / f"carton.{ext}").read_bytes()
        )
    xml = tmp_path / "carton.xml"
    xml.write_text(
        '<mujoco><compiler meshdir="m"/><asset>'
        '<mesh name="c" file="carton.obj" scale="0.001 0.001 0.001"/></asset></mujoco>'
    )
    m = load_mesh(MeshRef(str(xml), 1.0, "hulls"))
    np.testing.assert_allclose(m.extent, (0.045, 0.065, 0.15), atol=1e-9)
    assert m.texture_png is not None
    empty = tmp_path / "empty.xml"
    empty.write_text("<mujoco><asset/></mujoco>")
    with pytest.raises(InputError, match="no <mesh file"):
        load_mesh(MeshRef(str(empty), 1.0, "hulls"))


def test_without_trimesh_a_mesh_item_is_an_input_error(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "trimesh", None)  # import trimesh now fails
    carton = str(REPO / "assets" / "meshes" / "carton.obj")
    with pytest.raises(InputError, match=r"pip install -e '\.\[mesh\]'"):
        load_mesh(MeshRef(carton, 0.000777, "hulls"))  # a scale nothing cached yet
