"""The console's HTTP API with FastAPI's TestClient on a small simulated shelf."""

from __future__ import annotations

import time

import pytest

pytest.importorskip("lightgrasp.sim")  # sets MUJOCO_GL=egl before mujoco loads
pytest.importorskip("fastapi")
pytest.importorskip("httpx")

from fastapi.testclient import TestClient  # noqa: E402

from lightgrasp.console.app import create_app  # noqa: E402
from lightgrasp.console.session import ConsoleSession, sim_backend  # noqa: E402

ITEMS = ("water_bottle", "soup_can")
TOKEN = "s3cret-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}  # a script: the token header, no Origin


@pytest.fixture(scope="module")
def session():
    s = ConsoleSession(lambda: sim_backend(level=1, seed=0, items=ITEMS))
    s.wait_ready()
    yield s
    s.close()


@pytest.fixture()
def client(session, tmp_path):
    app = create_app(session, token=TOKEN, runs_dir=tmp_path)
    return TestClient(app, base_url="http://127.0.0.1:8000", headers=AUTH)


def wait_status(client, done, timeout=90.0, headers=None):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        s = client.get("/api/state", headers=headers).json()
        if done(s):
            return s
        time.sleep(0.1)
    raise AssertionError(f"timed out; last state {s['status']}, results {s['results']}")


def idle_again(client):
    client.post("/api/reset")
    return wait_status(client, lambda s: s["status"] == "idle", 60)


def test_state_items_camera(client):
    s = client.get("/api/state").json()
    assert s["status"] == "idle" and s["simulated"] is True
    items = client.get("/api/items").json()
    assert [i["name"] for i in items] == list(ITEMS)
    assert all(i["on_shelf"] and not i["delivered"] for i in items)
    r = client.get("/api/camera.jpg")
    assert r.status_code == 200 and r.headers["content-type"] == "image/jpeg"
    assert r.content[:2] == b"\xff\xd8"
    assert client.get("/api/near.jpg").status_code in (200, 404)


def test_bad_item_is_422_with_the_names(client):
    r = client.post("/api/pick/no_such_item")
    assert r.status_code == 422
    assert "unknown item 'no_such_item'" in r.json()["detail"]
    assert "water_bottle" in r.json()["detail"]
    r = client.post("/api/order", json={"items": []})
    assert r.status_code == 422 and "empty" in r.json()["detail"]


def test_pick_delivers_in_sim(client):
    idle_again(client)
    r = client.post("/api/pick/water_bottle")
    assert r.status_code == 200, r.text
    assert client.post("/api/pick/soup_can").status_code == 409  # busy
    s = wait_status(client, lambda s: s["status"] != "running" and s["results"])
    assert s["status"] == "idle"
    assert s["results"][-1]["outcome"] == "delivered" and s["results"][-1]["delivered"]
    items = {i["name"]: i for i in client.get("/api/items").json()}
    assert items["water_bottle"]["delivered"] and not items["water_bottle"]["on_shelf"]
    assert any(e["kind"] == "state" for e in s["log"])
    r = client.get("/api/near.jpg")
    assert r.status_code == 200 and r.content[:2] == b"\xff\xd8"


def test_stop_halts_the_run(client, session):
    idle_again(client)
    assert client.post("/api/pick/soup_can").status_code == 200
    wait_status(client, lambda s: s["state"] in ("align_base", "detect_near", "approach"), 60)
    r = client.post("/api/stop")
    assert r.status_code == 200 and r.json()["was"] == "running"
    s = wait_status(client, lambda s: s["status"] == "stopped", 30)
    assert s["results"][-1]["outcome"] == "emergency_stop"
    assert s["halted"] == "operator stop"
    assert s["stop_latency_s"] is not None and s["stop_latency_s"] < 0.5
    assert client.post("/api/pick/soup_can").status_code == 409  # stopped: reset first
    idle_again(client)


