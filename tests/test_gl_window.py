"""The live preview window, for real: glfw on an X server (Xvfb started here), moderngl in it."""

from __future__ import annotations

import os
import shutil
import subprocess

import numpy as np
import pytest

from camlight.colour import to_preview

from gl_support import lamp_maps

glfw = pytest.importorskip("glfw", reason="pip install 'camlight[gl]' (glfw)")


def _die_with_parent() -> None:
    """In the child: ask Linux to send SIGTERM when the test process dies, however it dies
    (an X error handler may exit the process before any fixture teardown runs)."""
    import ctypes
    import signal

    try:
        ctypes.CDLL(None).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


@pytest.fixture(scope="module")
def display():
    """A private X server: Xvfb on a free display number (it tells us which), stopped after."""
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.skip("Xvfb is missing: apt-get install xvfb (and libgl1-mesa-dri for GLX)")
    proc = subprocess.Popen([xvfb, "-displayfd", "1", "-screen", "0", "1024x768x24",
                             "-nolisten", "tcp"], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, preexec_fn=_die_with_parent)
    try:
        number = proc.stdout.readline().strip().decode()
        if not number:
            pytest.skip("Xvfb did not start")
        old = os.environ.get("DISPLAY")
        os.environ["DISPLAY"] = f":{number}"
        yield os.environ["DISPLAY"]
    finally:
        proc.terminate()
        proc.wait(timeout=10)
        if "old" in locals():
            if old is None:
                os.environ.pop("DISPLAY", None)
            else:
                os.environ["DISPLAY"] = old


@pytest.fixture
def window(display):
    from camlight.render.gl import GLUnavailableError
    from camlight.render.window import PreviewWindow

    try:
        w = PreviewWindow(640, 320, mesh="builtin:torus")
    except GLUnavailableError as exc:
        pytest.skip(str(exc))
    yield w
    w.close()


def _panel_centre(image, rect):
    x, y, w, h = rect
    return image[y + h // 2, x + w // 2].astype(int)


def test_window_shows_the_panels_and_the_lit_object(window):
    frame = np.zeros((60, 80, 3), np.uint8)
    frame[...] = (200, 30, 10)                      # uint8: shown as it is
    ball = np.full((50, 50, 3), 0.2, np.float32)    # linear: encoded
    diffuse, glossy = lamp_maps([1.0, 0.0, 0.3], ambient=0.1)
    window.update(frame, ball, diffuse, glossy)
    assert window.poll() == set()
    image = window.read_pixels()
    assert image.shape == (320, 640, 3)
    p = window.panels
    np.testing.assert_array_equal(_panel_centre(image, p["frame"]), [200, 30, 10])
    assert np.abs(_panel_centre(image, p["mirror_ball"]) - to_preview(ball)[0, 0]).max() <= 1
    shown = _panel_centre(image, p["diffuse"])
    around = to_preview(diffuse)[31:33, 31:33].reshape(-1, 3).astype(int)  # the centre texels
    assert (shown >= around.min(0) - 1).all() and (shown <= around.max(0) + 1).all()
    x, y, w, h = p["object"]
    obj = image[y:y + h, x:x + w].astype(float).mean(axis=2)
    lit = obj - obj[0, 0]
    assert (lit > 20).mean() > 0.05                 # the object is there, lit
    # the lamp is at +x: whatever the turn, the object is not lit evenly
    assert lit[:, w // 2:].sum() != pytest.approx(lit[:, :w // 2].sum(), rel=0.05)
    # every panel says what it is: its label, pixel for pixel, in its top-left corner
    from camlight.render.labels import label_image
    from camlight.render.window import PANEL_LABELS
    assert len(set(PANEL_LABELS.values())) == len(p)
    for name, (x, y, w, h) in p.items():
        label = label_image(PANEL_LABELS[name]).astype(int)
        lh, lw = label.shape[:2]
        shown = image[y + 4:y + 4 + lh, x + 4:x + 4 + lw].astype(int)
        assert np.abs(shown - label).max() <= 2, name


class _XTest:
    """Real key presses for the X server (the XTEST extension, through libXtst by ctypes)."""

    def __init__(self, display_name: str) -> None:
        import ctypes
        import ctypes.util

        names = {lib: ctypes.util.find_library(lib) for lib in ("X11", "Xtst")}
        if not all(names.values()):
            pytest.skip("libXtst / libX11 missing (apt-get install libxtst6): cannot press keys")
        self.x11 = ctypes.CDLL(names["X11"])
        self.xtst = ctypes.CDLL(names["Xtst"])
        self.x11.XOpenDisplay.restype = ctypes.c_void_p
        self.x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
        self.x11.XStringToKeysym.restype = ctypes.c_ulong
        self.x11.XStringToKeysym.argtypes = [ctypes.c_char_p]
        self.x11.XKeysymToKeycode.restype = ctypes.c_ubyte
        self.x11.XKeysymToKeycode.argtypes = [ctypes.c_void_p, ctypes.c_ulong]
        self.x11.XFlush.argtypes = [ctypes.c_void_p]
        self.x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
        self.xtst.XTestFakeKeyEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int,
                                                ctypes.c_ulong]
        self.xtst.XTestFakeMotionEvent.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int,
                                                   ctypes.c_int, ctypes.c_ulong]
        self.dpy = self.x11.XOpenDisplay(display_name.encode())
        if not self.dpy:
            pytest.skip(f"cannot open the X display {display_name}")

    def press(self, *keysyms: str) -> None:
        self.xtst.XTestFakeMotionEvent(self.dpy, -1, 50, 50, 0)  # the pointer over the window
        for name in keysyms:
            code = self.x11.XKeysymToKeycode(self.dpy, self.x11.XStringToKeysym(name.encode()))
            self.xtst.XTestFakeKeyEvent(self.dpy, code, 1, 0)
            self.xtst.XTestFakeKeyEvent(self.dpy, code, 0, 0)
        self.x11.XFlush(self.dpy)

    def close(self) -> None:
        self.x11.XCloseDisplay(self.dpy)


