"""Babylon.js' .env (`--format babylon-env`): the container's structure in Python, then read
back by real Babylon.js 9.28 in headless Chromium (new CubeTexture(url), as a Babylon user
loads it): (a) the irradiance Babylon holds (its spherical polynomial, and the pre-scaled
harmonics its PBR shader evaluates) against camlight's SH of the same map, and against
Babylon's own polynomial of the same map; (b) the brightest direction of mip 0 read back as
pixels, and the texel values within RGBD's precision; (c) the same file written in camlight's
own GL conventions (no Babylon axes) fails both. Then glTF's EXT_lights_image_based
(`--format gltf-ibl`): its structure, the Khronos glTF-Validator, and Babylon's own glTF loader
(npm babylonjs-loaders 9.28) with the same checks, over the frame that loader gives the file."""

from __future__ import annotations

import json
import math
import re
import shutil
import struct
import subprocess

import numpy as np
import pytest

from browser_support import (angle_deg, bright_direction, browser, site, sphere_normals,
                             static_server)
from camlight import engines
from camlight.cli import main
from camlight.envmap import EnvMap
from camlight.export import babylon_env, gltf_ibl, write_gltf
from camlight.export.formats import _faces_array
from camlight.io import write_hdr_image
from camlight.projections import get_projection
from camlight.sh import sh_evaluate, sh_irradiance, sh_project_envmap
from conftest import ROOT
from tolerances import F32_RTOL, HALF_RTOL, LIGHT_DIRECTION_DEG

VALIDATOR = ROOT / "tests" / "node" / "gltf_validate.mjs"

SUN = np.array([0.55, 0.45, 0.70]) / np.linalg.norm([0.55, 0.45, 0.70])
#: Babylon's axes in camlight's (the preset): z mirrored
TO_BABYLON = engines.ENGINES["babylon"].matrix
#: RGBD's precision (module docstring of camlight.export.babylon_env): a texel whose brightest
#: channel is >= 1 keeps it within 2.2 x 0.5 / 255 / 0.73 of itself
RGBD_BRIGHT_RTOL = 2.2 * 0.5 / 255 / 0.73
#: Babylon's own polynomial is summed over its own resampling of the .hdr (RGBE, 1 % steps,
#: nearest-texel cube of 128): within 2 % of the terms' largest
BABYLON_OWN_RTOL = 0.02


def sun_map(h: int = 64) -> np.ndarray:
    """A lat-long: a smooth sky that differs per axis and channel, and a 6-degree sun of 40."""
    dirs, _ = get_projection("latlong").pixel_directions(h, 2 * h)
    image = np.stack([0.3 + 0.2 * dirs[..., 0], 0.3 + 0.2 * dirs[..., 1],
                      0.3 + 0.2 * dirs[..., 2]], axis=-1).astype(np.float32)
    image[dirs @ SUN > math.cos(math.radians(6))] = (40.0, 36.0, 30.0)
    return image


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("babylon_env")
    image = sun_map(128)
    write_hdr_image(tmp / "sun.exr", image)
    assert main(["export", str(tmp / "sun.exr"), "--format", "babylon-env", "--size", "64",
                 "--samples", "64", "--out", str(tmp / "sun.env")]) == 0
    return tmp, EnvMap(image, "latlong")


def _png_chunks(png: bytes) -> list[str]:
    out, i = [], 8
    while i < len(png):
        length, kind = struct.unpack(">I4s", png[i:i + 8])
        out.append(kind.decode("ascii"))
        i += 12 + length
    return out


