"""Median cut, the dominant light, the ambient SH, glTF lights and `camlight lights`."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from camlight.cli import main
from camlight.colour import LUMA_WEIGHTS
from camlight.envmap import EnvMap
from camlight.errors import UsageError
from camlight.export import gltf_document, quaternion_from_z, write_gltf
from camlight.io import read_hdr_image, write_hdr_image
from camlight.lights import ambient_sh, dominant_light, extract_lights, median_cut
from camlight.projections import get_projection
from camlight.sh import sh_project_envmap

from conftest import envmap_path, write_unchecked_exr
from tolerances import (ENERGY_RTOL, F64_ATOL, F64_CHAIN_ATOL, F64_CHAIN_RTOL, JSON_ATOL,
                        LIGHT_DIRECTION_DEG)

ROOT = Path(__file__).resolve().parents[1]
SUN_RGB = np.array([5000.0, 4500.0, 4000.0])
SUN_RADIUS_DEG = 0.8


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def angle_deg(a, b) -> float:
    return math.degrees(math.acos(min(1.0, float(np.dot(unit(a), unit(b))))))


def sky(height=256, sun=None, supersample=4):
    """A lat-long sky: a bluish gradient brighter toward the zenith, a darker ground, and a sun
    disc of radius SUN_RADIUS_DEG at `sun` (supersampled so that its power is known exactly)."""
    ll = get_projection("latlong")
    h, w = height, 2 * height
    dirs, _ = ll.pixel_directions(h, w)
    up = np.clip(dirs[..., 1], 0, 1)
    base = np.where(dirs[..., 1] > 0, 0.3 + 0.9 * up, 0.15)[..., None]
    sky_rgb = (base * np.array([0.6, 0.8, 1.0])).astype(np.float32)
    if sun is None:
        return EnvMap(sky_rgb), EnvMap(sky_rgb)
    s = supersample
    offsets = (np.arange(s) + 0.5) / s
    cover = np.zeros((h, w))
    cos_r = math.cos(math.radians(SUN_RADIUS_DEG))
    for dy in offsets:
        for dx in offsets:
            uv = np.stack(np.meshgrid((np.arange(w) + dx) / w, (np.arange(h) + dy) / h), -1)
            d, _ = ll.uv_to_direction(uv)
            cover += (d @ unit(sun)) >= cos_r
    cover /= s * s
    data = sky_rgb + (cover[..., None] * SUN_RGB).astype(np.float32)
    return EnvMap(data.astype(np.float32)), EnvMap(sky_rgb)


SUNS = [unit([0.4, 0.6, -0.5]), unit([-0.7, 0.15, 0.2]), unit([0.05, 0.2, -1.0]),
        unit([0.3, 0.93, 0.1])]


@pytest.mark.parametrize("sun", SUNS, ids=["high-back", "low-left", "seam", "near-zenith"])
def test_dominant_light_finds_the_sun_within_2_degrees(sun):
    envmap, _ = sky(256, sun)
    dom = dominant_light(envmap)
    assert angle_deg(dom.direction, sun) < LIGHT_DIRECTION_DEG
    # the sun's power above the sky: pi r^2 (small-angle) times its radiance
    sun_power = SUN_RGB * 2 * math.pi * (1 - math.cos(math.radians(SUN_RADIUS_DEG)))
    np.testing.assert_allclose(dom.rgb, sun_power, rtol=0.03)
    assert dom.intensity == pytest.approx(float(dom.rgb @ LUMA_WEIGHTS.astype(np.float64)))


def test_dominant_light_beats_a_brighter_but_tiny_glint():
    """A one-pixel glint brighter than the sun, but with far less power, is not dominant."""
    sun = SUNS[0]
    envmap, _ = sky(256, sun)
    data = envmap.data.copy()
    data[200, 40] = 8_000.0  # a ground glint: radiance 1.7x the sun's, power about 1/4 of it
    dom = dominant_light(EnvMap(data))
    assert angle_deg(dom.direction, sun) < LIGHT_DIRECTION_DEG


def test_ambient_sh_removes_the_dominant_light():
    envmap, sky_only = sky(256, SUNS[0])
    dom = dominant_light(envmap)
    ambient = ambient_sh(envmap, dom)
    full = sh_project_envmap(envmap)
    sky_sh = sh_project_envmap(sky_only)
    # what is left is the sky (the sun is ~5x the sky's whole L00 here)
    assert np.abs(full - sky_sh).max() > 1.0
    np.testing.assert_allclose(ambient, sky_sh, atol=0.02 * sky_sh[0].max())
    # and ambient + a directional light of rgb along d is the whole map's SH again
    from camlight.sh import sh_basis
    np.testing.assert_allclose(ambient + np.outer(sh_basis(dom.direction), dom.rgb), full,
                               rtol=F64_CHAIN_RTOL, atol=F64_CHAIN_ATOL)


@pytest.mark.parametrize("count", [1, 8, 13, 64])
def test_median_cut_keeps_the_maps_power_and_splits_it_evenly(count):
    envmap, _ = sky(128)
    lights = median_cut(envmap, count)
    assert len(lights) == count
    total = sum(light.rgb for light in lights)
    np.testing.assert_allclose(total, envmap.energy(), rtol=F64_CHAIN_RTOL)
    assert sum(light.solid_angle for light in lights) == pytest.approx(4 * math.pi,
                                                                       rel=F64_CHAIN_RTOL)
    # every region holds about 1/count of the luminance power (cuts fall on pixel edges; an
    # odd count splits k : k + 1 in that ratio, so 13 regions hold 1/13 each too)
    powers = np.array([light.rgb @ LUMA_WEIGHTS.astype(np.float64) for light in lights])
    np.testing.assert_allclose(powers, powers.sum() / count, rtol=0.12)
    for light in lights:
        assert np.linalg.norm(light.direction) == pytest.approx(1.0)


def test_median_cut_regions_tile_the_map():
    envmap, _ = sky(64, SUNS[1])
    lights = median_cut(envmap, 32)
    cover = np.zeros(envmap.shape, dtype=int)
    for light in lights:
        r0, r1, c0, c1 = light.region
        cover[r0:r1, c0:c1] += 1
    assert np.all(cover == 1)


def test_median_cut_concentrates_lights_on_the_sun():
    sun = SUNS[0]
    envmap, _ = sky(256, sun)
    lights = median_cut(envmap, 32)
    near = [light for light in lights if angle_deg(light.direction, sun) < 3]
    sun_lum = float(SUN_RGB @ LUMA_WEIGHTS) * 2 * math.pi * (1 - math.cos(math.radians(0.8)))
    sun_share = sun_lum / float(envmap.energy() @ LUMA_WEIGHTS.astype(np.float64))
    # the sun holds most of the power, so most of the equal-power regions sit on it
    assert len(near) >= int(0.8 * sun_share * 32)


def test_power_is_kept_from_an_angular_map_within_1_percent():
    envmap, _ = sky(128, SUNS[2])
    angular = envmap.convert("angular", 192)
    lights = median_cut(angular, 16)
    total = sum(light.rgb for light in lights)
    np.testing.assert_allclose(total, angular.energy(), rtol=ENERGY_RTOL)


def test_bad_counts_and_black_maps_are_refused():
    envmap, _ = sky(32)
    for bad in (0, -3, 2.5):
        with pytest.raises(UsageError):
            median_cut(envmap, bad)
    with pytest.raises(ValueError, match="black"):
        extract_lights(EnvMap(np.zeros((16, 32, 3), np.float32)))


# -- glTF ----------------------------------------------------------------------------------

def rotate(q, v):
    """Rotate v by the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    u = np.array([x, y, z])
    return 2 * np.dot(u, v) * u + (w * w - np.dot(u, u)) * np.asarray(v) + 2 * w * np.cross(u, v)


