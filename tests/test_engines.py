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
from camlight.sh import sh_basis, sh_project_envmap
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


def three_equirect(d):  # three.js equirectUv, flipY texture: v = 1 at the top
    u = math.atan2(d[2], d[0])
    return (u / (2 * math.pi) + 0.5) % 1, 1 - (math.asin(d[1]) / math.pi + 0.5)


@pytest.mark.parametrize("name, formula, world_to_engine", [
    ("unity", unity_panoramic, lambda w: np.array([w[0], w[1], -w[2]])),
    ("blender", blender_equirect, lambda w: np.array([w[0], -w[2], w[1]])),
    ("three", three_equirect, lambda w: w),
])
def test_latlong_lands_the_sun_where_the_engines_formula_reads_it(name, formula,
                                                                  world_to_engine):
    image = engines.engine_latlong(sun_map(), engines.get_engine(name), 64)
    u, v = brightest_uv(image)
    eu, ev = formula(world_to_engine(SUN))
    assert abs(u - eu) < 0.01 and abs(v - ev) < 0.01, (name, (u, v), (eu, ev))
    # camlight's own lat-long is not what any of them reads
    cu, cv = brightest_uv(sun_map().data)
    assert abs(cu - eu) > 0.1


def test_presets_are_exact_texel_permutations():
    env = sun_map()
    for name in ("three", "blender", "unity"):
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
        np.testing.assert_allclose(sh_basis(w @ preset.matrix.T) @ got, sh_basis(w) @ c,
                                   atol=F64_CHAIN_ATOL, err_msg=name)
    # Unreal: the viewer looks along +x; camlight's +z (toward the user) is Unreal's -x
    np.testing.assert_allclose(engines.engine_directions([0, 0, 1], engines.get_engine(
        "unreal")), [-1, 0, 0])
    assert np.linalg.det(engines.get_engine("unreal").matrix) == pytest.approx(-1)
    assert np.linalg.det(engines.get_engine("blender").matrix) == pytest.approx(1)


def test_unknown_engine_lists_the_valid_ones():
    with pytest.raises(Exception, match="three, filament, gltf, blender, unity, unreal"):
        engines.get_engine("godot")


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
    c = sh_project_envmap(sun_map())
    np.testing.assert_allclose(np.asarray(doc["engine"]["coefficients"])[2], -c[2],
                               atol=F32_CHAIN_ATOL)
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
                 ["--for", "godot", "--format", "latlong", "--out", str(tmp_path / "z.exr")]):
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