def _poll_until(window, want, tries: int = 50):
    """Poll (as a live loop does) until the events in `want` came, or the window closed."""
    import time

    seen: set[str] = set()
    for _ in range(tries):
        events = window.poll()
        if events is None:
            return None
        seen |= events
        if want <= seen:
            break
        time.sleep(0.02)
    return seen


def test_keys_become_events_and_closing_stops(window, display):
    """Real key presses through the X server reach glfw's callback and come out of poll()."""
    keys = _XTest(display)
    try:
        diffuse, glossy = lamp_maps([0.0, 0.0, 1.0], ambient=0.2)
        window.update(None, None, diffuse, glossy)
        glfw.focus_window(window._window)
        before = window.read_pixels()
        keys.press("e", "Up")
        assert _poll_until(window, {"next_extrapolation", "exposure_up"}) == {
            "next_extrapolation", "exposure_up"}
        assert window.exposure_factor == pytest.approx(2 ** 0.5)
        window.update(None, None, diffuse, glossy)
        brighter = window.read_pixels()
        x, y, w, h = window.panels["diffuse"]
        assert brighter[y:y + h, x:x + w].mean() > before[y:y + h, x:x + w].mean() + 5
        keys.press("minus")
        assert _poll_until(window, {"exposure_down"}) == {"exposure_down"}
        assert window.exposure_factor == pytest.approx(1.0)
        keys.press("Escape")
        assert _poll_until(window, {"never"}) is None    # closed: the live loop stops
    finally:
        keys.close()
    window.close()
    assert window.poll() is None
    window.update(None, None, diffuse, glossy)      # harmless after close


def test_no_display_is_one_clear_error(monkeypatch):
    from camlight.render.gl import GLUnavailableError
    from camlight.render.window import PreviewWindow

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(GLUnavailableError, match="xvfb-run"):
        PreviewWindow(320, 240)


def test_headless_renderer_and_window_in_one_process(display):
    """A live process may render headless (EGL) and show a window: both keep working."""
    from camlight.render.gl import GLUnavailableError, Renderer
    from camlight.render.meshes import builtin_mesh
    from camlight.render.window import PreviewWindow

    diffuse, glossy = lamp_maps([1.0, 0.0, 0.3], ambient=0.1)
    headless = Renderer(64, 64)
    headless.set_mesh(builtin_mesh("sphere"))
    headless.set_maps(diffuse, glossy)
    before = headless.render(orthographic=True)
    try:
        window = PreviewWindow(320, 200, mesh="builtin:sphere")
    except GLUnavailableError as exc:
        headless.release()
        pytest.skip(str(exc))
    window.update(None, None, diffuse, glossy)
    shown = window.read_pixels()
    after = headless.render(orthographic=True)
    window.close()
    headless.release()
    np.testing.assert_array_equal(before, after)
    assert shown[:, window.panels["object"][0]:].max() > 60