def test_token_required_for_motion(session, tmp_path):
    app = create_app(session, token=TOKEN, protect_reads=True, runs_dir=tmp_path)
    c = TestClient(app, base_url="http://127.0.0.1:8000")
    origin = {"Origin": "http://127.0.0.1:8000"}
    r = c.post("/api/pick/water_bottle", headers=origin)
    assert r.status_code == 403 and "token required" in r.json()["detail"]
    r = c.post("/api/pick/water_bottle", headers={**origin, "X-Lightgrasp-Token": "wrong"})
    assert r.status_code == 403 and r.json()["detail"] == "wrong token"
    assert c.get("/api/state").status_code == 403
    assert c.get("/api/state", params={"token": TOKEN}).status_code == 403  # not in URLs
    assert c.get("/api/state", headers=AUTH).status_code == 200
    assert c.post("/api/pick/nope", headers={"X-Lightgrasp-Token": TOKEN}).status_code == 422
    assert c.get("/").status_code == 200  # the page itself is static


def test_results_lists_past_runs(session, tmp_path):
    from pathlib import Path

    src = Path(__file__).resolve().parents[2] / "docs" / "results" / "oracle-seed4242"
    if not (src / "results.json").is_file():
        pytest.skip("no shipped results to list")
    run = tmp_path / "oracle"
    run.mkdir()
    (run / "results.json").write_bytes((src / "results.json").read_bytes())
    (run / "results.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    c = TestClient(create_app(session, token=TOKEN, runs_dir=tmp_path), base_url="http://127.0.0.1")
    runs = c.get("/api/results").json()
    assert runs[0]["run"] == "oracle" and runs[0]["has_plot"]
    assert {lv["level"] for lv in runs[0]["levels"]} >= {1}
    assert c.get("/api/results/oracle/results.png").status_code == 200
    assert c.get("/api/results/..%2Fx/results.png").status_code == 404


def test_forged_requests_on_real_uvicorn_start_no_pick(session, serve, tmp_path):
    """uvicorn on 127.0.0.1 (random port), the simulated robot idle: every forged
    request of issue 19, and one without the token, is 403 and nothing starts."""
    import httpx

    idle_again(
        TestClient(create_app(session, token=TOKEN), base_url="http://127.0.0.1", headers=AUTH)
    )
    srv = serve(create_app(session, token=TOKEN, runs_dir=tmp_path))
    port, log_mark = srv.port, session.snapshot()["log_total"]
    forged = {
        "Origin evil": {"Origin": "http://evil.example"},
        "Host rebinding": {"Host": f"evil.example:{port}", "Origin": f"http://evil.example:{port}"},
        "Origin null": {"Origin": "null"},
        "no token": {"Origin": srv.origin},
    }
    with httpx.Client(base_url=srv.origin, timeout=10) as c:
        for name, headers in forged.items():
            for path in ("/api/pick/water_bottle", "/api/reset"):
                r = c.post(path, headers=headers)
                assert r.status_code == 403, (name, path, r.text)
        for name in ("Origin evil", "Host rebinding", "Origin null"):
            assert c.post("/api/stop", headers=forged[name]).status_code == 403, name
        time.sleep(1.0)  # a pick, had one been queued, would be running by now
        s = c.get("/api/state").json()
        assert s["status"] == "idle" and s["results"] == [] and s["current_item"] is None
        assert s["log_total"] == log_mark  # the task logged nothing: no state, no motion
        refused = [a for a in s["audit"] if a["verdict"] == "refused"]
        assert len(refused) == 11 and {a["status"] for a in refused} == {403}


def test_access_log_never_shows_the_token(session, serve, tmp_path):
    import logging

    import httpx

    lines: list[str] = []
    handler = logging.Handler()
    handler.emit = lambda rec: lines.append(rec.getMessage())  # type: ignore[method-assign]
    access = logging.getLogger("uvicorn.access")
    srv = serve(create_app(session, token=TOKEN, runs_dir=tmp_path), access_log=True)
    access.addHandler(handler)
    try:
        with httpx.Client(base_url=srv.origin, timeout=10) as c:
            assert c.get(f"/?token={TOKEN}").status_code == 200
            assert c.post("/api/login", headers={"Origin": srv.origin, **AUTH}).status_code == 200
        time.sleep(0.3)
    finally:
        access.removeHandler(handler)
    assert any("GET /?token=*** HTTP" in x for x in lines), lines
    assert not any(TOKEN in x for x in lines)
