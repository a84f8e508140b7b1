"""The three.js client (clients/three/, npm `camlight-three`) in headless Chromium with three.js
r187, against a running `camlight serve`: a white sphere lit by the module's one wiring must
match camlight's own render of it from the server's diffuse map within 2% on every side; the
double-counted wiring (three.js's irradiance from scene.environment on top of the LightProbe,
the dominant light added once more, as the old example had it) must be more than 30% too bright
on the lit side, in the same test; a chrome sphere's reflections must be the glossy map."""

from __future__ import annotations

import json

import numpy as np
import pytest

from browser_support import browser, site, sphere_normals, static_server
from camlight.envmap import EnvMap
from conftest import ROOT
from serve_support import running_server, wait_for_frames

CLIENT = ROOT / "clients" / "three"
#: a side's mean within this of camlight's own render (the issue's target: 2%)
SIDE_RTOL = 0.02
#: the double-counted wiring is at least this much too bright on the lit side
DOUBLED_AT_LEAST = 0.30
LUMA = np.array([0.2126, 0.7152, 0.0722])


def test_the_package_is_the_served_file_and_publishable():
    """clients/three/ is an npm package as it is; camlight serve ships the same file."""
    from camlight.serve.app import CLIENT_MODULE

    package = json.loads((CLIENT / "package.json").read_text())
    assert package["name"] == "camlight-three" and package["type"] == "module"
    assert package["main"] in package["files"] and (CLIENT / package["main"]).is_file()
    assert "three" in package["peerDependencies"]
    assert CLIENT_MODULE.read_bytes() == (CLIENT / package["main"]).read_bytes(), \
        "copy clients/three/camlight-three.js to src/camlight/serve/static/client/"
    import camlight
    assert package["version"] == camlight.__version__


def _sides(image, normals, valid):
    """Mean luminance on each side of the sphere as the camera sees it: its right, left, top
    and bottom halves (+x, -x, +y, -y) and its front (+z, normals within 60 degrees)."""
    lum = image[..., :3] @ LUMA
    out = {}
    for name, axis in (("+x", (1, 0, 0)), ("-x", (-1, 0, 0)), ("+y", (0, 1, 0)),
                       ("-y", (0, -1, 0)), ("+z", (0, 0, 1))):
        sel = valid & (normals @ np.array(axis, float) > (0.5 if name == "+z" else 0.0))
        out[name] = float(lum[sel].mean())
    return out


def _render(page, spec):
    res = page.evaluate("spec => window.renderSphere(spec)", spec)
    n = res["n"]
    return np.array(res["pixels"], np.float32).reshape(n, n, 4)[::-1, :, :3], res


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("client_three")
    with static_server(site(tmp)) as page_url, \
            running_server(allowed_origins=(page_url,), sim_turn_deg_s=0.0) as (url, hub), \
            browser() as b:
        wait_for_frames(hub, 3)
        page = b.new_page()
        errors = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        host = url.removeprefix("http://")
        page.goto(f"{page_url}/pages/camlight_three_sphere.html?server={host}",
                  wait_until="commit")
        page.wait_for_function(
            "window.camlightReady === true && ['plain', 'directional'].every(k => "
            "window.camlightLighting[k].lighting.estimates >= 3 && "
            "window.camlightLighting[k].lighting.environments >= 1)", timeout=180_000)
        images = {name: _render(page, spec) for name, spec in {
            "module": {"scene": "plain"},
            "doubled": {"scene": "plain", "doubled": True},
            "directional": {"scene": "directional"},
            "chrome": {"scene": "plain", "material": "chrome"},
        }.items()}
        estimate = hub.snapshot().estimate
        assert not errors, errors
    return images, estimate


def test_the_module_lights_a_sphere_as_camlight_does_and_double_counting_shows(rendered):
    images, estimate = rendered
    n = images["module"][0].shape[0]
    normals, valid = sphere_normals(n)
    reference = EnvMap(estimate.diffuse, "angular").sample(normals)  # white: D(n)
    ref = _sides(reference, normals, valid)
    got = _sides(images["module"][0], normals, valid)
    directional = _sides(images["directional"][0], normals, valid)
    doubled = _sides(images["doubled"][0], normals, valid)
    for name, sides in (("module", got), ("directional", directional), ("doubled", doubled)):
        print(f"{name}: " + ", ".join(f"{side} {100 * (sides[side] / ref[side] - 1):+.1f}%"
                                      for side in ref))
    for side in ref:
        assert got[side] == pytest.approx(ref[side], rel=SIDE_RTOL), (side, got, ref)
    # the dominant light as a DirectionalLight, taken out of the probe: the same energy
    for side in ref:
        assert directional[side] == pytest.approx(ref[side], rel=0.05), (side, directional, ref)
    # the double-counted wiring: measurably wrong where the light comes from
    lit = max(ref, key=ref.get)
    assert doubled[lit] > (1 + DOUBLED_AT_LEAST) * ref[lit], (lit, doubled, ref)


def test_the_environment_gives_the_glossy_reflections(rendered):
    """A mirror sphere shows G(r), r the view direction reflected about the normal: the
    environment is the glossy map, oriented as camlight's world (the `three` preset)."""
    images, estimate = rendered
    image = images["chrome"][0]
    n = image.shape[0]
    normals, valid = sphere_normals(n)
    view = np.array([0.0, 0.0, 1.0])
    r = 2 * (normals @ view)[..., None] * normals - view
    reference = EnvMap(estimate.glossy, "angular").sample(r / np.linalg.norm(r, axis=-1,
                                                                              keepdims=True))
    ref = _sides(reference, normals, valid & (normals[..., 2] > 0.3))
    got = _sides(image, normals, valid & (normals[..., 2] > 0.3))
    print("chrome: " + ", ".join(f"{side} {100 * (got[side] / ref[side] - 1):+.1f}%"
                                 for side in ref))
    for side in ref:  # PMREM resamples the lat-long to a cube: a few percent
        assert got[side] == pytest.approx(ref[side], rel=0.1), (side, got, ref)
