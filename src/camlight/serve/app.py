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

import asyncio
import contextlib
import errno
import hmac
import json
import math
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from .. import engines
from .. import export as ex
from ..export import formats as export_formats
from ..colour import auto_exposure, to_preview
from ..errors import CamlightError
from ..extrapolation import fill_capabilities

from ..io import json_depth, write_folder, write_hdr_image, write_json, write_png
from .guard import RequestPolicy
from .hub import MAX_PREVIEW_WIDTH, Hub, estimate_maps

__all__ = ["IDLE_TIMEOUT_S", "MAX_MAP_SIZES", "STATIC_DIR", "MapCache", "check_layout",
           "check_map_size",
           "create_app", "encode_maps", "export_zip", "listening_socket", "parse_message",
           "parse_settings", "parse_subscription", "server_config"]

STATIC_DIR = Path(__file__).with_name("static")
#: the three.js client (npm package `camlight-three`, clients/three/ in the repository)
CLIENT_MODULE = STATIC_DIR / "client" / "camlight-three.js"
#: largest map side a client may ask for over the WebSocket or /maps, per layout: each costs
#: at most about 40 ms of one core, a few estimates' worth (a cube of 6 x 128 x 128 faces
#: ~35 ms, a 512 x 256 lat-long ~30 ms, a 64 x 64 angular map resampled ~37 ms; docs/serve.md)
MAX_MAP_SIZES = {"cube": 128, "latlong": 256, "angular": 64}
#: largest WebSocket message a client may send (a JPEG frame)
MAX_MESSAGE_BYTES = 4 << 20
#: deepest nesting of a client's JSON message (a subscription is three levels deep)
MAX_MESSAGE_DEPTH = 8
#: seconds a connection may stay open without a request (also between keep-alive requests)
IDLE_TIMEOUT_S = 5.0
#: most connections and requests at once; more are answered 503
MAX_CONNECTIONS = 128
#: most maps one subscription may ask for with each estimate
MAX_MAPS = 4


def encode_maps(estimate, which: str, layout: str, size: int, engine: engines.EnginePreset
                ) -> tuple[dict, bytes]:
    """A map of an estimate in an engine's layout as (header, float16 RGB bytes).

    layout "cube": six faces (6 N, N, 3) in px nx py ny pz nz order as the engine reads them
    (camlight.engines.engine_cube_faces, top row first); "latlong": (N, 2N, 3) in the engine's
    equirectangular formula; "angular": camlight's (N, N, 3) as it is.

    Parameters
    ----------
    estimate : the estimate whose map is sent.
    which : "diffuse" or "glossy".
    layout : "cube", "latlong" or "angular".
    size : N (a cube face's side, the lat-long's height, the angular map's side).
    engine : the preset whose axes and layout the map is given in.

    Returns
    -------
    header : {"type": "maps", "map", "layout", "engine", "shape", "dtype": "float16", "order"}.
    data : the map's bytes: float16 linear RGB, rows top first, clipped to [0, 65504].

    Raises
    ------
    ValueError
        For another layout.
    """
    envmap = estimate_maps(estimate, which)
    if layout == "cube":
        faces = engines.engine_cube_faces(envmap, engine, size, "hdr")
        data = np.concatenate([faces[name] for name in ("px", "nx", "py", "ny", "pz", "nz")])
    elif layout == "latlong":
        data = engines.engine_latlong(envmap, engine, size)
    elif layout == "angular":
        data = envmap.data if envmap.shape[0] == size else envmap.convert("angular", size).data
    else:
        raise ValueError(f"layout {layout!r}: expected cube, latlong or angular")
    data = np.ascontiguousarray(np.clip(data, 0, 65504), dtype=np.float16)
    header = {"type": "maps", "map": which, "layout": layout, "engine": engine.name,
              "shape": list(data.shape), "dtype": "float16", "order": "rows top first, RGB"}
    return header, data.tobytes()


def _bad(reason: str) -> ValueError:
    return ValueError(reason)


#: the export format that stands behind each streamed layout
_LAYOUT_FORMATS = {"cube": "cube-faces", "latlong": "latlong"}


