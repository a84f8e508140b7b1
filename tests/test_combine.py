"""Combining maps: projection inference, energy, yaw, masks, and `camlight combine`."""

from __future__ import annotations

import math

import numpy as np
import pytest

from camlight.cli import main
from camlight.combine import combine_maps, infer_projection, load_envmap
from camlight.envmap import EnvMap
from camlight.errors import InputError, UsageError
from camlight.io import read_hdr_image, write_hdr_image
from camlight.lights import dominant_light
from camlight.projections import get_projection

from conftest import write_unchecked_exr
from tolerances import ENERGY_RTOL, F32, F32_CHAIN_RTOL, F32_RTOL, ZERO_FLOOR_ATOL


def lamp_map(direction, height=64, projection="latlong", radiance=2000.0, radius_deg=3.0):
    """A dim grey room with one round lamp toward `direction`."""
    proj = get_projection(projection)
    h, w = proj.shape_for(height)
    dirs, valid = proj.pixel_directions(h, w)
    d = np.asarray(direction, dtype=np.float64)
    d /= np.linalg.norm(d)
    lamp = (dirs @ d) >= math.cos(math.radians(radius_deg))
    data = np.where(valid[..., None], 0.2, 0.0) + lamp[..., None] * np.array([radiance, 0.8 *
                                                                               radiance, 0.5 * radiance])
    return EnvMap(data.astype(np.float32), projection)


def angle_deg(a, b):
    a, b = np.asarray(a) / np.linalg.norm(a), np.asarray(b) / np.linalg.norm(b)
    return math.degrees(math.acos(min(1.0, float(a @ b))))


@pytest.mark.parametrize("shape,expected", [((64, 128), "latlong"), ((64, 64), "angular"),
                                            ((96, 16), "cube"), ((48, 64), "cross")])
def test_projection_is_inferred_from_the_shape(shape, expected):
    assert infer_projection(*shape) == expected


def test_projection_override_and_errors():
    assert infer_projection(64, 64, "mirrorball") == "mirrorball"
    with pytest.raises(InputError, match="2:1"):
        infer_projection(64, 64, "latlong")
    with pytest.raises(InputError, match="cannot tell"):
        infer_projection(50, 70)
    with pytest.raises(UsageError, match="expected one of"):
        infer_projection(64, 64, "fisheye")


def test_energy_adds_up_across_projections_and_sizes():
    a = lamp_map([0, 0.5, 1], 128, "latlong")
    b = lamp_map([1, 0.2, 0], 96, "angular")
    c = lamp_map([0, -1, 0.3], 24, "cube")
    weights = [0.5, 1.5, 2.0]
    out = combine_maps([a, b, c], weights, None, "latlong", 96)
    assert out.projection == "latlong" and out.shape == (96, 192)
    expected = sum(w * m.energy() for w, m in zip(weights, [a, b, c]))
    np.testing.assert_allclose(out.energy(), expected, rtol=ENERGY_RTOL)


def test_yaw_turns_plus_z_toward_plus_x():
    lamp = lamp_map([0, 0.3, 1], 128)
    out = combine_maps([lamp], None, [math.radians(90)], "latlong", 128)
    expected = np.array([1, 0.3, 0])  # R_y(90 deg) (0, 0.3, 1) = (1, 0.3, 0)
    assert angle_deg(dominant_light(out).direction, expected) < 1.5
    np.testing.assert_allclose(out.energy(), lamp.energy(), rtol=ENERGY_RTOL)


def test_same_grid_is_an_exact_weighted_sum_and_masks_and():
    a = lamp_map([0, 0, 1], 32, "angular")
    b = lamp_map([1, 0, 0], 32, "angular")
    known_a = np.zeros((32, 32), bool)
    known_a[:, :20] = True
    known_b = np.zeros((32, 32), bool)
    known_b[10:, :] = True
    a = EnvMap(a.data, "angular", known_a)
    b = EnvMap(b.data, "angular", known_b)
    out = combine_maps([a, b], [0.25, 2.0], None, "angular", 32)
    np.testing.assert_allclose(out.data, 0.25 * a.data + 2.0 * b.data, rtol=F32_RTOL)
    np.testing.assert_array_equal(out.known, known_a & known_b)


def test_negative_weights_subtract_and_clamp():
    lamp_on = lamp_map([0, 0, 1], 32, radius_deg=8.0)
    lamp_off = lamp_map([0, 0, 1], 32, radiance=0.0)
    lamp = combine_maps([lamp_on, lamp_off], [1.0, -1.0])  # the lamp alone
    assert lamp.data.max() == pytest.approx(2000.0, rel=F32_CHAIN_RTOL)
    assert np.count_nonzero(lamp.data.max(axis=-1)) == np.count_nonzero(
        lamp_on.data.max(axis=-1) > 1)
    negative = combine_maps([lamp_off, lamp_on], [1.0, -1.0])  # would be negative: clamped
    assert negative.data.min() == 0 and negative.data.max() == 0


def test_library_errors():
    a = lamp_map([0, 0, 1], 16)
    with pytest.raises(UsageError, match="2 weights"):
        combine_maps([a, a], [1.0])
    with pytest.raises(UsageError, match="yaws"):
        combine_maps([a], None, [0.0, 1.0])
    with pytest.raises(UsageError, match="finite"):
        combine_maps([a], [float("nan")])
    with pytest.raises(UsageError, match="at least one"):
        combine_maps([])


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("combine")
    a = folder / "a.exr"
    b = folder / "b.hdr"
    write_hdr_image(a, lamp_map([0, 0.3, 1], 64).data)
    write_hdr_image(b, lamp_map([-1, 0.1, 0], 80, "angular").data)
    return a, b


