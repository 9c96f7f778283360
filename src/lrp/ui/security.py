"""Who may talk to the server: the per-run token, the Host and Origin checks, and the
headers every response carries.

The server runs Python by design, so reaching it is remote code execution. Every HTTP and
WebSocket request needs the token (query parameter once, then a cookie), compared in
constant time; WebSocket handshakes need the server's own Origin; on a loopback address
the Host header must name that address (against DNS rebinding). A pure ASGI middleware, so
nothing reaches a route, a static file or the WebSocket without passing it.
"""

from __future__ import annotations

import hmac
import secrets
from dataclasses import dataclass, field
from http.cookies import SimpleCookie
from typing import Any
from urllib.parse import parse_qs

LOOPBACK = ("127.0.0.1", "localhost", "::1", "[::1]")

ASGIApp = Any


def new_token() -> str:
    return secrets.token_urlsafe(32)


def csp(host: str) -> str:
    return ("default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
            "img-src 'self' data: blob:; font-src 'self'; "
            f"connect-src 'self' ws://{host}; worker-src 'self' blob:; object-src 'none'; "
            "base-uri 'none'; form-action 'none'; frame-ancestors 'none'")


@dataclass
class Access:
    """The rules of one server: its token, its bound host and (once bound) its port."""

    token: str = field(default_factory=new_token)
    host: str = "127.0.0.1"
    port: int = 0

    @property
    def cookie_name(self) -> str:
        return f"lrp-token-{self.port}"

    @property
    def loopback(self) -> bool:
        return self.host in LOOPBACK

    def url(self) -> str:
        shown = "127.0.0.1" if self.host in ("0.0.0.0", "::", "") else self.host
        if ":" in shown and not shown.startswith("["):
            shown = f"[{shown}]"
        return f"http://{shown}:{self.port}/?token={self.token}"

    def host_ok(self, host_header: str | None) -> bool:
        if not host_header:
            return False
        if not self.loopback:
            return True
        return host_header in {f"{name}:{self.port}" for name in LOOPBACK}

    def token_ok(self, given: str | None) -> bool:
        if not given:
            return False
        return hmac.compare_digest(given.encode("utf-8", "replace"), self.token.encode())

    def cookie(self) -> str:
        return (f"{self.cookie_name}={self.token}; HttpOnly; SameSite=Strict; Path=/")


def _headers(scope: dict[str, Any]) -> dict[str, str]:
    found: dict[str, str] = {}
    for key, value in scope.get("headers", []):
        name = key.decode("latin-1").lower()
        if name not in found:
            found[name] = value.decode("latin-1")
    return found


class Guard:
    """ASGI middleware: refuse (403) what lacks the token, a good Host or, for WebSockets,
    the server's own Origin; add the security headers to every HTTP response."""

    def __init__(self, app: ASGIApp, access: Access) -> None:
        self.app = app
        self.access = access

    def allowed(self, scope: dict[str, Any]) -> tuple[bool, bool]:
        """(allowed, token came in the query): checks Host, token and Origin."""
        headers = _headers(scope)
        host = headers.get("host")
        if not self.access.host_ok(host):
            return False, False
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        from_query = query.get("token", [None])[-1]
        from_cookie = None
        if "cookie" in headers:
            cookies: SimpleCookie = SimpleCookie()
            try:
                cookies.load(headers["cookie"])
            except Exception:
                cookies = SimpleCookie()
            morsel = cookies.get(self.access.cookie_name)
            from_cookie = morsel.value if morsel is not None else None
        if not (self.access.token_ok(from_query) or self.access.token_ok(from_cookie)):
            return False, False
        if scope["type"] == "websocket" and headers.get("origin") != f"http://{host}":
            return False, False
        return True, self.access.token_ok(from_query)

    async def __call__(self, scope: dict[str, Any], receive: Any, send: Any) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        ok, from_query = self.allowed(scope)
        if scope["type"] == "websocket":
            if not ok:
                await receive()  # the connect event
                await send({"type": "websocket.close", "code": 1008})
                return
            await self.app(scope, receive, send)
            return
        host = _headers(scope).get("host", f"127.0.0.1:{self.access.port}")
        extra = [
            (b"content-security-policy", csp(host).encode()),
            (b"x-content-type-options", b"nosniff"),
            (b"referrer-policy", b"no-referrer"),
            (b"cache-control", b"no-store"),
            (b"x-frame-options", b"DENY"),
        ]
        if not ok:
            body = b"403 Forbidden: this lrp edit session needs the URL with its token\n"
            await send({"type": "http.response.start", "status": 403, "headers": [
                (b"content-type", b"text/plain; charset=utf-8"),
                (b"content-length", str(len(body)).encode()), *extra]})
            await send({"type": "http.response.body", "body": body})
            return
        if from_query and scope.get("path") == "/":
            await send({"type": "http.response.start", "status": 303, "headers": [
                (b"location", b"/"), (b"set-cookie", self.access.cookie().encode()),
                (b"content-length", b"0"), *extra]})
            await send({"type": "http.response.body", "body": b""})
            return

        async def send_with_headers(message: dict[str, Any]) -> None:
            if message["type"] == "http.response.start":
                message = dict(message)
                message["headers"] = [*message.get("headers", []), *extra]
            await send(message)

        await self.app(scope, receive, send_with_headers)
