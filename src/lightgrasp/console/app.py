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

Motion endpoints (pick, order, stop, reset) check the token when one is set (header
``X-Lightgrasp-Token`` or query ``?token=``); with ``protect_reads`` the reads do too.
"""

from __future__ import annotations

import json
import secrets
from pathlib import Path
from typing import Any

from fastapi import Depends, FastAPI, HTTPException, Request
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel

from lightgrasp.console.session import BusyError, ConsoleSession
from lightgrasp.errors import InputError, LightgraspError

STATIC = Path(__file__).parent / "static"
TOKEN_HEADER = "X-Lightgrasp-Token"


class Order(BaseModel):
    items: list[str]


def _token_check(token: str | None) -> Any:
    def check(request: Request) -> None:
        if token is None:
            return
        given = request.headers.get(TOKEN_HEADER) or request.query_params.get("token")
        if not given:
            raise HTTPException(401, f"token required: send the {TOKEN_HEADER} header or ?token=")
        if not secrets.compare_digest(given.encode(), token.encode()):
            raise HTTPException(403, "wrong token")

    return check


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
    protect_reads: bool = False,
    runs_dir: str | Path = "runs",
) -> FastAPI:
    """The console app around a running session (the caller owns and closes it)."""
    runs = Path(runs_dir)
    app = FastAPI(title="lightgrasp console", docs_url=None, redoc_url=None)
    motion = [Depends(_token_check(token))]
    reads = motion if protect_reads else []

    @app.exception_handler(InputError)
    async def _bad_input(_: Request, exc: InputError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=422)

    @app.exception_handler(BusyError)
    async def _busy(_: Request, exc: BusyError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=409)

    @app.exception_handler(LightgraspError)
    async def _other(_: Request, exc: LightgraspError) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=503)

    @app.get("/", include_in_schema=False)
    def index() -> FileResponse:
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-store"})

    @app.get("/api/config")
    def config() -> dict[str, Any]:
        return {"token_required": token is not None, "protect_reads": protect_reads}

    @app.get("/api/state", dependencies=reads)
    def state() -> dict[str, Any]:
        return session.snapshot()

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

    @app.post("/api/pick/{item}", dependencies=motion)
    def pick(item: str) -> dict[str, Any]:
        return {"queued": session.pick([item])}

    @app.post("/api/order", dependencies=motion)
    def order(body: Order) -> dict[str, Any]:
        return {"queued": session.pick(body.items)}

    @app.post("/api/stop", dependencies=motion)
    def stop() -> dict[str, Any]:
        return session.stop()

    @app.post("/api/reset", dependencies=motion)
    def reset() -> dict[str, Any]:
        session.reset()
        return {"status": "starting"}

    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    return app
