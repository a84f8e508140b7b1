"""What a camera sees, by solid angle: closed forms for a pinhole camera."""

from __future__ import annotations

import math

import numpy as np
import pytest

from camlight.camera import Camera, apertures_from_diagonal
from camlight.coverage import camera_coverage, cone_seen_fraction
from tolerances import F64_ATOL, F64_CHAIN_ATOL


def _pinhole_fractions(fov_x_deg, fov_y_deg):
    """|S| / 4pi = asin(sin(gx/2) sin(gy/2)) / pi (the solid angle of a rectangular pyramid),
    and the cosine-lobe share of its axis: 4 x the form factor of a quarter rectangle seen from
    its corner's normal, (1/2pi)[X/sqrt(1+X^2) atan(Y/sqrt(1+X^2)) + (X <-> Y)]."""
    gx, gy = math.radians(fov_x_deg) / 2, math.radians(fov_y_deg) / 2
    solid = math.asin(math.sin(gx) * math.sin(gy)) / math.pi
    x, y = math.tan(gx), math.tan(gy)
    quarter = (x / math.hypot(1, x) * math.atan(y / math.hypot(1, x))
               + y / math.hypot(1, y) * math.atan(x / math.hypot(1, y))) / (2 * math.pi)
    return solid, 4 * quarter


@pytest.mark.parametrize("fov", [(62, 48), (90, 60), (30, 120)])
def test_pinhole_coverage_matches_closed_forms(fov):
    cov = camera_coverage(Camera.from_degrees(800, 600, *fov))
    solid, lobe = _pinhole_fractions(*fov)
    assert cov.seen_solid_angle_fraction == pytest.approx(solid, rel=2e-3)
    assert cov.view_axis_diffuse_seen_fraction == pytest.approx(lobe, rel=2e-3)
    assert cov.view_axis == (0.0, 0.0, 1.0)


def test_62x48_sees_6_7_percent_of_the_sphere_not_the_2_2_percent_of_pixels():
    cov = camera_coverage(Camera.from_degrees(800, 600, 62, 48))
    assert round(100 * cov.seen_solid_angle_fraction, 1) == 6.7


def test_turned_camera_turns_its_axis_and_keeps_its_fractions():
    straight = camera_coverage(Camera.from_degrees(640, 480, 62, 48))
    turned = camera_coverage(Camera.from_degrees(640, 480, 62, 48, yaw_deg=90))
    np.testing.assert_allclose(turned.view_axis, [1, 0, 0], atol=F64_ATOL)   # yaw > 0: toward +x
    assert turned.seen_solid_angle_fraction == pytest.approx(
        straight.seen_solid_angle_fraction, rel=5e-3)


def test_cone_seen_fraction_in_front_behind_and_on_the_edge():
    cam = Camera.from_degrees(800, 600, 62, 48)
    assert cone_seen_fraction(cam, [0, 0, 1], 0.2) == pytest.approx(1.0, abs=5e-3)  # inside
    assert cone_seen_fraction(cam, [0, 0, -2], 0.2) == 0.0          # behind the display
    edge = [-math.sin(math.radians(31)), 0, math.cos(math.radians(31))]  # the right edge
    assert cone_seen_fraction(cam, edge, 0.1) == pytest.approx(0.5, abs=0.02)


def test_apertures_from_diagonal():
    # a 62 x 48 pinhole has a diagonal of 2 atan(hypot(tan 31, tan 24)); 4:3 frames share it
    d = 2 * math.atan(math.hypot(math.tan(math.radians(31)), math.tan(math.radians(24))))
    gx, gy = apertures_from_diagonal(d, 800, 800 * math.tan(math.radians(24))
                                     / math.tan(math.radians(31)))
    assert (math.degrees(gx), math.degrees(gy)) == pytest.approx((62, 48), abs=F64_CHAIN_ATOL)
    # equidistant: angles split in proportion to the sides
    gx, gy = apertures_from_diagonal(math.radians(150), 300, 400, "equidistant")
    assert (math.degrees(gx), math.degrees(gy)) == pytest.approx((90, 120), abs=F64_CHAIN_ATOL)
    from camlight.errors import UsageError
    for bad in (0.0, math.pi, float("nan")):
        with pytest.raises(UsageError, match="^diagonal_rad: "):
            apertures_from_diagonal(bad, 640, 480)


def test_coverage_is_computed_once_per_camera():
    """estimate.json reports the camera's coverage with every estimate a live run writes: it
    is computed once per camera (an equal camera included), not per write."""
    cam = Camera.from_degrees(320, 240, 58, 44)
    first = camera_coverage(cam)
    assert camera_coverage(Camera.from_degrees(320, 240, 58, 44)) is first
    assert camera_coverage(Camera.from_degrees(320, 240, 58, 45)) is not first