def check_layout(engine: engines.EnginePreset, layout: str) -> None:
    """Raise ValueError unless `engine` has a verified loader for `layout` ("angular" is
    camlight's own map and always allowed).

    Parameters
    ----------
    engine : the engine preset.
    layout : "cube", "latlong" or "angular" (other names pass: the caller checks them).

    Raises
    ------
    ValueError
        Naming the layouts `engine` takes.
    """
    fmt = _LAYOUT_FORMATS.get(layout)
    if fmt is not None and fmt not in engine.formats:
        takes = [k for k, v in _LAYOUT_FORMATS.items() if v in engine.formats] + ["angular"]
        raise _bad(f"maps.layout {layout}: not verified for {engine.name}; "
                   f"{engine.name} takes {', '.join(takes)}")


def check_map_size(layout: str, size, name: str = "size") -> None:
    """Raise ValueError unless `size` is a whole number 1..MAX_MAP_SIZES[layout] (the cap that
    keeps one map request to a fraction of a second of CPU).

    Parameters
    ----------
    layout : "cube", "latlong" or "angular".
    size : the requested side (any JSON value).
    name : what the message calls it.

    Raises
    ------
    ValueError
        Naming the layout's largest size.

    Examples
    --------
    >>> check_map_size("cube", 16)
    >>> check_map_size("angular", 512)
    Traceback (most recent call last):
    ...
    ValueError: size: expected a whole number 1..64 for the angular layout
    """
    top = MAX_MAP_SIZES[layout]
    if isinstance(size, bool) or not isinstance(size, int) or not 1 <= size <= top:
        raise _bad(f"{name}: expected a whole number 1..{top} for the {layout} layout")


def _parse_map_request(maps) -> dict:
    if not isinstance(maps, dict):
        raise _bad("maps: expected an object {map, layout, size, for} or a list of them")
    which = maps.get("map", "diffuse")
    layout = maps.get("layout", "cube")
    size = maps.get("size", 16)
    engine = maps.get("for", "three")
    if not isinstance(which, str) or which not in ("diffuse", "glossy"):
        raise _bad("maps.map: expected diffuse or glossy")
    if not isinstance(layout, str) or layout not in MAX_MAP_SIZES:
        raise _bad("maps.layout: expected cube, latlong or angular")
    check_map_size(layout, size, "maps.size")
    if not isinstance(engine, str) or engine not in engines.ENGINES:
        raise _bad(f"maps.for: expected one of {', '.join(engines.ENGINES)}")
    check_layout(engines.get_engine(engine), layout)
    return {"map": which, "layout": layout, "size": size, "engine": engines.get_engine(engine)}


def parse_subscription(message: dict) -> dict:
    """Check a client's {"type": "subscribe", ...}; raise ValueError with the reason.

    Fields (each optional; a subscription replaces the previous one):
    rate : estimates per second, at most.
    maps : {map, layout, size, for} or a list of up to MAX_MAPS of them: binary maps after
        each estimate.
    preview : {"width": W} (8..MAX_PREVIEW_WIDTH): the camera frame, W wide, and the frame on
        the virtual mirror ball, W x W, as JPEG after each estimate; null or absent: none.

    Parameters
    ----------
    message : the client's JSON message, decoded.

    Returns
    -------
    dict : {"rate": float or None, "maps": list of {map, layout, size, engine (a preset)} or
        None, "preview": {"width": W} or None}.

    Raises
    ------
    ValueError
        Naming the field that is wrong and what it expects.

    Examples
    --------
    >>> parse_subscription({"type": "subscribe", "rate": 10, "preview": {"width": 64}})
    {'rate': 10.0, 'maps': None, 'preview': {'width': 64}}
    """
    out = {"rate": None, "maps": None, "preview": None}
    rate = message.get("rate")
    if rate is not None:
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) \
                or not math.isfinite(rate) or not 0 < rate <= 240:
            raise _bad("rate: expected estimates per second in (0, 240]")
        out["rate"] = float(rate)
    maps = message.get("maps")
    if maps is not None:
        if isinstance(maps, list):
            if not 1 <= len(maps) <= MAX_MAPS:
                raise _bad(f"maps: expected 1..{MAX_MAPS} map requests")
            out["maps"] = [_parse_map_request(m) for m in maps]
        else:
            out["maps"] = [_parse_map_request(maps)]
    out["preview"] = _parse_preview(message.get("preview"))
    return out


