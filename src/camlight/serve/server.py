"""How `camlight serve` is served: uvicorn's configuration (idle connections closed, a cap on
connections, WebSocket sends that wait on a slow client) and the listening socket (a small
unsent-data limit, so a slow client is handed the newest estimate rather than old ones).
"""

from __future__ import annotations

import asyncio
import contextlib

from .messages import MAX_MESSAGE_BYTES

__all__ = ["IDLE_TIMEOUT_S", "MAX_CONNECTIONS", "listening_socket", "server_config"]

#: seconds a connection may stay open without a request (also between keep-alive requests)
IDLE_TIMEOUT_S = 5.0
#: most connections and requests at once; more are answered 503
MAX_CONNECTIONS = 128


def server_config(app, host: str, port: int, *, log_level: str = "warning",
                  ws_ping_interval_s: float = 20.0):
    """The uvicorn configuration `camlight serve` runs `app` with (and the tests too).

    - WebSocket messages up to MAX_MESSAGE_BYTES, on the websockets (legacy) protocol, which
      awaits the socket's drain on every send (a client that stops reading holds one message,
      not a queue), with its drain shared by the sender and the keep-alive ping (the library
      allows one waiter and failed an assertion, with a traceback in the log, when a ping met
      a send waiting on a slow client);
    - a connection that sends nothing for IDLE_TIMEOUT_S is closed, from its first byte on
      (uvicorn starts its keep-alive timer only after a first response), and at most
      MAX_CONNECTIONS connections and requests are served at once (503 beyond).

    Parameters
    ----------
    app : the ASGI application (`create_app`).
    host, port : what the server reports it listens on (the socket is `listening_socket`'s).
    log_level : uvicorn's log level.
    ws_ping_interval_s : seconds between keep-alive pings on each WebSocket.

    Returns
    -------
    uvicorn.Config
    """
    import warnings

    # uvicorn marks the websockets (legacy) protocol deprecated in 0.57 (on import)
    warnings.filterwarnings("ignore", message=".*websockets.* implementation is deprecated")
    import uvicorn
    from uvicorn.protocols.http.h11_impl import H11Protocol
    from uvicorn.protocols.websockets.websockets_impl import WebSocketProtocol

    class IdleTimeoutH11(H11Protocol):
        """uvicorn's h11 protocol whose idle timer also runs before the first request."""

        def connection_made(self, transport) -> None:
            super().connection_made(transport)
            if self.timeout_keep_alive_task is None:
                self.timeout_keep_alive_task = self.loop.call_later(
                    self.timeout_keep_alive, self.timeout_keep_alive_handler)

    class SharedDrainWebSocket(WebSocketProtocol):
        """uvicorn's websockets protocol whose drain any number of tasks may await."""

        async def _drain_helper(self) -> None:
            if self.connection_lost_waiter.done():
                raise ConnectionResetError("Connection lost")
            if not self._paused:
                return
            waiter = self._drain_waiter
            if waiter is None or waiter.cancelled():
                waiter = self.loop.create_future()
                self._drain_waiter = waiter
            # shielded: one waiter cancelled (a client task ending) leaves the others waiting
            await asyncio.shield(waiter)

    return uvicorn.Config(app, host=host, port=port, ws=SharedDrainWebSocket,
                          http=IdleTimeoutH11, log_level=log_level,
                          ws_max_size=MAX_MESSAGE_BYTES, ws_ping_interval=ws_ping_interval_s,
                          timeout_keep_alive=IDLE_TIMEOUT_S, limit_concurrency=MAX_CONNECTIONS,
                          lifespan="on")


def listening_socket(host: str, port: int):
    """The server's listening socket, with a small unsent-data limit (TCP_NOTSENT_LOWAT,
    inherited by every accepted connection): a client that stops reading leaves at most a few
    kB unsent in the kernel, the server's send then waits, and the client is handed the newest
    estimate when it reads again, rather than seconds of old ones.

    Parameters
    ----------
    host : the address to bind (IPv6 when it holds a colon).
    port : the TCP port (0: any free one).

    Returns
    -------
    socket.socket : bound, listening, non-blocking.
    """
    import socket

    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    lowat = getattr(socket, "TCP_NOTSENT_LOWAT", 25)  # Linux's number where Python lacks it
    with contextlib.suppress(OSError):
        sock.setsockopt(socket.IPPROTO_TCP, lowat, 16384)
    sock.bind((host, port))
    sock.listen(128)
    sock.setblocking(False)
    return sock
