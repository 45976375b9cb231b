"""``lightgrasp console``: the operator console (a web page) on the simulation or robot."""

from __future__ import annotations

import argparse
import secrets
from typing import Any

from lightgrasp.errors import InputError

LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")
WILDCARDS = ("0.0.0.0", "::")
DEFAULT_AUDIT = "runs/console/audit.jsonl"


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "console",
        help="web console: live camera, items, pick / stop, state and log, results",
        description="Serve the operator console. Binds 127.0.0.1 by default. Every command "
        "but STOP needs the token (generated and printed once in the start-up URL, or "
        "--token); with --config the robot starts disarmed until 'enable robot'.",
    )
    src = p.add_mutually_exclusive_group()
    src.add_argument("--sim", action="store_true", help="drive the simulation (default)")
    src.add_argument("--config", default=None, help="hardware YAML (configs/robot-real.yaml)")
    p.add_argument("--dry-run", action="store_true", help="with --config: print, do not move")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (127.0.0.1)")
    p.add_argument("--port", type=int, default=8000, help="port (8000)")
    p.add_argument("--allow-host", action="append", default=[], metavar="NAME",
                   help="a Host name / address the browser uses to reach the console when "
                   "bound beyond loopback (repeat; the bound address is allowed)")  # fmt: skip
    p.add_argument("--tls-cert", default=None, help="TLS certificate (PEM) for uvicorn")
    p.add_argument("--tls-key", default=None, help="TLS private key (PEM) for uvicorn")
    p.add_argument("--require-enable", action="store_true",
                   help="simulation: start disarmed like real devices")  # fmt: skip
    p.add_argument("--audit-log", default=DEFAULT_AUDIT,
                   help=f"JSON-lines audit of every command ({DEFAULT_AUDIT})")  # fmt: skip
    p.add_argument("--access-log", action="store_true",
                   help="uvicorn's line per request too (tokens shown as ***)")  # fmt: skip
    p.add_argument("--level", type=int, default=1, help="simulation: shelf of level N (1)")
    p.add_argument("--seed", type=int, default=0, help="simulation: scene seed (0)")
    p.add_argument("--items", default=None, help="simulation: a subset of the level's items")
    p.add_argument("--catalogue", default=None,
                   help="simulation: item catalogue YAML (default: shipped)")  # fmt: skip
    p.add_argument("--perception", choices=("oracle", "model"), default="oracle")
    p.add_argument("--token", default=None, help="use this token (default: a fresh "
                   "random one; at least 8 characters)")  # fmt: skip
    p.add_argument("--runs", default="runs", help="folder of past benchmark runs (runs)")
    p.set_defaults(func=run)


def check_args(args: argparse.Namespace) -> bool:
    """Validate the network options; True when TLS is on."""
    from lightgrasp.console.server import check_tls

    if not 0 < args.port < 65536:
        raise InputError(f"--port must be 1-65535, got {args.port}")
    if args.host in WILDCARDS and not args.allow_host:
        raise InputError(
            f"--host {args.host} listens on every interface: name the host names / "
            "addresses the operator's browser will use with --allow-host (repeat it)"
        )
    if args.token is not None and len(args.token) < 8:
        raise InputError("--token must be at least 8 characters")
    return check_tls(args.tls_cert, args.tls_key)


def build_session(args: argparse.Namespace) -> tuple[Any, Any]:
    """The session and the armed flag: real devices start disarmed, enabled on request."""
    from lightgrasp.console.arming import Arming
    from lightgrasp.console.session import ConsoleSession, sim_backend

    if args.config:
        from lightgrasp.console.robot import disarmed_real_backend

        hook: dict[str, Any] = {}

        def make() -> Any:
            backend, hook["enable"] = disarmed_real_backend(args.config, dry_run=args.dry_run)
            return backend

        return ConsoleSession(make), Arming(require_enable=True, on_enable=lambda: hook["enable"]())
    items = [s.strip() for s in args.items.split(",") if s.strip()] if args.items else None
    session = ConsoleSession(
        lambda: sim_backend(
            level=args.level,
            seed=args.seed,
            items=items,
            perception=args.perception,
            catalogue=args.catalogue,
        )
    )
    return session, Arming(require_enable=args.require_enable)


def run(args: argparse.Namespace) -> int:
    try:
        import uvicorn

        from lightgrasp.console.app import create_app
        from lightgrasp.console.audit import AuditLog
        from lightgrasp.console.security import allowed_hosts
        from lightgrasp.console.server import log_audit_to_stderr, start_up_lines, uvicorn_config
    except ImportError as exc:
        raise InputError(
            f"the console needs the console extra ({exc}): pip install -e '.[console]'"
        ) from None
    tls = check_args(args)
    token = args.token or secrets.token_urlsafe(24)
    hosts = allowed_hosts(args.host, args.allow_host)
    session, arming = build_session(args)
    try:
        session.wait_ready(120.0)
        log_audit_to_stderr()
        app = create_app(
            session, token=token, hosts=hosts, arming=arming, audit=AuditLog(args.audit_log),
            protect_reads=args.host not in LOCAL_HOSTS, runs_dir=args.runs,
        )  # fmt: skip
        cfg = uvicorn_config(
            app,
            host=args.host,
            port=args.port,
            tls_cert=args.tls_cert,
            tls_key=args.tls_key,
            access_log=args.access_log,
        )
        for line in start_up_lines(
            args.host, args.port, token, tls=tls, allowed=tuple(args.allow_host)
        ):
            print(line, flush=True)
        uvicorn.Server(cfg).run()
    finally:
        session.stop()
        session.close()
    return 0