def _parse_preview(preview) -> dict | None:
    """A subscription's preview field checked: {"width": W} or None."""
    if preview is None or preview is False:
        return None
    width = preview.get("width", 160) if isinstance(preview, dict) else None
    if isinstance(width, bool) or not isinstance(width, int) \
            or not 8 <= width <= MAX_PREVIEW_WIDTH:
        raise _bad(f"preview: expected {{\"width\": W}}, W a whole number "
                   f"8..{MAX_PREVIEW_WIDTH}")
    return {"width": width}


def parse_message(text: str) -> dict:
    """A client's text message decoded and checked: a JSON object of type "subscribe" or
    "settings", at most MAX_MESSAGE_DEPTH deep; raise ValueError with the reason otherwise.

    Parameters
    ----------
    text : the message as received.

    Returns
    -------
    dict : the decoded message (its fields are checked by `parse_subscription` or
        `parse_settings`).

    Raises
    ------
    ValueError
        For text that is not JSON, nests too deeply (also one that would exhaust Python's
        recursion), or is not such an object.

    Examples
    --------
    >>> parse_message('{"type": "subscribe", "rate": 5}')
    {'type': 'subscribe', 'rate': 5}
    >>> parse_message("[" * 100000)
    Traceback (most recent call last):
    ...
    ValueError: malformed message: nested too deeply (at most 8 levels)
    """
    deep = ValueError(f"malformed message: nested too deeply (at most {MAX_MESSAGE_DEPTH} "
                      "levels)")
    try:
        message = json.loads(text)
    except RecursionError:
        raise deep from None
    except ValueError:
        raise ValueError("malformed message: expected JSON") from None
    if json_depth(message) > MAX_MESSAGE_DEPTH:
        raise deep
    if not isinstance(message, dict) or message.get("type") not in ("subscribe", "settings"):
        raise ValueError("unknown message: expected {\"type\": \"subscribe\" or "
                         "\"settings\", ...}")
    return message


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def parse_settings(message: dict) -> dict:
    """Check the types of a client's {"type": "settings", ...} (the hub checks the ranges);
    raise ValueError with the reason.

    Fields (each optional): extrapolation (a mode name), smoothing_half_life_s (seconds),
    room (true or false), added_weight (a number), added_constant ([r, g, b] numbers).

    Parameters
    ----------
    message : the decoded message.

    Returns
    -------
    dict : {"extrapolation", "smoothing_half_life_s", "room", "added_weight",
        "added_constant"}, None for each field not given.

    Raises
    ------
    ValueError
        Naming the field that is wrong.

    Examples
    --------
    >>> parse_settings({"type": "settings", "room": False})["room"]
    False
    """
    out = {name: message.get(name) for name in ("extrapolation", "smoothing_half_life_s",
                                                "room", "added_weight", "added_constant")}
    if out["smoothing_half_life_s"] is not None and not _number(out["smoothing_half_life_s"]):
        raise _bad("bad settings: smoothing_half_life_s: expected seconds")
    if out["extrapolation"] is not None and not isinstance(out["extrapolation"], str):
        raise _bad("bad settings: extrapolation: expected a mode name")
    if out["room"] is not None and not isinstance(out["room"], bool):
        raise _bad("bad settings: room: expected true or false")
    if out["added_weight"] is not None and not _number(out["added_weight"]):
        raise _bad("bad settings: added_weight: expected a weight in [0, 1000]")
    constant = out["added_constant"]
    if constant is not None and not (isinstance(constant, list) and len(constant) == 3
                                     and all(_number(c) for c in constant)):
        raise _bad("bad settings: added_constant: expected [r, g, b] radiance in [0, 1000]")
    return out


