"""The studio's panels in headless Chromium, against what the library computes for the same
frame: the diffuse and glossy maps, the camera frame and mirror ball (sent only while the page
asks), the room toggle, the added maps and the export buttons.

One server and one page for the module (the tests run in order on them). The server runs
without smoothing, so every estimate is exactly the library's for its frame: the simulated
webcam's frame n is a function of n alone."""

from __future__ import annotations

import base64
import json
import time

import cv2
import numpy as np
import pytest
from browser_support import browser

from camlight.engines import ENGINES
from camlight.extrapolation import EXTRAPOLATIONS, FILLS
from conftest import envmap_path
from serve_support import (
    running_server,
    server_settings,
    source_options,
    wait_for_frames,
)
from tolerances import (BACKGROUND_CODES_ATOL, PANEL_CODES_ATOL, RECORD_SH_ADDED_ATOL,
                        RECORD_SH_ATOL)

httpx = pytest.importorskip("httpx")

#: the studio's export buttons come from the registry (/capabilities): one per preset
ENGINE_NAMES = tuple(ENGINES)


def _room():
    from camlight.camera import Camera
    from camlight.io import read_hdr_image
    from camlight.room.roommap import RoomMap

    # another room than the simulated webcam's (the lobby, not the apartment): the fill differs
    lobby = cv2.resize(read_hdr_image(envmap_path("pmndrs_lobby")), (64, 32),
                       interpolation=cv2.INTER_AREA)
    return RoomMap(lobby, np.ones((32, 64), np.float32), Camera.from_degrees(160, 120, 62, 48))


def _lamp():
    from camlight.envmap import EnvMap

    lamp = np.zeros((16, 32, 3), np.float32)
    lamp[3:5, 20:22] = (40.0, 30.0, 20.0)  # a warm lamp up and to one side
    return EnvMap(lamp, "latlong")


class Reference:
    """The library's estimate for frame n of the same simulated webcam, with or without the
    room, with the server's added map (the lamp: weight 1 until the page changes it, as
    `serve --add-map` starts)."""

    def __init__(self, room, lamp):
        from camlight.pipeline import Pipeline
        from camlight.sources import open_source

        options = source_options()
        self.source = open_source("sim:demo", options)
        camera = options.camera(160, 120)
        self.pipelines = {True: Pipeline(camera, server_settings(room)),
                          False: Pipeline(camera, server_settings())}
        self.lamp = lamp
        self.additions = {}

    def frame(self, index: int):
        self.source.index = index
        return self.source.read()

    def estimate(self, index: int, room: bool, lamp_weight: float = 1.0):
        from camlight.combine import live_addition

        est = self.pipelines[room].process(self.frame(index).linear, maps_only=True)
        if lamp_weight:
            if lamp_weight not in self.additions:  # filtered exactly: a second, once
                self.additions[lamp_weight] = live_addition([self.lamp], [lamp_weight], [0.0],
                                                            32, 32.0)
            est = self.additions[lamp_weight](est)
        return est


@pytest.fixture(scope="module")
def studio():
    room, lamp = _room(), _lamp()
    with running_server(room=room, added_maps=(lamp,), smooth=0.0) as (url, hub), \
            browser() as b:
        wait_for_frames(hub)
        page = b.new_page(viewport={"width": 960, "height": 560}, accept_downloads=True)
        errors = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(f"{url}/?spin=0", wait_until="commit")
        page.wait_for_function("window.camlightStudio && window.camlightStudio.estimates >= 3"
                               " && window.camlightStudio.environments >= 1"
                               " && window.camlightStudio.settings", timeout=120_000)
        yield page, url, hub, Reference(room, lamp)
        assert not errors, errors


def _png(data_url: str) -> np.ndarray:
    raw = base64.b64decode(data_url.split(",", 1)[1])
    return cv2.imdecode(np.frombuffer(raw, np.uint8), cv2.IMREAD_COLOR)[..., ::-1].astype(float)


def _panel(page, name: str, kind: str = "mapFrame") -> tuple[np.ndarray, int | None]:
    """A panel's pixels and the frame they show, read together."""
    got = page.evaluate(f"""(() => ({{png: document.getElementById('{name}').toDataURL(),
        frame: window.camlightStudio.{kind}['{name}' === 'ball' ? 'mirror_ball' : '{name}']}}))()""")
    return _png(got["png"]), got["frame"]