def test_env_container_is_babylons_layout(exported):
    tmp, envmap = exported
    data = (tmp / "sun.env").read_bytes()
    assert data[:8] == bytes([0x86, 0x16, 0x87, 0x96, 0xF6, 0xD6, 0x96, 0x36])
    manifest, levels = babylon_env.read_env(data)
    assert (manifest["version"], manifest["width"], manifest["imageType"]) == (2, 64, "image/png")
    assert manifest["specular"]["lodGenerationScale"] == 0.8
    assert sorted(manifest["irradiance"]) == sorted(babylon_env.POLYNOMIAL_TERMS)
    mipmaps = manifest["specular"]["mipmaps"]
    assert len(mipmaps) == 6 * 7 and [lv.shape for lv in levels] == [
        (6, 64 >> k, 64 >> k, 3) for k in range(7)]  # every level down to 1 x 1
    base = data.index(b"\0", 8) + 1
    assert [m["position"] for m in mipmaps] == list(np.cumsum([0] + [m["length"]
                                                                   for m in mipmaps[:-1]]))
    assert base + mipmaps[-1]["position"] + mipmaps[-1]["length"] == len(data)
    png = data[base:base + mipmaps[0]["length"]]
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[24:26] == bytes([8, 6])  # 8-bit RGBA
    # no colour-space chunk a browser would convert the codes by
    assert not {"gAMA", "sRGB", "iCCP", "cHRM"} & set(_png_chunks(png))
    # level 0: the map in Babylon's face table, within RGBD's precision
    want = _faces_array(envmap.as_projection("cube", 64), engines.ENGINES["babylon"])
    bright = want.max(-1) >= 1
    np.testing.assert_allclose(levels[0][bright], want[bright], rtol=RGBD_BRIGHT_RTOL)
    assert np.abs(levels[0] - want).max() < 0.02 * want.max(-1, keepdims=True).max()


def test_rgbd_codes_and_roughness_law():
    rng = np.random.default_rng(3)
    c = np.concatenate([rng.uniform(1, 250, (4000, 3)), rng.uniform(0, 1, (4000, 3))])
    rgba, clipped = babylon_env.rgbd_encode(c)
    back = babylon_env.rgbd_decode(rgba)
    top = c.max(-1) >= 1
    peak = np.argmax(c, axis=-1)
    rel = np.abs(back - c)[np.arange(len(c)), peak] / c[np.arange(len(c)), peak]
    assert clipped == 0 and rel[top].max() <= RGBD_BRIGHT_RTOL
    assert rel[top].max() > 0.8 * RGBD_BRIGHT_RTOL  # the bound is what RGBD gives
    # darker texels: D = 1, half a code of their 2.2 power
    x = c[~top] ** (1 / 2.2)
    assert (np.abs(back[~top] - c[~top]) <= ((x + 0.5 / 255) ** 2.2 - x ** 2.2) + 1e-7).all()
    assert babylon_env.rgbd_encode(np.array([300.0, 1.0, 1.0]))[1] == 1  # above 255: clipped
    # Babylon's law: lod = 0.8 log2(N alpha), level k at alpha 2^(k/0.8)/N
    alphas = babylon_env.babylon_alphas(256)
    assert len(alphas) == 9 and alphas[0] == 0
    assert [0.8 * math.log2(256 * a) for a in alphas[1:]] == pytest.approx(range(1, 9))


def test_polynomial_is_babylons_irradiance_over_its_axes():
    """A constant map gives the polynomial of a constant (Babylon's 0.886277 is its rounding
    of sqrt(pi) / 2); a map's polynomial, turned back into Babylon's pre-scaled harmonics by
    Babylon's FromPolynomial and evaluated by its shader's formula (ported in _babylon_d),
    is camlight's diffuse map D(n) at Babylon's n = (x, y, -z)."""
    flat = EnvMap(np.full((32, 64, 3), 2.0, np.float32), "latlong")
    poly = babylon_env.spherical_polynomial(sh_project_envmap(flat), TO_BABYLON)
    for k in ("x", "y", "z", "yz", "zx", "xy"):
        assert np.abs(poly[k]).max() < 1e-6
    # Babylon's 0.886277 is 5.6e-5 above sqrt(pi) / 2
    assert poly["xx"] == pytest.approx([2.0] * 3, rel=1e-4)  # own tolerance: its rounding
    envmap = EnvMap(sun_map(), "latlong")
    coeffs = sh_project_envmap(envmap)
    poly = babylon_env.spherical_polynomial(coeffs, TO_BABYLON)
    n = _fibonacci(2000)
    want = sh_evaluate(sh_irradiance(coeffs), n) / math.pi
    got = _babylon_d(_prescaled(poly), n @ TO_BABYLON.T)
    assert np.abs(got - want).max() < 1e-4 * want.max()


