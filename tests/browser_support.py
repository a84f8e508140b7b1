"""Shared pieces of the browser tests: Debian's chromium driven by Playwright (no browser
download: `executable_path`), WebGL2 on SwiftShader, and a local static server for the pages.

Without chromium or the playwright package the tests skip and say what to install; CI
(.ci/run) installs both. Pages are opened with `wait_until="commit"` and then waited on for a
flag the page sets, with long timeouts: on a loaded 2-core machine loading three.js and
compiling its shaders in SwiftShader can take most of a minute."""

from __future__ import annotations

import contextlib
import functools
import http.server
import shutil
import threading
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT

#: the three.js files vendored inside the package (the studio uses them too)
THREE_DIR = ROOT / "src" / "camlight" / "serve" / "static" / "vendor" / "three"
#: Filament's npm build, vendored for the tests only (tests/vendor/README.md)
FILAMENT_DIR = ROOT / "tests" / "vendor" / "filament-1.53.4"
#: Babylon.js' UMD build from npm (tests/vendor/README.md)
BABYLON_DIR = ROOT / "tests" / "vendor" / "babylonjs-9.28.0"
#: Babylon.js' glTF 2.0 loader (npm babylonjs-loaders, beside babylonjs; tests/vendor/README.md)
BABYLON_LOADERS_DIR = ROOT / "tests" / "vendor" / "babylonjs-loaders-9.28.0"
#: three.js' KTX2Loader and what it imports, from the same npm release (tests/vendor/README.md)
THREE_KTX2_DIR = ROOT / "tests" / "vendor" / "three-0.187.0-ktx2"
#: three.js' UltraHDRLoader, from the same npm release (tests/vendor/README.md)
THREE_ULTRAHDR_DIR = ROOT / "tests" / "vendor" / "three-0.187.0-ultrahdr"
#: @monogrid/gainmap-js' decoder (tests/vendor/README.md)
GAINMAP_JS_DIR = ROOT / "tests" / "vendor" / "gainmap-js-3.7.3"
PAGES_DIR = ROOT / "tests" / "browser"

CHROMIUM_ARGS = ["--headless=new", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                 "--no-sandbox", "--ignore-gpu-blocklist"]
FAKE_CAMERA_ARGS = ["--use-fake-ui-for-media-stream", "--use-fake-device-for-media-stream"]


def chromium_path() -> str:
    """The chromium executable, or pytest.skip with the install command."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("browser tests need Debian's chromium: apt-get install chromium")


@contextlib.contextmanager
def browser(extra_args=()):
    """A Playwright chromium browser (headless, SwiftShader WebGL2)."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("browser tests need the playwright package: pip install playwright")
    exe = chromium_path()
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=[*CHROMIUM_ARGS, *extra_args])
        try:
            yield b
        finally:
            b.close()


class _Handler(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map,
                      ".js": "text/javascript", ".wasm": "application/wasm",
                      ".hdr": "application/octet-stream", ".exr": "application/octet-stream",
                      ".ktx2": "image/ktx2", ".glb": "model/gltf-binary",
                      ".gltf": "model/gltf+json"}

    def log_message(self, *args):  # quiet
        pass


@contextlib.contextmanager
def static_server(root: Path):
    """Serve `root` on 127.0.0.1 (a free port); yields the base URL."""
    handler = functools.partial(_Handler, directory=str(root))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def site(tmp: Path) -> Path:
    """A folder to serve: the test pages, three.js and Filament linked in, files added by the
    test beside them."""
    for name, target in (("three", THREE_DIR), ("filament", FILAMENT_DIR), ("pages", PAGES_DIR),
                         ("three-ktx2", THREE_KTX2_DIR), ("babylon", BABYLON_DIR),
                         ("three-uhdr", THREE_ULTRAHDR_DIR), ("gainmap-js", GAINMAP_JS_DIR),
                         ("babylon-loaders", BABYLON_LOADERS_DIR)):
        link = tmp / name
        if not link.exists():
            link.symlink_to(target, target_is_directory=True)
    return tmp


def bright_direction(image: np.ndarray, dirs: np.ndarray, valid: np.ndarray,
                     level: float = 0.8, weights: np.ndarray | None = None) -> np.ndarray:
    """Where a lit sphere (or sky) is brightest: the solid-angle-weighted centroid of the
    directions whose luminance is at least `level` of the way from the darkest to the brightest
    valid pixel, normalized.

    For a lobe that is rotationally symmetric about d, every level set is symmetric about d,
    so the centroid points along d whatever the lobe's profile or the renderer's tone curve.
    `dirs` (H, W, 3) are the surface normals (or view directions) of the pixels; the weight
    1 / |n_z| undoes the orthographic view's foreshortening (pixels -> solid angle)."""
    lum = image[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
    lo, hi = lum[valid].min(), lum[valid].max()
    sel = valid & (lum >= lo + level * (hi - lo))
    w = 1.0 / np.maximum(np.abs(dirs[..., 2]), 0.05) if weights is None else weights
    c = (dirs[sel] * w[sel, None]).sum(axis=0)
    return c / np.linalg.norm(c)


def sphere_normals(n: int, rows_bottom_first: bool = False):
    """Normals (n, n, 3) of a unit sphere seen orthographically from +z over [-1, 1]^2, and the
    mask of the disc. Row 0 is the top unless `rows_bottom_first` (GL readPixels)."""
    c = (np.arange(n) + 0.5) / n * 2 - 1
    x, y = np.meshgrid(c, c[::-1] if not rows_bottom_first else c)
    r2 = x * x + y * y
    valid = r2 < 0.96  # keep off the rim, where a pixel mixes sphere and background
    z = np.sqrt(np.maximum(0.0, 1.0 - r2))
    return np.stack([x, y, z], axis=-1), valid


def angle_deg(a, b) -> float:
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return float(np.degrees(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b),
                                              -1, 1))))
