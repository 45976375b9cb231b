"""End-to-end: Debian's chromium driven by Playwright against the console in simulation.

Playwright's own browser download does not work here, so the tests launch
``/usr/bin/chromium`` (``apt-get install chromium``) and skip when it or the python
``playwright`` package is missing. ``LIGHTGRASP_SCREENSHOTS=dir`` also writes the
README's screenshots (console_idle.png, console_delivered.png, console_results.png).
"""

from __future__ import annotations

import os
import shutil
import socket
import threading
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
from lightgrasp.console.session import ConsoleSession, sim_backend  # noqa: E402


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Served:
    def __init__(self, app) -> None:
        self.port = free_port()
        cfg = uvicorn.Config(app, host="127.0.0.1", port=self.port, log_level="warning")
        self.server = uvicorn.Server(cfg)
        self.thread = threading.Thread(target=self.server.run, daemon=True)
        self.thread.start()
        t0 = time.monotonic()
        while not self.server.started:
            if time.monotonic() - t0 > 20:
                raise RuntimeError("uvicorn did not start")
            time.sleep(0.05)
        self.url = f"http://127.0.0.1:{self.port}/"

    def close(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=10)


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
def server(session, runs_dir):
    srv = Served(create_app(session, token=TOKEN, runs_dir=runs_dir))
    yield srv
    srv.close()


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


def reset(page) -> None:
    page.click("#reset")  # the world is rebuilt: "starting" (~1-2 s), then "idle"
    try:
        wait_for(page, lambda: not status_of(page).startswith("idle"), 5)
    except AssertionError:
        pass  # rebuilt before the page saw it
    wait_for(page, lambda: status_of(page).startswith("idle"), 60)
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


def test_wrong_token_is_refused(browser, server):
    page = open_console(browser, server, token="wrong")
    page.click("#stop")
    page.wait_for_selector("#error:not([hidden])", timeout=10_000)
    assert "403" in page.locator("#error").inner_text()
    assert "wrong token" in page.locator("#error").inner_text()
    page.close()