def test_env_sizes_and_targets_are_checked(tmp_path, capsys):
    write_hdr_image(tmp_path / "m.exr", sun_map(16))
    for args, words in ((["--size", "48"], "power-of-two"),
                        (["--for", "three"], "formats for three"),
                        (["--out", str(tmp_path / "x.hdr")], "writes a .env file")):
        out = ["--out", str(tmp_path / "x.env")] if "--out" not in args else []
        assert main(["export", str(tmp_path / "m.exr"), "--format", "babylon-env", *out,
                     *args]) == 2
        err = capsys.readouterr().err.strip()
        assert words in err and len(err.splitlines()) == 1
    assert not list(tmp_path.glob("x.*"))
    # a texel above RGBD's 255 is written clipped, and the summary says so
    hot = sun_map(16)
    hot[3, 5] = 1000.0
    write_hdr_image(tmp_path / "hot.exr", hot)
    for out in ("hot.env", "hot.glb"):
        fmt = "babylon-env" if out.endswith(".env") else "gltf-ibl"
        assert main(["export", str(tmp_path / "hot.exr"), "--format", fmt, "--size", "16",
                     "--samples", "8", "--out", str(tmp_path / out)]) == 0
        line = capsys.readouterr().err.strip()
        assert re.search(r"; \d+ texels? above RGBD's 255 clipped$", line)


# -- Babylon's own formulas, for reading back what Babylon holds ------------------------------

def _fibonacci(count: int) -> np.ndarray:
    i = np.arange(count) + 0.5
    z = 1 - 2 * i / count
    phi = math.pi * (1 + 5 ** 0.5) * i
    r = np.sqrt(1 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=-1)


def _prescaled(poly: dict) -> np.ndarray:
    """SphericalHarmonics.FromPolynomial then preScaleForRendering (sphericalPolynomial.ts)."""
    p = {k: np.asarray(v, np.float64) for k, v in poly.items()}
    h = [0.376127 * p["xx"] + 0.376127 * p["yy"] + 0.376126 * p["zz"],
         -0.977204 * p["y"], 0.977204 * p["z"], -0.977204 * p["x"],
         1.16538 * p["xy"], -1.16538 * p["yz"],
         1.34567 * p["zz"] - 0.672834 * p["xx"] - 0.672834 * p["yy"],
         -1.16538 * p["zx"], 1.16538 * (p["xx"] - p["yy"])]
    basis = [math.sqrt(1 / (4 * math.pi)), -math.sqrt(3 / (4 * math.pi)),
             math.sqrt(3 / (4 * math.pi)), -math.sqrt(3 / (4 * math.pi)),
             math.sqrt(15 / (4 * math.pi)), -math.sqrt(15 / (4 * math.pi)),
             math.sqrt(5 / (16 * math.pi)), -math.sqrt(15 / (4 * math.pi)),
             math.sqrt(15 / (16 * math.pi))]
    return np.stack([math.pi * c * b for c, b in zip(h, basis)])


def _babylon_d(harmonics: np.ndarray, n: np.ndarray) -> np.ndarray:
    """computeEnvironmentIrradiance of Babylon's PBR shader (harmonicsFunctions, the
    SPHERICAL_HARMONICS branch) at Babylon-world normals n (..., 3)."""
    x, y, z = n[..., 0], n[..., 1], n[..., 2]
    terms = np.stack([np.ones_like(x), y, z, x, y * x, y * z, 3 * z * z - 1, z * x,
                      x * x - y * y], axis=-1)
    return terms @ np.asarray(harmonics, np.float64)


def _lobe_direction(values: np.ndarray, n: np.ndarray) -> np.ndarray:
    lum = values @ np.array([0.2126, 0.7152, 0.0722])
    sel = lum >= lum.min() + 0.9 * (lum.max() - lum.min())
    c = n[sel].sum(axis=0)
    return c / np.linalg.norm(c)


def _wrong_env(envmap: EnvMap, size: int) -> bytes:
    """The same map and chain in camlight's own GL conventions: no Babylon axes."""
    mips = [envmap.as_projection("cube", size >> k) for k in range(int(math.log2(size)) + 1)]
    poly = babylon_env.spherical_polynomial(sh_project_envmap(envmap), np.eye(3))
    return babylon_env.env_bytes([_faces_array(m, None) for m in mips], poly)[0]


