"""Who may talk to `camlight serve` (camlight.serve.guard), over a real uvicorn server: the
Host x Origin x method matrix for every route, DNS rebinding, cross-site writes, the
WebSocket's handshake and settings, and the server's bounded cost (map caps, one map per
estimate whoever asks, idle connections closed)."""

from __future__ import annotations

import json
import logging
import socket
import time

import pytest

from serve_support import running_server, wait_for_frames

httpx = pytest.importorskip("httpx")
ws_client = pytest.importorskip("websockets.sync.client")
from websockets.exceptions import ConnectionClosed, InvalidStatus  # noqa: E402

#: (method, path) of every HTTP route (and the static folder)
ROUTES = [("GET", "/"), ("GET", "/latest.json"), ("GET", "/healthz"),
          ("GET", "/maps/diffuse.png?size=8"), ("GET", "/export/three.zip"),
          ("GET", "/static/studio.html"), ("GET", "/capabilities"),
          ("GET", "/client/camlight-three.js"), ("POST", "/snapshot")]
JSON = {"Content-Type": "application/json"}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    snaps = tmp_path_factory.mktemp("snapshots")
    with running_server(snapshot_dir=snaps, allowed_hosts=("studio.lan",),
                        allowed_origins=("https://tools.example",)) as (url, hub):
        wait_for_frames(hub, 2)
        yield url, hub, snaps, int(url.rsplit(":", 1)[1])


def _request(url, method, path, headers):
    return httpx.request(method, url + path, headers=headers,
                         content=b"{}" if method == "POST" else None, timeout=30)


def _good_hosts(port):
    return [f"127.0.0.1:{port}", f"localhost:{port}", f"[::1]:{port}", f"LocalHost:{port}",
            f"studio.lan:{port}"]


def _bad_hosts(port):
    return [f"evil.example:{port}", f"127.0.0.1.evil.example:{port}", f"localhost:{port + 1}",
            "localhost", f"studio.lan.evil:{port}", f"127.0.0.1:{port}@evil.example",
            f"[::1:{port}", "", f"127.0.0.2:{port}"]


@pytest.mark.parametrize("method,path", ROUTES)
def test_every_route_answers_its_own_hosts_and_pages(server, method, path):
    url, _, snaps, port = server
    before = len(list(snaps.iterdir()))
    for host in _good_hosts(port):
        origin = f"http://{host.lower()}"
        r = _request(url, method, path, {"Host": host, "Origin": origin, **JSON})
        assert r.status_code == 200, (host, r.status_code, r.text[:200])
    # a client that is no browser (no Origin) may read
    if method == "GET":
        assert _request(url, method, path, {}).status_code == 200
    else:
        assert len(list(snaps.iterdir())) == before + len(_good_hosts(port))


@pytest.mark.parametrize("method,path", ROUTES)
def test_every_route_refuses_foreign_hosts_rebinding_and_foreign_pages(server, method, path):
    url, _, snaps, port = server
    before = sorted(snaps.iterdir())
    tried = []
    for host in _bad_hosts(port):
        tried.append({"Host": host, **JSON})
        # DNS rebinding: the page's own name, pointed at 127.0.0.1, in both headers
        tried.append({"Host": host, "Origin": f"http://{host}", **JSON})
    for origin in ("http://evil.example", f"http://evil.example:{port}", "null",
                   f"http://localhost:{port + 1}", f"https://localhost:{port}.evil.example",
                   f"http://127.0.0.1:{port}/path", "file://", f"ws://127.0.0.1:{port}"):
        tried.append({"Host": f"127.0.0.1:{port}", "Origin": origin, **JSON})
    for headers in tried:
        r = _request(url, method, path, headers)
        assert r.status_code == 403, (headers, r.status_code)
        reason = r.json()["error"]
        assert "\n" not in reason and ("host" in reason or "origin" in reason), reason
        assert "sh_radiance" not in r.text and b"PK" not in r.content[:2]
    assert sorted(snaps.iterdir()) == before  # nothing written


def test_a_rebinding_page_gets_no_camera_frame_over_the_websocket(server):
    url, hub, _, port = server
    sent = hub.preview_sent
    for host, origin in ((f"evil.example:{port}", f"http://evil.example:{port}"),
                         (f"127.0.0.1:{port}", "http://evil.example"),
                         (f"127.0.0.1:{port}", f"http://evil.example:{port}"),
                         (f"evil.example:{port}", None)):
        sock = socket.create_connection(("127.0.0.1", port))  # the name points here
        with pytest.raises(InvalidStatus) as refused:
            with ws_client.connect(f"ws://{host}/ws", sock=sock, origin=origin,
                                   open_timeout=10) as ws:
                ws.send(json.dumps({"type": "subscribe", "preview": {"width": 64}}))
                ws.recv(timeout=5)
        assert refused.value.response.status_code == 403
    assert hub.preview_sent == sent and hub.preview_clients == 0
    # the server's own page, and an added one, get the stream
    for origin in (url, f"http://localhost:{port}", "https://tools.example"):
        with ws_client.connect(f"ws://127.0.0.1:{port}/ws", origin=origin, open_timeout=10) as ws:
            assert "sh_radiance" in json.loads(ws.recv(timeout=10))


