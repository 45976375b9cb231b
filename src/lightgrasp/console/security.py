"""The console's request checks: a Host allow-list, same-origin commands and the token.

The threat is a web page the operator has open in the same browser (a simple POST to
127.0.0.1 needs no CORS preflight; a DNS-rebinding page arrives with its own Host
header) and, when bound beyond loopback, the network. ``SecurityMiddleware`` (pure ASGI,
Starlette's ``Headers`` / ``Request`` do the parsing) answers 403 to

- every request whose Host is not a loopback name or one the operator allowed;
- every state-changing request (anything but GET / HEAD / OPTIONS) whose ``Origin`` is
  not the console's own origin, ``Origin: null`` included, or that comes from another
  site by ``Sec-Fetch-Site``;
- a state-changing request without ``Origin`` unless it carries the token in a header
  (browsers always send ``Origin`` on a POST, so a request without one is a script).

The token itself is checked per endpoint (:func:`token_dependency`): the header
``Authorization: Bearer T`` or ``X-Lightgrasp-Token: T`` (scripts) or the HttpOnly,
SameSite=Strict session cookie the page gets from ``POST /api/login``.
"""

from __future__ import annotations

import logging
import re
import secrets
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from urllib.parse import urlsplit

from fastapi import HTTPException, Request
from starlette.datastructures import Headers
from starlette.responses import JSONResponse
from starlette.types import ASGIApp, Receive, Scope, Send

from lightgrasp.errors import InputError

TOKEN_HEADER = "X-Lightgrasp-Token"
COOKIE = "lightgrasp_session"
LOOPBACK_NAMES = frozenset({"127.0.0.1", "localhost", "::1"})
WILDCARD_BINDS = frozenset({"0.0.0.0", "::", ""})
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
DEFAULT_PORTS = {"http": 80, "https": 443}
VERDICT_KEY = "lightgrasp_verdict"  # scope["state"] key the audit reads


def normal_host(name: str) -> str:
    """A host name as compared: lower case, no brackets, no trailing dot."""
    return name.strip().strip("[]").rstrip(".").lower()


def is_loopback(host: str) -> bool:
    return normal_host(host) in LOOPBACK_NAMES


def allowed_hosts(bind: str, extra: Iterable[str] = ()) -> frozenset[str]:
    """The loopback names, the bound address (unless a wildcard) and ``extra``."""
    names = set(LOOPBACK_NAMES) | {normal_host(h) for h in extra if h.strip()}
    if normal_host(bind) not in WILDCARD_BINDS:
        names.add(normal_host(bind))
    return frozenset(names)


@dataclass(frozen=True)
class SecurityPolicy:
    """What the console accepts: the allowed Host names and the token (and the page's
    session cookie value, handed out by ``POST /api/login``)."""

    token: str
    hosts: frozenset[str] = LOOPBACK_NAMES
    session: str = field(default_factory=lambda: secrets.token_urlsafe(32), repr=False)

    def __post_init__(self) -> None:
        if len(self.token) < 8:
            raise InputError(
                f"the console token must be at least 8 characters, got {len(self.token)}"
            )

    def __repr__(self) -> str:  # never show the token
        return f"SecurityPolicy(hosts={sorted(self.hosts)})"

    def header_token_ok(self, headers: Headers) -> bool:
        given = header_token(headers)
        return given is not None and secrets.compare_digest(given.encode(), self.token.encode())

    def cookie_ok(self, value: str | None) -> bool:
        return value is not None and secrets.compare_digest(value.encode(), self.session.encode())


def header_token(headers: Headers) -> str | None:
    """The token a script sent: ``Authorization: Bearer T`` or ``X-Lightgrasp-Token: T``."""
    auth = headers.get("authorization", "")
    scheme, _, value = auth.partition(" ")
    if scheme.lower() == "bearer" and value.strip():
        return value.strip()
    return headers.get(TOKEN_HEADER.lower()) or None


def _origin_tuple(scheme: str, host: str | None, port: int | None) -> tuple[str, str, int]:
    scheme = scheme.lower()
    return scheme, normal_host(host or ""), port or DEFAULT_PORTS.get(scheme, 0)


