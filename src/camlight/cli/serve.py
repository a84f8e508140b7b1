"""`camlight serve`: the live pipeline behind a local HTTP + WebSocket server and the studio."""

from __future__ import annotations

import argparse
import ipaddress
import secrets
import sys
from pathlib import Path

from .. import engines
from ..errors import UsageError
from ..extrapolation import parse_extrapolation
from . import finite_float
from ._common import add_fov_arguments, add_pipeline_arguments, camera_response_from_args, \
    room_from_args, settings_from_args, source_camera

_EPILOG = """\
endpoints: / (studio page), /latest.json, /ws (JSON per estimate; binary maps on request),
/maps/diffuse.exr?for=three, POST /snapshot, /healthz. See docs/serve.md.

Loopback only by default. Any other --host needs a token: --token T, or one is generated and
printed once. The token goes in 'Authorization: Bearer T' or '?token=T'.
Every request must name the server in its Host header (the bound address, localhost,
127.0.0.1, [::1], or an --allow-host name) and come from an allowed page when it carries an
Origin; POST needs an allowed Origin and Content-Type: application/json.
"""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "serve", help="serve the live lighting over HTTP/WebSocket, with a browser studio",
        description="Run the live pipeline and serve each estimate: /latest.json, a "
                    "WebSocket /ws, maps in engine presets, snapshots, and the studio page.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--source", "-s", default="sim:demo",
                   help="camera index, video, stream URL, image glob, sim:PANORAMA, or "
                        "'browser' (the studio page's own camera, sent over the WebSocket); "
                        "default sim:demo")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1, loopback only)")
    p.add_argument("--port", type=int, default=8765, help="port (default 8765; 0: any free)")
    p.add_argument("--token", default=None,
                   help="token every request must carry (required off loopback; generated "
                        "and printed once if not given there)")
    p.add_argument("--allow-origin", action="append", default=[], metavar="ORIGIN",
                   help="another page origin (scheme://host[:port]) allowed to use the "
                        "server: the WebSocket, POST /snapshot, CORS reads (repeatable)")
    p.add_argument("--allow-host", action="append", default=[], metavar="NAME",
                   help="another name the server answers to in the Host header, besides "
                        "the bound address, localhost, 127.0.0.1 and [::1] (repeatable; "
                        "e.g. the machine's name on the network; NAME:PORT for a forwarded "
                        "port)")
    p.add_argument("--for", dest="engine", choices=tuple(engines.ENGINES), default="three",
                   metavar="ENGINE", help="engine preset of the stream's SH and maps: "
                   + ", ".join(engines.ENGINES) + " (default three)")
    add_fov_arguments(p, "the camera's full field of view in degrees (default 62x48)")
    p.add_argument("--mirrored", action="store_true", help="the feed is mirrored (selfie)")
    p.add_argument("--resolution", default="640x480",
                   help="camera resolution, WxH (the browser camera's frames are resized to "
                        "it; default 640x480)")
    p.add_argument("--fps", type=finite_float, default=30.0,
                   help="frame rate to ask for (cameras, the simulation; default 30)")
    p.add_argument("--smooth", type=finite_float, default=0.1, metavar="SECONDS",
                   help="smoothing half-life in seconds (default 0.1; 0 = off)")
    p.add_argument("-o", "--out", "--snapshots", dest="snapshots", type=Path, default=None,
                   metavar="DIR", help="folder POST /snapshot writes estimate folders into "
                                       "(default: off)")
    p.add_argument("--loop", action="store_true", help="loop a video file")
    p.add_argument("--room", metavar="ROOM.exr", default=None,
                   help="a room made by 'camlight capture': the camera's window plus the room "
                        "map light the scene (instead of --extrapolation); the studio switches "
                        "it on and off")
    p.add_argument("--add-map", action="append", default=[], metavar="MAP",
                   help="an environment map (.exr/.hdr, any projection) added to the live "
                        "lighting, e.g. a key light, as in camlight live; repeatable; the "
                        "studio scales it")
    p.add_argument("--add-weights", metavar="W,W,...",
                   help="one weight per --add-map (default 1)")
    p.add_argument("--add-yaws", metavar="DEG,DEG,...",
                   help="turn each --add-map about +y first (default 0)")
    add_pipeline_arguments(p)
    p.set_defaults(inputs=("source", "room", "add_map"))
    p.set_defaults(outputs={"snapshots": "folder"}, func=run)


