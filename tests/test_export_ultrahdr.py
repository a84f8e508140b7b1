"""Ultra HDR exports (`--format ultrahdr`) read back by maintained readers: three.js r187's
UltraHDRLoader (vendored from npm, with the studio's three.js) and @monogrid/gainmap-js 3.7.3's
HDRJPGLoader, in Chromium; and, for fast checks of the container, by tests/ultrahdr_read.py (a
parser written from the format's specification, and the two decoding formulas, which the
browser readers match to half-float precision here).

The targets: the diffuse irradiance of the decoded map within 2% of the map's at every normal
(`ULTRAHDR_IRRADIANCE_RTOL`), the brightest direction within 1 degree, and wrong variants (the
SDR alone, a gain map with wrong metadata, a gain map solved for the other reader) outside."""

from __future__ import annotations

import math
import re

import cv2
import numpy as np
import pytest

import ultrahdr_read
from browser_support import (angle_deg, bright_direction, browser, site, sphere_normals,
                             static_server)
from camlight import engines
from camlight.cli import main
from camlight.colour import luminance
from camlight.envmap import EnvMap
from camlight.io import read_hdr_image, write_hdr_image
from camlight.projections import get_projection
from conftest import envmap_path
from tolerances import F32_ATOL, HALF_RTOL, ULTRAHDR_DIRECTION_DEG, ULTRAHDR_IRRADIANCE_RTOL

SUN = np.array([0.55, 0.45, 0.70]) / np.linalg.norm([0.55, 0.45, 0.70])
LAMP = np.array([-0.6, 0.2, -0.5]) / np.linalg.norm([-0.6, 0.2, -0.5])
H = 64


def room(h: int = H) -> np.ndarray:
    """A lat-long: a sky that brightens upward (bluish), a 7-degree sun of radiance ~20 and a
    10-degree lamp of ~3, off every axis."""
    dirs, _ = get_projection("latlong").pixel_directions(h, 2 * h)
    image = (0.04 * (1.6 + dirs[..., 1:2]) * np.array([0.8, 0.9, 1.0])).astype(np.float32)
    image[dirs @ SUN > math.cos(math.radians(7))] = (20.0, 18.0, 15.0)
    image[dirs @ LAMP > math.cos(math.radians(10))] = (3.0, 2.6, 2.0)
    return image


