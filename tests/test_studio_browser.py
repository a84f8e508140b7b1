"""The studio page of `camlight serve` in headless Chromium: estimates arrive over the
WebSocket and light a model (pixels asserted), and the browser's own camera (chromium's fake
device) feeds the server's pipeline."""

from __future__ import annotations

import time

import cv2
import numpy as np

from browser_support import FAKE_CAMERA_ARGS, browser
from serve_support import running_server, wait_for_frames
from tolerances import BACKGROUND_CODES_ATOL


def _canvas(page) -> np.ndarray:
    png = page.locator("#view").screenshot(timeout=120_000)
    return cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)[..., ::-1]


def test_studio_page_lights_a_model_with_the_live_estimates():
    with running_server() as (url, hub), browser() as b:
        wait_for_frames(hub)
        page = b.new_page(viewport={"width": 800, "height": 600})
        errors = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(f"{url}/", wait_until="commit")
        page.wait_for_function("window.camlightStudio && window.camlightStudio.estimates >= 3",
                               timeout=120_000)
        image = _canvas(page).astype(np.float64)
        state = page.evaluate("window.camlightStudio.last")
    assert not errors, errors
    h, w = image.shape[:2]
    background = image[: h // 10, : w // 10].reshape(-1, 3).mean(axis=0)
    model = image[h // 2 - 20: h // 2 + 20, w // 2 - 60: w // 2 + 60].reshape(-1, 3)
    # the background is the page's 0x202020; the knot, black until the first estimate, is lit
    np.testing.assert_allclose(background, 32, atol=BACKGROUND_CODES_ATOL)
    lit = model.max(axis=1) > 80
    assert lit.mean() > 0.2, lit.mean()
    assert np.ptp(model.mean(axis=1)) > 40  # shaded, not a flat fill
    assert np.asarray(state["sh_radiance"]).shape == (9, 3)


def test_browser_camera_frames_feed_the_server():
    with running_server("browser") as (url, hub), browser(FAKE_CAMERA_ARGS) as b:
        context = b.new_context()
        context.grant_permissions(["camera"])
        page = context.new_page()
        page.goto(f"{url}/?camera=1", wait_until="commit")
        page.wait_for_function("window.camlightStudio && window.camlightStudio.framesSent >= 3",
                               timeout=120_000)
        wait_for_frames(hub, 3)
        page.wait_for_function("window.camlightStudio.estimates >= 2", timeout=120_000)
        error = page.evaluate("window.camlightStudio.error")
    assert error is None
    assert hub.source.received >= 3
    assert "browser camera" in hub.source.describe()


def test_threejs_example_connects_to_the_stream(tmp_path):
    """examples/threejs/index.html, served from its own origin as its README says."""
    from browser_support import static_server
    from conftest import ROOT

    example = ROOT / "examples" / "threejs"
    with static_server(example) as page_url:
        with running_server(allowed_origins=(page_url,)) as (url, hub), browser() as b:
            wait_for_frames(hub)
            page = b.new_page(viewport={"width": 320, "height": 240})  # SwiftShader: keep it small
            errors = []
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            host = url.removeprefix("http://")
            # the page imports three.js from the camlight server: point it at this test's port
            page.route("http://127.0.0.1:8765/**", lambda route: route.continue_(
                url=route.request.url.replace("127.0.0.1:8765", host)))
            # one PMREM update in ten seconds: SwiftShader takes about a second for each
            page.goto(f"{page_url}/index.html?server={host}&environmentRate=0.1",
                      wait_until="commit")
            page.wait_for_function("window.camlightExample && window.camlightExample.estimates"
                                   " >= 3", timeout=120_000)
            png = page.screenshot(timeout=120_000)
    assert not errors, errors
    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    h, w = image.shape[:2]
    assert image[h // 2 - 10: h // 2 + 10, w // 2 - 10: w // 2 + 10].mean() > 40  # lit sphere


def test_the_studio_page_writes_snapshots_and_a_foreign_page_cannot(tmp_path):
    """The studio's own snapshot button works (a JSON POST from the server's page); a page of
    another origin, in the same browser, gets nothing from the stream and writes nothing:
    its WebSocket is refused, its text/plain POST (sent without a preflight) is refused, its
    JSON POST fails the preflight, and its fetch of /latest.json is not readable."""
    from browser_support import static_server

    snaps = tmp_path / "snapshots"
    snaps.mkdir()
    site = tmp_path / "site"
    site.mkdir()
    (site / "attack.html").write_text("""<!doctype html><script>
const server = new URLSearchParams(location.search).get('server');
window.result = {messages: 0};
(async () => {
  const ws = new WebSocket(`ws://${server}/ws`);
  ws.onmessage = () => { window.result.messages += 1; };
  const closed = new Promise(done => { ws.onclose = done; ws.onerror = done; });
  try { await fetch(`http://${server}/snapshot`, {method: 'POST', mode: 'no-cors',
          headers: {'Content-Type': 'text/plain'}, body: '{}'}); } catch (e) {}
  try { await fetch(`http://${server}/snapshot`, {method: 'POST',
          headers: {'Content-Type': 'application/json'}, body: '{}'});
        window.result.json_post = 'answered'; } catch (e) { window.result.json_post = 'failed'; }
  try { await (await fetch(`http://${server}/latest.json`)).json();
        window.result.read = 'read'; } catch (e) { window.result.read = 'failed'; }
  await closed;
  await new Promise(done => setTimeout(done, 1000));
  window.result.done = true;
})();
</script>""")
    with running_server(snapshot_dir=snaps) as (url, hub), browser() as b, \
            static_server(site) as other:
        wait_for_frames(hub)
        page = b.new_page(viewport={"width": 320, "height": 240})
        page.goto(f"{url}/", wait_until="commit")
        page.wait_for_function("window.camlightStudio && window.camlightStudio.estimates >= 1",
                               timeout=120_000)
        page.click("#snapshot")
        deadline = time.monotonic() + 60
        while not list(snaps.glob("*/estimate.json")):  # the status line moves on at once
            assert time.monotonic() < deadline, "the studio's snapshot was not written"
            time.sleep(0.1)
        written = sorted(snaps.iterdir())
        attacker = b.new_page()
        attacker.goto(f"{other}/attack.html?server={url.removeprefix('http://')}")
        attacker.wait_for_function("window.result && window.result.done", timeout=60_000)
        result = attacker.evaluate("window.result")
        after = sorted(snaps.iterdir())
    assert len(written) == 1
    assert (written[0] / "estimate.json").is_file()
    assert result == {"messages": 0, "json_post": "failed", "read": "failed", "done": True}
    assert after == written  # the foreign page wrote nothing
