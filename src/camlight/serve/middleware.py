"""The middleware of `camlight serve` that checks every HTTP request and WebSocket connect before
any route runs: Host, Origin and request kind (camlight.serve.guard's RequestPolicy), then the
token; CORS headers for the pages of an allowed origin.
"""

from __future__ import annotations

import hmac

from .guard import RequestPolicy

__all__ = ["Guard", "token_ok"]


def token_ok(token: str | None, scope) -> bool:
    """Whether a request or WebSocket connect carries the token (always, when there is none).

    Parameters
    ----------
    token : the server's token; None or empty: no token is needed.
    scope : the ASGI scope (its ``Authorization: Bearer T`` header or ``?token=T`` query).

    Returns
    -------
    bool : True when no token is needed or the scope carries it (compared in constant time).
    """
    if not token:
        return True
    from urllib.parse import parse_qs
    headers = {k.decode("latin-1").lower(): v.decode("latin-1")
               for k, v in scope.get("headers", [])}
    given = ""
    auth = headers.get("authorization", "")
    if auth.lower().startswith("bearer "):
        given = auth[7:].strip()
    if not given:
        given = parse_qs(scope.get("query_string", b"").decode("latin-1")).get(
            "token", [""])[0]
    return hmac.compare_digest(given.encode(), token.encode())


class Guard:
    """Host, Origin and request kind (camlight.serve.guard), then the token, on every
    request and WebSocket connect, before any route runs.

    Parameters
    ----------
    app : the ASGI application it stands in front of.
    policy : the hosts and origins allowed (`RequestPolicy.make`).
    token : the token every request must carry (`token_ok`), or None.
    """

    def __init__(self, app, policy: RequestPolicy, token: str | None):
        self.app = app
        self.policy = policy
        self.token = token

    async def __call__(self, scope, receive, send):
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        origin = next((v.decode("latin-1") for k, v in scope.get("headers", [])
                       if k.lower() == b"origin"), None)
        cors = origin is not None and self.policy.cors_origin(origin)
        reason = self.policy.refusal(scope)
        if scope["type"] == "http" and scope.get("method") == "OPTIONS" and cors \
                and reason is None:
            from starlette.responses import Response

            await Response(status_code=204, headers=_cors_headers(origin, preflight=True)
                           )(scope, receive, send)  # a CORS preflight of an added page
            return
        status = 403
        if reason is None and not token_ok(self.token, scope):
            reason, status = "a valid token is needed", 401
        if reason is not None:
            await self._refuse(scope, receive, send, reason, status)
            return
        if scope["type"] != "http" or not cors:
            await self.app(scope, receive, send)
            return
        await self.app(scope, receive, _with_cors(send, origin))

    @staticmethod
    async def _refuse(scope, receive, send, reason: str, status: int) -> None:
        if scope["type"] == "http":
            from starlette.responses import JSONResponse

            await JSONResponse({"error": reason}, status_code=status)(scope, receive, send)
        else:  # refused at the handshake: the connection never opens (HTTP 403)
            await send({"type": "websocket.close", "code": 1008, "reason": reason[:120]})


def _with_cors(send, origin: str):
    async def send_with_cors(message):
        # a page of an allowed origin may load the vendored three.js (module scripts
        # are fetched with CORS) and read the JSON endpoints
        if message["type"] == "http.response.start":
            message = {**message, "headers": [
                *message.get("headers", []),
                *((k.lower().encode("latin-1"), v.encode("latin-1"))
                  for k, v in _cors_headers(origin).items())]}
        await send(message)
    return send_with_cors


def _cors_headers(origin: str, preflight: bool = False) -> dict[str, str]:
    headers = {"Access-Control-Allow-Origin": origin, "Vary": "Origin"}
    if preflight:
        headers.update({"Access-Control-Allow-Methods": "GET, POST",
                        "Access-Control-Allow-Headers": "Authorization, Content-Type",
                        "Access-Control-Max-Age": "600"})
    return headers