class MapCache:
    """Maps made once per estimate, whoever asks: each (estimate version, what) is computed
    once on the cache's one worker thread, and every request for it while it is the newest
    estimate's shares that result (the WebSocket subscriptions of every client, /maps,
    /export). Entries of older estimates are dropped as new ones come. One worker: however
    many requests come at once, the maps take at most one core from the live loop.

    Used on the server's event loop.
    """

    def __init__(self):
        self._executor = ThreadPoolExecutor(max_workers=1, initializer=_lower_priority,
                                            thread_name_prefix="camlight-serve-maps")
        self._entries: dict[tuple, asyncio.Future] = {}
        self._newest = 0
        #: maps computed (each once per estimate and key)
        self.computed = 0
        #: CPU seconds the worker spent on them, in all and at most on one
        self.cpu_s = 0.0
        self.max_cpu_s = 0.0

    def _timed(self, fn, *args):
        started = time.thread_time()
        try:
            return fn(*args)
        finally:
            spent = time.thread_time() - started
            self.cpu_s += spent
            self.max_cpu_s = max(self.max_cpu_s, spent)

    async def get(self, version: int, key: tuple, fn, *args):
        """The result of `fn(*args)` for this estimate version and key, computed once.

        Parameters
        ----------
        version : the estimate's version (Snapshot.version).
        key : what is computed (hashable), besides the version.
        fn, *args : the computation, run on the worker thread.

        Returns
        -------
        object : what `fn` returns (an exception it raises is raised to every caller).
        """
        loop = asyncio.get_running_loop()
        if version > self._newest:
            self._newest = version
            self._entries = {k: f for k, f in self._entries.items() if k[0] >= version - 1}
        future = self._entries.get((version, key))
        if future is None:
            self.computed += 1
            future = loop.run_in_executor(self._executor, self._timed, fn, *args)
            if version >= self._newest - 1:
                self._entries[(version, key)] = future
        return await asyncio.shield(future)

    def close(self) -> None:
        """Stop the worker thread (after the computation it runs, if any)."""
        self._executor.shutdown(wait=False, cancel_futures=True)


def _lower_priority() -> None:
    """The map worker's thread runs at a lower priority (nice +10) than the live loop: under
    load the estimates come first."""
    import os
    import threading

    with contextlib.suppress(OSError, AttributeError):
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), 10)


