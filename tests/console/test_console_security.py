"""The console's request checks, armed flag and audit, on a recording session (fast)."""

from __future__ import annotations

import json
import logging
import shutil
import subprocess
from pathlib import Path

import pytest

pytest.importorskip("fastapi")
pytest.importorskip("httpx")

from fastapi.testclient import TestClient  # noqa: E402

from lightgrasp.console.app import create_app  # noqa: E402
from lightgrasp.console.arming import Arming  # noqa: E402
from lightgrasp.console.audit import AuditLog  # noqa: E402
from lightgrasp.console.security import (  # noqa: E402
    COOKIE,
    RedactTokenFilter,
    SecurityPolicy,
    allowed_hosts,
    redact_query,
    same_origin,
)
from lightgrasp.errors import InputError  # noqa: E402

TOKEN = "t0ken-for-tests-1234"
BASE = "http://127.0.0.1:8000"
SAME = {"Origin": BASE}
BEARER = {"Authorization": f"Bearer {TOKEN}"}


class RecordingSession:
    """Stands in for ConsoleSession: records the commands that reach it."""

    def __init__(self) -> None:
        self.calls: list[tuple[str, tuple[str, ...]]] = []

    def pick(self, names):
        self.calls.append(("pick", tuple(names)))
        return list(names)

    def stop(self):
        self.calls.append(("stop", ()))
        return {"status": "stopped", "was": "idle"}

    def reset(self):
        self.calls.append(("reset", ()))

    def snapshot(self):
        return {"status": "idle", "results": [], "log": []}

    def item_list(self):
        return [{"name": "water_bottle", "on_shelf": True, "delivered": False}]

    def live_jpeg(self):
        return None

    def near_jpeg(self):
        return None


def make_client(tmp_path, *, arming=None, hosts=("127.0.0.1", "localhost", "::1"), **kw):
    session = RecordingSession()
    audit = AuditLog(tmp_path / "audit.jsonl")
    app = create_app(session, token=TOKEN, hosts=hosts, arming=arming, audit=audit,
                     runs_dir=tmp_path, **kw)  # fmt: skip
    return TestClient(app, base_url=BASE), session, audit


def signed_in(client) -> None:
    r = client.post("/api/login", headers={**SAME, **BEARER})
    assert r.status_code == 200, r.text
    assert client.cookies.get(COOKIE)


# ------------------------------------------------------------------ forged requests
FORGED = [
    ("foreign origin", {"Origin": "http://evil.example"}, None, "cross-origin"),
    ("rebinding", {"Host": "evil.example:8000", "Origin": "http://evil.example:8000"}, None,
     "not allowed"),
    ("origin null", {"Origin": "null"}, None, "Origin null"),
    ("other local port", {"Origin": "http://127.0.0.1:9000"}, None, "cross-origin"),
    ("https vs http", {"Origin": "https://127.0.0.1:8000"}, None, "cross-origin"),
    ("cross-site fetch", {**SAME, "Sec-Fetch-Site": "cross-site"}, None, "cross-site"),
    ("no origin, cookie only", {}, None, "no Origin"),
    ("no token", SAME, "nocookie", "token required"),
    ("wrong token", {**SAME, "X-Lightgrasp-Token": "wrong-token-x"}, "nocookie", "wrong token"),
]  # fmt: skip


@pytest.mark.parametrize(("name", "headers", "cookie", "why"), FORGED, ids=[f[0] for f in FORGED])
@pytest.mark.parametrize("path", ["/api/pick/water_bottle", "/api/reset", "/api/enable"])
def test_forged_commands_are_403_and_reach_nothing(tmp_path, name, headers, cookie, why, path):
    client, session, audit = make_client(tmp_path)
    signed_in(client)  # worst case: the browser holds the cookie and sends it
    if cookie == "nocookie":
        client.cookies.clear()
    r = client.post(path, headers=headers, json={"confirm": True})
    assert r.status_code == 403, r.text
    assert why in r.json()["detail"]
    assert session.calls == []
    last = audit.tail()[-1]
    assert last["verdict"] == "refused" and last["status"] == 403 and why in last["why"]