def test_babylon_reads_the_env_where_camlight_puts_it(exported):
    tmp, envmap = exported
    (tmp / "wrong.env").write_bytes(_wrong_env(envmap, 64))
    assert main(["export", str(tmp / "sun.exr"), "--for", "babylon", "--format", "latlong",
                 "--size", "128", "--out", str(tmp / "sun.hdr")]) == 0
    # for the render, a lobe symmetric about the sun (ambient 0.05, the sun): the bright side's
    # centroid then points at it whatever Babylon's tone curve (tests/browser_support.py)
    dirs, _ = get_projection("latlong").pixel_directions(128, 256)
    sym = np.full((128, 256, 3), 0.05, np.float32)
    sym[dirs @ SUN > math.cos(math.radians(7))] = 20.0
    write_hdr_image(tmp / "sym.exr", sym)
    assert main(["export", str(tmp / "sym.exr"), "--format", "babylon-env", "--size", "32",
                 "--samples", "32", "--out", str(tmp / "sym.env")]) == 0
    with browser() as b, static_server(site(tmp)) as url:
        page = b.new_page()
        page.goto(f"{url}/pages/babylon_sphere.html", wait_until="commit")
        page.wait_for_function("window.camlightReady === true", timeout=120_000)
        ours = page.evaluate("s => window.envInfo(s)", {"env": f"{url}/sun.env", "levels": [0, 2]})
        wrong = page.evaluate("s => window.envInfo(s)", {"env": f"{url}/wrong.env", "levels": [0]})
        own = page.evaluate("s => window.hdrPolynomial(s)", {"hdr": f"{url}/sun.hdr", "size": 128})
        lit = page.evaluate("s => window.renderSphere(s)", {"env": f"{url}/sym.env"})
    assert (ours["width"], ours["lodGenerationScale"]) == (64, pytest.approx(0.8))
    # (a) the irradiance Babylon holds, as its shader evaluates it, against camlight's
    coeffs = sh_project_envmap(envmap)
    n = _fibonacci(4000)
    want = sh_evaluate(sh_irradiance(coeffs), n) / math.pi
    got = _babylon_d(np.asarray(ours["harmonics"]), n @ TO_BABYLON.T)
    bad = _babylon_d(np.asarray(wrong["harmonics"]), n @ TO_BABYLON.T)
    irr_error = float(np.abs(got - want).max() / want.max())
    irr_angle = angle_deg(_lobe_direction(got, n), _lobe_direction(want, n))
    bad_angle = angle_deg(_lobe_direction(bad, n), _lobe_direction(want, n))
    # and against Babylon's own polynomial of the same map (its HDRCubeTexture's)
    scale = max(np.abs(v).max() for v in own.values())
    own_error = max(np.abs(np.subtract(ours["polynomial"][k], own[k])).max() for k in own) / scale
    # Babylon's polynomial of the faces it loaded agrees with the one the file states
    pix_error = max(np.abs(np.subtract(ours["polynomial"][k], ours["fromPixels"][k])).max()
                    for k in own) / scale
    # (b) mip 0 read back as pixels: faces in the GL table over Babylon's axes, rows top first
    cube = get_projection("cube")
    dirs, _ = cube.pixel_directions(6 * 64, 64)
    omega = cube.solid_angles(6 * 64, 64)
    faces = np.asarray(ours["levels"]["0"], np.float32).reshape(6 * 64, 64, 4)[..., :3]
    sun_dir = bright_direction(faces, dirs, np.ones(omega.shape, bool),
                               level=0.5, weights=omega)
    sun_error = angle_deg(sun_dir, TO_BABYLON @ SUN)
    wrong_faces = np.asarray(wrong["levels"]["0"], np.float32).reshape(6 * 64, 64, 4)[..., :3]
    wrong_dir = bright_direction(wrong_faces, dirs, np.ones(omega.shape, bool),
                                 level=0.5, weights=omega)
    wrong_error = angle_deg(wrong_dir, TO_BABYLON @ SUN)
    # values: the decoded half floats are the file's RGBD codes as Babylon decodes them
    _, levels = babylon_env.read_env((tmp / "sun.env").read_bytes())
    for k in (0, 2):
        m = 64 >> k
        back = np.asarray(ours["levels"][str(k)], np.float32).reshape(6, m, m, 4)[..., :3]
        np.testing.assert_allclose(back, levels[k], rtol=4 * HALF_RTOL, atol=1e-3,
                                   err_msg=f"level {k}")
    expect = _faces_array(envmap.as_projection("cube", 64), engines.ENGINES["babylon"])
    back0 = faces.reshape(6, 64, 64, 3)
    bright = expect.max(-1) >= 1
    value_error = float((np.abs(back0 - expect)[bright] / expect[bright]).max())
    # a white PBR sphere (roughness 1) lit by the .env: brightest toward the sun as seen from +z
    image = np.array(lit["pixels"], np.float32).reshape(lit["n"], lit["n"], 4)[::-1, :, :3]
    normals, valid = sphere_normals(lit["n"])
    sphere_error = angle_deg(bright_direction(image, normals, valid), SUN)
    print(f"Babylon .env: irradiance within {100 * irr_error:.3f} % and {irr_angle:.2f} deg of "
          f"camlight's, {100 * own_error:.2f} % of Babylon's own polynomial; mip 0's sun "
          f"{sun_error:.2f} deg off (its pixels' polynomial {100 * pix_error:.2f} %), bright "
          f"texels within {100 * value_error:.2f} %; camlight's "
          f"GL faces: sun {wrong_error:.0f} deg, irradiance {bad_angle:.0f} deg off; a white PBR "
          f"sphere {sphere_error:.2f} deg")
    assert irr_error < 0.01 and irr_angle < 1.0
    assert own_error < BABYLON_OWN_RTOL and pix_error < BABYLON_OWN_RTOL
    assert sun_error < 1.0 and value_error < RGBD_BRIGHT_RTOL + 4 * HALF_RTOL
    # (c) the wrong variant fails the same checks
    assert wrong_error > 20 and bad_angle > 20
    # the canvas is 8-bit sRGB and the sphere a mesh (as tests/test_engines_browser.py)
    assert sphere_error < 1.5 * LIGHT_DIRECTION_DEG
    assert image[valid].mean() > 2 * image[~valid].mean()