def test_cross_site_writes_are_refused(server):
    """A POST any page may send without a preflight (a form, text/plain) and a POST with no
    Origin are refused; the server's own page's JSON POST is not."""
    url, _, snaps, port = server
    own = {"Host": f"127.0.0.1:{port}", "Origin": url}
    before = sorted(snaps.iterdir())
    for headers in ({**own, "Content-Type": "text/plain"},
                    {**own, "Content-Type": "application/x-www-form-urlencoded"},
                    {**own, "Content-Type": "multipart/form-data; boundary=x"},
                    {**own},
                    {"Content-Type": "application/json"},  # no Origin
                    {"Origin": "http://evil.example", "Content-Type": "application/json"},
                    {"Origin": "http://evil.example", "Content-Type": "text/plain"}):
        r = httpx.post(f"{url}/snapshot", headers=headers, content=b"{}")
        assert r.status_code == 403, (headers, r.status_code)
        assert "\n" not in r.json()["error"]
    assert sorted(snaps.iterdir()) == before
    r = httpx.post(f"{url}/snapshot", headers={**own, **JSON}, content=b"{}")
    assert r.status_code == 200 and len(list(snaps.iterdir())) == len(before) + 1


def test_an_added_origin_gets_cors_and_its_preflight(server):
    url, _, snaps, port = server
    page = "https://tools.example"
    pre = httpx.options(f"{url}/snapshot", headers={
        "Origin": page, "Access-Control-Request-Method": "POST",
        "Access-Control-Request-Headers": "content-type"})
    assert pre.status_code == 204
    assert pre.headers["access-control-allow-origin"] == page
    assert "content-type" in pre.headers["access-control-allow-headers"].lower()
    r = httpx.post(f"{url}/snapshot", headers={"Origin": page, **JSON}, content=b"{}")
    assert r.status_code == 200 and r.headers["access-control-allow-origin"] == page
    assert httpx.get(f"{url}/latest.json", headers={"Origin": page}).headers[
        "access-control-allow-origin"] == page
    # a foreign page's preflight is refused, and the server's own page needs no CORS
    assert httpx.options(f"{url}/snapshot", headers={
        "Origin": "http://evil.example", "Access-Control-Request-Method": "POST"}
    ).status_code == 403
    assert "access-control-allow-origin" not in httpx.get(
        f"{url}/latest.json", headers={"Origin": url}).headers


def test_settings_need_a_page_and_watching_does_not(server):
    """A client with no Origin (no browser) may watch the stream but not change the pipeline;
    the page's own settings message goes through."""
    url, hub, _, port = server
    ws_url = f"ws://127.0.0.1:{port}/ws"
    with ws_client.connect(ws_url, origin=None, open_timeout=10) as ws:
        assert "sh_radiance" in json.loads(ws.recv(timeout=10))
        ws.send(json.dumps({"type": "subscribe", "rate": 5}))
        ws.recv(timeout=10)
        ws.send(json.dumps({"type": "settings", "smoothing_half_life_s": 0.3}))
        with pytest.raises(ConnectionClosed) as closed:
            for _ in range(200):
                ws.recv(timeout=10)
        assert closed.value.rcvd.code == 1008 and "Origin" in closed.value.rcvd.reason
    assert hub.settings_record["smoothing_half_life_s"] == 0.1
    with ws_client.connect(ws_url, origin=url, open_timeout=10) as ws:
        ws.send(json.dumps({"type": "settings", "smoothing_half_life_s": 0.1}))
        ws.recv(timeout=10)


def test_a_request_without_a_host_header_is_refused(server):
    _, _, _, port = server
    for request in (b"GET /latest.json HTTP/1.0\r\n\r\n",
                    b"GET /latest.json HTTP/1.0\r\nHost: evil.example\r\n\r\n"):
        with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
            s.sendall(request)
            answer = b""
            while chunk := s.recv(65536):
                answer += chunk
        assert answer.startswith(b"HTTP/1.1 403"), answer[:80]