@pytest.mark.parametrize(
    ("name", "headers", "cookie", "why"), FORGED[:7], ids=[f[0] for f in FORGED[:7]]
)
def test_stop_refused_from_a_foreign_origin(tmp_path, name, headers, cookie, why):
    client, session, _ = make_client(tmp_path)
    r = client.post("/api/stop", headers=headers)
    assert r.status_code == 403 and why in r.json()["detail"]
    assert session.calls == []


def test_stop_is_one_click_from_the_page_without_the_token(tmp_path):
    client, session, _ = make_client(tmp_path)
    r = client.post("/api/stop", headers=SAME)
    assert r.status_code == 200 and session.calls == [("stop", ())]


def test_genuine_page_and_script_pass(tmp_path):
    client, session, _ = make_client(tmp_path)
    signed_in(client)
    assert client.post("/api/pick/water_bottle", headers=SAME).status_code == 200
    client.cookies.clear()
    script = TestClient(client.app, base_url=BASE)  # no Origin, token header
    assert script.post("/api/order", headers=BEARER, json={"items": ["a", "b"]}).status_code == 200
    r = script.post("/api/pick/x", headers={"X-Lightgrasp-Token": TOKEN})
    assert r.status_code == 200
    assert session.calls == [("pick", ("water_bottle",)), ("pick", ("a", "b")), ("pick", ("x",))]


def test_host_allow_list_applies_to_reads(tmp_path):
    client, _, audit = make_client(tmp_path)
    assert client.get("/api/state").status_code == 200
    for host in ("evil.example", "127.0.0.2:8000", "localhost.evil.example"):
        r = client.get("/api/state", headers={"Host": host})
        assert r.status_code == 403, host
    assert audit.tail()[-1]["what"] == "GET /api/state"
    for host in ("localhost:8000", "LOCALHOST.:8000", "[::1]:8000"):
        assert client.get("/api/state", headers={"Host": host}).status_code == 200, host


def test_operator_allowed_host_and_protected_reads(tmp_path):
    hosts = allowed_hosts("0.0.0.0", ["robot-pc.local", "192.168.1.20"])
    assert "0.0.0.0" not in hosts and {"robot-pc.local", "192.168.1.20", "127.0.0.1"} <= hosts
    client, _, _ = make_client(tmp_path, hosts=hosts, protect_reads=True)
    h = {"Host": "robot-pc.local:8000"}
    assert client.get("/api/state", headers=h).status_code == 403  # no token
    assert client.get("/api/state", headers={**h, **BEARER}).status_code == 200
    origin = {**h, "Origin": "http://robot-pc.local:8000"}
    assert client.post("/api/pick/w", headers={**origin, **BEARER}).status_code == 200
    assert client.get("/", headers={"Host": "other-pc.local"}).status_code == 403


def test_login_cookie_is_httponly_strict_and_not_the_token(tmp_path):
    client, _, _ = make_client(tmp_path)
    r = client.post("/api/login", headers={**SAME, **BEARER})
    cookie = r.headers["set-cookie"]
    assert "HttpOnly" in cookie and "SameSite=strict" in cookie and "Path=/" in cookie
    assert "Secure" not in cookie  # plain http on loopback; https adds it (see the TLS test)
    assert TOKEN not in cookie
    assert client.get("/api/config").json()["signed_in"] is True
    bad = TestClient(client.app, base_url=BASE)
    assert (
        bad.post("/api/login", headers={**SAME, "Authorization": "Bearer nope"}).status_code == 403
    )
    assert bad.post("/api/login", headers=SAME).status_code == 403
    assert not bad.cookies.get(COOKIE)
    assert bad.get("/api/config").json()["signed_in"] is False


def test_token_in_the_query_is_not_a_credential(tmp_path):
    client, session, _ = make_client(tmp_path)
    r = client.post(f"/api/pick/water_bottle?token={TOKEN}", headers=SAME)
    assert r.status_code == 403 and session.calls == []