def same_origin(origin: str, scheme: str, host_header: str) -> bool:
    """``Origin`` equals scheme://Host of the request (default ports filled in)."""
    try:
        o = urlsplit(origin)
        h = urlsplit("//" + host_header)
        return _origin_tuple(o.scheme, o.hostname, o.port) == _origin_tuple(
            scheme, h.hostname, h.port
        )
    except ValueError:  # a port that is not a number
        return False


def host_name(host_header: str) -> str | None:
    try:
        return urlsplit("//" + host_header).hostname
    except ValueError:
        return None


def refusal(scope: Scope, headers: Headers, policy: SecurityPolicy) -> str | None:
    """Why the middleware refuses this request, or None."""
    host = headers.get("host", "")
    name = host_name(host)
    if name is None or normal_host(name) not in policy.hosts:
        return (
            f"Host {host!r} is not allowed (DNS rebinding?): the console answers to "
            f"{', '.join(sorted(policy.hosts))}; add names with --allow-host"
        )
    if scope["method"] in SAFE_METHODS:
        return None
    origin = headers.get("origin")
    if origin is None:
        if policy.header_token_ok(headers):
            return None  # a script with the token header
        return (
            "no Origin header: a browser always sends one on POST; "
            "scripts must send the token header"
        )
    if origin.strip().lower() == "null":
        return "Origin null refused (sandboxed frame or file:// page)"
    if not same_origin(origin, scope.get("scheme", "http"), host):
        return (
            f"cross-origin command from {origin!r} refused: "
            "only the console's own page may send commands"
        )
    if headers.get("sec-fetch-site", "same-origin") not in ("same-origin", "none"):
        return f"cross-site command refused (Sec-Fetch-Site {headers.get('sec-fetch-site')})"
    return None


class SecurityMiddleware:
    """Pure ASGI middleware: Host allow-list on every request, Origin on commands."""

    def __init__(self, app: ASGIApp, policy: SecurityPolicy) -> None:
        self.app = app
        self.policy = policy

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        why = refusal(scope, Headers(scope=scope), self.policy)
        if why is None:
            await self.app(scope, receive, send)
            return
        scope.setdefault("state", {})[VERDICT_KEY] = why
        await JSONResponse({"detail": why}, status_code=403)(scope, receive, send)


def token_dependency(policy: SecurityPolicy) -> Callable[[Request], None]:
    """A FastAPI dependency: the header token or the page's session cookie, else 403."""

    def check(request: Request) -> None:
        if policy.header_token_ok(request.headers) or policy.cookie_ok(request.cookies.get(COOKIE)):
            return
        if header_token(request.headers) is not None:
            raise HTTPException(403, "wrong token")
        raise HTTPException(
            403,
            "token required: open the URL printed at start-up (?token=...), or send "
            f"Authorization: Bearer <token> or {TOKEN_HEADER}",
        )

    return check


# ----------------------------------------------------------------------------- logs
_TOKEN_IN_QUERY = re.compile(r"([?&]token=)[^&\s\"']*", re.IGNORECASE)


def redact_query(text: str) -> str:
    """``text`` with the value of every ``?token=`` / ``&token=`` replaced by ``***``."""
    return _TOKEN_IN_QUERY.sub(r"\1***", text)


class RedactTokenFilter(logging.Filter):
    """Drops the token from uvicorn's access lines (``GET /?token=... HTTP/1.1``)."""

    def filter(self, record: logging.LogRecord) -> bool:
        if isinstance(record.args, tuple):
            record.args = tuple(redact_query(a) if isinstance(a, str) else a for a in record.args)
        if isinstance(record.msg, str):
            record.msg = redact_query(record.msg)
        return True


def install_log_redaction(names: Iterable[str] = ("uvicorn.access", "uvicorn.error")) -> None:
    """Add :class:`RedactTokenFilter` to uvicorn's loggers (once; after uvicorn's
    ``Config`` has configured its logging)."""
    for name in names:
        logger = logging.getLogger(name)
        if not any(isinstance(f, RedactTokenFilter) for f in logger.filters):
            logger.addFilter(RedactTokenFilter())