# -- glTF 2.0 with EXT_lights_image_based ------------------------------------------------------

#: where Babylon's glTF loader puts a file's content: (x, y, z) -> (-x, y, z)
GLTF_TO_BABYLON = np.asarray(gltf_ibl.BABYLON_FROM_GLTF)


def test_gltf_ibl_is_the_extensions_layout(exported):
    tmp, envmap = exported
    assert main(["export", str(tmp / "sun.exr"), "--format", "gltf-ibl", "--size", "64",
                 "--samples", "32", "--out", str(tmp / "sun.glb")]) == 0
    data = (tmp / "sun.glb").read_bytes()
    magic, version, total = struct.unpack("<4sII", data[:12])
    assert (magic, version, total) == (b"glTF", 2, len(data))
    json_len, kind = struct.unpack("<I4s", data[12:20])
    assert kind == b"JSON" and json_len % 4 == 0
    doc = json.loads(data[20:20 + json_len])
    bin_len, kind = struct.unpack("<I4s", data[20 + json_len:28 + json_len])
    binary = data[28 + json_len:28 + json_len + bin_len]
    assert kind == b"BIN\0" and doc["buffers"] == [{"byteLength": bin_len}]
    assert doc["extensionsUsed"] == ["EXT_lights_image_based"]
    assert doc["scenes"][doc["scene"]]["extensions"]["EXT_lights_image_based"] == {"light": 0}
    light = doc["extensions"]["EXT_lights_image_based"]["lights"][0]
    assert (light["intensity"], light["rotation"], light["specularImageSize"]) == (
        1.0, [0, 0, 0, 1], 64)
    assert light["specularImages"] == [list(range(6 * k, 6 * k + 6)) for k in range(3)]
    # roughness 1 at the last level (faces 16), on the loader's lod scale (3 - 1) / log2(64)
    alphas = gltf_ibl.gltf_ibl_alphas(64)
    assert alphas[-1] == pytest.approx(1.0) and len(alphas) == 3
    want = babylon_env.irradiance_harmonics(sh_project_envmap(envmap), GLTF_TO_BABYLON)
    np.testing.assert_allclose(light["irradianceCoefficients"], want, rtol=1e-12)
    view = doc["bufferViews"][doc["images"][0]["bufferView"]]
    face = babylon_env.read_rgbd_png(binary[view["byteOffset"]:view["byteOffset"]
                                            + view["byteLength"]], 64)
    from camlight.export.formats import _GLTF_IN_BABYLON
    expect = _faces_array(envmap.as_projection("cube", 64), _GLTF_IN_BABYLON)[0]
    bright = expect.max(-1) >= 1
    np.testing.assert_allclose(face[bright], expect[bright], rtol=RGBD_BRIGHT_RTOL)
    # a constant map: only l00, pi x 2 sqrt(pi) L0 (irradiance, A_0 = pi)
    flat = EnvMap(np.full((32, 64, 3), 2.0, np.float32), "latlong")
    h = babylon_env.irradiance_harmonics(sh_project_envmap(flat), GLTF_TO_BABYLON)
    assert h[0] == pytest.approx([math.pi * 2 * math.sqrt(math.pi) * 2.0] * 3, rel=F32_RTOL)
    assert np.abs(h[1:]).max() < 1e-3 * h[0].max()  # l20: the 32-row quadrature