# ------------------------------------------------------------------ armed flag
def test_disarmed_until_enabled_with_confirmation(tmp_path):
    enabled = []
    arming = Arming(require_enable=True, on_enable=lambda: enabled.append(1))
    client, session, _ = make_client(tmp_path, arming=arming)
    signed_in(client)
    r = client.post("/api/pick/water_bottle", headers=SAME)
    assert r.status_code == 409 and "disarmed" in r.json()["detail"]
    assert client.post("/api/order", headers=SAME, json={"items": ["w"]}).status_code == 409
    assert client.get("/api/state").json()["arming"]["state"] == "disarmed"
    r = client.post("/api/enable", headers=SAME, json={})
    assert r.status_code == 422 and "confirm" in r.json()["detail"] and not enabled
    assert client.post("/api/enable", headers=SAME, json={"confirm": True}).json() == {
        "arming": "armed"
    }
    assert enabled == [1]
    assert client.post("/api/pick/water_bottle", headers=SAME).status_code == 200
    assert client.post("/api/stop", headers=SAME).json()["arming"] == "disarmed"
    assert client.post("/api/pick/water_bottle", headers=SAME).status_code == 409
    client.post("/api/enable", headers=SAME, json={"confirm": True})
    assert client.post("/api/disarm", headers=SAME).json() == {"arming": "disarmed"}
    assert [c[0] for c in session.calls] == ["pick", "stop"]


def test_failed_enable_stays_disarmed(tmp_path):
    from lightgrasp.errors import LightgraspError

    def fail() -> None:
        raise LightgraspError("arm could not reach the observe joints: protective stop")

    client, session, _ = make_client(tmp_path, arming=Arming(require_enable=True, on_enable=fail))
    signed_in(client)
    r = client.post("/api/enable", headers=SAME, json={"confirm": True})
    assert r.status_code == 503 and "protective stop" in r.json()["detail"]
    a = client.get("/api/state").json()["arming"]
    assert a["state"] == "disarmed" and "protective stop" in a["error"]
    assert client.post("/api/pick/w", headers=SAME).status_code == 409


def test_simulation_default_is_armed(tmp_path):
    client, session, _ = make_client(tmp_path)
    signed_in(client)
    assert client.post("/api/pick/w", headers=SAME).status_code == 200
    client.post("/api/stop", headers=SAME)
    assert client.get("/api/state").json()["arming"]["state"] == "armed"


# ------------------------------------------------------------------ audit
def test_every_command_is_audited_without_the_token(tmp_path, caplog):
    client, _, audit = make_client(tmp_path)
    with caplog.at_level(logging.INFO, logger="lightgrasp.console.audit"):
        signed_in(client)
        client.post(
            "/api/order", headers={**SAME, "User-Agent": "ua-test/1"}, json={"items": ["a", "b"]}
        )
        client.post("/api/pick/w", headers={"Origin": "http://evil.example"})
        client.get("/api/state")  # a read that passes: not audited
    lines = [json.loads(x) for x in (tmp_path / "audit.jsonl").read_text().splitlines()]
    assert [(r["what"], r["verdict"], r["status"]) for r in lines] == [
        ("POST /api/login", "accepted", 200),
        ("POST /api/order a,b", "accepted", 200),
        ("POST /api/pick/w", "refused", 403),
    ]
    assert lines[1]["user_agent"] == "ua-test/1" and lines[1]["client"].startswith("testclient")
    assert lines[2]["why"].startswith("cross-origin command from 'http://evil.example'")
    assert all(r["time"].endswith("+00:00") for r in lines)
    text = (tmp_path / "audit.jsonl").read_text() + caplog.text
    assert TOKEN not in text and client.cookies.get(COOKIE) not in text
    assert "POST /api/order a,b -> accepted 200" in caplog.text
    assert audit.tail() == lines


# ------------------------------------------------------------------ pieces
@pytest.mark.parametrize(("origin", "scheme", "host", "same"), [
    ("http://127.0.0.1:8000", "http", "127.0.0.1:8000", True),
    ("http://localhost", "http", "localhost:80", True),
    ("https://robot.local", "https", "robot.local:443", True),
    ("http://LOCALHOST:8000", "http", "localhost:8000", True),
    ("http://127.0.0.1:8001", "http", "127.0.0.1:8000", False),
    ("http://127.0.0.1:8000", "https", "127.0.0.1:8000", False),
    ("http://127.0.0.1:bad", "http", "127.0.0.1:8000", False),
    ("null", "http", "127.0.0.1:8000", False),
])  # fmt: skip
def test_same_origin(origin, scheme, host, same):
    assert same_origin(origin, scheme, host) is same


