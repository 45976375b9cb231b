"""The console's HTTP API and page (FastAPI): ``create_app(session, ...)``.

Endpoints (JSON unless noted):

- ``GET /`` the page (``static/index.html``, plain JS, no build step)
- ``GET /api/state`` status, current item and state, results, log tail
- ``GET /api/items`` the shelf's items (on the shelf / delivered from the simulator)
- ``GET /api/camera.jpg`` the live left camera view with masks, contours, PCA axes
- ``GET /api/near.jpg`` the latest near frame with the grasp drawn (404 before a pick)
- ``GET /api/results`` past benchmark runs (``runs/*/results.json``) as summary tables
- ``GET /api/results/{run}/results.png`` a run's plot
- ``POST /api/pick/{item}``, ``POST /api/order`` ``{"items": [...]}`` start picking
- ``POST /api/stop`` stop all motion now; ``POST /api/reset`` rebuild the world (sim)
- ``POST /api/login`` (token header) -> the page's HttpOnly, SameSite=Strict cookie
- ``POST /api/enable`` ``{"confirm": true}`` / ``POST /api/disarm``: the armed flag

Security (see :mod:`lightgrasp.console.security` and docs/console.md): every request
passes the Host allow-list, every command the same-origin check; every command but
STOP needs the token (header or the page's cookie); with ``protect_reads`` the reads do
too. Pick and order need the console armed (:mod:`lightgrasp.console.arming`). Every
command is audited (:mod:`lightgrasp.console.audit`).
"""

from __future__ import annotations

import json
import secrets
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from fastapi import Depends, FastAPI, HTTPException, Request
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel

from lightgrasp.console.arming import Arming, DisarmedError
from lightgrasp.console.audit import WHAT_KEY, AuditLog, AuditMiddleware
from lightgrasp.console.security import (
    COOKIE,
    LOOPBACK_NAMES,
    TOKEN_HEADER,
    SecurityMiddleware,
    SecurityPolicy,
    token_dependency,
)
from lightgrasp.console.session import BusyError, ConsoleSession
from lightgrasp.errors import InputError, LightgraspError

STATIC = Path(__file__).parent / "static"
__all__ = ["TOKEN_HEADER", "create_app", "list_runs"]


class Order(BaseModel):
    items: list[str]


class Enable(BaseModel):
    confirm: bool = False


def list_runs(runs_dir: Path) -> list[dict[str, Any]]:
    """Summaries of ``runs_dir/*/results.json`` (newest first), unreadable ones skipped."""
    out = []
    paths = sorted(runs_dir.glob("*/results.json"), key=lambda p: p.stat().st_mtime, reverse=True)
    for path in paths:
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
            meta = doc["meta"]
            levels = []
            for key, level in sorted(doc.get("levels", {}).items()):
                rows = []
                for name, item in level.get("items", {}).items():
                    s = item["summary"]
                    rows.append(
                        {
                            "item": name,
                            "attempts": s["attempts"],
                            "successes": s["successes"],
                            "exec_ms": _ms(s["exec_time_s"]["mean"]),
                            "fps": s.get("fps"),
                        }
                    )
                s = level["summary"]
                levels.append(
                    {
                        "level": int(key),
                        "attempts": s["attempts"],
                        "successes": s["successes"],
                        "success_rate": s["success_rate"],
                        "success_ci95": s.get("success_ci95"),  # Wilson 95 %
                        "exec_ms_mean": _ms(s["exec_time_s"]["mean"]),
                        "exec_ms_p90": _ms(s["exec_time_s"]["p90"]),
                        "items": rows,
                    }
                )
        except (OSError, ValueError, KeyError, TypeError):
            continue
        out.append(
            {
                "run": path.parent.name,
                "command": meta.get("command"),
                "perception": meta.get("perception"),
                "seed": meta.get("seed"),
                "started": meta.get("started"),
                "finished": meta.get("finished"),
                "has_plot": (path.parent / "results.png").is_file(),
                "levels": levels,
            }
        )
    return out


def _ms(v: float | None) -> float | None:
    return None if v is None else round(1000.0 * float(v), 1)


def _jpeg(found: tuple[bytes, float] | None, what: str) -> Response:
    if found is None:
        raise HTTPException(404, f"no {what} yet")
    data, t = found
    return Response(
        data,
        media_type="image/jpeg",
        headers={"Cache-Control": "no-store", "X-Frame-Time": f"{t:.3f}"},
    )


