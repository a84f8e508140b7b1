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


def _ws(url: str, **kw):
    return ws_client.connect(url.replace("http://", "ws://") + "/ws", open_timeout=10, **kw)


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
    np.testing.assert_allclose(rec["engine"]["sh"], rec["sh_radiance"], atol=1e-6)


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
    res = httpx.post(f"{url}/snapshot").json()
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