@pytest.mark.parametrize("d", [[0, 0, 1], [0, 0, -1], [1, 0, 0], [0.2, -0.9, 0.3]])
def test_quaternion_points_the_node_minus_z_along_minus_direction(d):
    q = quaternion_from_z(d)
    assert np.linalg.norm(q) == pytest.approx(1.0)
    np.testing.assert_allclose(rotate(q, [0, 0, -1]), -unit(d), atol=F64_ATOL)


@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
def test_gltf_reads_back_with_pygltflib(tmp_path, suffix):
    pygltflib = pytest.importorskip("pygltflib")
    envmap, _ = sky(64, SUNS[0])
    lights = median_cut(envmap, 8)
    path = write_gltf(tmp_path / f"lights{suffix}", gltf_document(lights, lux_per_unit=683.0))
    gltf = pygltflib.GLTF2().load(str(path))
    assert gltf.asset.version == "2.0"
    assert "KHR_lights_punctual" in gltf.extensionsUsed
    gl_lights = gltf.extensions["KHR_lights_punctual"]["lights"]
    assert len(gl_lights) == len(gltf.nodes) == len(gltf.scenes[0].nodes) == 8
    for node, light in zip(gltf.nodes, lights):
        gl = gl_lights[node.extensions["KHR_lights_punctual"]["light"]]
        assert gl["type"] == "directional"
        # the light shines along the node's -Z: from the light toward the object
        np.testing.assert_allclose(rotate(node.rotation, [0, 0, -1]), -light.direction,
                                   atol=JSON_ATOL)
        assert max(gl["color"]) == pytest.approx(1.0)
        np.testing.assert_allclose(np.array(gl["color"]) * gl["intensity"], 683.0 * light.rgb,
                                   rtol=F64_CHAIN_RTOL)


# -- the command ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def sky_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("lights") / "sky.exr"
    envmap, _ = sky(128, SUNS[0])
    write_hdr_image(path, envmap.data)
    return path


