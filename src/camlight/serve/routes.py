"""The HTTP routes of `camlight serve` (the list is camlight.serve.app's docstring), one
function each, reading what they share from the application's state (``app.state``: hub,
engine, cache, snapshot_dir, snapshot_lock).
"""

from __future__ import annotations

import asyncio
import errno
import time
from pathlib import Path

import numpy as np

from .. import engines
from ..errors import CamlightError
from ..export import formats as export_formats
from ..extrapolation import fill_capabilities
from ..io import write_folder, write_hdr_image, write_json, write_png
from .maps import _cached_maps, _encode_file
from .messages import MAX_MAP_SIZES, check_layout, check_map_size
from .stream import ws_endpoint
from .zip_export import export_zip

__all__ = ["CLIENT_MODULE", "STATIC_DIR", "route_table"]

STATIC_DIR = Path(__file__).with_name("static")
#: the three.js client (npm package `camlight-three`, clients/three/ in the repository)
CLIENT_MODULE = STATIC_DIR / "client" / "camlight-three.js"


def route_table() -> list:
    """The application's routes (camlight.serve.app's docstring lists them), in the order
    they are matched: the HTTP routes below, the WebSocket (camlight.serve.stream) and the
    static folder.

    Returns
    -------
    list : Starlette's Route, WebSocketRoute and Mount objects.
    """
    from starlette.routing import Mount, Route, WebSocketRoute
    from starlette.staticfiles import StaticFiles

    return [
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


def _json(body, status_code: int = 200):
    from starlette.responses import JSONResponse

    return JSONResponse(body, status_code=status_code)


def _attachment(body: bytes, media_type: str, filename: str):
    from starlette.responses import Response

    return Response(body, media_type=media_type,
                    headers={"Content-Disposition": f'attachment; filename="{filename}"'})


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


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    if isinstance(exc, OSError) and exc.strerror:
        text = f"{exc.filename or ''}: {exc.strerror}".lstrip(": ")
    return text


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