def _with_marker(doc: dict, direction) -> dict:
    """The exported .gltf with one more node, at 10 x `direction` in the file's frame."""
    out = json.loads(json.dumps(doc))
    out["nodes"] = [{"name": "marker", "translation": (10 * np.asarray(direction)).tolist()}]
    out["scenes"][0]["nodes"] = [0]
    return out


def test_babylon_gltf_loader_lights_where_the_file_says(exported):
    """Babylon's glTF loader (babylonjs-loaders 9.28, EXT_lights_image_based) sets the scene's
    environment from the .gltf / .glb: its harmonics are camlight's D(n) over the frame the
    loader gives the file's content (checked with a node the file places along the sun), and
    mip 0 read back as pixels shows the sun where that node is; the same file in the Babylon
    preset's axes (the .env's) puts the sun elsewhere."""
    tmp, envmap = exported
    for out in ("ibl.gltf", "ibl.glb"):
        assert main(["export", str(tmp / "sun.exr"), "--format", "gltf-ibl", "--size", "64",
                     "--samples", "32", "--out", str(tmp / out)]) == 0
    doc = json.loads((tmp / "ibl.gltf").read_text())
    (tmp / "marked.gltf").write_text(json.dumps(_with_marker(doc, SUN)))
    mips = [envmap.as_projection("cube", 64 >> k) for k in range(3)]
    preset = engines.ENGINES["babylon"]
    wrong, binary, _ = gltf_ibl.gltf_ibl_document(
        [_faces_array(m, preset) for m in mips],
        babylon_env.irradiance_harmonics(sh_project_envmap(envmap), preset.matrix))
    write_gltf(tmp / "wrong.gltf", _with_marker(wrong, SUN), binary=binary)
    with browser() as b, static_server(site(tmp)) as url:
        page = b.new_page()
        page.goto(f"{url}/pages/babylon_sphere.html", wait_until="commit")
        page.wait_for_function("window.camlightReady === true", timeout=120_000)
        marked = page.evaluate("s => window.gltfInfo(s)", {"gltf": f"{url}/marked.gltf",
                                                          "levels": [0]})
        glb = page.evaluate("s => window.gltfInfo(s)", {"gltf": f"{url}/ibl.glb", "levels": []})
        bad = page.evaluate("s => window.gltfInfo(s)", {"gltf": f"{url}/wrong.gltf",
                                                       "levels": [0]})
    assert (marked["width"], marked["level"]) == (64, 1)
    assert marked["lodGenerationScale"] == pytest.approx(2 / 6)
    marker = np.asarray(marked["nodes"]["marker"]) / 10
    frame_error = angle_deg(marker, GLTF_TO_BABYLON @ SUN)
    # (a) the environment's irradiance as Babylon's shader evaluates it
    n = _fibonacci(4000)
    want = sh_evaluate(sh_irradiance(sh_project_envmap(envmap)), n) / math.pi
    got = _babylon_d(np.asarray(marked["harmonics"]), n @ GLTF_TO_BABYLON.T)
    irr_error = float(np.abs(got - want).max() / want.max())
    irr_angle = angle_deg(_lobe_direction(got, n), _lobe_direction(want, n))
    glb_error = float(np.abs(np.subtract(glb["harmonics"], marked["harmonics"])).max())
    # (b) mip 0's sun against the marker (where the file's frame puts the sun)
    cube = get_projection("cube")
    dirs, _ = cube.pixel_directions(6 * 64, 64)
    omega = cube.solid_angles(6 * 64, 64)
    every = np.ones(omega.shape, bool)

    def sun_of(info):
        faces = np.asarray(info["levels"]["0"], np.float32).reshape(6 * 64, 64, 4)[..., :3]
        return bright_direction(faces, dirs, every, level=0.5, weights=omega), faces

    sun, faces = sun_of(marked)
    sun_error = angle_deg(sun, marker)
    wrong_sun, _ = sun_of(bad)
    wrong_error = angle_deg(wrong_sun, marker)
    wrong_irr = angle_deg(_lobe_direction(_babylon_d(np.asarray(bad["harmonics"]),
                                                     n @ GLTF_TO_BABYLON.T), n),
                          _lobe_direction(want, n))
    from camlight.export.formats import _GLTF_IN_BABYLON
    expect = _faces_array(mips[0], _GLTF_IN_BABYLON).reshape(6 * 64, 64, 3)
    bright = expect.max(-1) >= 1
    value_error = float((np.abs(faces - expect)[bright] / expect[bright]).max())
    print(f"Babylon glTF EXT_lights_image_based: loader frame {frame_error:.2f} deg; irradiance "
          f"within {100 * irr_error:.3f} % and {irr_angle:.2f} deg; mip 0's sun {sun_error:.2f} "
          f"deg from the file's, bright texels within {100 * value_error:.2f} %; .glb = .gltf "
          f"to {glb_error:.1e}; in the .env's axes: sun {wrong_error:.0f} deg, irradiance "
          f"{wrong_irr:.0f} deg off")
    assert frame_error < 1e-3  # the loader's (x, y, z) -> (-x, y, z)
    assert irr_error < 0.01 and irr_angle < 1.0 and glb_error < 1e-9
    assert sun_error < 1.0 and value_error < RGBD_BRIGHT_RTOL + 4 * HALF_RTOL
    assert wrong_error > 20 and wrong_irr > 20  # (c)


