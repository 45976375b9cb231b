"""Console fixtures: uvicorn serving an app on 127.0.0.1 at a free port."""

from __future__ import annotations

import socket
import threading
import time

import pytest


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Served:
    """A real uvicorn server (the console's own config: access log, token filter)."""

    def __init__(self, app, access_log: bool = False, **tls: str) -> None:
        import uvicorn

        from lightgrasp.console.server import uvicorn_config

        self.port = free_port()
        cfg = uvicorn_config(app, host="127.0.0.1", port=self.port, access_log=access_log, **tls)
        self.server = uvicorn.Server(cfg)
        self.thread = threading.Thread(target=self.server.run, daemon=True)
        self.thread.start()
        t0 = time.monotonic()
        while not self.server.started:
            if time.monotonic() - t0 > 20:
                raise RuntimeError("uvicorn did not start")
            time.sleep(0.05)
        scheme = "https" if tls else "http"
        self.origin = f"{scheme}://127.0.0.1:{self.port}"
        self.url = self.origin + "/"

    def close(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=10)


@pytest.fixture(scope="module")
def serve():
    """``serve(app, access_log=False, **tls) -> Served``; all shut down after the module."""
    pytest.importorskip("uvicorn")
    started: list[Served] = []

    def start(app, access_log: bool = False, **tls: str) -> Served:
        srv = Served(app, access_log, **tls)
        started.append(srv)
        return srv

    yield start
    for srv in started:
        srv.close()
