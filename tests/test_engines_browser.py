"""The engine presets, verified in the real engines: three.js r187, Filament 1.53 and
Babylon.js 9.28 in headless Chromium (tests/browser_support.py). A white sphere lit by camlight's exports, loaded the way a
user of each engine would, must be brightest where camlight's own render of the same sphere
is (within 2 degrees); without the preset (camlight's GL conventions as they are) three.js gets
it wrong, which shows the test can tell."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from browser_support import (angle_deg, bright_direction, browser, site, sphere_normals,
                             static_server)
from camlight.cli import main
from camlight.io import read_hdr_image, write_hdr_image
from camlight.projections import get_projection
from tolerances import LIGHT_DIRECTION_DEG

#: the sun: off every axis, so that any flip or quarter turn moves it by tens of degrees
SUN = np.array([0.55, 0.45, 0.70]) / np.linalg.norm([0.55, 0.45, 0.70])


def sun_latlong(h: int = 64) -> np.ndarray:
    """A lat-long map: ambient 0.05 and a 7-degree disc of radiance 20 around SUN."""
    dirs, _ = get_projection("latlong").pixel_directions(h, 2 * h)
    image = np.full((h, 2 * h, 3), 0.05, np.float32)
    image[dirs @ SUN > math.cos(math.radians(7))] = 20.0
    return image


def camlight_sphere(envmap: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """camlight's own render of the white sphere: D(n) = (1/pi) int L max(0, n.w) dw, summed
    exactly over the map's pixels; with its normals and disc mask (row 0 at the top)."""
    proj = get_projection("latlong")
    h, w = envmap.shape[:2]
    dirs, _ = proj.pixel_directions(h, w)
    omega = proj.solid_angles(h, w)
    normals, valid = sphere_normals(n)
    weights = np.maximum(normals.reshape(-1, 3) @ dirs.reshape(-1, 3).T, 0) * omega.ravel()
    image = (weights @ envmap.reshape(-1, 3) / math.pi).reshape(n, n, 3)
    return image, normals, valid


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("engines")
    env = sun_latlong()
    write_hdr_image(tmp / "sun.exr", env)
    return tmp, env


def _export(tmp, *args):
    assert main(["export", str(tmp / "sun.exr"), *args]) == 0


def _three(tmp, specs):
    """Render each spec in the three.js page; returns {name: (image rows top first)}."""
    out = {}
    with browser() as b, static_server(site(tmp)) as url:
        page = b.new_page()
        page.goto(f"{url}/pages/three_sphere.html", wait_until="commit")
        page.wait_for_function("window.camlightReady === true", timeout=120_000)
        for name, spec in specs.items():
            res = page.evaluate("spec => window.renderSphere(spec)", spec)
            n = res["n"]
            out[name] = np.array(res["pixels"], np.float32).reshape(n, n, 4)[::-1, :, :3]
    return out


def test_three_presets_light_the_sphere_where_camlight_does(scene):
    tmp, env = scene
    _export(tmp, "--for", "three", "--format", "sh-json", "--out", str(tmp / "sh.json"))
    _export(tmp, "--for", "three", "--format", "cube-faces", "--size", "32",
            "--out", str(tmp / "cube_hdr"))
    _export(tmp, "--for", "three", "--format", "cube-faces", "--size", "32", "--ext", "exr",
            "--out", str(tmp / "cube_exr"))
    _export(tmp, "--for", "three", "--format", "latlong", "--out", str(tmp / "three_ll.hdr"))
    _export(tmp, "--for", "three", "--format", "latlong", "--out", str(tmp / "three_ll.exr"))
    # without the preset: camlight's own GL faces and lat-long, as a user would load them
    _export(tmp, "--format", "cube-faces", "--size", "32", "--ext", "hdr",
            "--out", str(tmp / "cube_gl"))
    _export(tmp, "--format", "cube-faces", "--size", "32", "--ext", "exr", "--flip-x",
            "--out", str(tmp / "cube_flipx_exr"))
    faces = ("px", "nx", "py", "ny", "pz", "nz")
    sh = json.loads((tmp / "sh.json").read_text())["engine"]["flat"]
    specs = {
        "sh": {"kind": "sh", "sh": sh},
        "cube-hdr": {"kind": "cube-hdr", "urls": [f"/cube_hdr/{f}.hdr" for f in faces]},
        "cube-exr": {"kind": "cube-exr", "urls": [f"/cube_exr/{f}.exr" for f in faces]},
        "latlong-hdr": {"kind": "latlong", "url": "/three_ll.hdr"},
        "latlong-exr": {"kind": "latlong", "url": "/three_ll.exr"},
        "unpreset-cube": {"kind": "cube-hdr", "urls": [f"/cube_gl/{f}.hdr" for f in faces]},
        "unpreset-latlong": {"kind": "latlong", "url": "/sun.exr"},
        "flipx-exr": {"kind": "cube-exr", "urls": [f"/cube_flipx_exr/{f}.exr" for f in faces]},
    }
    images = _three(tmp, specs)
    n = next(iter(images.values())).shape[0]
    ours, normals, valid = camlight_sphere(env, n)
    expected = bright_direction(ours, normals, valid)
    assert angle_deg(expected, SUN) < 3.0  # the estimator itself finds the sun
    errors = {k: angle_deg(bright_direction(im, normals, valid), expected)
              for k, im in images.items()}
    print("three.js bright-side error vs camlight's render (deg):",
          {k: round(v, 2) for k, v in errors.items()})
    for name in ("sh", "cube-hdr", "cube-exr", "latlong-hdr", "latlong-exr"):
        assert errors[name] < LIGHT_DIRECTION_DEG, (name, str({k: round(v, 2)
                                                               for k, v in errors.items()}))
        lit = images[name][valid].mean()
        assert 0.5 < lit / ours[valid].mean() < 2.0, (name, lit)  # lit, and at the right level
    # camlight's GL conventions as they are: the cube mirrored, the lat-long turned
    # and EXR faces top row first (as camlight writes them) come out wrong through EXRLoader
    assert min(errors["unpreset-cube"], errors["unpreset-latlong"], errors["flipx-exr"]) > 20