def test_redaction_and_policy_never_show_the_token():
    assert redact_query("GET /?token=abc&x=1 HTTP/1.1") == "GET /?token=***&x=1 HTTP/1.1"
    assert redact_query("/api/x?a=1&TOKEN=abc") == "/api/x?a=1&TOKEN=***"
    assert redact_query("/api/state") == "/api/state"
    args = ("1.2.3.4:5", "GET", f"/?token={TOKEN}", "1.1", 200)
    rec = logging.LogRecord("uvicorn.access", logging.INFO, __file__, 1, '%s - "%s %s HTTP/%s" %d',
                            args, None)  # fmt: skip
    RedactTokenFilter().filter(rec)
    assert TOKEN not in rec.getMessage() and "/?token=***" in rec.getMessage()
    policy = SecurityPolicy(TOKEN)
    assert TOKEN not in repr(policy) and policy.session not in repr(policy)
    with pytest.raises(InputError, match="at least 8"):
        SecurityPolicy("short")


def test_cli_network_options(tmp_path):
    import argparse

    from lightgrasp.cli.console import check_args, register
    from lightgrasp.console.server import start_up_lines

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    parse = parser.parse_args
    with pytest.raises(InputError, match="--allow-host"):
        check_args(parse(["console", "--host", "0.0.0.0"]))
    with pytest.raises(InputError, match="go together"):
        check_args(parse(["console", "--tls-cert", "c.pem"]))
    with pytest.raises(InputError, match="no such file"):
        check_args(parse(["console", "--tls-cert", "c.pem", "--tls-key", "k.pem"]))
    with pytest.raises(InputError, match="at least 8"):
        check_args(parse(["console", "--token", "abc"]))
    assert check_args(parse(["console", "--host", "0.0.0.0", "--allow-host", "pc.local"])) is False
    lines = start_up_lines("0.0.0.0", 8000, TOKEN, tls=False, allowed=("pc.local",))
    assert lines[0] == f"lightgrasp console: http://pc.local:8000/?token={TOKEN}"
    assert "\n".join(lines).count(TOKEN) == 1 and "reverse proxy" in lines[-1]
    lines = start_up_lines("127.0.0.1", 8000, TOKEN, tls=False)
    assert not any("WARNING" in x for x in lines)
    assert start_up_lines("::1", 8000, TOKEN, tls=True)[0].startswith(
        "lightgrasp console: https://[::1]:8000/"
    )


def test_real_devices_move_nothing_before_enable(capsys):
    """The dry-run devices print every command: none that moves before enable."""
    from lightgrasp.console.robot import disarmed_real_backend

    moving = ("moveJ(", "moveL(", "SET ACT", "SET POS", "mission_queue")
    config = Path(__file__).resolve().parents[2] / "configs" / "robot-real.yaml"
    backend, enable = disarmed_real_backend(config, dry_run=True)
    try:
        built = capsys.readouterr().out
        assert not any(m in built for m in moving), built
        enable()
        after = capsys.readouterr().out
        assert all(m in after for m in ("moveJ(", "SET ACT", "mission_queue")), after
    finally:
        backend.close()


# ------------------------------------------------------------------ TLS through uvicorn
def test_tls_options_reach_uvicorn(tmp_path, serve):
    import httpx

    if shutil.which("openssl") is None:
        pytest.skip("openssl missing: cannot make a test certificate")
    cert, key = tmp_path / "cert.pem", tmp_path / "key.pem"
    subprocess.run(
        ["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj",
         "/CN=127.0.0.1", "-keyout", str(key), "-out", str(cert)],
        check=True, capture_output=True, timeout=60,
    )  # fmt: skip
    client, _, _ = make_client(tmp_path)
    srv = serve(client.app, tls_cert=str(cert), tls_key=str(key))
    assert srv.url.startswith("https://")
    with httpx.Client(verify=False, base_url=srv.origin) as c:
        r = c.post("/api/login", headers={"Origin": srv.origin, **BEARER})
        assert r.status_code == 200 and "Secure" in r.headers["set-cookie"]
    with pytest.raises(httpx.HTTPError):
        httpx.get(srv.origin.replace("https", "http") + "/api/config", timeout=5)