def create_app(
    session: ConsoleSession,
    *,
    token: str | None = None,
    hosts: Iterable[str] = LOOPBACK_NAMES,
    arming: Arming | None = None,
    audit: AuditLog | None = None,
    protect_reads: bool = False,
    runs_dir: str | Path = "runs",
) -> FastAPI:
    """The console app around a running session (the caller owns and closes it).

    ``token``: the token every command but STOP needs (None: a fresh random one, in
    ``app.state.policy.token``); ``hosts``: the Host names answered (loopback by
    default); ``arming``: armed from the start unless given; ``audit``: where the audit
    lines go (None: the logger and the page's tail only)."""
    policy = SecurityPolicy(token or secrets.token_urlsafe(16), frozenset(hosts))
    arming = arming or Arming(require_enable=False)
    audit = audit or AuditLog()
    app = FastAPI(title="lightgrasp console", docs_url=None, redoc_url=None, openapi_url=None)
    app.state.policy, app.state.arming, app.state.audit = policy, arming, audit
    motion = [Depends(token_dependency(policy))]
    _error_handlers(app)
    _read_routes(app, session, Path(runs_dir), motion if protect_reads else [], protect_reads)
    _command_routes(app, session, motion)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    app.add_middleware(SecurityMiddleware, policy=policy)
    app.add_middleware(AuditMiddleware, audit=audit)  # outermost: sees every refusal
    return app


def _error_handlers(app: FastAPI) -> None:
    @app.exception_handler(InputError)
    async def _bad_input(_: Request, exc: InputError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=422)

    @app.exception_handler(BusyError)
    async def _busy(_: Request, exc: BusyError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=409)

    @app.exception_handler(DisarmedError)
    async def _disarmed(_: Request, exc: DisarmedError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=409)

    @app.exception_handler(LightgraspError)
    async def _other(_: Request, exc: LightgraspError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=503)


def _read_routes(
    app: FastAPI, session: ConsoleSession, runs: Path, reads: list[Any], protect: bool
) -> None:
    policy: SecurityPolicy = app.state.policy
    arming: Arming = app.state.arming
    audit: AuditLog = app.state.audit

    @app.get("/", include_in_schema=False)
    def index() -> FileResponse:
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-store"})

    @app.get("/api/config")
    def config(request: Request) -> dict[str, Any]:
        signed_in = policy.cookie_ok(request.cookies.get(COOKIE)) or policy.header_token_ok(
            request.headers
        )
        return {
            "token_required": True,
            "signed_in": signed_in,
            "protect_reads": protect,
            "arming": arming.snapshot(),
        }

    @app.get("/api/state", dependencies=reads)
    def state() -> dict[str, Any]:
        return {**session.snapshot(), "arming": arming.snapshot(), "audit": audit.tail()}

    @app.get("/api/items", dependencies=reads)
    def items() -> list[dict[str, Any]]:
        return session.item_list()

    @app.get("/api/camera.jpg", dependencies=reads)
    def camera() -> Response:
        return _jpeg(session.live_jpeg(), "camera frame")

    @app.get("/api/near.jpg", dependencies=reads)
    def near() -> Response:
        return _jpeg(session.near_jpeg(), "near frame (no pick yet)")

    @app.get("/api/results", dependencies=reads)
    def results() -> list[dict[str, Any]]:
        return list_runs(runs)

    @app.get("/api/results/{run}/results.png", dependencies=reads)
    def results_png(run: str) -> FileResponse:
        known = {p.parent.name for p in runs.glob("*/results.png")}
        if run not in known:
            raise HTTPException(404, f"no plot for run {run!r}")
        return FileResponse(runs / run / "results.png", media_type="image/png")


def _command_routes(app: FastAPI, session: ConsoleSession, motion: list[Any]) -> None:
    policy: SecurityPolicy = app.state.policy
    arming: Arming = app.state.arming

    @app.post("/api/login")
    def login(request: Request, response: Response) -> dict[str, Any]:
        if not policy.header_token_ok(request.headers):
            raise HTTPException(403, "wrong token" if request.headers.get("authorization")
                                else "login needs the token header")  # fmt: skip
        response.set_cookie(
            COOKIE, policy.session, httponly=True, samesite="strict",
            secure=request.url.scheme == "https", path="/",
        )  # fmt: skip
        return {"signed_in": True}

    @app.post("/api/pick/{item}", dependencies=motion)
    def pick(item: str) -> dict[str, Any]:
        arming.check()
        return {"queued": session.pick([item])}

    @app.post("/api/order", dependencies=motion)
    def order(body: Order, request: Request) -> dict[str, Any]:
        setattr(request.state, WHAT_KEY, ",".join(body.items))
        arming.check()
        return {"queued": session.pick(body.items)}

    @app.post("/api/stop")  # no token: one click for the person at the console
    def stop() -> dict[str, Any]:
        arming.disarm()
        return {**session.stop(), "arming": arming.state}

    @app.post("/api/reset", dependencies=motion)
    def reset() -> dict[str, Any]:
        session.reset()
        return {"status": "starting"}

    @app.post("/api/enable", dependencies=motion)
    def enable(body: Enable) -> dict[str, Any]:
        if not body.confirm:
            raise InputError('enable needs {"confirm": true}: the person at the console confirms')
        return {"arming": arming.enable()}

    @app.post("/api/disarm", dependencies=motion)
    def disarm() -> dict[str, Any]:
        arming.disarm()
        return {"arming": arming.state}
