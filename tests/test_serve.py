"""`camlight serve` over a real socket: uvicorn on loopback, httpx and the websockets client."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest

from serve_support import running_server, wait_for_frames

httpx = pytest.importorskip("httpx")
ws_client = pytest.importorskip("websockets.sync.client")
from websockets.exceptions import ConnectionClosed, InvalidStatus  # noqa: E402
from tolerances import F32_RTOL, F64_CHAIN_RTOL, JSON_ATOL  # noqa: E402


def _ws(url: str, **kw):
    """A WebSocket client as the studio page is one: its Origin is the server's own page
    (settings messages need one); origin=None for a client that is no browser."""
    kw.setdefault("origin", url)
    return ws_client.connect(url.replace("http://", "ws://") + "/ws", open_timeout=10, **kw)


#: what a page's fetch of POST /snapshot sends (a JSON request from the server's own page)
def _post_headers(url: str) -> dict:
    return {"Origin": url, "Content-Type": "application/json"}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    snaps = tmp_path_factory.mktemp("snapshots")
    with running_server(snapshot_dir=snaps) as (url, hub):
        wait_for_frames(hub, 2)
        yield url, hub, snaps


def test_latest_json_is_the_estimate_in_its_json_form(server):
    url, hub, _ = server
    health = httpx.get(f"{url}/healthz").json()
    assert health["ok"] and health["frames"] >= 2 and "simulated" in health["source"]
    rec = httpx.get(f"{url}/latest.json").json()
    assert np.asarray(rec["sh_radiance"]).shape == (9, 3)
    assert rec["sh_radiance"][0][0] > 0  # L00 of a lit room
    d = np.asarray(rec["dominant_light"]["direction"])
    assert abs(np.linalg.norm(d) - 1) < 1e-5
    assert {"frame", "timestamp", "exposure", "lights"} <= rec.keys()
    # three.js takes camlight's SH as it is (docs/engines.md)
    assert rec["engine"]["name"] == "three"
    np.testing.assert_allclose(rec["engine"]["sh"], rec["sh_radiance"], atol=JSON_ATOL)


def test_websocket_sends_json_per_estimate_and_binary_maps_on_request(server):
    url, _, _ = server
    with _ws(url) as ws:
        ws.send(json.dumps({"type": "subscribe", "rate": 20,
                            "maps": {"map": "diffuse", "layout": "cube", "size": 8,
                                     "for": "three"}}))
        got = {"json": [], "maps": [], "bytes": []}
        deadline = time.monotonic() + 20
        while len(got["bytes"]) < 2 and time.monotonic() < deadline:
            msg = ws.recv(timeout=10)
            if isinstance(msg, bytes):
                got["bytes"].append(msg)
            else:
                m = json.loads(msg)
                got["maps" if m.get("type") == "maps" else "json"].append(m)
    assert len(got["bytes"]) >= 2 and got["maps"][-1]["shape"] == [48, 8, 3]
    faces = np.frombuffer(got["bytes"][-1], np.float16).reshape(48, 8, 3)
    assert np.isfinite(faces).all() and faces.min() >= 0 and faces.max() > 0
    frames = [m["frame"] for m in got["json"]]
    assert frames == sorted(frames) and len(set(frames)) == len(frames)  # each estimate once


def test_malformed_message_closes_only_that_client(server):
    url, _, _ = server
    with _ws(url) as good, _ws(url) as bad:
        good.recv(timeout=10)
        bad.send("this is not json")
        with pytest.raises(ConnectionClosed) as closed:
            for _ in range(100):
                bad.recv(timeout=10)
        assert closed.value.rcvd.code == 1008 and "JSON" in closed.value.rcvd.reason
        first = json.loads(good.recv(timeout=10))["frame"]
        later = first
        for _ in range(3):
            later = json.loads(good.recv(timeout=10))["frame"]
        assert later > first  # the other client goes on receiving
    with _ws(url) as bad:
        bad.send(json.dumps({"type": "subscribe", "maps": {"size": 10**9}}))
        with pytest.raises(ConnectionClosed) as closed:
            for _ in range(100):
                bad.recv(timeout=10)
        assert "maps.size" in closed.value.rcvd.reason
    with _ws(url) as bad:
        bad.send(json.dumps({"type": "subscribe", "maps": {"layout": "cube", "for": "blender"}}))
        with pytest.raises(ConnectionClosed) as closed:
            for _ in range(100):
                bad.recv(timeout=10)
        assert "not verified for blender" in closed.value.rcvd.reason
    with _ws(url) as bad:  # frames only when the source is the browser's camera
        bad.send(b"\xff\xd8 not a camera")
        with pytest.raises(ConnectionClosed) as closed:
            for _ in range(100):
                bad.recv(timeout=10)
        assert closed.value.rcvd.code == 1003


def test_slow_client_gets_the_newest_estimate_not_a_queue(server):
    url, hub, _ = server
    import socket
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 16)  # a small, fixed buffer
    sock.connect(("127.0.0.1", int(url.rsplit(":", 1)[1])))
    with _ws(url, sock=sock, max_queue=1) as ws:
        # 150 kB of maps per estimate, so that the socket buffers fill at once
        ws.send(json.dumps({"type": "subscribe", "maps": {"map": "glossy", "layout": "cube",
                                                           "size": 64}}))
        ws.recv(timeout=10)
        time.sleep(3.0)  # ~90 estimates pass while this client reads nothing
        newest = hub.snapshot().record["frame"]
        buffered = []
        while len(buffered) < 300:
            msg = ws.recv(timeout=10)
            if isinstance(msg, str) and '"sh_radiance"' in msg:
                buffered.append(json.loads(msg)["frame"])
                if buffered[-1] >= newest:
                    break
    # what the socket buffers held when it stopped reading, then the newest estimate: the
    # others it missed are gone, not queued
    assert buffered[-1] >= newest
    assert len(buffered) < 20, buffered
    assert max(np.diff(buffered)) > 10, buffered  # it skipped ahead


def test_snapshot_freezes_the_lighting_as_a_folder(server):
    url, _, snaps = server
    res = httpx.post(f"{url}/snapshot", headers=_post_headers(url), content=b"{}").json()
    from pathlib import Path
    folder = Path(res["path"])
    assert folder.parent == snaps
    assert {p.name for p in folder.iterdir()} == {"diffuse.exr", "diffuse.png", "glossy.exr",
                                                  "glossy.png", "estimate.json"}
    assert not any(p.name.startswith("frame") for p in folder.iterdir())  # no camera frame
    assert httpx.get(f"{url}/snapshot").status_code == 405


def test_maps_endpoint_in_engine_presets(server):
    url, _, _ = server
    r = httpx.get(f"{url}/maps/diffuse.hdr", params={"for": "blender", "size": 16})
    assert r.status_code == 200 and r.content[:2] == b"#?"
    assert httpx.get(f"{url}/maps/diffuse.png").content[:4] == b"\x89PNG"
    assert httpx.get(f"{url}/maps/diffuse.exr", params={"size": "big"}).status_code == 400
    assert httpx.get(f"{url}/maps/secret.exr").status_code == 404
    # an engine with no verified lat-long loader gets none
    r = httpx.get(f"{url}/maps/diffuse.exr", params={"for": "unreal"})
    assert r.status_code == 400 and "not verified for unreal" in r.json()["error"]


@pytest.mark.parametrize("path", [
    "/static/../pyproject.toml", "/static/%2e%2e/%2e%2e/%2e%2e/pyproject.toml",
    "/static/..%2f..%2f..%2fpyproject.toml", "/maps/..%2f..%2fpyproject.toml",
    "/maps/../../etc/passwd", "/static//etc/passwd", "/static/%2fetc%2fpasswd",
])
def test_no_file_outside_the_servers_folders(server, path):
    url, _, _ = server
    r = httpx.get(url + path)
    assert r.status_code == 404, (path, r.status_code)
    assert b"[project]" not in r.content and b"root:" not in r.content


def test_token_is_checked_on_every_request_and_the_websocket():
    with running_server(token="s3cret") as (url, hub):
        wait_for_frames(hub)
        assert httpx.get(f"{url}/healthz").status_code == 401
        assert httpx.get(f"{url}/latest.json", params={"token": "wrong"}).status_code == 401
        assert httpx.get(f"{url}/", headers={"Authorization": "Bearer s3cret"}).status_code == 200
        assert httpx.get(f"{url}/latest.json", params={"token": "s3cret"}).status_code == 200
        with pytest.raises((InvalidStatus, ConnectionClosed)):
            with _ws(url) as ws:
                ws.recv(timeout=5)
        with ws_client.connect(url.replace("http", "ws") + "/ws?token=s3cret") as ws:
            assert "sh_radiance" in json.loads(ws.recv(timeout=10))


def test_websocket_origin_must_be_the_servers_own(server):
    url, _, _ = server
    with pytest.raises((InvalidStatus, ConnectionClosed)):
        with _ws(url, origin="http://evil.example") as ws:
            ws.recv(timeout=5)
    host = url.removeprefix("http://")
    with _ws(url, origin=f"http://{host}") as ws:
        assert "sh_radiance" in json.loads(ws.recv(timeout=10))


def test_serve_refuses_bad_usage_in_one_line(capsys):
    from camlight.cli import main
    from camlight.cli.serve import _loopback

    assert _loopback("127.0.0.1") and _loopback("::1") and _loopback("localhost")
    assert not _loopback("0.0.0.0") and not _loopback("192.168.1.4")
    assert main(["serve", "--port", "70000"]) == 2
    assert "--port" in capsys.readouterr().err


def test_settings_message_changes_the_extrapolation_live(server):
    url, hub, _ = server
    with _ws(url) as ws:
        ws.recv(timeout=10)
        ws.send(json.dumps({"type": "settings", "extrapolation": "constant:0.5,0.5,0.5",
                            "smoothing_half_life_s": 0}))
        deadline = time.monotonic() + 30
        while httpx.get(f"{url}/healthz").json()["settings"]["extrapolation"] != \
                "constant:0.5,0.5,0.5":
            assert time.monotonic() < deadline
            time.sleep(0.1)
        settings = httpx.get(f"{url}/healthz").json()["settings"]
        assert settings["smoothing_half_life_s"] == 0
        frames = hub.frames
        wait_for_frames(hub, frames + 2)  # the loop runs on with the new pipeline
        ws.send(json.dumps({"type": "settings", "extrapolation": "nonsense"}))
        with pytest.raises(ConnectionClosed) as closed:
            for _ in range(200):
                ws.recv(timeout=10)
        assert "bad settings" in closed.value.rcvd.reason
    with _ws(url) as ws:  # back to the default for the other tests
        ws.send(json.dumps({"type": "settings", "extrapolation": "average",
                            "smoothing_half_life_s": 0.1}))
        ws.recv(timeout=10)


def _collect(ws, estimates: int, timeout: float = 30.0) -> list:
    """Messages until `estimates` estimates have come: JSON as dicts, binary as bytes."""
    got, n = [], 0
    deadline = time.monotonic() + timeout
    while n < estimates:
        assert time.monotonic() < deadline, f"{n} estimates in {timeout} s"
        msg = ws.recv(timeout=10)
        if isinstance(msg, bytes):
            got.append(msg)
        else:
            m = json.loads(msg)
            got.append(m)
            n += "sh_radiance" in m
    return got


def _previews(messages) -> list[tuple[dict, bytes]]:
    return [(m, messages[i + 1]) for i, m in enumerate(messages[:-1])
            if isinstance(m, dict) and m.get("type") == "preview"]


def test_camera_preview_is_sent_only_to_a_client_that_asks(server):
    """The privacy rule: no client gets camera frames unless it asks, and while none asks the
    server keeps no frame past its estimate. The frame and mirror ball it sends are the
    simulated webcam's frame of that index, downscaled, and that frame on the virtual mirror
    ball as the pipeline maps it."""
    import cv2

    from camlight.colour import to_preview
    from camlight.pipeline import Pipeline
    from camlight.sources import open_source
    from serve_support import server_settings, source_options

    url, hub, _ = server
    sent = hub.preview_sent
    # unbounded client queues: a client that stops reading would hold the close handshake
    with _ws(url, max_queue=None) as quiet, _ws(url, max_queue=None) as viewer:
        quiet.send(json.dumps({"type": "subscribe",
                               "maps": {"map": "diffuse", "layout": "latlong", "size": 8}}))
        got = _collect(quiet, 12)
        assert not _previews(got) and hub.preview_sent == sent
        assert hub.frames_kept == 0 and hub.preview_clients == 0
        assert httpx.get(f"{url}/healthz").json()["preview"]["frames_kept"] == 0

        viewer.send(json.dumps({"type": "subscribe", "preview": {"width": 80}}))
        shown = []
        for _ in range(60):  # the first estimates were on their way before it asked
            shown += _previews(_collect(viewer, 1))
            if len(shown) >= 4:
                break
        assert hub.preview_clients == 1 and hub.preview_sent > sent
        quiet_later = _collect(quiet, 10)
        assert not _previews(quiet_later)  # the other client still gets none

        options = source_options()
        source = open_source("sim:demo", options)
        pipeline = Pipeline(options.camera(160, 120), server_settings())
        names = [h["image"] for h, _ in shown]
        assert {"frame", "mirror_ball"} <= set(names)
        for header, blob in shown[-2:]:
            image = cv2.imdecode(np.frombuffer(blob, np.uint8), cv2.IMREAD_COLOR)[..., ::-1]
            source.index = header["frame"]
            frame = source.read()
            if header["image"] == "frame":
                assert image.shape == (60, 80, 3) and (header["width"], header["height"]) == (80, 60)
                want = cv2.resize(frame.codes, (80, 60), interpolation=cv2.INTER_AREA)
            else:
                assert image.shape == (80, 80, 3)
                ball = cv2.resize(pipeline.shown_angular(frame.linear), (80, 80),
                                  interpolation=cv2.INTER_AREA)
                want = to_preview(ball)
                known = cv2.resize(pipeline.known.astype(np.float32), (80, 80),
                                   interpolation=cv2.INTER_AREA)
                seen = cv2.dilate(known, np.ones((15, 15), np.uint8)) > 0  # JPEG's 8x8 blocks ring
                assert np.count_nonzero(~seen) > 500  # a band of the ball the camera never sees
                assert image[~seen].max() < 16  # unseen: black on the mirror ball
                assert image[known == 1].mean() > 20
            err = np.abs(image.astype(np.float64) - want).mean()
            assert err < 4, (header["image"], err)  # JPEG at quality 85

        viewer.send(json.dumps({"type": "subscribe"}))  # no preview any more
        deadline = time.monotonic() + 10
        while hub.preview_clients:
            assert time.monotonic() < deadline
            time.sleep(0.02)
        sent, newest = hub.preview_sent, hub.frames
        wait_for_frames(hub, newest + 10)
        assert hub.preview_sent == sent and hub.frames_kept == 0
    # a client that asked and went away leaves no frame behind
    with _ws(url) as viewer:
        viewer.send(json.dumps({"type": "subscribe", "preview": {"width": 16}}))
        assert _previews(_collect(viewer, 20))
    deadline = time.monotonic() + 10
    while hub.preview_clients or hub.frames_kept:
        assert time.monotonic() < deadline
        time.sleep(0.05)


@pytest.mark.parametrize("message,reason", [
    ({"type": "subscribe", "preview": {"width": 4}}, "preview"),
    ({"type": "subscribe", "preview": {"width": 10**6}}, "preview"),
    ({"type": "subscribe", "preview": {"width": "big"}}, "preview"),
    ({"type": "subscribe", "preview": 3}, "preview"),
    ({"type": "subscribe", "maps": []}, "maps"),
    ({"type": "subscribe", "maps": [{"map": "diffuse"}] * 5}, "maps"),
    ({"type": "settings", "room": True}, "no room map"),
    ({"type": "settings", "room": "yes"}, "room"),
    ({"type": "settings", "added_weight": 1}, "no added maps"),
    ({"type": "settings", "added_constant": [1, 2]}, "added_constant"),
    ({"type": "settings", "added_constant": [1, float("nan"), 1]}, "added_constant"),
])
def test_bad_subscriptions_and_settings_close_the_client(server, message, reason):
    url, hub, _ = server
    with _ws(url) as bad:
        bad.send(json.dumps(message))
        with pytest.raises(ConnectionClosed) as closed:
            for _ in range(200):
                bad.recv(timeout=10)
        assert reason in closed.value.rcvd.reason, closed.value.rcvd.reason
    assert hub.preview_clients == 0 and hub.settings_record["added_constant"] == [0, 0, 0]


def test_export_zip_per_engine_holds_what_its_preset_takes(server):
    import io
    import zipfile

    from camlight import engines

    url, _, _ = server
    cube = {f"cube_{m}/{f}" for m in ("diffuse", "glossy") for f in
            ("px", "nx", "py", "ny", "pz", "nz")}
    latlong = {"latlong_diffuse.hdr", "latlong_glossy.hdr"}
    want = {"three": latlong | {c + ".hdr" for c in cube} | {"sh.json"},
            "filament": {c + ".exr" for c in cube} | {"sh.json"},
            "gltf": {"lights.gltf"},
            "blender": latlong | {"lights.gltf"},
            "babylon": latlong,
            "godot": latlong,
            "unity": latlong | {c + ".exr" for c in cube} | {"sh.json"},
            "unity-hdrp": latlong | {c + ".exr" for c in cube},
            "unreal": {"sh.json"}}
    assert set(want) == set(engines.ENGINES)
    for name, files in want.items():
        r = httpx.get(f"{url}/export/{name}.zip")
        assert r.status_code == 200 and r.headers["content-type"] == "application/zip"
        z = zipfile.ZipFile(io.BytesIO(r.content))
        assert set(z.namelist()) == files | {"lights.json", "manifest.json"}, name
        manifest = json.loads(z.read("manifest.json"))
        assert manifest["engine"]["engine"] == name
        lights = json.loads(z.read("lights.json"))
        rgb = np.asarray(lights["dominant"]["rgb"])
        np.testing.assert_allclose(lights["dominant"]["lux"],
                                   engines.get_engine(name).lux_per_unit * rgb,
                                   rtol=1e-12)  # one float64 product
        if "lights.gltf" in files:  # glTF's axes are camlight's; 683 lux per unit
            doc = json.loads(z.read("lights.gltf"))
            light = doc["extensions"]["KHR_lights_punctual"]["lights"][0]
            assert light["type"] == "directional"
            assert light["intensity"] == pytest.approx(683 * rgb.max(), rel=F64_CHAIN_RTOL)
        # each file's own loader, not the preset's whole sentence (the lat-long is not for the
        # cube loader)
        preset = engines.get_engine(name)
        for file, words in manifest["files"].items():
            if file.startswith("latlong_"):
                assert preset.how_to_load("latlong") in words
            if file.startswith("cube_"):
                assert preset.how_to_load("cube-faces") in words
        if name == "unity":  # Unity's own layouts beside the coefficients
            sh = json.loads(z.read("sh.json"))
            assert set(sh["shader_constants"]) == {f"unity_SH{k}" for k in (
                "Ar", "Ag", "Ab", "Br", "Bg", "Bb", "C")}
            np.testing.assert_allclose(np.asarray(sh["SphericalHarmonicsL2"]).T,
                                       sh["coefficients"], rtol=0, atol=JSON_ATOL)
        if name == "three":
            head = z.read("latlong_glossy.hdr")[:200]
            assert head.startswith(b"#?") and b"-Y 64 +X 128" in head
    assert httpx.get(f"{url}/export/unknown.zip").status_code == 404
    assert httpx.get(f"{url}/export/three.tar").status_code == 404


def test_serve_room_and_added_maps_from_the_command_line(tmp_path):
    """`camlight serve --room ROOM.exr --add-map MAP` starts with the room filling the unseen
    directions and the map added (what /healthz reports), as the studio's controls show."""
    import os
    import subprocess
    import sys

    from camlight.camera import Camera
    from camlight.io import write_hdr_image
    from camlight.room.roommap import RoomMap

    RoomMap(np.full((16, 32, 3), 0.3, np.float32), np.ones((16, 32), np.float32),
            Camera.from_degrees(160, 120, 62, 48)).save(tmp_path / "room.exr")
    write_hdr_image(tmp_path / "lamp.exr", np.full((16, 32, 3), 0.1, np.float32))
    proc = subprocess.Popen(
        [sys.executable, "-m", "camlight", "serve", "--port", "0", "--resolution", "160x120",
         "--size", "16", "--angular-size", "64", "--room", str(tmp_path / "room.exr"),
         "--add-map", str(tmp_path / "lamp.exr"), "--add-weights", "2"],
        stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        line = proc.stderr.readline()
        assert "http://127.0.0.1:" in line, line
        url = line.split("-> ")[1].split("/ ")[0]
        deadline = time.monotonic() + 60
        while True:
            assert time.monotonic() < deadline and proc.poll() is None
            try:
                health = httpx.get(f"{url}/healthz").json()
            except httpx.HTTPError:
                health = {"frames": 0}
            if health["frames"] >= 1:
                break
            time.sleep(0.1)
        settings = health["settings"]
        assert settings["room"] and settings["room_available"]
        assert settings["added_maps"] == 1 and settings["added_weight"] == 1.0
        # the added map (0.1 x weight 2, a constant) is in every estimate: L00 >= 2 sqrt(pi) 0.2
        rec = httpx.get(f"{url}/latest.json").json()
        assert rec["sh_radiance"][0][0] > 2 * np.sqrt(np.pi) * 0.2
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def test_a_settings_change_does_not_stall_the_stream(server):
    """The live loop restarts with new settings on the same source: the frames' clock starts
    again, so a simulated webcam (or a video) paced in real time goes on at once rather than
    waiting as long as it had already run."""
    url, hub, _ = server
    wait_for_frames(hub, 60)  # the source has run for a while
    with _ws(url) as ws:
        ws.send(json.dumps({"type": "settings", "smoothing_half_life_s": 0.2}))
        deadline = time.monotonic() + 30
        while hub.settings_record["smoothing_half_life_s"] != 0.2:
            assert time.monotonic() < deadline
            time.sleep(0.01)
        frames = hub.frames
        wait_for_frames(hub, frames + 3, timeout=30)
        record = hub.snapshot().record
        ws.send(json.dumps({"type": "settings", "smoothing_half_life_s": 0.1}))
    # the restarted loop's clock began at its first frame, not at the source's first
    assert record["frame"] >= 60
    assert record["time_s"] < 0.5 * record["frame"] / 30.0, record


def test_streamed_maps_have_no_dark_spot_behind_the_display():
    """An estimate's angular maps are 0 outside their disc; an engine's lat-long looked up
    bilinearly near -z (the rim) read those zeros (a dark spot behind the display). The server
    hands out maps whose corners repeat the rim: a map constant on the disc stays constant."""
    from camlight import engines
    from camlight.envmap import EnvMap, sample_image
    from camlight.projections import get_projection
    from camlight.engines import rim_extended

    for n in (16, 32, 33, 64):
        _, valid = get_projection("angular").pixel_directions(n, n)
        disc = np.repeat(valid[..., None], 3, -1).astype(np.float32) * 0.7
        if n in (32, 64):  # where pixel centres fall next to -z: the spot, read plainly
            three = engines.get_engine("three")
            dirs = engines._invert_uv(three, n, 2 * n) @ np.linalg.inv(three.matrix).T
            assert sample_image(disc, get_projection("angular"), dirs).min() < 0.69
        # camlight export's engine maps read the rim too (engines._lookup), not only the server's
        for name in ("three", "blender"):
            ll = engines.engine_latlong(EnvMap(disc, "angular"), engines.get_engine(name), n)
            np.testing.assert_allclose(ll, 0.7, rtol=F32_RTOL)
        extended = rim_extended(disc)
        np.testing.assert_array_equal(extended[valid], disc[valid])  # the disc is untouched
        for name in ("three", "blender", "unity"):
            ll = engines.engine_latlong(EnvMap(extended, "angular"), engines.get_engine(name), n)
            np.testing.assert_allclose(ll, 0.7, rtol=F32_RTOL)
        faces = engines.engine_cube_faces(EnvMap(extended, "angular"),
                                          engines.get_engine("filament"), n // 2)
        np.testing.assert_allclose(np.stack(list(faces.values())), 0.7, rtol=F32_RTOL)


def test_the_hub_runs_its_live_loop_one_thread_per_call():
    """The hub's thread (the one that runs the live loop, not the server's) has OpenCV and
    BLAS on one thread each, as `camlight live` does; they are put back when the hub stops."""
    import asyncio

    import cv2
    from threadpoolctl import threadpool_info

    from camlight.pipeline import Pipeline
    from camlight.serve.hub import Hub
    from camlight.sources import open_source
    from serve_support import server_settings, source_options

    def blas_threads():
        return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}

    seen = []

    def decorate(record):  # called on the hub's thread, for every frame
        seen.append((cv2.getNumThreads(), blas_threads()))
        return record

    before = (cv2.getNumThreads(), blas_threads())
    options = source_options()
    src = open_source("sim:demo", options)
    hub = Hub(src, Pipeline(options.camera(src.width, src.height), server_settings()), 0.1,
              decorate=decorate)
    loop = asyncio.new_event_loop()
    try:
        hub.start(loop)
        deadline = time.monotonic() + 60
        while len(seen) < 3 and time.monotonic() < deadline and not hub.finished.is_set():
            time.sleep(0.05)
        hub.stop()
    finally:
        loop.close()
    assert hub.error is None and len(seen) >= 3
    assert all(cv == 1 and b == {1} for cv, b in seen), seen
    assert (cv2.getNumThreads(), blas_threads()) == before


def test_capabilities_are_the_export_registry(server):
    """/capabilities serves camlight.export.formats.capabilities() and the fills: what the
    studio builds its export buttons (one per engine preset) and its extrapolation menu from."""
    from camlight import engines
    from camlight.export.formats import capabilities
    from camlight.extrapolation import EXTRAPOLATIONS, FILLS

    url, _, _ = server
    r = httpx.get(f"{url}/capabilities")
    assert r.status_code == 200
    assert r.json() == json.loads(json.dumps({**capabilities(), "fills": [
        {"name": name, "parameter": FILLS[name].parameter, "prefill": FILLS[name].prefill}
        for name in EXTRAPOLATIONS]}))
    assert [e["name"] for e in r.json()["engines"]] == list(engines.ENGINES)
    assert [f["name"] for f in r.json()["fills"]] == list(EXTRAPOLATIONS)