def create_app(hub: Hub, *, token: str | None = None, allowed_origins: tuple[str, ...] = (),
               snapshot_dir: Path | None = None, engine: engines.EnginePreset | None = None,
               browser_source=None, host: str = "127.0.0.1",
               allowed_hosts: tuple[str, ...] = ()):
    """The Starlette application around a running (or to-be-started) `Hub`.

    The routes are the module docstring's, one function each below, reading what they share
    from the application's state (``app.state``: hub, engine, cache, snapshot_dir,
    snapshot_lock, browser_source); the `Guard` middleware checks every request first; the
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
    from starlette.routing import Mount, Route, WebSocketRoute
    from starlette.staticfiles import StaticFiles

    policy = RequestPolicy.make(host, allowed_hosts, allowed_origins)
    routes = [
        Route("/", homepage),
        Route("/latest.json", latest),
        Route("/client/camlight-three.js", client_module),
        Route("/healthz", healthz),
        Route("/maps/{name}", maps),
        Route("/export/{name}", export),
        Route("/capabilities", capabilities),
        Route("/snapshot", snapshot, methods=["POST"]),
        WebSocketRoute("/ws", ws_endpoint),
        Mount("/static", app=StaticFiles(directory=str(STATIC_DIR)), name="static"),
    ]
    app = Starlette(routes=routes, lifespan=_lifespan,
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


def _json(body, status_code: int = 200):
    from starlette.responses import JSONResponse

    return JSONResponse(body, status_code=status_code)


def _attachment(body: bytes, media_type: str, filename: str):
    from starlette.responses import Response

    return Response(body, media_type=media_type,
                    headers={"Content-Disposition": f'attachment; filename="{filename}"'})


async def _cached_maps(state, snap, which, layout, size, preset):
    return await state.cache.get(snap.version, ("maps", which, layout, size, preset.name),
                                 encode_maps, snap.estimate, which, layout, size, preset)


# -- the HTTP routes ------------------------------------------------------------------------

async def homepage(request):
    from starlette.responses import FileResponse

    return FileResponse(STATIC_DIR / "studio.html", media_type="text/html")


async def client_module(request):  # the three.js client, importable without a build step
    from starlette.responses import FileResponse

    return FileResponse(CLIENT_MODULE, media_type="text/javascript")


async def latest(request):
    hub = request.app.state.hub
    snap = hub.snapshot()
    if snap.record is None:
        return _json({"error": "no estimate yet", "frames": hub.frames}, 503)
    return _json(snap.record)


async def healthz(request):
    hub, cache = request.app.state.hub, request.app.state.cache
    return _json({"ok": hub.error is None, "frames": hub.frames,
                  "clients": hub.clients, "source": hub.source.describe(),
                  "error": hub.error, "settings": hub.settings_record,
                  "maps_made": cache.computed,
                  "maps_cpu_s": round(cache.cpu_s, 4),
                  "maps_max_cpu_s": round(cache.max_cpu_s, 4),
                  "preview": {"clients": hub.preview_clients,
                              "images_sent": hub.preview_sent,
                              "frames_kept": hub.frames_kept}})


def _map_query(request) -> tuple[str, int, str] | str:
    """/maps' layout, size and engine from the query, or the reason they are refused."""
    layout = request.query_params.get("layout", "latlong")
    for_name = request.query_params.get("for", request.app.state.engine.name)
    size_text = request.query_params.get("size", "64")
    size = int(size_text) if size_text.isdigit() and len(size_text) < 6 else -1
    if layout not in ("latlong", "angular") or for_name not in engines.ENGINES:
        return ("layout: latlong|angular; for: an engine; size: "
                f"1..{MAX_MAP_SIZES['latlong']} (angular: "
                f"1..{MAX_MAP_SIZES['angular']})")
    try:
        check_map_size(layout, size)
        check_layout(engines.get_engine(for_name), layout)
    except ValueError as exc:
        return str(exc)
    return layout, size, for_name


async def maps(request):
    name = request.path_params["name"]
    stem, _, ext = name.partition(".")
    if stem not in ("diffuse", "glossy") or ext not in ("exr", "hdr", "png"):
        return _json({"error": "expected /maps/diffuse|glossy.exr|hdr|png"}, 404)
    query = _map_query(request)
    if isinstance(query, str):
        return _json({"error": query}, 400)
    layout, size, for_name = query
    state = request.app.state
    snap = state.hub.snapshot()
    if snap.estimate is None:
        return _json({"error": "no estimate yet"}, 503)
    preset = engines.get_engine(for_name)
    header, blob = await _cached_maps(state, snap, stem, layout, size, preset)
    image = np.frombuffer(blob, np.float16).reshape(header["shape"]).astype(np.float32)
    body = await state.cache.get(snap.version, ("file", stem, layout, size, preset.name, ext),
                                 _encode_file, image, ext)
    media = {"exr": "image/x-exr", "hdr": "image/vnd.radiance", "png": "image/png"}[ext]
    return _attachment(body, media, name)


async def capabilities(request):
    return _json({**export_formats.capabilities(), "fills": fill_capabilities()})


async def export(request):
    name = request.path_params["name"]
    for_name = name.removesuffix(".zip")
    if not name.endswith(".zip") or for_name not in engines.ENGINES:
        return _json({"error": "expected /export/ENGINE.zip, ENGINE one of "
                      + ", ".join(engines.ENGINES)}, 404)
    state = request.app.state
    snap = state.hub.snapshot()
    if snap.estimate is None:
        return _json({"error": "no estimate yet"}, 503)
    body = await state.cache.get(snap.version, ("export", for_name), export_zip, snap,
                                 engines.get_engine(for_name))
    return _attachment(body, "application/zip", f"camlight_{for_name}.zip")