def _loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def run(args) -> int:
    try:
        from ..serve import require_serve
        require_serve()
    except ImportError as exc:
        raise UsageError(str(exc)) from None
    import uvicorn

    from ..camera import parse_fov
    from ..pipeline import Pipeline
    from ..serve.app import create_app, listening_socket, server_config
    from ..serve.guard import RequestPolicy, normalize_origin
    from ..serve.hub import BrowserSource, Hub
    from ..sources import SourceOptions, open_source, parse_resolution

    if not 0 <= args.port <= 65535:
        raise UsageError(f"--port: expected 0..65535, got {args.port}")
    for flag, values, check in (
            ("--allow-host", args.allow_host, lambda v: RequestPolicy.make(allowed_hosts=[v])),
            ("--allow-origin", args.allow_origin, normalize_origin)):
        for value in values:
            try:
                check(value)
            except ValueError as exc:
                raise UsageError(f"{flag}: {exc}") from None
    token = args.token
    if not _loopback(args.host) and not token:
        token = secrets.token_urlsafe(24)
        print(f"camlight serve: --host {args.host} is not loopback; token (shown once): "
              f"{token}", file=sys.stderr)
    width, height = parse_resolution(args.resolution)
    options = SourceOptions(width=width, height=height, fps=args.fps,
                            fov_deg=parse_fov(args.fov) if args.fov else None,
                            mirrored=args.mirrored,
                            # an unusable CAMERA.json: one line before anything opens
                            response=camera_response_from_args(args))
    settings = settings_from_args(args)  # loads --room (one line and exit 1 if unusable)
    added = _added_maps(args)
    engine = engines.get_engine(args.engine)
    browser = None
    if args.source == "browser":
        browser = source = BrowserSource(width, height, options.decode_table)
    else:
        source = open_source(args.source, options, loop=args.loop)
    try:
        camera = source_camera(args, options, source.width, source.height)
        pipeline = Pipeline(camera, settings)  # a room of another camera is refused here
    except BaseException:
        source.close()
        raise
    # the room (the room fill's option where --room gave one) and the mode it replaces
    hub = Hub(source, pipeline, args.smooth, decorate=_decorator(engine),
              room=room_from_args(args), added_maps=added[0], added_weights=added[1],
              added_yaws_rad=added[2], extrapolation=parse_extrapolation(args.extrapolation))
    app = create_app(hub, token=token, allowed_origins=tuple(args.allow_origin),
                     snapshot_dir=args.snapshots, engine=engine, browser_source=browser,
                     host=args.host, allowed_hosts=tuple(args.allow_host))
    server = uvicorn.Server(server_config(app, args.host, args.port))
    try:
        sock = listening_socket(args.host, args.port)
    except OSError as exc:
        raise UsageError(f"--host {args.host} --port {args.port}: cannot listen there "
                         f"({exc.strerror or exc})") from None
    print(f"camlight serve: {source.describe()} -> http://{args.host}:{sock.getsockname()[1]}/ "
          f"(engine preset {engine.name}; Ctrl-C stops)", file=sys.stderr, flush=True)
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
    return 0


def _added_maps(args):
    """(maps, weights, yaws in radians) of --add-map/--add-weights/--add-yaws, read and checked
    as `camlight live` does (cli._maps.weighted_maps)."""
    if not args.add_map:
        if args.add_weights or args.add_yaws:
            raise UsageError("--add-weights/--add-yaws need --add-map")
        return (), None, None
    from ._maps import weighted_maps

    maps, weights, yaws_rad = weighted_maps(args.add_map, args.add_weights, args.add_yaws,
                                            what="--add-weights/--add-yaws")
    return tuple(maps), weights, yaws_rad


def _decorator(engine):
    """Adds the engine's SH form and axes to each record (camlight.engines)."""
    import numpy as np

    def decorate(record: dict) -> dict:
        if engine.sh_form is not None:
            form = engines.engine_sh(np.asarray(record["sh_radiance"]), engine)
            record["engine"] = {"name": engine.name, "sh_form": form["form"],
                                "axes": form["axes"],
                                "sh": np.round(form["coefficients"], 7).tolist()}
        d = np.asarray(record["dominant_light"]["direction"], dtype=np.float64)
        record["lights"] = [{"type": "directional", "direction": d.tolist(),
                             "engine_direction": engines.engine_directions(d, engine).tolist(),
                             "rgb": record["dominant_light"]["rgb"],
                             "lux": (engine.lux_per_unit
                                     * np.asarray(record["dominant_light"]["rgb"])).tolist()}]
        return record
    return decorate


