"""The console on a shelf of mesh items (``lightgrasp console --catalogue``): the
simulated world it reads has the textured meshes, and a pick delivers one."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

pytest.importorskip("lightgrasp.sim")  # sets MUJOCO_GL=egl before mujoco loads
pytest.importorskip("fastapi")
pytest.importorskip("httpx")
pytest.importorskip("trimesh")

from fastapi.testclient import TestClient  # noqa: E402

from lightgrasp.console.app import create_app  # noqa: E402
from lightgrasp.console.session import ConsoleSession, sim_backend  # noqa: E402

MESH_ITEMS = Path(__file__).resolve().parents[2] / "configs" / "mesh-items.yaml"
TOKEN = "s3cret-token"


def test_console_picks_a_mesh_item(tmp_path, monkeypatch):
    monkeypatch.setenv("LIGHTGRASP_CACHE", str(tmp_path / "cache"))
    s = ConsoleSession(lambda: sim_backend(level=1, seed=2, catalogue=str(MESH_ITEMS)))
    s.wait_ready()
    try:
        app = create_app(s, token=TOKEN, runs_dir=tmp_path)
        c = TestClient(app, base_url="http://127.0.0.1:8000",
                       headers={"Authorization": f"Bearer {TOKEN}"})  # fmt: skip
        names = [i["name"] for i in c.get("/api/items").json()]
        assert names == ["juice_carton", "aqua_bottle"]
        assert c.post("/api/pick/juice_carton").status_code == 200
        t0 = time.monotonic()
        while time.monotonic() - t0 < 120:
            state = c.get("/api/state").json()
            if state["status"] != "running" and state["results"]:
                break
            time.sleep(0.2)
        assert state["results"][-1]["outcome"] == "delivered", state["results"]
    finally:
        s.close()
