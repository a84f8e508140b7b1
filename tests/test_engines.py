"""Engine presets without a browser: the documented conventions of each engine, tested
numerically (camlight.engines, docs/engines.md), and `export --for` / `lights --for`."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from camlight import engines
from camlight.cli import main
from camlight.envmap import EnvMap
from camlight.io import read_hdr_image, write_hdr_image
from camlight.projections import get_projection
from camlight.export.forms import sh_prescale_factors
from camlight.sh import sh_basis, sh_evaluate, sh_irradiance, sh_project_envmap
from tolerances import F32_CHAIN_ATOL, F64_CHAIN_ATOL

SUN = np.array([0.55, 0.45, 0.70]) / np.linalg.norm([0.55, 0.45, 0.70])


def sun_map(h: int = 64) -> EnvMap:
    dirs, _ = get_projection("latlong").pixel_directions(h, 2 * h)
    image = np.full((h, 2 * h, 3), 0.05, np.float32)
    image[dirs @ SUN > math.cos(math.radians(5))] = 20.0
    return EnvMap(image, "latlong")


def brightest_uv(image: np.ndarray) -> tuple[float, float]:
    lum = image.sum(axis=-1)
    w = np.where(lum > 0.5 * lum.max(), lum, 0)
    i, j = np.nonzero(w)
    # the sun never straddles the seam here: a plain centroid of pixel centres
    return ((j + 0.5).mean() / image.shape[1], (i + 0.5).mean() / image.shape[0])


# The engines' own formulas, written out from their shaders as documented, independent of
# camlight.engines: direction in the engine's world -> (u, v from the top row).
def unity_panoramic(d):  # Skybox/Panoramic ToRadialCoords, v = 1 at the top
    u = 0.5 - math.atan2(d[2], d[0]) / (2 * math.pi)
    v = 1 - math.acos(d[1]) / math.pi
    return u % 1, 1 - v


def blender_equirect(d):  # Cycles direction_to_equirectangular, z up
    u = (math.atan2(d[1], d[0]) - math.pi) / (-2 * math.pi)
    v = (math.acos(d[2] / np.linalg.norm(d)) - math.pi / 2) / (-math.pi) + 0.5
    return u % 1, 1 - v


def godot_sky(d):  # Godot 4 sky.glsl: (atan(x, -z) in [0, 2pi), acos(y)) / (2pi, pi), v down
    a = math.atan2(d[0], -d[2])
    return (a + 2 * math.pi if a < 0 else a) / (2 * math.pi), math.acos(d[1]) / math.pi


def babylon_hdr_cube(d):  # Babylon HDRCubeTexture as measured in Babylon 9.28 (left-handed)
    return (math.atan2(d[0], d[2]) / (2 * math.pi) + 0.5) % 1, math.acos(d[1]) / math.pi


def three_equirect(d):  # three.js equirectUv, flipY texture: v = 1 at the top
    u = math.atan2(d[2], d[0])
    return (u / (2 * math.pi) + 0.5) % 1, 1 - (math.asin(d[1]) / math.pi + 0.5)


@pytest.mark.parametrize("name, formula, world_to_engine", [
    ("unity", unity_panoramic, lambda w: np.array([w[0], w[1], -w[2]])),
    ("blender", blender_equirect, lambda w: np.array([w[0], -w[2], w[1]])),
    ("three", three_equirect, lambda w: w),
    ("godot", godot_sky, lambda w: w),
    ("babylon", babylon_hdr_cube, lambda w: np.array([w[0], w[1], -w[2]])),
    ("unity-hdrp", unity_panoramic, lambda w: np.array([w[0], w[1], -w[2]])),
])
def test_latlong_lands_the_sun_where_the_engines_formula_reads_it(name, formula,
                                                                  world_to_engine):
    image = engines.engine_latlong(sun_map(), engines.get_engine(name), 64)
    u, v = brightest_uv(image)
    eu, ev = formula(world_to_engine(SUN))
    assert abs(u - eu) < 0.01 and abs(v - ev) < 0.01, (name, (u, v), (eu, ev))
    cu, cv = brightest_uv(sun_map().data)
    if name == "godot":  # Godot's sky formula is camlight's own lat-long, texel for texel
        np.testing.assert_array_equal(image, sun_map().data)
    else:  # camlight's own lat-long is not what any of the others reads
        assert abs(cu - eu) > 0.1


def test_presets_are_exact_texel_permutations():
    env = sun_map()
    for name in ("three", "blender", "unity", "godot", "babylon"):
        image = engines.engine_latlong(env, engines.get_engine(name), 64)
        assert sorted(np.unique(image)) == sorted(np.unique(env.data))  # no blur
        assert math.isclose(image.sum(), env.data.sum(), rel_tol=1e-6)


def test_unity_cube_faces_mirror_z_and_three_mirror_x():
    """A GL sampler (camlight's cube table) reading the engine's faces with the engine's own
    sampling direction returns L of the camlight direction it stands for."""
    rng = np.random.default_rng(3)
    env = EnvMap(rng.random((32, 64, 3)).astype(np.float32), "latlong")
    cube = get_projection("cube")
    for name, sample_dir in (("unity", lambda w: w * [1, 1, -1]),
                             ("unity-hdrp", lambda w: w * [1, 1, -1]),
                             ("three", lambda w: w * [-1, 1, 1]),
                             ("filament", lambda w: w)):
        faces = engines.engine_cube_faces(env, engines.get_engine(name), 16, "hdr")
        strip = np.concatenate([faces[f] for f in ("px", "nx", "py", "ny", "pz", "nz")])
        dirs, _ = cube.pixel_directions(96, 16)
        w = dirs.reshape(-1, 3)
        from camlight.envmap import sample_image
        got = sample_image(strip, cube, sample_dir(w))
        want = sample_image(env.data, env.proj, w)
        np.testing.assert_allclose(got, want, atol=F32_CHAIN_ATOL, err_msg=name)


def test_engine_sh_evaluates_the_same_radiance_in_the_engines_axes():
    rng = np.random.default_rng(5)
    c = rng.normal(size=(9, 3))
    w = rng.normal(size=(50, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    for name in ("unity", "unreal", "three"):
        preset = engines.get_engine(name)
        got = engines.engine_sh(c, preset)["coefficients"]
        if preset.sh_form == "unity":  # pre-scaled: back to radiance coefficients
            got = got / sh_prescale_factors()[:, None]
        np.testing.assert_allclose(sh_basis(w @ preset.matrix.T) @ got, sh_basis(w) @ c,
                                   atol=F64_CHAIN_ATOL, err_msg=name)
    # Unreal: the viewer looks along +x; camlight's +z (toward the user) is Unreal's -x
    np.testing.assert_allclose(engines.engine_directions([0, 0, 1], engines.get_engine(
        "unreal")), [-1, 0, 0])
    assert np.linalg.det(engines.get_engine("unreal").matrix) == pytest.approx(-1)
    assert np.linalg.det(engines.get_engine("blender").matrix) == pytest.approx(1)


def test_unknown_engine_lists_the_valid_ones():
    with pytest.raises(Exception, match=", ".join(engines.ENGINES)):
        engines.get_engine("babylon2")


def test_export_for_engines_on_the_command_line(tmp_path, capsys):
    write_hdr_image(tmp_path / "sun.exr", sun_map().data)
    src = str(tmp_path / "sun.exr")
    assert main(["export", src, "--for", "blender", "--format", "latlong",
                 "--out", str(tmp_path / "b.hdr")]) == 0
    u, v = brightest_uv(read_hdr_image(tmp_path / "b.hdr"))
    eu, ev = blender_equirect(np.array([SUN[0], -SUN[2], SUN[1]]))
    assert abs(u - eu) < 0.01 and abs(v - ev) < 0.01
    assert main(["export", src, "--for", "unity", "--format", "sh-json",
                 "--out", str(tmp_path / "u.json")]) == 0
    doc = json.loads((tmp_path / "u.json").read_text())
    assert doc["engine"]["engine"] == "unity" and len(doc["engine"]["flat"]) == 27
    c = sh_project_envmap(sun_map())  # Unity's z is camlight's -z; its form is pre-scaled
    np.testing.assert_allclose(np.asarray(doc["engine"]["coefficients"])[2],
                               -c[2] * sh_prescale_factors()[2], atol=F32_CHAIN_ATOL)
    assert main(["export", src, "--for", "three", "--format", "cube-faces", "--size", "8",
                 "--out", str(tmp_path / "faces")]) == 0
    assert {p.name for p in (tmp_path / "faces").iterdir()} == {
        "px.hdr", "nx.hdr", "py.hdr", "ny.hdr", "pz.hdr", "nz.hdr", "manifest.json"}
    capsys.readouterr()
    # what an engine cannot take, and --flip-x on top of a preset: one line, exit 2
    for argv in (["--for", "blender", "--format", "cube-faces", "--out", str(tmp_path / "x")],
                 ["--for", "three", "--format", "cube-faces", "--flip-x", "--out",
                  str(tmp_path / "y")],
                 ["--for", "unreal", "--format", "latlong", "--out", str(tmp_path / "z.exr")],
                 ["--for", "nosuch", "--format", "latlong", "--out", str(tmp_path / "z.exr")]):
        try:
            code = main(["export", src, *argv])
        except SystemExit as exc:  # argparse's own choice check
            code = exc.code
        assert code == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err, err
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_lights_for_three_writes_lux_in_the_maps_units(tmp_path):
    write_hdr_image(tmp_path / "sun.exr", sun_map().data)
    assert main(["lights", str(tmp_path / "sun.exr"), "--for", "three", "--count", "4",
                 "--gltf", str(tmp_path / "l.gltf"), "--json", str(tmp_path / "l.json")]) == 0
    three = json.loads((tmp_path / "l.gltf").read_text())
    assert main(["lights", str(tmp_path / "sun.exr"), "--count", "4",
                 "--gltf", str(tmp_path / "p.gltf")]) == 0
    physical = json.loads((tmp_path / "p.gltf").read_text())
    a = three["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"]
    b = physical["extensions"]["KHR_lights_punctual"]["lights"][0]["intensity"]
    assert b / a == pytest.approx(683.0)
    rec = json.loads((tmp_path / "l.json").read_text())
    assert rec["engine"]["lux_per_unit"] == 1.0
    assert angle(rec["engine"]["dominant_direction"], SUN) < 5


def angle(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return math.degrees(math.acos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1)))


def shade_sh9(constants: dict, n: np.ndarray) -> np.ndarray:
    """Unity's ShadeSH9 (UnityCG.cginc), written out from the shader: SHEvalLinearL0L1 dots
    unity_SHA{r,g,b} with (n, 1); SHEvalLinearL2 dots unity_SHB{r,g,b} with n.xyzz * n.yzzx and
    adds unity_SHC.rgb (x^2 - y^2). n: (..., 3) unit normals in Unity's world."""
    a = np.stack([constants[f"unity_SHA{c}"] for c in "rgb"])  # (3, 4)
    b = np.stack([constants[f"unity_SHB{c}"] for c in "rgb"])
    x, y, z = n[..., 0], n[..., 1], n[..., 2]
    v_a = np.stack([x, y, z, np.ones_like(x)], axis=-1)
    v_b = np.stack([x * y, y * z, z * z, z * x], axis=-1)
    return v_a @ a.T + v_b @ b.T + (x * x - y * y)[..., None] * np.asarray(
        constants["unity_SHC"][:3])


def test_unity_shade_sh9_of_the_exported_constants_is_camlights_irradiance(tmp_path):
    """`export --for unity --format sh-json`: Unity's own ShadeSH9, fed the exported
    unity_SHAr..SHC, gives camlight's E(n)/pi at the Unity direction of every camlight normal
    n (within 1 %: here to float64 rounding), and is brightest within 1 degree of where
    camlight's SH irradiance is; the SphericalHarmonicsL2 array is the same numbers."""
    write_hdr_image(tmp_path / "sun.exr", sun_map().data)
    assert main(["export", str(tmp_path / "sun.exr"), "--for", "unity", "--format", "sh-json",
                 "--out", str(tmp_path / "u.json")]) == 0
    doc = json.loads((tmp_path / "u.json").read_text())["engine"]
    c = sh_project_envmap(EnvMap(read_hdr_image(tmp_path / "sun.exr"), "latlong"))
    dirs, _ = get_projection("latlong").pixel_directions(90, 180)
    w = dirs.reshape(-1, 3)
    want = sh_evaluate(sh_irradiance(c), w) / math.pi  # camlight's D(n) = E(n) / pi
    unity_n = w * [1, 1, -1]  # Unity's axes: z forward, away from the viewer
    got = shade_sh9(doc["shader_constants"], unity_n)
    lum = want @ [0.2126, 0.7152, 0.0722]
    assert np.abs(got - want).max() <= 0.01 * np.abs(want).max()
    np.testing.assert_allclose(got, want, atol=F64_CHAIN_ATOL * np.abs(want).max())
    best_camlight = w[np.argmax(lum)]
    best_unity = unity_n[np.argmax(got @ [0.2126, 0.7152, 0.0722])] * [1, 1, -1]
    assert math.degrees(math.acos(min(1.0, best_camlight @ best_unity))) < 1.0
    # the bright side faces the sun, in Unity's axes too (z flipped)
    assert best_camlight @ SUN > 0.9
    sh_l2 = np.asarray(doc["SphericalHarmonicsL2"])  # [rgb, k]
    np.testing.assert_array_equal(sh_l2.T, np.asarray(doc["coefficients"]))
    assert doc["shader_constants"]["unity_SHC"][3] == 1.0


def test_unity_pipelines_units():
    """Built-in and URP: Lambert without 1/pi, so a light of E/pi matches the sky (1/pi per
    unit); HDRP: physical units, 683 lux per unit; the same axes and maps for both."""
    unity, hdrp = engines.get_engine("unity"), engines.get_engine("unity-hdrp")
    assert unity.lux_per_unit == pytest.approx(1 / math.pi) and hdrp.lux_per_unit == 683.0
    assert unity.engine_from_world == hdrp.engine_from_world
    assert unity.latlong_uv is hdrp.latlong_uv
    assert hdrp.sh_form is None and unity.sh_form == "unity"