def test_cli_writes_json_gltf_and_preview(sky_file, tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(["lights", str(sky_file), "--count", "16", "--json", str(out / "l.json"),
               "--gltf", str(out / "l.gltf"), "--preview", str(out / "l.png")])
    assert rc == 0
    doc = json.loads((out / "l.json").read_text())
    assert len(doc["lights"]) == 16
    assert set(doc["lights"][0]) == {"direction", "rgb", "solid_angle"}
    assert set(doc["dominant"]) == {"direction", "rgb", "intensity"}
    assert np.asarray(doc["ambient_sh"]).shape == (9, 3)
    assert angle_deg(doc["dominant"]["direction"], SUNS[0]) < LIGHT_DIRECTION_DEG
    envmap = EnvMap(read_hdr_image(sky_file))
    np.testing.assert_allclose(np.sum([l["rgb"] for l in doc["lights"]], axis=0),
                               envmap.energy(), rtol=ENERGY_RTOL)
    gltf = json.loads((out / "l.gltf").read_text())
    assert len(gltf["nodes"]) == 16
    import cv2
    png = cv2.imread(str(out / "l.png"))
    assert png is not None and png.shape[1] == 2 * png.shape[0]
    assert "dominant light" in capsys.readouterr().out


def test_preview_draws_lights_yellow_and_the_dominant_light_red():
    """The colours docs/lighting-design.md names: yellow dots at the lights, a red ring."""
    from camlight.lights import direction_to_latlong_pixel
    from camlight.render.figures import lights_preview

    envmap, _ = sky(64, SUNS[0])
    design = extract_lights(envmap, 8)
    img = lights_preview(envmap, design, width=512)              # RGB, uint8
    h, w = img.shape[:2]
    away = [light for light in design.lights  # dots not under the dominant light's marks
            if angle_deg(light.direction, design.dominant.direction) > 30]
    assert away
    for light in away:
        row, col = direction_to_latlong_pixel(light.direction, h, w)
        r, g, b = img[int(row), int(col)].astype(int)
        assert r > 200 and g > 180 and b < 80, (r, g, b)         # yellow, not cyan
    row, col = direction_to_latlong_pixel(design.dominant.direction, h, w)
    ring = max(4, int(round(design.dominant.cone_rad / math.pi * h)))
    around = img[int(row) - ring - 2:int(row) + ring + 3, int(col) - ring - 2:int(col) + ring + 3]
    red = (around[..., 0] > 200) & (around[..., 1] < 90) & (around[..., 2] < 90)
    assert red.sum() > 2 * ring                                 # the ring is drawn in red


def test_sheet_panels_have_distinct_letters_and_labels_without_a_ghost():
    """Each sheet panel has its own letter, in order; a label is white text on a dark box with
    nothing darker than the box (the old black outline left a ghost copy of the last letter)."""
    from camlight.render.figures import SHEET_LABELS
    from camlight.render.labels import draw_label, label_image

    letters = [label[1] for label in SHEET_LABELS]
    assert letters == list("abcdefg"[:len(SHEET_LABELS)])
    label = label_image("(a) frame")
    assert label.min() == 24 and label.max() == 255
    assert (label[..., 0] == label[..., 1]).all() and (label[..., 1] == label[..., 2]).all()
    on_white = draw_label(np.full((40, 200, 3), 255, np.uint8), "(a) frame")
    lh, lw = label.shape[:2]
    assert on_white[4:4 + lh, 4:4 + lw].min() >= 24 and (on_white[4 + lh:] == 255).all()
    assert (on_white[:, 4 + lw:] == 255).all()                  # nothing past the label's box


def test_cli_bad_input_one_line_nonzero_nothing_written(sky_file, tmp_path, capsys):
    out = tmp_path / "l.json"
    assert main(["lights", str(tmp_path / "missing.exr"), "--json", str(out)]) == 1
    err = capsys.readouterr().err
    assert "no such file" in err and err.count("\n") == 1
    with pytest.raises(SystemExit) as exc:
        main(["lights", str(sky_file), "--count", "-2", "--json", str(out)])
    assert exc.value.code == 2
    assert main(["lights", str(sky_file), "--json", str(tmp_path / "l.txt")]) == 2
    assert main(["lights", str(sky_file), "--cone", "60"]) == 2
    # a NaN in the map
    bad = np.ones((16, 32, 3), np.float32)
    bad[3, 4, 1] = np.nan
    nan_path = write_unchecked_exr(tmp_path / "nan.exr", bad)
    capsys.readouterr()
    assert main(["lights", str(nan_path), "--json", str(out)]) == 1
    assert "NaN" in capsys.readouterr().err
    assert not out.exists()
    assert list(tmp_path.glob(".*")) == []


@pytest.mark.parametrize("name", ["blender_city", "blender_sunrise"])
def test_real_suns(name):
    """On real panoramas with a clear sun the dominant light is the sun: within 2 degrees of the
    centroid of the pixels at least half as bright as the brightest; power kept to 1e-9."""
    envmap = EnvMap(read_hdr_image(envmap_path(name)))
    dirs, _ = envmap.directions()
    lum = envmap.data @ LUMA_WEIGHTS
    hot = lum >= 0.5 * lum.max()
    sun = ((lum * envmap.solid_angles())[hot] @ dirs[hot])
    dom = dominant_light(envmap)
    assert angle_deg(dom.direction, sun) < LIGHT_DIRECTION_DEG
    lights = median_cut(envmap, 32)
    np.testing.assert_allclose(sum(light.rgb for light in lights), envmap.energy(),
                               rtol=F64_CHAIN_RTOL)
