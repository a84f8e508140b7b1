"""The HTTP and WebSocket server of `camlight serve` (Starlette on uvicorn; docs/serve.md).

    GET  /              the studio page (three.js vendored in static/, works offline)
    GET  /latest.json   the newest estimate, as `camlight live --jsonl` writes it, plus the
                        engine's SH form
    WS   /ws            one text message of that JSON per estimate; ask for binary maps, the
                        camera preview and a rate with {"type": "subscribe", ...}; send JPEG
                        frames as binary messages when the source is the browser's camera
    GET  /maps/NAME     NAME = diffuse|glossy . exr|hdr|png, ?for=ENGINE&layout=latlong|angular
    GET  /export/ENGINE.zip  the current lighting as that engine takes it (its preset's maps,
                        SH and lights)
    GET  /capabilities  the export formats and engine presets (camlight.export.formats) and
                        the fills (camlight.extrapolation.fill_capabilities), from which the
                        studio builds its export buttons and its extrapolation menu
    POST /snapshot      the current lighting as an estimate folder in the snapshot folder
    GET  /healthz       {"ok", "frames", "clients", "source", "error"}
    GET  /client/camlight-three.js  the three.js client module (clients/three/)

Privacy: camera frames are never written anywhere, and sent only to a client that asks for
the preview (``"preview": {"width": W}`` in its subscription); while no client asks, no frame
is kept past its estimate.

Security: every HTTP request and WebSocket handshake must name this server in its Host
header and, when it carries an Origin, come from a page of an allowed origin; state changes
need an allowed Origin and a non-simple request (camlight.serve.guard: DNS rebinding and
cross-site requests). A token (when set) is checked on every HTTP request and WebSocket connect
(``Authorization: Bearer T`` or ``?token=T``); files are served only from the package's static
folder (Starlette's StaticFiles, which refuses paths outside it) and snapshots are written only
under the snapshot folder, with names the server makes.

Cost: a map request is capped in size per layout (MAX_MAP_SIZES), each map is made once per
estimate whoever asks (a cache shared by every client and route), on one worker thread
(so no number of requests takes more than one core from the live loop); a connection that
sends nothing is closed after IDLE_TIMEOUT_S.
"""

from __future__ import annotations

# one concern a module (messages, maps, zip_export, routes, stream, middleware, server); the
# names app.py had that others import (__all__'s, and CLIENT_MODULE, MAX_MAPS, MAX_MESSAGE_DEPTH,
# Guard, token_ok, ...) re-exported here, so that `from camlight.serve.app import X` is unchanged
import asyncio
import contextlib
from pathlib import Path

from .. import engines
from .guard import RequestPolicy
from .hub import Hub
from .maps import MapCache, encode_maps
from .messages import (MAX_MAP_SIZES, MAX_MAPS, MAX_MESSAGE_BYTES, MAX_MESSAGE_DEPTH,
                       check_layout, check_map_size, parse_message, parse_settings,
                       parse_subscription)
from .middleware import Guard, token_ok
from .routes import CLIENT_MODULE, STATIC_DIR, route_table
from .server import IDLE_TIMEOUT_S, MAX_CONNECTIONS, listening_socket, server_config
from .zip_export import export_zip

__all__ = ["IDLE_TIMEOUT_S", "MAX_MAP_SIZES", "STATIC_DIR", "MapCache", "check_layout",
           "check_map_size",
           "create_app", "encode_maps", "export_zip", "listening_socket", "parse_message",
           "parse_settings", "parse_subscription", "server_config"]


def create_app(hub: Hub, *, token: str | None = None, allowed_origins: tuple[str, ...] = (),
               snapshot_dir: Path | None = None, engine: engines.EnginePreset | None = None,
               browser_source=None, host: str = "127.0.0.1",
               allowed_hosts: tuple[str, ...] = ()):
    """The Starlette application around a running (or to-be-started) `Hub`.

    The routes are the module docstring's, one function each in camlight.serve.routes (the
    WebSocket's in camlight.serve.stream), reading what they share from the application's
    state (``app.state``: hub, engine, cache, snapshot_dir, snapshot_lock, browser_source);
    the `Guard` middleware (camlight.serve.middleware) checks every request first; the
    application's lifespan starts and stops the hub.

    Parameters
    ----------
    hub : the hub that runs the pipeline and holds the newest estimate.
    token : when set, every HTTP request and WebSocket connect must carry it (``Authorization:
        Bearer T`` or ``?token=T``); None or empty: no token.
    allowed_origins : origins besides the server's own whose pages may use it (and get CORS
        headers on HTTP responses), "scheme://host[:port]".
    snapshot_dir : the folder POST /snapshot writes into; None turns snapshots off (404).
    engine : the default engine of /maps and /export (default three.js).
    browser_source : the source that takes the browser's JPEG frames (binary WebSocket
        messages), or None when the server's source is another.
    host : the address the server listens on (a Host header may name it).
    allowed_hosts : more names a Host header may hold (camlight.serve.guard).

    Returns
    -------
    starlette.applications.Starlette

    Raises
    ------
    ValueError
        For an allowed host or origin that is none.
    """
    from starlette.applications import Starlette
    from starlette.middleware import Middleware

    policy = RequestPolicy.make(host, allowed_hosts, allowed_origins)
    app = Starlette(routes=route_table(), lifespan=_lifespan,
                    middleware=[Middleware(Guard, policy=policy, token=token)])
    app.state.hub = hub
    app.state.engine = engine or engines.get_engine("three")
    app.state.cache = MapCache()
    app.state.snapshot_dir = Path(snapshot_dir) if snapshot_dir is not None else None
    app.state.snapshot_lock = asyncio.Lock()
    app.state.browser_source = browser_source
    return app


@contextlib.asynccontextmanager
async def _lifespan(app):
    app.state.hub.start(asyncio.get_running_loop())
    try:
        yield
    finally:
        app.state.hub.stop()
        app.state.cache.close()