def _new_snapshot_folder(snapshot_dir: Path, version: int) -> Path:
    base = time.strftime(f"snapshot_%Y%m%d_%H%M%S_{version:06d}")
    folder = snapshot_dir / base
    n = 1
    while folder.exists():
        n += 1
        folder = snapshot_dir / f"{base}_{n}"
    return folder


async def snapshot(request):
    state = request.app.state
    if state.snapshot_dir is None:
        return _json({"error": "snapshots are off (camlight serve --snapshots DIR "
                               "turns them on)"}, 404)
    snap = state.hub.snapshot()
    if snap.estimate is None:
        return _json({"error": "no estimate yet"}, 503)
    async with state.snapshot_lock:  # one at a time, each in a folder of its own
        folder = _new_snapshot_folder(state.snapshot_dir, snap.version)
        try:
            await asyncio.to_thread(_write_snapshot, folder, snap)
        except (CamlightError, OSError) as exc:  # a full disk, a folder gone: nothing written
            full = isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT) \
                or "no space left" in str(exc).lower()
            return _json({"error": f"snapshot not written: {_one_line(exc)}"},
                         507 if full else 500)
    return _json({"path": str(folder), "frame": snap.record.get("frame")})


# -- the WebSocket ----------------------------------------------------------------------------

async def ws_endpoint(websocket):
    """One client: its messages read here (frames, subscriptions, settings), the estimates
    and what it subscribed to sent by `_send_loop` beside it."""
    from starlette.websockets import WebSocketDisconnect

    # the Guard has checked the Host, the Origin (if any) and the token; a page's
    # settings need an Origin (browsers always send one): a client without one may watch
    browser_page = websocket.headers.get("origin") is not None
    app_state = websocket.app.state
    hub = app_state.hub
    await websocket.accept()
    state = {"rate": None, "maps": None, "preview": None}
    event = hub.waiter()
    event.set()
    sender = asyncio.create_task(_send_loop(websocket, event, state))
    try:
        while True:
            message = await websocket.receive()
            if message["type"] == "websocket.disconnect":
                break
            if message.get("bytes") is not None:
                reason = _frame(app_state.browser_source, message["bytes"])
            else:
                reason = await _control(hub, message.get("text") or "", state, event,
                                        browser_page)
            if reason:
                await websocket.close(code=1003 if reason.startswith("binary") else 1008,
                                      reason=reason[:120])
                break
    except WebSocketDisconnect:
        pass
    finally:
        sender.cancel()
        with contextlib.suppress(BaseException):
            await sender
        hub.drop(event)
        if state.get("preview") is not None:
            hub.want_preview(False)


def _frame(browser_source, data: bytes) -> str | None:
    if browser_source is None:
        return "binary frames: this server's source is not the browser's camera"
    if len(data) > MAX_MESSAGE_BYTES:
        return "binary frame too large"
    try:
        browser_source.push_jpeg(data)
    except CamlightError as exc:
        return f"binary frame: {exc}"
    return None


async def _control(hub: Hub, text: str, state: dict, event, browser_page: bool) -> str | None:
    try:
        message = parse_message(text)
    except ValueError as exc:
        return str(exc)
    if message["type"] == "settings":
        if not browser_page:
            return ("settings need an Origin header naming an allowed page (a settings "
                    "change is a state change)")
        try:
            fields = parse_settings(message)
        except ValueError as exc:
            return str(exc)
        return await asyncio.to_thread(_settings, hub, fields)  # builds a pipeline: off the loop
    try:
        sub = parse_subscription(message)
    except ValueError as exc:
        return f"bad subscribe: {exc}"
    was, now = state.get("preview") is not None, sub["preview"] is not None
    if now != was:
        hub.want_preview(now)
    state.update(sub)
    event.set()
    return None


def _settings(hub: Hub, fields: dict) -> str | None:
    smooth, mode, room = (fields["smoothing_half_life_s"], fields["extrapolation"],
                          fields["room"])
    weight, constant = fields["added_weight"], fields["added_constant"]
    try:
        if weight is not None or constant is not None:
            hub.set_added(weight, constant)
        if mode is not None or smooth is not None or room is not None:
            hub.reconfigure(mode, None if smooth is None else float(smooth), room)
    except CamlightError as exc:
        return f"bad settings: {exc}"
    return None