def test_wildcard_binds_take_ip_literals_not_names():
    from camlight.serve.guard import RequestPolicy

    wide = RequestPolicy.make("0.0.0.0")
    assert wide.host_header_ok("192.168.1.4:8765", 8765)
    assert wide.host_header_ok("[fe80::1]:8765", 8765)
    assert not wide.host_header_ok("evil.example:8765", 8765)
    assert not wide.host_header_ok("192.168.1.4:8766", 8765)
    assert wide.origin_ok("http://192.168.1.4:8765", 8765)
    assert not wide.origin_ok("http://evil.example:8765", 8765)
    named = RequestPolicy.make("192.168.1.4", allowed_hosts=("Studio.Lan",))
    assert named.host_header_ok("192.168.1.4:80", 80) and named.host_header_ok("studio.lan", 80)
    assert not named.host_header_ok("192.168.1.5:80", 80)
    forwarded = RequestPolicy.make(allowed_hosts=("localhost:9000",))  # docker -p 9000:8765
    assert forwarded.host_header_ok("localhost:9000", 8765)
    assert forwarded.origin_ok("http://localhost:9000", 8765)
    assert not forwarded.host_header_ok("localhost:9001", 8765)
    assert not forwarded.host_header_ok("evil.example:9000", 8765)
    with pytest.raises(ValueError):
        RequestPolicy.make(allowed_hosts=("http://studio.lan",))
    with pytest.raises(ValueError):
        RequestPolicy.make(allowed_origins=("tools.example",))


@pytest.mark.parametrize("argv,flag", [(["--allow-host", "http://x/"], "--allow-host"),
                                       (["--allow-host", ""], "--allow-host"),
                                       (["--allow-origin", "tools.example"], "--allow-origin"),
                                       (["--allow-origin", "null"], "--allow-origin")])