def _sphere_glb(path):
    """A white, fully rough, non-metallic unit sphere as glTF binary (trimesh)."""
    trimesh = pytest.importorskip("trimesh")
    mesh = trimesh.creation.icosphere(subdivisions=5, radius=1.0)
    mesh.visual = trimesh.visual.TextureVisuals(material=trimesh.visual.material.PBRMaterial(
        baseColorFactor=[255, 255, 255, 255], metallicFactor=0.0, roughnessFactor=1.0))
    path.write_bytes(mesh.export(file_type="glb", include_normals=True))
    return path


def _filament(tmp, spec):
    """Render one spec in the Filament page; the canvas screenshot as float RGB, rows top
    first (8-bit, display-encoded: the direction estimator needs no linear values)."""
    import cv2

    with browser() as b, static_server(site(tmp)) as url:
        page = b.new_page(viewport={"width": 96, "height": 96})
        page.goto(f"{url}/pages/filament_sphere.html", wait_until="commit")
        page.wait_for_function("window.camlightReady === true", timeout=120_000)
        page.evaluate("spec => window.setupFilament(spec)", spec)
        page.wait_for_function("(window.filamentFrames || 0) > 5", timeout=120_000)
        png = page.locator("#c").screenshot(timeout=120_000)
    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)[..., ::-1]
    return image.astype(np.float32) / 255.0


def _view_directions(n: int) -> np.ndarray:
    """World directions of the pixel centres (rows top first) of a 90-degree camera at the
    origin looking along +z with +y up: image right is -x."""
    c = (np.arange(n) + 0.5) / n * 2 - 1
    x, y = np.meshgrid(c, -c)
    d = np.stack([-x, y, np.ones_like(x)], axis=-1)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def test_filament_preset_skybox_and_sh_land_where_camlight_puts_them(scene):
    tmp, env = scene
    _export(tmp, "--for", "filament", "--format", "cube-faces", "--size", "32",
            "--out", str(tmp / "fil_cube"))
    _export(tmp, "--for", "filament", "--format", "sh-json", "--out", str(tmp / "fil_sh.json"))
    faces = np.concatenate([read_hdr_image(tmp / "fil_cube" / f"{f}.exr")
                            for f in ("px", "nx", "py", "ny", "pz", "nz")])
    sky = _filament(tmp, {"kind": "skybox", "size": 32,
                          "faces": faces.astype(np.float32).ravel().tolist()})
    dirs = _view_directions(sky.shape[0])
    seen = bright_direction(sky, dirs, np.ones(sky.shape[:2], bool), level=0.5,
                            weights=np.ones(sky.shape[:2]))
    sky_error = angle_deg(seen, SUN)
    mirrored = bright_direction(sky[:, ::-1], dirs, np.ones(sky.shape[:2], bool), level=0.5,
                                weights=np.ones(sky.shape[:2]))
    sh = json.loads((tmp / "fil_sh.json").read_text())["engine"]["flat"]
    glb = _sphere_glb(tmp / "sphere.glb")
    lit = _filament(tmp, {"kind": "sh", "sh": sh, "glb": f"/{glb.name}"})
    ours, normals, valid = camlight_sphere(env, lit.shape[0])
    sh_error = angle_deg(bright_direction(lit, normals, valid),
                         bright_direction(ours, normals, valid))
    print(f"Filament: skybox sun {sky_error:.2f} deg off, SH-lit sphere {sh_error:.2f} deg off")
    assert sky_error < LIGHT_DIRECTION_DEG
    assert angle_deg(mirrored, SUN) > 20  # a mirrored sky would be caught
    assert sh_error < LIGHT_DIRECTION_DEG
    assert lit[valid].mean() > 2 * lit[~valid].mean()  # the sphere is lit, the background not


