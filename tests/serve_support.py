"""A real `camlight serve` server (uvicorn on a free loopback port, in a thread) for the tests."""

from __future__ import annotations

import contextlib
import socket
import threading
import time

import pytest


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def running_server(source: str = "sim:demo", *, token=None, snapshot_dir=None,
                   allowed_origins=(), engine: str = "three", fps: float = 30.0, room=None,
                   added_maps=(), smooth: float = 0.1, sim_turn_deg_s: float = 10.0,
                   allowed_hosts=(), ws_ping_interval_s: float = 20.0):
    """Start the server around a live pipeline; yields (base URL, hub). `room`: a RoomMap the
    pipeline starts with (the studio can switch it off); `added_maps`: EnvMaps added to every
    estimate (`serve --add-map`). The server runs with `camlight serve`'s own uvicorn
    configuration (`server_config`)."""
    pytest.importorskip("starlette")
    uvicorn = pytest.importorskip("uvicorn")
    from camlight import engines
    from camlight.cli.serve import _decorator
    from camlight.pipeline import Pipeline
    from camlight.serve.app import create_app
    from camlight.serve.hub import BrowserSource, Hub
    from camlight.sources import open_source

    options = source_options(fps, sim_turn_deg_s)
    browser = None
    if source == "browser":
        browser = src = BrowserSource(160, 120)
    else:
        src = open_source(source, options)
    pipeline = Pipeline(options.camera(src.width, src.height), server_settings(room))
    preset = engines.get_engine(engine)
    hub = Hub(src, pipeline, smooth, decorate=_decorator(preset), room=room,
              added_maps=tuple(added_maps))
    app = create_app(hub, token=token, allowed_origins=tuple(allowed_origins),
                     snapshot_dir=snapshot_dir, engine=preset, browser_source=browser,
                     host="127.0.0.1", allowed_hosts=tuple(allowed_hosts))
    from camlight.serve.app import listening_socket, server_config

    sock = listening_socket("127.0.0.1", 0)
    port = sock.getsockname()[1]
    server = uvicorn.Server(server_config(app, "127.0.0.1", port, log_level="error",
                                          ws_ping_interval_s=ws_ping_interval_s))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the test server did not start")
        time.sleep(0.05)
    try:
        yield f"http://127.0.0.1:{port}", hub
    finally:
        server.should_exit = True
        thread.join(timeout=10)


def source_options(fps: float = 30.0, sim_turn_deg_s: float = 10.0):
    """The test servers' source options (160 x 120, 62 x 48 degrees): a library reference
    opens the same simulated webcam with them."""
    from camlight.sources import SourceOptions

    return SourceOptions(width=160, height=120, fps=fps, fov_deg=(62.0, 48.0),
                         sim_turn_deg_s=sim_turn_deg_s)


def server_settings(room=None):
    """The small pipeline settings of the test servers (a library reference uses the same);
    with `room` the room fill's spec, as serve's room switch builds it."""
    from camlight.extrapolation import Extrapolation
    from camlight.pipeline import Settings

    spec = Extrapolation() if room is None else Extrapolation("room", {"room": room})
    return Settings(angular_size=128, output_size=32, extrapolation=spec)


def wait_for_frames(hub, n: int = 1, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while hub.frames < n:
        if time.monotonic() > deadline:
            raise AssertionError(f"no estimate within {timeout} s ({hub.error})")
        time.sleep(0.02)