def test_bad_allow_flags_are_usage_errors(argv, flag, capsys):
    from camlight.cli import main

    assert main(["serve", "--port", "0", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and flag in err[0], err


# -- bounded cost ----------------------------------------------------------------------------

def test_map_sizes_are_capped_per_layout(server):
    from camlight.serve.app import MAX_MAP_SIZES

    url, _, _, _ = server
    r = httpx.get(f"{url}/maps/glossy.exr", params={"size": 512, "layout": "angular"})
    assert r.status_code == 400 and "1..64" in r.json()["error"]
    for layout, top in (("latlong", MAX_MAP_SIZES["latlong"]),
                        ("angular", MAX_MAP_SIZES["angular"])):
        assert httpx.get(f"{url}/maps/glossy.hdr", params={"size": top + 1, "layout": layout}
                         ).status_code == 400
    assert httpx.get(f"{url}/maps/glossy.hdr", params={"size": "1e9"}).status_code == 400
    for layout, top in MAX_MAP_SIZES.items():
        with ws_client.connect(url.replace("http", "ws") + "/ws", open_timeout=10) as ws:
            ws.send(json.dumps({"type": "subscribe", "maps": {"layout": layout,
                                                              "size": top + 1}}))
            with pytest.raises(ConnectionClosed) as closed:
                for _ in range(100):
                    ws.recv(timeout=10)
            assert closed.value.rcvd.code == 1008 and f"1..{top}" in closed.value.rcvd.reason


def _maps_made(url) -> int:
    return httpx.get(f"{url}/healthz").json()["maps_made"]


def test_a_map_is_made_once_per_estimate_whoever_asks(server):
    """Three clients subscribed to the same map, and /maps asked for one by ten requests at
    once: the server makes each map once per estimate, not once per client or request."""
    from concurrent.futures import ThreadPoolExecutor

    url, hub, _, _ = server
    sub = {"type": "subscribe", "maps": {"map": "glossy", "layout": "cube", "size": 24}}
    made, version = _maps_made(url), hub.snapshot().version
    received = 0
    with ws_client.connect(url.replace("http", "ws") + "/ws", open_timeout=10) as a, \
            ws_client.connect(url.replace("http", "ws") + "/ws", open_timeout=10) as b, \
            ws_client.connect(url.replace("http", "ws") + "/ws", open_timeout=10) as c:
        for ws in (a, b, c):
            ws.send(json.dumps(sub))
        for ws in (a, b, c):
            got = 0
            while got < 15:
                m = ws.recv(timeout=10)
                if isinstance(m, str) and json.loads(m).get("type") == "maps":
                    got += 1
            received += got
    time.sleep(0.5)  # the senders' last maps
    passed = hub.snapshot().version - version + 1
    ws_made = _maps_made(url) - made
    assert received == 45 and ws_made <= passed, (ws_made, passed)

    made, version = _maps_made(url), hub.snapshot().version
    with ThreadPoolExecutor(10) as pool:
        codes = list(pool.map(lambda _: httpx.get(f"{url}/maps/glossy.hdr",
                                                  params={"size": 32}).status_code, range(10)))
    passed = hub.snapshot().version - version + 1
    http_made = _maps_made(url) - made  # a map and its file per estimate
    assert codes == [200] * 10 and http_made <= 2 * min(passed, 10), (http_made, passed)
    assert http_made < 20


def test_idle_connections_are_closed(server):
    from camlight.serve.app import IDLE_TIMEOUT_S

    _, _, _, port = server
    socks = [socket.create_connection(("127.0.0.1", port), timeout=IDLE_TIMEOUT_S * 6)
             for _ in range(20)]
    try:
        for s in socks:  # a connection that never sends a byte is closed by the server
            assert s.recv(1) == b""
    finally:
        for s in socks:
            s.close()


def test_a_client_that_stops_reading_leaves_no_traceback_in_the_log():
    """The keep-alive ping and a send waiting on a client that stopped reading both wait for
    the socket's drain: the websockets library allowed one waiter and logged 'keepalive ping
    failed' with an AssertionError traceback."""
    records = []

    class Keep(logging.Handler):
        def emit(self, record):
            records.append(record)

    handler = Keep(level=logging.DEBUG)
    log = logging.getLogger("uvicorn.error")
    # the first ping a second after connecting: the sender waits on the drain by then
    with running_server(ws_ping_interval_s=1.0) as (url, hub):
        log.addHandler(handler)  # after uvicorn's logging set-up, which resets the handlers
        try:
            wait_for_frames(hub, 1)
            sock = socket.socket()
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 12)
            sock.connect(("127.0.0.1", int(url.rsplit(":", 1)[1])))
            with ws_client.connect(url.replace("http", "ws") + "/ws", sock=sock, max_queue=1,
                                   open_timeout=10, ping_interval=None) as ws:
                ws.send(json.dumps({"type": "subscribe", "maps": {
                    "map": "glossy", "layout": "cube", "size": 64}}))
                ws.recv(timeout=10)
                frames = hub.frames
                wait_for_frames(hub, frames + 60)  # two seconds: a ping while the sender waits
        finally:
            log.removeHandler(handler)
    failed = [r for r in records if r.exc_info or "keepalive" in r.getMessage()]
    assert not failed, [(r.getMessage(), r.exc_info) for r in failed]


def test_a_snapshot_on_a_full_disk_is_one_line_and_leaves_nothing(tmp_path):
    """POST /snapshot on a disk that is full (a real tmpfs, ENOSPC): 507 with one line, no
    traceback in the server's log, nothing half-written; the server goes on."""
    from disk_support import filled, small_disk

    records = []

    class Keep(logging.Handler):
        def emit(self, record):
            records.append(record)

    with small_disk(tmp_path / "disk", 1 << 20) as disk:
        snaps = disk / "snaps"
        snaps.mkdir()
        filled(disk, 8192)
        with running_server(snapshot_dir=snaps) as (url, hub):
            handler = Keep(level=logging.DEBUG)
            logging.getLogger("uvicorn.error").addHandler(handler)
            try:
                wait_for_frames(hub, 1)
                r = httpx.post(f"{url}/snapshot", headers={"Origin": url, **JSON},
                               content=b"{}")
                later = httpx.get(f"{url}/latest.json")
            finally:
                logging.getLogger("uvicorn.error").removeHandler(handler)
            left = sorted(p.name for p in snaps.rglob("*"))
    assert r.status_code == 507, (r.status_code, r.text)
    error = r.json()["error"]
    assert "\n" not in error and "space" in error.lower(), error
    assert ".camlight-tmp" not in error
    assert left == [], left
    assert not [rec for rec in records if rec.exc_info or rec.levelno >= logging.ERROR]
    assert later.status_code == 200


@pytest.mark.parametrize("text", ["[" * 100_000,
                                  '{"type": "subscribe", "maps": ' + "[" * 50 + "]" * 50 + "}",
                                  '{"a":' * 100_000 + "1" + "}" * 100_000])
def test_a_deeply_nested_message_closes_that_client_with_1008(server, text):
    """Python's JSON decoder answers 100k levels with RecursionError: the client is closed
    with 1008 and a reason (not dropped with 1006), and the others go on."""
    url, hub, _, _ = server
    with ws_client.connect(url.replace("http", "ws") + "/ws", open_timeout=10,
                           max_size=None) as good, \
            ws_client.connect(url.replace("http", "ws") + "/ws", open_timeout=10) as bad:
        good.recv(timeout=10)
        bad.send(text)
        with pytest.raises(ConnectionClosed) as closed:
            for _ in range(200):
                bad.recv(timeout=10)
        assert closed.value.rcvd is not None, "dropped without a close frame (1006)"
        assert closed.value.rcvd.code == 1008 and "deep" in closed.value.rcvd.reason
        frames = hub.frames
        assert "sh_radiance" in good.recv(timeout=10)
        wait_for_frames(hub, frames + 2)
