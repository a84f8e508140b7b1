"""KTX 2.0 exports (`--format ktx2`, `ktx2-latlong`) read back by a maintained reader: npm's
ktx-parse 2.0.0 (vendored in tests/vendor, run by the machine's Node.js). The reader's header,
data format descriptor and level bytes are checked against what camlight meant to write: the
GGX levels of `ggx-mips` within half-float precision, the lat-long exactly in RGBA32F, and
the sun where it is."""

from __future__ import annotations

import base64
import json
import math
import shutil
import subprocess

import numpy as np
import pytest

from camlight.cli import main
from camlight.envmap import EnvMap
from camlight.io import read_hdr_image, write_hdr_image
from camlight.projections import FACE_NAMES, get_projection

from conftest import ROOT
from tolerances import F32_CHAIN_ATOL, HALF_RTOL

READER = ROOT / "tests" / "node" / "ktx2_read.mjs"
SUN = np.array([0.55, 0.45, 0.70]) / np.linalg.norm([0.55, 0.45, 0.70])


def ktx_parse(path) -> dict:
    node = shutil.which("node")
    if node is None:
        pytest.skip("the KTX2 read-back needs Node.js (Debian: apt-get install nodejs)")
    out = subprocess.run([node, str(READER), str(path)], capture_output=True, text=True,
                         check=True, timeout=60)
    return json.loads(out.stdout)


def _level(doc: dict, k: int, dtype) -> np.ndarray:
    data = np.frombuffer(base64.b64decode(doc["levels"][k]["data"]), dtype=dtype)
    return data.astype(np.float32).reshape(-1, 4)


