"""``lightgrasp console``: the operator console (a web page) on the simulation or robot."""

from __future__ import annotations

import argparse
import secrets

from lightgrasp.errors import InputError

LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "console",
        help="web console: live camera, items, pick / stop, state and log, results",
        description="Serve the operator console. Binds 127.0.0.1 by default; on any other "
        "address a token is required (generated and printed, or --token).",
    )
    src = p.add_mutually_exclusive_group()
    src.add_argument("--sim", action="store_true", help="drive the simulation (default)")
    src.add_argument("--config", default=None, help="hardware YAML (configs/robot-real.yaml)")
    p.add_argument("--dry-run", action="store_true", help="with --config: print, do not move")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (127.0.0.1)")
    p.add_argument("--port", type=int, default=8000, help="port (8000)")
    p.add_argument("--level", type=int, default=1, help="simulation: shelf of level N (1)")
    p.add_argument("--seed", type=int, default=0, help="simulation: scene seed (0)")
    p.add_argument("--items", default=None, help="simulation: a subset of the level's items")
    p.add_argument("--perception", choices=("oracle", "model"), default="oracle")
    p.add_argument("--token", default=None, help="require this token (default: generated "
                   "when not bound to localhost)")  # fmt: skip
    p.add_argument("--runs", default="runs", help="folder of past benchmark runs (runs)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        import uvicorn

        from lightgrasp.console.app import create_app
    except ImportError as exc:
        raise InputError(
            f"the console needs the console extra ({exc}): pip install -e '.[console]'"
        ) from None
    from lightgrasp.console.session import ConsoleSession, real_backend, sim_backend

    if not 0 < args.port < 65536:
        raise InputError(f"--port must be 1-65535, got {args.port}")
    local = args.host in LOCAL_HOSTS
    token = args.token or (None if local else secrets.token_urlsafe(16))
    items = [s.strip() for s in args.items.split(",") if s.strip()] if args.items else None
    if args.config:
        session = ConsoleSession(lambda: real_backend(args.config, dry_run=args.dry_run))
    else:
        session = ConsoleSession(
            lambda: sim_backend(
                level=args.level, seed=args.seed, items=items, perception=args.perception
            )
        )
    try:
        session.wait_ready(120.0)
        app = create_app(session, token=token, protect_reads=not local, runs_dir=args.runs)
        url = f"http://{args.host}:{args.port}/"
        print(f"lightgrasp console: {url}" + (f"?token={token}" if token else ""), flush=True)
        if token:
            print(f"token: {token}  (header X-Lightgrasp-Token or ?token=)", flush=True)
        uvicorn.run(app, host=args.host, port=args.port, log_level="warning")
    finally:
        session.stop()
        session.close()
    return 0
