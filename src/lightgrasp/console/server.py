"""Serving the console: uvicorn's config (TLS, the access log without tokens) and the
start-up lines (the URL with the token, printed once, and the warnings)."""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import Any

from lightgrasp.console.audit import LOGGER as AUDIT_LOGGER
from lightgrasp.console.security import WILDCARD_BINDS, install_log_redaction, is_loopback
from lightgrasp.errors import InputError

PLAIN_BEYOND_LOOPBACK = (
    "WARNING: bound beyond loopback without TLS: the token and the session cookie cross "
    "the network in clear text. Put a reverse proxy that terminates TLS in front (it must "
    "pass the Host header and X-Forwarded-Proto) or pass --tls-cert / --tls-key."
)


def check_tls(cert: str | None, key: str | None) -> bool:
    """True when both files are given and exist; InputError for one of them alone."""
    if (cert is None) != (key is None):
        raise InputError("--tls-cert and --tls-key go together: give both or neither")
    for flag, path in (("--tls-cert", cert), ("--tls-key", key)):
        if path is not None and not Path(path).is_file():
            raise InputError(f"{flag} {path}: no such file")
    return cert is not None


def url_host(bind: str, allowed: tuple[str, ...]) -> str:
    """The host to print in the URL: the bound address, or for a wildcard bind the first
    name the operator allowed (else 127.0.0.1)."""
    host = bind
    if bind in WILDCARD_BINDS:
        host = next((h for h in allowed if not is_loopback(h)), "127.0.0.1")
    return f"[{host}]" if ":" in host else host


def start_up_lines(
    bind: str, port: int, token: str, *, tls: bool, allowed: tuple[str, ...] = ()
) -> list[str]:
    """What the console prints once at start-up: the URL with the token, then notes."""
    scheme = "https" if tls else "http"
    lines = [
        f"lightgrasp console: {scheme}://{url_host(bind, allowed)}:{port}/?token={token}",
        "  open it once in the browser (the page trades the token for a cookie); scripts "
        "send 'Authorization: Bearer <the token above>'. It is not printed again.",
    ]
    if not is_loopback(bind) and not tls:
        lines.append(PLAIN_BEYOND_LOOPBACK)
    return lines


def uvicorn_config(
    app: Any,
    *,
    host: str,
    port: int,
    tls_cert: str | None = None,
    tls_key: str | None = None,
    access_log: bool = False,
) -> Any:
    """uvicorn's Config for the console, the token filter on its loggers installed.

    ``access_log``: uvicorn's line per request (the page polls several times a second;
    the audit has every command without it)."""
    import uvicorn

    cfg = uvicorn.Config(
        app,
        host=host,
        port=port,
        log_level="info" if access_log else "warning",
        access_log=access_log,
        ssl_certfile=tls_cert,
        ssl_keyfile=tls_key,
    )
    install_log_redaction()  # after Config: it configures uvicorn's loggers
    return cfg


def log_audit_to_stderr() -> None:
    """Audit lines on the console's terminal (stderr), once."""
    if not AUDIT_LOGGER.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(message)s"))
        AUDIT_LOGGER.addHandler(handler)
    AUDIT_LOGGER.setLevel(logging.INFO)
    AUDIT_LOGGER.propagate = False