@pytest.fixture(scope="module")
def sun(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ktx2")
    h = 64
    dirs, _ = get_projection("latlong").pixel_directions(h, 2 * h)
    image = np.full((h, 2 * h, 3), 0.05, np.float32)
    image[dirs @ SUN > math.cos(math.radians(5))] = 20.0
    image[..., 1] *= 0.9  # colours that differ per channel
    write_hdr_image(tmp / "sun.exr", image)
    return tmp, image


def test_ktx2_cube_is_the_ggx_chain_in_half_floats(sun):
    tmp, _ = sun
    args = ["--size", "32", "--levels", "4", "--samples", "32"]
    assert main(["export", str(tmp / "sun.exr"), "--format", "ktx2", *args,
                 "--out", str(tmp / "sun.ktx2")]) == 0
    assert main(["export", str(tmp / "sun.exr"), "--format", "ggx-mips", *args,
                 "--out", str(tmp / "mips")]) == 0
    doc = ktx_parse(tmp / "sun.ktx2")
    assert (doc["vkFormat"], doc["typeSize"], doc["faceCount"]) == (97, 2, 6)  # R16G16B16A16
    assert (doc["pixelWidth"], doc["pixelHeight"], doc["pixelDepth"], doc["layerCount"]) == (
        32, 32, 0, 0)
    assert doc["supercompressionScheme"] == 0 and len(doc["levels"]) == 4
    assert doc["dfd"]["colorModel"] == 1 and doc["dfd"]["transferFunction"] == 1  # RGBSDA, linear
    assert [s["channelType"] & 0x0F for s in doc["dfd"]["samples"]] == [0, 1, 2, 15]
    assert all(s["channelType"] & 0xC0 == 0xC0 for s in doc["dfd"]["samples"])  # signed float
    for k in range(4):
        n = 32 >> k
        got = _level(doc, k, "<f2").reshape(6, n, n, 4)
        want = np.stack([read_hdr_image(tmp / "mips" / f"m{k}_{f}.exr") for f in FACE_NAMES])
        np.testing.assert_allclose(got[..., :3], want, rtol=HALF_RTOL, atol=0, err_msg=str(k))
        assert (got[..., 3] == 1).all()
    # level 0 (roughness 0): the sun where it is, through the GL cube table
    faces = _level(doc, 0, "<f2").reshape(6 * 32, 32, 4)[..., :3]
    dirs, _ = get_projection("cube").pixel_directions(6 * 32, 32)
    lum = faces.sum(-1)
    w = np.where(lum > 0.5 * lum.max(), lum, 0)[..., None]
    centre = (dirs * w).sum((0, 1))
    assert math.degrees(math.acos(centre @ SUN / np.linalg.norm(centre))) < 1.0


def test_ktx2_latlong_in_float32_is_the_latlong_exactly(sun):
    tmp, image = sun
    assert main(["export", str(tmp / "sun.exr"), "--format", "ktx2-latlong",
                 "--vk-format", "rgba32f", "--out", str(tmp / "ll.ktx2")]) == 0
    doc = ktx_parse(tmp / "ll.ktx2")
    assert (doc["vkFormat"], doc["typeSize"], doc["faceCount"]) == (109, 4, 1)
    assert (doc["pixelWidth"], doc["pixelHeight"]) == (128, 64)
    assert doc["keyValue"]["KTXorientation"] == "rd"  # rows top first, as camlight's lat-long
    got = _level(doc, 0, "<f4").reshape(64, 128, 4)
    np.testing.assert_array_equal(got[..., :3], image)
    # and in half floats, within their precision
    assert main(["export", str(tmp / "sun.exr"), "--format", "ktx2-latlong", "--size", "32",
                 "--out", str(tmp / "half.ktx2")]) == 0
    doc = ktx_parse(tmp / "half.ktx2")
    want = EnvMap(image, "latlong").convert("latlong", 32).data
    np.testing.assert_allclose(_level(doc, 0, "<f2").reshape(32, 64, 4)[..., :3], want,
                               rtol=HALF_RTOL, atol=F32_CHAIN_ATOL)


def test_ktx2_levels_are_checked():
    from camlight.export.files import ktx2_bytes

    with pytest.raises(ValueError, match="expected half"):
        ktx2_bytes([np.ones((6, 4, 4, 3)), np.ones((6, 3, 3, 3))])
    with pytest.raises(ValueError, match=r"\(6, N, N, 3\)"):
        ktx2_bytes([np.ones((4, 4, 3))])
    big = ktx2_bytes([np.full((1, 2, 3), 1e6)], cube=False)  # clipped to the largest half
    assert np.isfinite(np.frombuffer(big[-16:], "<f2")).all()


def test_three_ktx2loader_reads_the_exports(sun):
    """three.js r187's KTX2Loader (vendored from the same npm release as the studio's three.js)
    parses both files in Chromium: half floats, RGBA, linear sRGB primaries, every level at its
    size with camlight's values. r187 hands an uncompressed cube back as a DataTexture (its
    createRawTexture builds a CompressedCubeTexture for block-compressed formats only): each
    level's data still holds the six faces in order, which is what is checked here; a three.js
    user uploads them as a cube (or uses the PMREM-ready cube-faces export)."""
    from browser_support import browser, site, static_server

    tmp, image = sun
    assert main(["export", str(tmp / "sun.exr"), "--format", "ktx2-latlong", "--size", "16",
                 "--out", str(tmp / "three_ll.ktx2")]) == 0
    assert main(["export", str(tmp / "sun.exr"), "--format", "ktx2", "--size", "8",
                 "--levels", "3", "--samples", "16", "--out", str(tmp / "three_cube.ktx2")]) == 0
    with browser() as b, static_server(site(tmp)) as url:
        page = b.new_page()
        page.goto(f"{url}/pages/three_ktx2.html", wait_until="commit")
        page.wait_for_function("window.camlightReady === true", timeout=120_000)
        ll = page.evaluate("u => window.readKtx2(u)", f"{url}/three_ll.ktx2")
        cube = page.evaluate("u => window.readKtx2(u)", f"{url}/three_cube.ktx2")
    want = EnvMap(image, "latlong").convert("latlong", 16).data
    assert (ll["type"], ll["format"], ll["colorSpace"]) == ("half", "RGBA", "srgb-linear")
    assert (ll["width"], ll["height"], len(ll["mipmaps"])) == (32, 16, 1)
    got = np.asarray(ll["mipmaps"][0]["data"], np.float32).reshape(16, 32, 4)
    np.testing.assert_allclose(got[..., :3], want, rtol=HALF_RTOL, atol=F32_CHAIN_ATOL)
    doc = ktx_parse(tmp / "three_cube.ktx2")
    assert [(m["width"], m["height"]) for m in cube["mipmaps"]] == [(8, 8), (4, 4), (2, 2)]
    for k, m in enumerate(cube["mipmaps"]):
        np.testing.assert_array_equal(np.asarray(m["data"], np.float32).reshape(-1, 4),
                                      _level(doc, k, "<f2"))  # all six faces, bit for bit