def test_gltf_validator_finds_no_error(exported):
    """The Khronos glTF-Validator (npm 2.0.0-dev.3.10, vendored) on both containers: 0 errors,
    0 warnings; its infos only say that it does not know the vendor extension (so the images
    only the extension uses look unused to it)."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("glTF validation needs Node.js (Debian: apt-get install nodejs)")
    tmp, _ = exported
    for name in ("v.glb", "v.gltf"):
        assert main(["export", str(tmp / "sun.exr"), "--format", "gltf-ibl", "--size", "32",
                     "--samples", "16", "--out", str(tmp / name)]) == 0
        out = subprocess.run([node, str(VALIDATOR), str(tmp / name)], capture_output=True,
                             text=True, check=True, timeout=120)
        report = json.loads(out.stdout)
        assert (report["errors"], report["warnings"]) == (0, 0), report
        assert {m["code"] for m in report["messages"]} <= {"UNSUPPORTED_EXTENSION",
                                                          "UNUSED_OBJECT"}
    # and it can tell: a buffer view running past its buffer is an error
    doc = json.loads((tmp / "v.gltf").read_text())
    doc["bufferViews"][-1]["byteLength"] += 64
    (tmp / "broken.gltf").write_text(json.dumps(doc))
    out = subprocess.run([node, str(VALIDATOR), str(tmp / "broken.gltf")], capture_output=True,
                         text=True, check=True, timeout=120)
    assert json.loads(out.stdout)["errors"] > 0
