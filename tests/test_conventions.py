"""Every convention of docs/conventions.md against independent reference vectors
(tests/data/conventions_vectors.json, computed from DESIGN.md's formulas outside camlight),
round trips through every projection including seams and poles, and solid angles."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from camlight.camera import Camera
from camlight.projections import FACE_NAMES, PROJECTIONS, get_projection
from camlight.sh import sh_basis
from tolerances import REFERENCE_ATOL


@pytest.fixture(scope="module")
def vectors(test_data):
    return json.loads((test_data / "conventions_vectors.json").read_text())


def test_pinhole_raw_and_mirrored_match_reference(vectors):
    for e in vectors["pinhole"]:
        cam = Camera.from_degrees(e["width"], e["height"], e["fov_x_deg"], e["fov_y_deg"],
                                  mirrored=e["mirrored"])
        got = cam.pixel_to_direction(e["row"], e["col"])
        np.testing.assert_allclose(got, e["direction"], atol=REFERENCE_ATOL)
        rows, cols, valid = cam.direction_to_pixel(np.array(e["direction"]))
        assert valid and abs(rows - e["row"]) < 1e-4 and abs(cols - e["col"]) < 1e-4


def test_raw_frame_left_column_looks_toward_plus_x():
    raw = Camera.from_degrees(640, 480, 60, 45)
    mirrored = Camera.from_degrees(640, 480, 60, 45, mirrored=True)
    assert raw.pixel_to_direction(240, 0)[0] > 0.4      # left of a raw frame: the user's right
    assert mirrored.pixel_to_direction(240, 0)[0] < -0.4
    assert raw.pixel_to_direction(0, 320)[1] > 0.3      # top row looks up


def test_angular_matches_reference(vectors):
    proj = get_projection("angular")
    for e in vectors["angular"]:
        dirs, valid = proj.pixel_directions(e["size"], e["size"])
        assert valid[e["row"], e["col"]] == e["valid"]
        np.testing.assert_allclose(dirs[e["row"], e["col"]], e["direction"], atol=REFERENCE_ATOL)


def test_latlong_matches_reference(vectors):
    proj = get_projection("latlong")
    for e in vectors["latlong"]:
        dirs, _ = proj.pixel_directions(e["height"], e["width"])
        np.testing.assert_allclose(dirs[e["row"], e["col"]], e["direction"], atol=REFERENCE_ATOL)


def test_cube_faces_match_gl_table(vectors):
    proj = get_projection("cube")
    for e in vectors["cube_gl"]:
        n = e["size"]
        dirs, _ = proj.pixel_directions(6 * n, n)
        face = FACE_NAMES.index(e["face"])
        np.testing.assert_allclose(dirs[face * n + e["row"], e["col"]], e["direction"],
                                   atol=REFERENCE_ATOL)


def test_sh_basis_matches_reference(vectors):
    for e in vectors["sh_basis"]:
        np.testing.assert_allclose(sh_basis(np.array(e["direction"])), e["Y"], atol=REFERENCE_ATOL)


def test_landmarks():
    ang = get_projection("angular")
    np.testing.assert_allclose(ang.direction_to_uv([0.0, 0.0, 1.0]), [0.5, 0.5])
    np.testing.assert_allclose(ang.direction_to_uv([1.0, 0.0, 0.0]), [0.75, 0.5])  # right = +x
    np.testing.assert_allclose(ang.direction_to_uv([0.0, 1.0, 0.0]), [0.5, 0.25])  # up = +y
    ll = get_projection("latlong")
    np.testing.assert_allclose(ll.direction_to_uv([0.0, 0.0, 1.0]), [0.5, 0.5])    # centre = +z
    assert ll.direction_to_uv([-1.0, 0.0, 0.0])[0] == pytest.approx(0.75)          # right = -x
    assert ll.direction_to_uv([0.0, 1.0, 0.0])[1] == pytest.approx(0.0)            # top = +y
    mb = get_projection("mirrorball")
    np.testing.assert_allclose(mb.direction_to_uv([1.0, 0.0, 0.0]),
                               [0.5 + 0.5 * math.sqrt(0.5), 0.5])


def _angle(a, b):
    return np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0))


@pytest.mark.parametrize("name", sorted(PROJECTIONS))
def test_round_trip_random_directions(name, rng):
    proj = get_projection(name)
    dirs = rng.normal(size=(20000, 3))
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    back, valid = proj.uv_to_direction(proj.direction_to_uv(dirs))
    assert valid.all()
    if name in ("angular", "mirrorball"):
        keep = dirs[:, 2] > -0.9999  # -z is the whole rim: its azimuth is undefined there
        dirs, back = dirs[keep], back[keep]
    assert _angle(dirs, back).max() <= 1e-6


SEAMS_AND_POLES = np.array([
    [0, 0, 1], [0, 0, -1 + 1e-9], [0, 1, 0], [0, -1, 0], [1, 0, 0], [-1, 0, 0],
    [1e-9, 0, -1],          # behind: lat-long seam
    [-1e-9, 0, -1],
    [1, 1, 0], [1, 0, 1], [0, 1, 1], [1, 1, 1], [-1, -1, -1], [1, -1, 1],  # cube edges, corners
    [0.3, 0.999, 0.0], [0.0, -0.999, 0.01],
], dtype=np.float64)


@pytest.mark.parametrize("name", sorted(PROJECTIONS))
def test_round_trip_seams_and_poles(name):
    proj = get_projection(name)
    dirs = SEAMS_AND_POLES / np.linalg.norm(SEAMS_AND_POLES, axis=-1, keepdims=True)
    if name in ("angular", "mirrorball"):
        dirs = dirs[dirs[:, 2] > -0.999]
    uv = proj.direction_to_uv(dirs)
    assert np.all((uv >= 0) & (uv <= 1))
    back, valid = proj.uv_to_direction(uv)
    assert valid.all()
    assert _angle(dirs, back).max() <= 1e-6


@pytest.mark.parametrize("name,size,tol", [("angular", 128, 1e-4), ("latlong", 64, 1e-12),
                                           ("cube", 32, 1e-12), ("mirrorball", 256, 1e-4)])
def test_solid_angles_sum_to_4pi(name, size, tol):
    proj = get_projection(name)
    h, w = proj.shape_for(size)
    omega = proj.solid_angles(h, w)
    _, valid = proj.pixel_directions(h, w)
    assert np.all(omega[~valid] == 0) and np.all(omega[valid] > 0)
    assert omega.sum() == pytest.approx(4 * math.pi, rel=tol)


def test_latlong_solid_angle_formula_is_exact():
    omega = get_projection("latlong").solid_angles(8, 16)
    i = 3
    expected = (math.cos(math.pi * i / 8) - math.cos(math.pi * (i + 1) / 8)) * 2 * math.pi / 16
    assert omega[i, 5] == pytest.approx(expected, rel=1e-14)


def test_angular_solid_angle_matches_density_at_centre():
    n = 600
    omega = get_projection("angular").solid_angles(n, n)
    # d(omega) = pi sin(pi r) / r dx dy -> pi^2 (2 / N)^2 near the centre; the pixel's own
    # extent off the limit is the difference
    assert omega[n // 2, n // 2] == pytest.approx(math.pi ** 2 * (2 / n) ** 2,
                                                  rel=1e-4)  # own tolerance: a limit


def test_unknown_projection_lists_choices():
    with pytest.raises(ValueError, match="angular, latlong, cube, mirrorball"):
        get_projection("fisheye")