def irradiance(image: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Diffuse irradiance E(n)/pi of a lat-long's luminance at each normal: the exact sum over
    its texels of L max(0, n.w) dw / pi (camlight's diffuse map)."""
    proj = get_projection("latlong")
    h, w = image.shape[:2]
    dirs, _ = proj.pixel_directions(h, w)
    weights = np.maximum(normals @ dirs.reshape(-1, 3).T, 0) * proj.solid_angles(h, w).ravel()
    return weights @ luminance(image).reshape(-1) / math.pi


def irradiance_error(decoded: np.ndarray, image: np.ndarray) -> float:
    """The largest relative irradiance error over 400 normals spread on the sphere."""
    normals = np.random.default_rng(7).normal(size=(400, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return float(np.abs(irradiance(decoded, normals) / irradiance(image, normals) - 1).max())


def texel_errors(decoded: np.ndarray, image: np.ndarray) -> dict[str, float]:
    """Relative luminance error per texel: medians and 95th percentiles over the bright texels
    (the sun and the lamp) and the dark ones (the lower half of the sky)."""
    y = luminance(image)
    rel = np.abs(luminance(decoded) / y - 1)
    bright, dark = y > 1.0, y < np.median(y)
    return {"bright_median": float(np.median(rel[bright])),
            "bright_p95": float(np.quantile(rel[bright], 0.95)),
            "dark_median": float(np.median(rel[dark])),
            "dark_p95": float(np.quantile(rel[dark], 0.95))}


def brightest(image: np.ndarray) -> np.ndarray:
    """The direction of the brightest texels of a lat-long (the solid-angle weighted centroid of
    those above 80% of the peak: `bright_direction`)."""
    proj = get_projection("latlong")
    dirs, _ = proj.pixel_directions(*image.shape[:2])
    valid = np.ones(image.shape[:2], bool)
    return bright_direction(image, dirs, valid, 0.8, proj.solid_angles(*image.shape[:2]))


def from_three(image: np.ndarray) -> np.ndarray:
    """A lat-long in three.js' equirect layout (`engine_latlong` for three) back in camlight's:
    the preset is a permutation of texels, found by sending each texel's index through it."""
    h, w = image.shape[:2]
    index = np.arange(h * w, dtype=np.float32).reshape(h, w, 1).repeat(3, axis=2)
    moved = engines.engine_latlong(EnvMap(index, "latlong"), engines.ENGINES["three"], h)
    source = np.rint(moved[..., 0]).astype(int).ravel()
    out = np.empty_like(image).reshape(-1, 3)
    out[source] = image.reshape(-1, 3)
    return out.reshape(image.shape)


@pytest.fixture(scope="module")
def exports(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ultrahdr")
    image = room()
    write_hdr_image(tmp / "room.exr", image)
    assert main(["export", str(tmp / "room.exr"), "--format", "ultrahdr",
                 "--out", str(tmp / "room.jpg")]) == 0
    assert main(["export", str(tmp / "room.exr"), "--format", "ultrahdr", "--for", "three",
                 "--out", str(tmp / "room_three.jpg")]) == 0
    return tmp, image


# -- the container, by the tests' own parser ---------------------------------------------------


def test_the_container_is_ultra_hdr_v1(exports):
    tmp, image = exports
    data = (tmp / "room.jpg").read_bytes()
    f = ultrahdr_read.parse(data)
    # MPF: little-endian, version 0100, two images; the primary from byte 0 over its own
    # length, the gain map at an offset from the MPF's TIFF header, ending the file
    assert f.mpf["little_endian"] and f.mpf["version"] == b"0100"
    (p_attr, p_size, p_off), (g_attr, g_size, g_off) = f.mpf["entries"]
    assert (p_attr, p_off, g_attr) == (0x030000, 0, 0)
    assert f.mpf_tiff_offset + g_off == p_size and p_size + g_size == len(data)
    assert f.primary[:2] == f.gain_map[:2] == b"\xff\xd8"
    assert f.primary[-2:] == f.gain_map[-2:] == b"\xff\xd9"
    # the primary's XMP: hdrgm:Version and the GContainer directory, the gain map's length
    assert 'hdrgm:Version="1.0"' in f.primary_xmp
    semantics = re.findall(r'Item:Semantic="(\w+)"', f.primary_xmp)
    assert semantics == ["Primary", "GainMap"]
    assert int(re.search(r'Item:Length="(\d+)"', f.primary_xmp)[1]) == g_size
    # the gain map's XMP: every hdrgm value, as numbers; the gain spans the map's range
    m = f.hdrgm()
    assert m["Version"] == "1.0" and m["BaseRenditionIsHDR"] == "False"
    lo, hi = float(m["GainMapMin"]), float(m["GainMapMax"])
    assert lo < 0 < hi  # the SDR base brightened the sky and clipped the sun
    assert float(m["Gamma"]) == 1 and float(m["OffsetSDR"]) == 1 / 64
    assert float(m["HDRCapacityMin"]) == 0 and float(m["HDRCapacityMax"]) == hi
    # the sun is 20 at an SDR white of 1 / exposure: the largest gain is log2(20) or more
    assert hi >= math.log2(20.0) - 0.05
    sdr = ultrahdr_read.decode(data, sdr_only=True)
    assert sdr.shape == image.shape and sdr.max() <= 1.0
    gain = ultrahdr_read._unjpeg(f.gain_map)
    assert gain.shape == image.shape  # full size by default, three channels


# -- the standard formula, in Python -------------------------------------------------------------


def test_the_standard_decode_is_the_map_and_wrong_variants_are_not(exports):
    tmp, image = exports
    data = (tmp / "room.jpg").read_bytes()
    decoded = ultrahdr_read.decode(data)
    errors = texel_errors(decoded, image)
    print("standard formula:", {k: round(v, 4) for k, v in errors.items()},
          "irradiance", irradiance_error(decoded, image))
    assert irradiance_error(decoded, image) < ULTRAHDR_IRRADIANCE_RTOL
    assert errors["bright_median"] < 0.03 and errors["dark_median"] < 0.03
    assert angle_deg(brightest(decoded), brightest(image)) < ULTRAHDR_DIRECTION_DEG
    # the SDR alone, and the file solved for three.js' formula read by the standard one
    assert irradiance_error(ultrahdr_read.decode(data, sdr_only=True), image) > 0.5
    three_file = (tmp / "room_three.jpg").read_bytes()
    assert irradiance_error(from_three(ultrahdr_read.decode(three_file)), image) > 0.05


def test_a_map_of_one_colour_keeps_its_level(tmp_path):
    """No dynamic range at all (every texel 0.3): the gain is one value, held by a range
    around it, and both formulas return the map."""
    from camlight.export.ultrahdr import encode_gain_map, ultrahdr_bytes

    image = np.full((16, 32, 3), 0.3, np.float32)
    for reader in ("standard", "three"):
        g = encode_gain_map(image, target=reader)
        assert g.gain_map_max > g.gain_map_min
        decoded = ultrahdr_read.decode(ultrahdr_bytes(g), reader)
        assert np.abs(decoded / image - 1).max() < 0.01, reader


@pytest.mark.parametrize("name", ["blender_sunrise", "pmndrs_lobby"])
def test_real_panoramas_keep_their_irradiance(tmp_path, name):
    """Two real captures: a sunrise (a sun of 3e4 over a 8e5:1 range) and an indoor lobby,
    at 128 rows, through both readers' formulas."""
    image = EnvMap(read_hdr_image(envmap_path(name)), "latlong").convert("latlong", 128).data
    write_hdr_image(tmp_path / "map.exr", image)
    for extra, reader in (((), "standard"), (("--for", "three"), "three")):
        out = tmp_path / f"{reader}.jpg"
        assert main(["export", str(tmp_path / "map.exr"), "--format", "ultrahdr", *extra,
                     "--out", str(out)]) == 0
        decoded = ultrahdr_read.decode(out.read_bytes(), reader)
        if reader == "three":
            decoded = from_three(decoded)
        err = irradiance_error(decoded, image)
        print(name, reader, "irradiance error", round(err, 4), out.stat().st_size, "bytes")
        assert err < ULTRAHDR_IRRADIANCE_RTOL, (name, reader, err)


# -- the maintained readers, in Chromium ---------------------------------------------------------


def _patched(data: bytes, key: str, factor: float) -> bytes:
    """The file with one hdrgm value of the gain map's XMP scaled, its length kept."""
    m = re.search(rf'hdrgm:{key}="([^"]*)"'.encode(), data)
    old = m[1]
    new = f"{float(old) * factor:.9g}".encode()[:len(old)].ljust(len(old), b"0")
    return data[:m.start(1)] + new + data[m.end(1):]


@pytest.fixture(scope="module")
def browser_reads(exports):
    """Everything the browser tests read, in one Chromium session: three.js' texels of the
    three file, the standard file, the three file with GainMapMax scaled by 0.8 and the SDR alone
    as a plain JPEG; the sphere three.js lights with the three file; gainmap-js' texels of the
    standard file."""
    tmp, _ = exports
    three_data = (tmp / "room_three.jpg").read_bytes()
    sdr = ultrahdr_read._unjpeg(ultrahdr_read.parse(three_data).primary).astype(np.uint8)
    (tmp / "sdr_only.jpg").write_bytes(cv2.imencode(".jpg", sdr[..., ::-1])[1].tobytes())
    (tmp / "wrong_max.jpg").write_bytes(_patched(three_data, "GainMapMax", 0.8))
    with browser() as b, static_server(site(tmp)) as url:
        page = b.new_page()
        page.goto(f"{url}/pages/three_ultrahdr.html", wait_until="commit")
        page.wait_for_function("window.camlightReady === true", timeout=120_000)
        out = {name: page.evaluate("u => window.readUltraHdr(u)", f"{url}/{name}.jpg")
               for name in ("room_three", "room", "wrong_max")}
        out["sphere"] = page.evaluate("u => window.renderSphere(u)", f"{url}/room_three.jpg")
        out["sdr_only"] = page.evaluate(
            "u => window.readUltraHdr(u).then(() => 'read', e => String(e))", f"{url}/sdr_only.jpg")
        out["gainmap-js"] = page.evaluate("u => window.readGainmapJs(u)", f"{url}/room.jpg")
    return out


def _texels(res: dict, rows_bottom_first: bool = False) -> np.ndarray:
    image = np.asarray(res["data"], np.float32).reshape(res["height"], res["width"], 4)[..., :3]
    return image[::-1] if rows_bottom_first else image


def test_three_ultrahdrloader_reads_the_map(exports, browser_reads):
    """three.js r187's UltraHDRLoader, loaded as its docs show (new UltraHDRLoader().load(url),
    half floats, EquirectangularReflectionMapping for scene.environment)."""
    tmp, image = exports
    read = browser_reads
    texels = {k: _texels(read[k]) for k in ("room_three", "room", "wrong_max")}
    assert read["room_three"]["half"] and read["room_three"]["colorSpace"] == "srgb-linear"
    assert (read["room_three"]["width"], read["room_three"]["height"]) == (2 * H, H)
    # what three.js decodes is what the tests' port of its formula decodes, to half floats (the
    # result rounded to a half, JavaScript's Math.pow against numpy's)
    three_data = (tmp / "room_three.jpg").read_bytes()
    np.testing.assert_allclose(texels["room_three"], ultrahdr_read.decode(three_data, "three"),
                               rtol=4 * HALF_RTOL, atol=F32_ATOL)
    decoded = from_three(texels["room_three"])
    errors = texel_errors(decoded, image)
    err = irradiance_error(decoded, image)
    print("three.js UltraHDRLoader:", {k: round(v, 4) for k, v in errors.items()},
          "irradiance", round(err, 4))
    assert err < ULTRAHDR_IRRADIANCE_RTOL
    assert errors["bright_median"] < 0.03 and errors["dark_median"] < 0.03
    assert angle_deg(brightest(decoded), SUN) < ULTRAHDR_DIRECTION_DEG
    # a white sphere lit by it in three.js is brightest where camlight's diffuse map is
    n = read["sphere"]["n"]
    lit = np.asarray(read["sphere"]["pixels"], np.float32).reshape(n, n, 4)[::-1, :, :3]
    normals, valid = sphere_normals(n)
    ours = irradiance(image, normals.reshape(-1, 3)).reshape(n, n)
    ours_rgb = np.repeat(ours[..., None], 3, axis=2)
    sphere_error = angle_deg(bright_direction(lit, normals, valid),
                             bright_direction(ours_rgb, normals, valid))
    print("three.js sphere's bright side vs camlight's (deg):", round(sphere_error, 2))
    assert sphere_error < ULTRAHDR_DIRECTION_DEG
    # wrong variants: the standard file (gain solved for the standard formula), a wrong
    # GainMapMax, and the SDR alone as a plain JPEG (the loader refuses it)
    wrong = {"standard file": irradiance_error(texels["room"], image),
             "GainMapMax x 0.8": irradiance_error(from_three(texels["wrong_max"]), image)}
    print("three.js, wrong variants' irradiance error:", {k: round(v, 3) for k, v in wrong.items()})
    assert min(wrong.values()) > 0.05
    assert "Not a valid UltraHDR image" in read["sdr_only"]


def test_gainmap_js_reads_the_standard_file(exports, browser_reads):
    """@monogrid/gainmap-js' HDRJPGLoader: the standard formula on the GPU at full display
    boost (2^HDRCapacityMax), on three.js' WebGLRenderer (its render target: rows bottom
    first)."""
    tmp, image = exports
    got = _texels(browser_reads["gainmap-js"], rows_bottom_first=True)
    data = (tmp / "room.jpg").read_bytes()
    np.testing.assert_allclose(got, ultrahdr_read.decode(data), rtol=4 * HALF_RTOL, atol=F32_ATOL)
    err = irradiance_error(got, image)
    print("gainmap-js:", {k: round(v, 4) for k, v in texel_errors(got, image).items()},
          "irradiance", round(err, 4))
    assert err < ULTRAHDR_IRRADIANCE_RTOL
    assert angle_deg(brightest(got), SUN) < ULTRAHDR_DIRECTION_DEG


# -- bad input -----------------------------------------------------------------------------------


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    write_hdr_image(tmp_path / "room.exr", room(16))
    write_hdr_image(tmp_path / "black.exr", np.zeros((16, 32, 3), np.float32))
    out = tmp_path / "x.jpg"
    cases = {
        "size": (["room.exr", "--size", "4"], "at least 8 rows"),
        "black": (["black.exr"], "the map is black"),
        "extension": (["room.exr", "--out", str(tmp_path / "x.png")], "writes a .jpg file"),
        "quality": (["room.exr", "--jpeg-quality", "0"], "expected a number >= 1"),
        "engine": (["room.exr", "--for", "filament"], "formats for"),
    }
    for name, (args, words) in cases.items():
        argv = ["export", str(tmp_path / args[0]), "--format", "ultrahdr", *args[1:]]
        if "--out" not in argv:
            argv += ["--out", str(out)]
        with pytest.raises(SystemExit) as exc:
            raise SystemExit(main(argv))
        err = capsys.readouterr().err
        assert exc.value.code == 2, (name, err)
        assert words in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, (
            name, err)
        assert not out.exists() and not (tmp_path / "x.png").exists(), name