async def _send_loop(websocket, event, state):
    app_state = websocket.app.state
    seen = 0
    while True:
        await event.wait()
        event.clear()
        snap = app_state.hub.snapshot()
        if snap.record is None or snap.version == seen:
            continue
        seen = snap.version
        started = time.perf_counter()
        await websocket.send_text(json.dumps({**snap.record, "sent_at": time.time()},
                                             separators=(",", ":")))
        await _send_maps(websocket, app_state, snap, state.get("maps") or ())
        await _send_preview(websocket, app_state.hub, snap, state)
        rate = state.get("rate")
        if rate:
            wait = 1.0 / rate - (time.perf_counter() - started)
            if wait > 0:
                await asyncio.sleep(wait)


async def _send_maps(websocket, app_state, snap, subscriptions) -> None:
    for sub in subscriptions:
        header, blob = await _cached_maps(app_state, snap, sub["map"], sub["layout"],
                                          sub["size"], sub["engine"])
        header = {**header, "frame": snap.record.get("frame")}
        await websocket.send_text(json.dumps(header))
        await websocket.send_bytes(blob)


async def _send_preview(websocket, hub: Hub, snap, state: dict) -> None:
    preview = state.get("preview")
    if preview is None:  # only for a client that asked (privacy: module docstring)
        return
    for header, blob in await asyncio.to_thread(hub.preview, snap, preview["width"]):
        if state.get("preview") is None:  # it stopped asking meanwhile
            break
        hub.preview_sent += 1  # counted where it is decided, on the event loop
        await websocket.send_text(json.dumps(header))
        await websocket.send_bytes(blob)


# -- the guard --------------------------------------------------------------------------------

