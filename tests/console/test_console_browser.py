"""End-to-end: Debian's chromium driven by Playwright against the console in simulation.

Playwright's own browser download does not work here, so the tests launch
``/usr/bin/chromium`` (``apt-get install chromium``) and skip when it or the python
``playwright`` package is missing. ``LIGHTGRASP_SCREENSHOTS=dir`` also writes the
README's screenshots (console_idle.png, console_delivered.png, console_results.png).

Security: the page trades the URL's token for the cookie and drops it from the address
bar; a page from a second local origin (another port on 127.0.0.1, same *site*, so the
SameSite=Strict cookie goes along) cannot make the robot move or stop; with
``require_enable`` the robot waits for the "enable robot" control and its confirmation.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import pytest

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
TOKEN = "browser-token"
ROOT = Path(__file__).resolve().parents[2]

pytest.importorskip("lightgrasp.sim")  # sets MUJOCO_GL=egl before mujoco loads
pytest.importorskip("fastapi")
uvicorn = pytest.importorskip("uvicorn")
sync_api = pytest.importorskip(
    "playwright.sync_api", reason="python playwright not installed (pip install playwright)"
)
if not os.access(CHROMIUM, os.X_OK):
    pytest.skip(f"{CHROMIUM} missing: apt-get install chromium", allow_module_level=True)

from lightgrasp.console.app import create_app  # noqa: E402
from lightgrasp.console.arming import Arming  # noqa: E402
from lightgrasp.console.security import COOKIE  # noqa: E402
from lightgrasp.console.session import ConsoleSession, sim_backend  # noqa: E402


@pytest.fixture(scope="module")
def runs_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs")
    src = ROOT / "docs" / "results" / "oracle-seed4242"
    if (src / "results.json").is_file():
        (out / "oracle-seed4242").mkdir()
        for name in ("results.json", "results.png"):
            if (src / name).is_file():
                shutil.copy(src / name, out / "oracle-seed4242" / name)
    return out


@pytest.fixture(scope="module")
def session():
    s = ConsoleSession(lambda: sim_backend(level=1, seed=0, items=("water_bottle", "soup_can")))
    s.wait_ready()
    yield s
    s.close()


@pytest.fixture(scope="module")
def server(session, runs_dir, serve):
    return serve(create_app(session, token=TOKEN, runs_dir=runs_dir))


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_api.sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(
            str(profile), executable_path=CHROMIUM, args=ARGS, headless=True,
            viewport={"width": 1400, "height": 1000},
        )  # fmt: skip
        yield ctx
        ctx.close()


def shot(page, name: str) -> None:
    folder = os.environ.get("LIGHTGRASP_SCREENSHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(Path(folder) / name), full_page=True)


def open_console(browser, server, token: str = TOKEN):
    page = browser.new_page()
    page.goto(server.url + (f"?token={token}" if token else ""))
    page.wait_for_selector("#items button[data-item]", timeout=20_000)
    assert "token" not in page.url  # dropped from the address bar (and the history)
    return page


def status_of(page) -> str:
    return page.locator("#status").inner_text()


def wait_for(page, predicate, timeout_s: float) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        if predicate():
            return
        page.wait_for_timeout(100)
    raise AssertionError(f"timed out; status {status_of(page)!r}")


def reset(page, armed: bool = True) -> None:
    page.click("#reset")  # the world is rebuilt: "starting" (~1-2 s), then "idle"
    try:
        wait_for(page, lambda: not status_of(page).startswith("idle"), 5)
    except AssertionError:
        pass  # rebuilt before the page saw it
    wait_for(page, lambda: status_of(page).startswith("idle"), 60)
    if armed:  # a disarmed console keeps the items disabled
        page.wait_for_selector("#items button[data-item]:not([disabled])", timeout=10_000)


def test_page_loads_and_camera_updates(browser, server):
    page = open_console(browser, server)
    assert page.title() == "lightgrasp console"
    assert "simulation" in page.locator("#mode").inner_text()
    wait_for(page, lambda: page.get_attribute("#camera", "src"), 20)
    first = page.get_attribute("#camera", "src")
    wait_for(page, lambda: page.get_attribute("#camera", "src") != first, 20)
    size = page.evaluate("document.getElementById('camera').naturalWidth")
    assert size == 672
    page.wait_for_selector("#results .run", timeout=10_000)
    page.wait_for_timeout(1500)
    shot(page, "console_idle.png")
    folder = os.environ.get("LIGHTGRASP_SCREENSHOTS")
    if folder:
        page.locator("#results").screenshot(path=str(Path(folder) / "console_results.png"))
    page.close()


def test_click_item_delivers(browser, server):
    page = open_console(browser, server)
    reset(page)
    page.click("#items button[data-item='water_bottle']")
    wait_for(page, lambda: status_of(page).startswith("running"), 10)
    wait_for(page, lambda: status_of(page).startswith("idle"), 120)
    row = page.locator("#picks tbody tr").first.inner_text()
    assert "water_bottle" in row and "delivered" in row
    assert "delivered" in page.locator("#items li", has_text="water_bottle").inner_text()
    page.wait_for_selector("#near:not([hidden])", timeout=10_000)
    page.wait_for_timeout(1500)
    shot(page, "console_delivered.png")
    page.close()


def test_stop_button_stops_the_run(browser, server):
    page = open_console(browser, server)
    reset(page)
    page.click("#items button[data-item='soup_can']")
    moving = ("align_base", "detect_near", "plan_grasp", "approach", "grasp", "lift", "carry")
    wait_for(page, lambda: page.locator("#state").inner_text() in moving, 60)
    page.click("#stop")
    wait_for(page, lambda: status_of(page).startswith("stopped"), 30)
    assert "emergency_stop" in page.locator("#picks tbody tr").first.inner_text()
    assert "operator stop" in status_of(page)
    page.close()


def test_token_becomes_an_httponly_strict_cookie(browser, server):
    page = open_console(browser, server)
    assert page.url == server.url
    cookies = {c["name"]: c for c in browser.cookies(server.url)}
    c = cookies[COOKIE]
    assert c["httpOnly"] and c["sameSite"] == "Strict" and c["value"] != TOKEN
    assert page.evaluate("document.cookie") == ""  # HttpOnly: the page's JS cannot read it
    assert page.locator("#signin").is_hidden()
    page.close()


def test_wrong_token_is_refused(browser, server, session):
    browser.clear_cookies()
    page = open_console(browser, server, token="wrong-token")
    page.wait_for_selector("#error:not([hidden])", timeout=10_000)
    assert "403" in page.locator("#error").inner_text()
    assert "wrong token" in page.locator("#error").inner_text()
    assert page.locator("#signin").is_visible()
    status, detail = page.evaluate(
        "fetch('/api/pick/water_bottle', {method: 'POST'})"
        ".then(async (r) => [r.status, (await r.json()).detail])"
    )
    assert status == 403 and detail.startswith("token required")
    assert session.snapshot()["status"] != "running"
    page.close()


FOREIGN_PAGE = """<!doctype html><html><body><h1>cat pictures</h1>
<form id="form" method="POST" action="{console}/api/pick/soup_can" enctype="text/plain">
<input name="a" value="b"></form>
<script>
async function attack() {{
  const out = [];
  for (const p of ["/api/pick/water_bottle", "/api/order", "/api/reset", "/api/enable",
                   "/api/stop"]) {{
    try {{
      await fetch("{console}" + p, {{method: "POST", mode: "no-cors", credentials: "include",
                                     body: '{{"items": ["soup_can"], "confirm": true}}'}});
      out.push("sent " + p);
    }} catch (e) {{ out.push("failed " + p); }}
  }}
  try {{
    const r = await fetch("{console}/api/pick/water_bottle", {{method: "POST",
      credentials: "include", headers: {{"Content-Type": "application/json"}}, body: "{{}}"}});
    out.push("cors " + r.status);
  }} catch (e) {{ out.push("cors blocked"); }}
  return out;
}}
</script></body></html>"""


def test_page_from_a_second_local_origin_cannot_command(browser, server, session, serve):
    from starlette.applications import Starlette
    from starlette.responses import HTMLResponse
    from starlette.routing import Route

    page = open_console(browser, server)  # the operator is signed in: the cookie is there
    reset(page)
    page.close()
    html = FOREIGN_PAGE.format(console=server.origin)
    evil = serve(Starlette(routes=[Route("/", lambda _: HTMLResponse(html))]))
    assert evil.origin != server.origin  # same site (127.0.0.1), another origin (port)
    mark = len(session.snapshot()["log"])
    page = browser.new_page()
    page.goto(evil.url)
    out = page.evaluate("attack()")
    assert out[:5] == [f"sent {p}" for p in ("/api/pick/water_bottle", "/api/order",
                       "/api/reset", "/api/enable", "/api/stop")]  # fmt: skip
    assert out[5] == "cors blocked"  # the preflighted one never leaves the browser
    with page.expect_navigation():
        page.evaluate("document.getElementById('form').submit()")
    assert "cross-origin command from 'http://127.0.0.1:" in page.content()
    page.wait_for_timeout(1000)
    s = session.snapshot()
    assert s["status"] == "idle" and s["results"] == [] and len(s["log"]) == mark
    foreign = [a for a in server_audit(server) if evil.origin in (a["why"] or "")]
    assert len(foreign) == 6 and {(a["verdict"], a["status"]) for a in foreign} == {
        ("refused", 403)
    }
    assert {a["what"].split()[1] for a in foreign} == {
        "/api/pick/water_bottle", "/api/order", "/api/reset", "/api/enable", "/api/stop",
        "/api/pick/soup_can",
    }  # fmt: skip
    page.close()


def server_audit(server) -> list[dict]:
    import httpx

    r = httpx.get(server.origin + "/api/state", timeout=10)
    return r.json()["audit"]


def test_enable_robot_control_with_confirmation(browser, session, runs_dir, serve):
    armed = serve(create_app(session, token=TOKEN, runs_dir=runs_dir,
                             arming=Arming(require_enable=True)))  # fmt: skip
    page = open_console(browser, armed)
    if not status_of(page).startswith("idle"):
        reset(page, armed=False)
    page.wait_for_selector("#enable:not([hidden])", timeout=10_000)
    assert page.locator("#arming").inner_text() == "disarmed"
    assert page.locator("#items button[data-item='soup_can']").is_disabled()
    page.once("dialog", lambda d: d.dismiss())  # the person says no: nothing is sent
    page.click("#enable")
    page.wait_for_timeout(800)
    assert page.locator("#arming").inner_text() == "disarmed"
    r = page.evaluate("fetch('/api/pick/soup_can', {method: 'POST'}).then(r => r.status)")
    assert r == 409  # same origin, cookie, but disarmed
    messages = []
    page.once("dialog", lambda d: (messages.append(d.message), d.accept()))
    page.click("#enable")
    wait_for(page, lambda: page.locator("#arming").inner_text() == "armed", 10)
    assert "workspace is clear" in messages[0]
    page.wait_for_selector("#disarm:not([hidden])", timeout=5_000)
    page.click("#items button[data-item='soup_can']")
    wait_for(page, lambda: status_of(page).startswith("running"), 10)
    page.click("#stop")
    wait_for(page, lambda: status_of(page).startswith("stopped"), 30)
    wait_for(page, lambda: page.locator("#arming").inner_text() == "disarmed", 5)
    assert page.locator("#enable").is_visible()
    whats = [(a["what"], a["verdict"]) for a in server_audit(armed)]
    assert ("POST /api/enable", "accepted") in whats and ("POST /api/stop", "accepted") in whats
    assert ("POST /api/pick/soup_can", "refused") in whats
    reset(page, armed=False)
    page.close()