def test_cli_combines_files(files, tmp_path):
    a, b = files
    out = tmp_path / "sum.exr"
    rc = main(["combine", str(a), str(b), "--weights", "0.5,0.5", "--yaws", "90,0", "--to",
               "angular", "--size", "96", "--out", str(out), "--preview",
               str(tmp_path / "sum.png")])
    assert rc == 0
    result = load_envmap(out)
    assert result.projection == "angular" and result.shape == (96, 96)
    expected = 0.5 * load_envmap(a).energy() + 0.5 * load_envmap(b).energy()
    # a little beyond ENERGY_RTOL: a map turned by 90 degrees, both resampled to 96 px angular
    np.testing.assert_allclose(result.energy(), expected, rtol=0.015)
    assert (tmp_path / "sum.png").is_file()


def test_cli_bad_input_one_line_nonzero_nothing_written(files, tmp_path, capsys):
    a, b = files
    out = tmp_path / "x.exr"
    cases = [
        (["combine", str(a), str(b), "--weights", "1", "--out", str(out)], 2, "2 values"),
        (["combine", str(a), "--yaws", "a,b", "--out", str(out)], 2, "numbers"),
        (["combine", str(a), str(tmp_path / "gone.exr"), "--out", str(out)], 1, "no such file"),
        (["combine", str(a), "--out", str(tmp_path / "x.png")], 2, ".exr or .hdr"),
        (["combine", str(a), "--projection", "cube", "--out", str(out)], 1, "1:6"),
    ]
    for args, code, text in cases:
        capsys.readouterr()
        assert main(args) == code, args
        err = capsys.readouterr().err
        assert text in err and err.count("\n") == 1, err
    bad = np.ones((16, 32, 3), np.float32)
    bad[0, 0, 0] = np.inf
    nan_path = write_unchecked_exr(tmp_path / "inf.exr", bad)
    assert main(["combine", str(a), str(nan_path), "--out", str(out)]) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["inf.exr"]
    assert read_hdr_image(a).shape == (64, 128, 3)  # inputs untouched


def test_the_combination_filters_like_its_parts():
    """The exact filtered maps of a combination are the same combination of the inputs'
    filtered maps (combining commutes with filtering), and a lamp lights the side facing it."""
    from camlight.combine import filtered_maps

    a = lamp_map([0, 0.4, 1], 64, "angular", radiance=50.0, radius_deg=15)
    b = lamp_map([1, 0, 0.2], 64, "angular", radiance=20.0, radius_deg=20)
    both = combine_maps([a, b], [0.5, 2.0])
    kw = dict(output_size=16, working_size=32)
    d_ab, g_ab = filtered_maps(both, **kw)
    d_a, g_a = filtered_maps(a, **kw)
    d_b, g_b = filtered_maps(b, **kw)
    # filtering is linear: what is left is round-off on lamps of radiance 20-50
    np.testing.assert_allclose(d_ab, 0.5 * d_a + 2.0 * d_b, rtol=1e-3, atol=1e-4)
    np.testing.assert_allclose(g_ab, 0.5 * g_a + 2.0 * g_b, rtol=1e-3, atol=1e-4)
    assert d_b[8, 12].sum() > 3 * d_b[8, 3].sum()  # (angular: +x at radius 1/2, right)


def test_live_addition_adds_the_filtered_key_light():
    """A key light added to every live estimate: maps and SH gain exactly its filtered maps."""
    from camlight.camera import Camera
    from camlight.combine import filtered_maps, live_addition
    from camlight.pipeline import Pipeline, Settings
    from camlight.sh import sh_project_envmap

    key = lamp_map([1, 0.3, 0.2], 64, "latlong", radiance=30.0, radius_deg=10)
    hook = live_addition([key], [2.0], [0.0], output_size=16)
    pipe = Pipeline(Camera.from_degrees(80, 60, 62, 48), Settings(output_size=16,
                                                                  angular_size=120))
    est = pipe.process(np.full((60, 80, 3), 0.1, np.float32))
    lit = hook(est)
    d_key, g_key = filtered_maps(combine_maps([key], [2.0], None, "latlong", 128), 16)
    np.testing.assert_allclose(lit.diffuse - est.diffuse, d_key, **F32)
    np.testing.assert_allclose(lit.glossy - est.glossy, g_key, **F32)
    np.testing.assert_allclose(lit.sh_radiance - est.sh_radiance,
                               sh_project_envmap(combine_maps([key], [2.0], None, "latlong",
                                                              128)),
                               rtol=F32_RTOL, atol=ZERO_FLOOR_ATOL)
    np.testing.assert_allclose(lit.sh_irradiance[1:4], lit.sh_radiance[1:4] * 2 * np.pi / 3)
    plus_x, minus_x = lit.diffuse[8, 12].sum(), lit.diffuse[8, 3].sum()  # +x, -x at r = 1/2
    assert plus_x > 3 * minus_x  # the key light at +x lights the +x side


def test_cli_spheres_picture(files, tmp_path):
    a, b = files
    out = tmp_path / "spheres.png"
    assert main(["combine", str(a), str(b), "--size", "32", "--out", str(tmp_path / "c.exr"),
                 "--spheres", str(out)]) == 0
    import cv2
    img = cv2.imread(str(out))
    assert img.shape == (256, 512, 3) and img.max() > 100