def token_ok(token: str | None, scope) -> bool:
    """Whether a request or WebSocket connect carries the token (always, when there is none)."""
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
    request and WebSocket connect, before any route runs."""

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
            await _json({"error": reason}, status)(scope, receive, send)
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


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    if isinstance(exc, OSError) and exc.strerror:
        text = f"{exc.filename or ''}: {exc.strerror}".lstrip(": ")
    return text


def _encode_file(image: np.ndarray, ext: str) -> bytes:
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"map.{ext}"
        if ext == "png":
            write_png(path, to_preview(image, auto_exposure(image)))
        else:
            write_hdr_image(path, image)
        return path.read_bytes()


def export_zip(snap, engine: engines.EnginePreset, size: int = 64) -> bytes:
    """The lighting of a snapshot as `engine` takes it, as one zip file (in memory):

    - diffuse and glossy maps in each map format the preset has a verified loader for:
      lat-long (`latlong_diffuse.hdr`, `latlong_glossy.hdr`, size x 2 size) and cube faces
      (`cube_diffuse/px.hdr` ..., size / 2 a side, the preset's face type);
    - `sh.json`: the SH in the engine's form and axes (where the engine takes SH);
    - `lights.json`: the dominant light in the engine's axes and lux; `lights.gltf` (glTF
      KHR_lights_punctual) for the engines that import lights as glTF (gltf, blender);
    - `manifest.json`: the preset and what each file is.

    Parameters
    ----------
    snap : the hub's snapshot (its record and estimate).
    engine : the preset.
    size : the lat-long maps' height; the cube faces get size / 2 (at least 1).

    Returns
    -------
    bytes : the zip file.
    """
    import io as _io
    import zipfile

    record = snap.record
    files: dict[str, bytes] = {}
    manifest = {"engine": engine.to_dict(), "frame": record.get("frame"),
                "timestamp": record.get("timestamp"), "files": {}}
    _zip_maps(snap.estimate, engine, size, files, manifest["files"])
    if engine.sh_form is not None:
        files["sh.json"] = _zip_sh(record, engine)
        manifest["files"]["sh.json"] = f"SH (9, 3) in {engine.sh_form} form over the engine's axes"
    _zip_lights(record, engine, files, manifest["files"])
    files["manifest.json"] = json.dumps(manifest, indent=1).encode()
    buf = _io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            z.writestr(name, data)
    return buf.getvalue()


def _zip_maps(estimate, engine: engines.EnginePreset, size: int, files: dict,
              described: dict) -> None:
    """export_zip's maps: each map format of the preset, diffuse then glossy, into `files`
    (name -> bytes), each described in `described` (the manifest's files)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for which in ("diffuse", "glossy"):
            envmap = estimate_maps(estimate, which)
            if "latlong" in engine.formats:
                path = tmp / f"latlong_{which}.hdr"
                write_hdr_image(path, engines.engine_latlong(envmap, engine, size))
                files[path.name] = path.read_bytes()
                described[path.name] = (f"{which} lat-long: "
                                        f"{engine.how_to_load('latlong')}")
            if "cube-faces" in engine.formats:
                ext = engine.face_ext
                faces = engines.engine_cube_faces(envmap, engine, max(1, size // 2), ext)
                folder = tmp / f"cube_{which}"
                folder.mkdir()
                for path in ex.write_faces(folder, faces, ext):
                    files[f"{folder.name}/{path.name}"] = path.read_bytes()
                described[f"cube_{which}/"] = (
                    f"{which} cube faces px nx py ny pz nz .{ext}: "
                    f"{engine.how_to_load('cube-faces')}"
                    + ("; EXR faces bottom row first" if ext == "exr"
                       and engine.exr_faces_bottom_first else ""))


def _zip_sh(record: dict, engine: engines.EnginePreset) -> bytes:
    """export_zip's sh.json: the record's SH in the engine's form and axes."""
    form = engines.engine_sh(np.asarray(record["sh_radiance"]), engine)
    return json.dumps({
        "form": form["form"], "axes": form["axes"],
        "coefficients": np.round(form["coefficients"], 7).tolist(),
        "flat": np.round(form["coefficients"], 7).ravel().tolist(), **form["layouts"]},
        indent=1).encode()


def _zip_lights(record: dict, engine: engines.EnginePreset, files: dict,
                described: dict) -> None:
    """export_zip's lights.json (the dominant light in the engine's axes and lux) and, for
    the engines that import lights as glTF, lights.gltf."""
    d = np.asarray(record["dominant_light"]["direction"], np.float64)
    rgb = np.asarray(record["dominant_light"]["rgb"], np.float64)
    lights = {"dominant": {"direction": engines.engine_directions(d, engine).tolist(),
                           "rgb": rgb.tolist(), "lux": (engine.lux_per_unit * rgb).tolist()},
              "lux_per_unit": engine.lux_per_unit}
    files["lights.json"] = json.dumps(lights, indent=1).encode()
    described["lights.json"] = "the dominant light in the engine's axes and lux"
    if engine.gltf_lights:
        from types import SimpleNamespace

        # glTF's frame is camlight's (docs/engines.md): the light in camlight's axes
        glight = SimpleNamespace(direction=d, rgb=rgb, name="camlight_dominant_light")
        doc = ex.gltf_document([glight], engine.lux_per_unit,
                               extras={"camlight": {"frame": record.get("frame")}})
        files["lights.gltf"] = json.dumps(doc, indent=1).encode()
        described["lights.gltf"] = ("the dominant light as a glTF KHR_lights_punctual "
                                    "directional light")


def _write_snapshot(folder: Path, snap) -> None:
    est = snap.estimate

    def fill(tmp: Path) -> None:
        for name in ("diffuse", "glossy"):
            data = getattr(est, name)
            write_hdr_image(tmp / f"{name}.exr", data)
            write_png(tmp / f"{name}.png", data)
        write_json(tmp / "estimate.json", {**snap.record, "maps": "diffuse.exr, glossy.exr: "
                                           "angular maps (docs/conventions.md), unsmoothed"})
    # a new folder each time (its name is the snapshot's time): the estimate folder's writer,
    # all or nothing, estimate.json last
    write_folder(folder, fill, last="estimate.json", shared_permissions=True)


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