def _babylon(tmp, calls):
    """Run each (function, spec) of the Babylon page; returns their results in order."""
    out = []
    with browser() as b, static_server(site(tmp)) as url:
        page = b.new_page()
        page.goto(f"{url}/pages/babylon_sphere.html", wait_until="commit")
        page.wait_for_function("window.camlightReady === true", timeout=120_000)
        for name, spec in calls:
            spec = {k: (f"{url}/{v}" if k == "hdr" else v) for k, v in spec.items()}
            out.append(page.evaluate(f"spec => window.{name}(spec)", spec))
    return out


def test_babylon_preset_lights_where_camlight_does(tmp_path):
    """`--for babylon --format latlong` loaded with Babylon's plain HDRCubeTexture: the
    irradiance Babylon computes from it (its spherical polynomial, what PBRMaterial's diffuse
    reads) is brightest within 1 degree of the sun (in Babylon's left-handed axes, camlight's z
    mirrored) for four suns; a white PBR sphere it lights is brightest near the sun as seen
    from camlight's +z; camlight's own lat-long is tens of degrees off. Babylon reads the
    nearest pixel of its own (rounded) coordinate, half a pixel off: 1.1 degrees at 128 rows,
    0.5-0.6 at 256, so the map here has 256."""
    h = 256
    dirs, _ = get_projection("latlong").pixel_directions(h, 2 * h)
    suns = [np.array(s) / np.linalg.norm(s) for s in
            ([0.55, 0.45, 0.70], [0.1, 0.9, -0.3], [-0.6, -0.2, 0.4], [0.3, -0.1, -0.9])]
    calls = []
    for i, sun in enumerate(suns):
        image = np.full((h, 2 * h, 3), 0.05, np.float32)
        image[dirs @ sun > math.cos(math.radians(7))] = 20.0
        write_hdr_image(tmp_path / f"sun{i}.exr", image)
        assert main(["export", str(tmp_path / f"sun{i}.exr"), "--for", "babylon", "--format",
                     "latlong", "--out", str(tmp_path / f"sun{i}.hdr")]) == 0
        calls.append(("irradiance", {"hdr": f"sun{i}.hdr", "size": h}))
    assert main(["export", str(tmp_path / "sun0.exr"), "--format", "latlong",
                 "--out", str(tmp_path / "own.hdr")]) == 0
    calls += [("irradiance", {"hdr": "own.hdr", "size": h}),
              ("renderSphere", {"hdr": "sun0.hdr", "size": h})]
    *polys, own, lit = _babylon(site(tmp_path), calls)
    to_babylon = np.array([1.0, 1.0, -1.0])
    errors = []
    for sun, p in zip(suns, polys):
        d = np.array([p["x"][0], p["y"][0], p["z"][0]])  # red channel's linear terms
        errors.append(angle_deg(d / np.linalg.norm(d), sun * to_babylon))
    d = np.array([own["x"][0], own["y"][0], own["z"][0]])
    own_error = angle_deg(d / np.linalg.norm(d), suns[0] * to_babylon)
    n = lit["n"]
    image = np.array(lit["pixels"], np.float32).reshape(n, n, 4)[::-1, :, :3]  # GL rows
    normals, valid = sphere_normals(n)
    sphere_error = angle_deg(bright_direction(image, normals, valid), suns[0])
    print(f"Babylon: irradiance {max(errors):.2f} deg off (worst of 4 suns), white sphere "
          f"{sphere_error:.2f} deg; camlight's own lat-long {own_error:.0f} deg off")
    assert max(errors) < 1.0
    assert own_error > 20
    # the canvas is 8-bit sRGB and the sphere a mesh: a looser bound than Babylon's own numbers
    assert sphere_error < 1.5 * LIGHT_DIRECTION_DEG
    assert image[valid].mean() > 2 * image[~valid].mean()