def _view(page) -> np.ndarray:
    return _png(page.evaluate("document.getElementById('view').toDataURL()"))


def _wait(predicate, what: str, timeout: float = 60.0):
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


def _latest(url: str) -> dict:
    return httpx.get(f"{url}/latest.json").json()


def _health(url: str) -> dict:
    return httpx.get(f"{url}/healthz").json()


def _map_pixels(estimate, which: str, size: int) -> np.ndarray:
    """What the page draws for a map: the three.js preset's lat-long, float16, sRGB at the
    camera's exposure (the exposure slider at its default)."""
    from camlight import engines
    from camlight.colour import to_preview
    from camlight.serve.hub import estimate_maps

    latlong = engines.engine_latlong(estimate_maps(estimate, which), engines.get_engine("three"),
                                     size)
    return to_preview(latlong.astype(np.float16).astype(np.float32)).astype(float)


def _placeholder(image: np.ndarray) -> bool:
    # the page's dark fill and grey caption: nothing of a camera picture
    return image.max() <= 0x55 + 2 and image.mean() < 40


def test_panels_show_the_estimates_maps_and_no_camera_until_asked(studio):
    page, _, hub, ref = studio
    start = hub.frames
    page.wait_for_function("window.camlightStudio.maps.glossy >= 3", timeout=60_000)
    wait_for_frames(hub, start + 10)
    # the page has not asked for the preview: none was sent, no frame is kept
    assert hub.preview_sent == 0 and hub.frames_kept == 0 and hub.preview_clients == 0
    assert page.evaluate("window.camlightStudio.previews") == {"frame": 0, "mirror_ball": 0}
    for name in ("frame", "ball"):
        assert _placeholder(_panel(page, name, "previewFrame")[0]), name
    # the diffuse and glossy panels: the library's maps of the frame they show (room on)
    for name, size in (("diffuse", 32), ("glossy", 64)):
        image, frame = _panel(page, name)
        assert image.shape == (size, 2 * size, 3)
        want = _map_pixels(ref.estimate(frame, room=True), name, size)
        assert np.abs(image - want).max() <= PANEL_CODES_ATOL, name
        assert image.std() > 5, name  # not a flat fill
    # the model and the chrome ball are lit; the background is the page's 0x202020
    view = _view(page)
    h, w = view.shape[:2]
    np.testing.assert_allclose(view[: h // 10, : w // 10].reshape(-1, 3).mean(0), 32,
                               atol=BACKGROUND_CODES_ATOL)
    assert (view[h // 2 - 20: h // 2 + 20, w // 2 - 60: w // 2 + 60].max(-1) > 80).mean() > 0.2
    ball = view[int(h * 0.80): int(h * 0.90), int(w * 0.86): int(w * 0.94)]
    assert ball.std() > 5 and ball.mean() > 40  # the glossy map, reflected


def test_camera_preview_only_while_the_page_asks(studio):
    page, _, hub, ref = studio
    _click(page, "#preview", True)
    page.wait_for_function("window.camlightStudio.previews.frame >= 3 && "
                           "window.camlightStudio.previews.mirror_ball >= 3", timeout=60_000)
    assert hub.preview_clients == 1
    frame_img, index = _panel(page, "frame", "previewFrame")
    assert frame_img.shape == (120, 160, 3)
    want = ref.frame(index).codes.astype(float)  # the simulated webcam's frame, as delivered
    assert np.abs(frame_img - want).mean() < 5  # JPEG at quality 85
    ball, index = _panel(page, "ball", "previewFrame")
    assert ball.shape == (160, 160, 3)
    known = cv2.resize(ref.pipelines[True].known.astype(np.float32), (160, 160),
                       interpolation=cv2.INTER_AREA)
    # JPEG rings within an 8 x 8 block of the disc's edge: 7 pixels from the seen area at most
    seen = cv2.dilate(known, np.ones((15, 15), np.uint8)) > 0
    assert np.count_nonzero(~seen) > 2000  # most of the ball: the camera sees 7% of the room
    assert ball[~seen].max() < 16 and ball[known == 1].mean() > 30
    # the camera turns (10 degrees a second): the frame panel follows it
    page.wait_for_function(f"window.camlightStudio.previewFrame.frame >= {index + 30}",
                           timeout=60_000)
    later, later_index = _panel(page, "frame", "previewFrame")
    assert later_index > index and np.abs(later - frame_img).mean() > 3
    assert np.abs(later - ref.frame(later_index).codes).mean() < 5
    # asked no more: the server stops sending and keeps no frame; the panels go blank
    _click(page, "#preview", False)
    _wait(lambda: hub.preview_clients == 0, "the page to stop asking")
    sent = hub.preview_sent
    wait_for_frames(hub, hub.frames + 10)
    assert hub.preview_sent == sent and hub.frames_kept == 0
    for name in ("frame", "ball"):
        assert _placeholder(_panel(page, name, "previewFrame")[0]), name


def _sh(record) -> np.ndarray:
    return np.asarray(record["sh_radiance"])


def test_room_toggle_changes_the_estimate_as_the_library_does(studio):
    page, url, hub, ref = studio
    assert page.is_enabled("#room") and page.is_checked("#room")  # the server has --room
    rec = _latest(url)
    with_room = ref.estimate(rec["frame"], room=True).sh_radiance
    np.testing.assert_allclose(_sh(rec), with_room, atol=RECORD_SH_ATOL)
    without = ref.estimate(rec["frame"], room=False).sh_radiance
    assert np.abs(with_room - without).max() > 0.02  # the room's fill is not the prior's
    before, _ = _panel(page, "diffuse")

    _click(page, "#room", False)
    _wait(lambda: not _health(url)["settings"]["room"], "the room to be off")
    switched = hub.frames
    wait_for_frames(hub, switched + 2)
    rec = _latest(url)
    np.testing.assert_allclose(_sh(rec), ref.estimate(rec["frame"], room=False).sh_radiance,
                               atol=RECORD_SH_ATOL)
    page.wait_for_function(f"window.camlightStudio.mapFrame.diffuse > {rec['frame']}",
                           timeout=60_000)
    after, frame = _panel(page, "diffuse")
    np.testing.assert_allclose(after, _map_pixels(ref.estimate(frame, room=False), "diffuse",
                                                  32), atol=PANEL_CODES_ATOL)
    assert np.abs(after - before).mean() > 1  # the panel shows the change

    _click(page, "#room", True)
    _wait(lambda: _health(url)["settings"]["room"], "the room to be on again")
    wait_for_frames(hub, hub.frames + 2)
    rec = _latest(url)
    np.testing.assert_allclose(_sh(rec), ref.estimate(rec["frame"], room=True).sh_radiance,
                               atol=RECORD_SH_ATOL)


def _click(page, selector: str, checked: bool) -> None:
    """Tick or untick a checkbox as a click does (its change event). Not Playwright's click:
    that waits for animation frames, which SwiftShader on a loaded machine makes rare."""
    page.eval_on_selector(selector, "(el, v) => { if (el.checked !== v) { el.checked = v; "
                          "el.dispatchEvent(new Event('change')); } }", checked)


def _set_range(page, selector: str, value: float) -> None:
    page.eval_on_selector(selector, "(el, v) => { el.value = v; "
                          "el.dispatchEvent(new Event('change')); }", value)


def test_added_constant_map_and_added_maps(studio):
    from dataclasses import replace

    page, url, hub, ref = studio
    before = _view(page)
    lit = before.max(-1) > 60  # the model and the chrome ball
    glossy_before = _panel(page, "glossy")[0].mean()

    # a constant map of radiance 1 (the white swatch at strength 1): exactly + 1 in every
    # filtered map pixel and + 2 sqrt(pi) in L00 (white furnace), nothing else
    _set_range(page, "#addstrength", 1.0)
    _wait(lambda: _health(url)["settings"]["added_constant"] == [1.0, 1.0, 1.0],
          "the constant map")
    wait_for_frames(hub, hub.frames + 2)
    rec = _latest(url)
    want = ref.estimate(rec["frame"], room=True).sh_radiance.astype(np.float64)
    want[0] += 2 * np.sqrt(np.pi)
    np.testing.assert_allclose(_sh(rec), want, atol=RECORD_SH_ADDED_ATOL)
    page.wait_for_function(f"window.camlightStudio.mapFrame.glossy > {rec['frame']}",
                           timeout=60_000)
    glossy, frame = _panel(page, "glossy")
    est = ref.estimate(frame, room=True)
    est = replace(est, glossy=est.glossy + np.float32(1.0))
    np.testing.assert_allclose(glossy, _map_pixels(est, "glossy", 64), atol=PANEL_CODES_ATOL)
    assert glossy.mean() > glossy_before + 10
    env = page.evaluate("window.camlightStudio.environments")
    page.wait_for_function(f"window.camlightStudio.environments > {env}", timeout=60_000)
    assert _view(page)[lit].mean() > before[lit].mean() + 5  # the model is lit by it

    # the server's --add-map lamp, scaled by the page's slider: the library's live_addition
    assert page.is_enabled("#addweight")
    _set_range(page, "#addstrength", 0)
    _set_range(page, "#addweight", 2)
    _wait(lambda: _health(url)["settings"]["added_weight"] == 2.0
          and _health(url)["settings"]["added_constant"] == [0, 0, 0], "the added maps")
    wait_for_frames(hub, hub.frames + 2)
    rec = _latest(url)
    np.testing.assert_allclose(_sh(rec), ref.estimate(rec["frame"], True, 2.0).sh_radiance,
                               atol=RECORD_SH_ADDED_ATOL)
    assert np.abs(_sh(rec) - ref.estimate(rec["frame"], True, 1.0).sh_radiance).max() > 0.05
    _set_range(page, "#addweight", 0)
    _wait(lambda: _health(url)["settings"]["added_weight"] == 0.0, "the added maps off")


def test_extrapolation_menu_is_the_registrys_fills(studio):
    """The menu's options come from /capabilities (the fills without a parameter first, then
    constant), and it shows the server's mode once both have arrived."""
    page, url, _, _ = studio
    want = [m for m in EXTRAPOLATIONS if not FILLS[m].parameter] + \
        [m for m in EXTRAPOLATIONS if FILLS[m].parameter]
    page.wait_for_function(f"document.querySelectorAll('#mode option').length === {len(want)}",
                           timeout=30_000)
    assert page.eval_on_selector_all("#mode option", "os => os.map(o => o.value)") == want
    mode = _health(url)["settings"]["extrapolation"].split(":")[0]
    page.wait_for_function(f"document.getElementById('mode').value === {json.dumps(mode)}",
                           timeout=30_000)


def test_export_buttons_download_each_engines_files(studio, tmp_path):
    import zipfile

    from camlight import engines
    from camlight.io import read_hdr_image
    from camlight.serve.hub import estimate_maps

    page, url, hub, ref = studio
    # its own settings (the added maps off, the room on), whichever tests ran before it
    _set_range(page, "#addstrength", 0)
    _set_range(page, "#addweight", 0)
    _click(page, "#room", True)
    _wait(lambda: (s := _health(url)["settings"])["added_weight"] == 0.0
          and s["added_constant"] == [0, 0, 0] and s["room"], "the added maps off, the room on")
    wait_for_frames(hub, hub.frames + 2)  # past the last settings change
    for name in ENGINE_NAMES:
        assert page.get_attribute(f"#export-{name}", "href") == f"/export/{name}.zip"
        with page.expect_download(timeout=60_000) as download:
            page.click(f"#export-{name}")
        path = tmp_path / f"{name}.zip"
        download.value.save_as(path)
        z = zipfile.ZipFile(path)
        manifest = json.loads(z.read("manifest.json"))
        assert manifest["engine"]["engine"] == name
        est = ref.estimate(manifest["frame"], room=True, lamp_weight=0.0)
        preset = engines.get_engine(name)
        if preset.sh_form is not None:
            sh = json.loads(z.read("sh.json"))
            want = engines.engine_sh(est.sh_radiance.astype(np.float64), preset)
            np.testing.assert_allclose(sh["coefficients"], want["coefficients"],
                                       atol=RECORD_SH_ADDED_ATOL)
        if "latlong" in preset.formats:
            (tmp_path / "g.hdr").write_bytes(z.read("latlong_glossy.hdr"))
            got = read_hdr_image(tmp_path / "g.hdr")
            want = engines.engine_latlong(estimate_maps(est, "glossy"), preset, 64)
            # RGBE: an 8-bit mantissa per channel under the pixel's largest channel's exponent
            assert (np.abs(got - want) <= want.max(-1, keepdims=True) / 128 + 1e-6).all()
        if "cube-faces" in preset.formats:
            assert len([n for n in z.namelist() if n.startswith("cube_glossy/")]) == 6
        if preset.gltf_lights:
            doc = json.loads(z.read("lights.gltf"))
            assert doc["extensionsUsed"] == ["KHR_lights_punctual"]
