"""An audit line for every command the console receives (and every refused request).

Each line: UTC time, client address, user agent, what (method, path, the command's
detail such as an order's items), verdict (``accepted`` or ``refused``), the HTTP
status and, when refused, why. Lines go to the ``lightgrasp.console.audit`` logger (the
console's terminal), to a JSON-lines file (``--audit-log``, appended and flushed line by
line) and to a short tail the page shows. Tokens never appear: neither headers nor query
strings are written.
"""

from __future__ import annotations

import json
import logging
import threading
from collections import deque
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from starlette.datastructures import Headers
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from lightgrasp.console.security import SAFE_METHODS, VERDICT_KEY

LOGGER = logging.getLogger("lightgrasp.console.audit")
WHAT_KEY = "lightgrasp_what"  # scope["state"] key: the endpoint's description of the command
TAIL = 50
UA_MAX = 200


class AuditLog:
    """Thread-safe sink of audit records: logger, JSON-lines file, in-memory tail."""

    def __init__(self, path: str | Path | None = None) -> None:
        self.path = None if path is None else Path(path)
        self._lock = threading.Lock()
        self._tail: deque[dict[str, Any]] = deque(maxlen=TAIL)
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)

    def add(self, record: dict[str, Any]) -> None:
        line = json.dumps(record, separators=(",", ":"))
        with self._lock:
            self._tail.append(record)
            if self.path is not None:
                with self.path.open("a", encoding="utf-8") as fh:
                    fh.write(line + "\n")
        LOGGER.info(format_line(record))

    def tail(self) -> list[dict[str, Any]]:
        with self._lock:
            return list(self._tail)


def format_line(r: dict[str, Any]) -> str:
    """One human line: ``time client "ua" what -> verdict status (why)``."""
    why = f" ({r['why']})" if r.get("why") else ""
    return (
        f"audit {r['time']} {r['client']} {json.dumps(r['user_agent'])} {r['what']} "
        f"-> {r['verdict']} {r['status']}{why}"
    )


def audit_record(scope: Scope, status: int, detail: str | None) -> dict[str, Any]:
    headers = Headers(scope=scope)
    client = scope.get("client")
    state = scope.get("state", {})
    what = f"{scope['method']} {scope['path']}"
    if state.get(WHAT_KEY):
        what += f" {state[WHAT_KEY]}"
    ok = status < 400
    return {
        "time": datetime.now(UTC).isoformat(timespec="milliseconds"),
        "client": f"{client[0]}:{client[1]}" if client else "?",
        "user_agent": headers.get("user-agent", "")[:UA_MAX],
        "what": what,
        "verdict": "accepted" if ok else "refused",
        "status": status,
        "why": None if ok else (state.get(VERDICT_KEY) or detail),
    }


class AuditMiddleware:
    """Pure ASGI middleware: audits every command and every refused request."""

    def __init__(self, app: ASGIApp, audit: AuditLog) -> None:
        self.app = app
        self.audit = audit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        scope.setdefault("state", {})
        status = 500
        body = bytearray()

        async def watch(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = int(message["status"])
            elif message["type"] == "http.response.body" and status >= 400 and len(body) < 2000:
                body.extend(message.get("body", b""))
            await send(message)

        try:
            await self.app(scope, receive, watch)
        finally:
            if scope["method"] not in SAFE_METHODS or status in (401, 403):
                self.audit.add(audit_record(scope, status, _detail(bytes(body))))


def _detail(body: bytes) -> str | None:
    """The ``detail`` of a JSON error answer (FastAPI's shape), else None."""
    try:
        detail = json.loads(body.decode("utf-8")).get("detail")
    except (ValueError, AttributeError, UnicodeDecodeError):
        return None
    return detail if isinstance(detail, str) else json.dumps(detail)[:300]
