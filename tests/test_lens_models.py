"""The distorting lens models ("opencv", "fisheye") against OpenCV itself as the oracle, both
directions, with principal points off the centre, the frame's corners, mirrored feeds and
resized frames; and the axis mapping between camlight and OpenCV written down in
docs/camera.md:

    OpenCV camera frame (X right, Y down, Z forward) of a camlight camera at the home pose:
    raw feed      (X, Y, Z) = (-x, -y, z)   (a half turn about the optical axis)
    mirrored feed (X, Y, Z) = ( x, -y, z)   (a reflection: the feed's image is flipped)

with (x, y, z) camlight's world frame, and OpenCV's pixel (u, v) = camlight's (col, row)
(pixel centres at whole numbers in both).
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from tolerances import F64_CHAIN_ATOL

from camlight.camera import CAMERA_MODELS, Camera, OpenCVModel
from camlight.errors import UsageError

#: OpenCV's projection is float64 throughout; 1e-7 pixels is its round-off over a chain of
#: ~20 operations on values of order 1e3, and any wrong sign or term is off by pixels
OPENCV_PIXEL_ATOL = 1e-7

#: a wide webcam's barrel distortion with some tangential decentring, OpenCV's order
BROWN = (-0.21, 0.06, 0.0012, -0.0009, -0.008)
#: a fisheye lens's Kannala-Brandt coefficients
KB = (0.03, -0.012, 0.004, -0.0007)


def _cameras():
    yield Camera.from_intrinsics(800, 600, 612.0, 605.5, 411.3, 287.9, distortion=BROWN)
    yield Camera.from_intrinsics(640, 360, 480.0, 480.0, 319.5, 179.5,
                                 distortion=(0.08, -0.02, 0.0, 0.0, 0.001))   # pincushion
    yield Camera.from_intrinsics(800, 600, 612.0, 605.5, 388.0, 311.0, distortion=BROWN,
                                 mirrored=True)


def _pixel_grid(cam: Camera, n: int = 9) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns over the whole frame, its corners (the pixel edges) included."""
    rows, cols = np.meshgrid(np.linspace(-0.5, cam.height - 0.5, n),
                             np.linspace(-0.5, cam.width - 0.5, n), indexing="ij")
    return rows.ravel(), cols.ravel()


def _to_opencv(dirs: np.ndarray, mirrored: bool) -> np.ndarray:
    """camlight world directions of a home-pose camera -> OpenCV camera-frame points."""
    out = dirs.copy()
    out[..., 1] = -out[..., 1]
    if not mirrored:
        out[..., 0] = -out[..., 0]
    return out


def _from_opencv(points: np.ndarray, mirrored: bool) -> np.ndarray:
    return _to_opencv(points, mirrored)  # the mapping is its own inverse


@pytest.mark.parametrize("cam", list(_cameras()), ids=["barrel", "pincushion", "mirrored"])
def test_opencv_model_projects_as_cv2_projectPoints(cam):
    """Forward: the directions of a grid of pixels (corners included) projected by OpenCV land
    on those pixels; and random directions in view project where OpenCV puts them."""
    rows, cols = _pixel_grid(cam)
    dirs = cam.pixel_to_direction(rows, cols)
    pts = _to_opencv(dirs, cam.mirrored)
    uv, _ = cv2.projectPoints(pts.reshape(-1, 1, 3), np.zeros(3), np.zeros(3),
                              cam.intrinsic_matrix, np.array(cam.distortion_coefficients))
    uv = uv.reshape(-1, 2)
    np.testing.assert_allclose(uv[:, 0], cols, atol=OPENCV_PIXEL_ATOL)
    np.testing.assert_allclose(uv[:, 1], rows, atol=OPENCV_PIXEL_ATOL)
    rng = np.random.default_rng(3)
    d = rng.normal(size=(500, 3)) * [0.4, 0.3, 0.0] + [0, 0, 1]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    r, c, valid = cam.direction_to_pixel(d)
    uv, _ = cv2.projectPoints(_to_opencv(d, cam.mirrored).reshape(-1, 1, 3), np.zeros(3),
                              np.zeros(3), cam.intrinsic_matrix,
                              np.array(cam.distortion_coefficients))
    uv = uv.reshape(-1, 2)
    assert valid.sum() > 100
    np.testing.assert_allclose(c, uv[:, 0], atol=OPENCV_PIXEL_ATOL)
    np.testing.assert_allclose(r, uv[:, 1], atol=OPENCV_PIXEL_ATOL)
    inside = (uv[:, 0] >= -0.5) & (uv[:, 0] <= cam.width - 0.5) & (uv[:, 1] >= -0.5) & \
        (uv[:, 1] <= cam.height - 0.5)
    np.testing.assert_array_equal(valid, inside)


@pytest.mark.parametrize("cam", list(_cameras()), ids=["barrel", "pincushion", "mirrored"])
def test_opencv_model_unprojects_as_cv2_undistortPoints(cam):
    """Inverse: camlight's rays of pixels are OpenCV's undistorted normalized points (OpenCV
    iterated to convergence), and round trips are exact to float64 round-off."""
    rows, cols = _pixel_grid(cam, 15)
    src = np.stack([cols, rows], axis=-1).reshape(-1, 1, 2)
    und = cv2.undistortPoints(src, cam.intrinsic_matrix,
                              np.array(cam.distortion_coefficients), None, None, None,
                              (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-15)
                              ).reshape(-1, 2)
    pts = _to_opencv(cam.pixel_to_direction(rows, cols), cam.mirrored)
    ab = pts[:, :2] / pts[:, 2:]
    np.testing.assert_allclose(ab, und, atol=1e-9)  # own tolerance: OpenCV stops near 1e-10
    r, c, valid = cam.direction_to_pixel(cam.pixel_to_direction(rows, cols))
    assert valid.all()
    np.testing.assert_allclose(c, cols, atol=F64_CHAIN_ATOL)
    np.testing.assert_allclose(r, rows, atol=F64_CHAIN_ATOL)


def test_opencv_undistortion_is_exact_where_opencvs_default_is_not():
    """cv2.undistortPoints' default five fixed-point steps leave errors of hundredths of a
    pixel at a strongly distorted corner; camlight's Newton steps reach round-off."""
    cam = Camera.from_intrinsics(800, 600, 420.0, 420.0, 399.5, 299.5,
                                 distortion=(-0.32, 0.11, 0.0, 0.0, -0.015))
    corner = np.array([[[-0.5, -0.5]]])
    default = cv2.undistortPoints(corner, cam.intrinsic_matrix,
                                  np.array(cam.distortion_coefficients)).reshape(2)
    ray = _to_opencv(cam.pixel_to_direction(np.array([-0.5]), np.array([-0.5])), False)[0]
    a, b = OpenCVModel.distort(ray[0] / ray[2], ray[1] / ray[2], cam.distortion)
    ours = np.array([a * cam.fx + cam.cx, b * cam.fy + cam.cy])
    np.testing.assert_allclose(ours, [-0.5, -0.5], atol=F64_CHAIN_ATOL)
    da, db = OpenCVModel.distort(default[0], default[1], cam.distortion)
    assert math.hypot(da * cam.fx + cam.cx + 0.5, db * cam.fy + cam.cy + 0.5) > 0.01


FISHEYES = [Camera.from_intrinsics(800, 800, 300.0, 301.0, 402.0, 397.5, model="fisheye",
                                   distortion=KB),
            Camera.from_intrinsics(640, 480, 250.0, 250.0, 319.5, 239.5, model="fisheye",
                                   distortion=KB, mirrored=True)]


@pytest.mark.parametrize("cam", FISHEYES, ids=["raw", "mirrored"])
def test_fisheye_model_against_cv2_fisheye_both_ways(cam):
    rows, cols = _pixel_grid(cam, 11)
    dirs = cam.pixel_to_direction(rows, cols)
    pts = _to_opencv(dirs, cam.mirrored)
    front = pts[:, 2] > 0.3   # cv2.fisheye goes through atan(r), and its undistortion
    # loses precision toward 90 degrees (a 3% error at 87)
    uv, _ = cv2.fisheye.projectPoints(pts[front].reshape(1, -1, 3), np.zeros(3), np.zeros(3),
                                      cam.intrinsic_matrix, np.array(cam.distortion_coefficients))
    uv = uv.reshape(-1, 2)
    np.testing.assert_allclose(uv[:, 0], cols[front], atol=OPENCV_PIXEL_ATOL)
    np.testing.assert_allclose(uv[:, 1], rows[front], atol=OPENCV_PIXEL_ATOL)
    src = np.stack([cols[front], rows[front]], axis=-1).reshape(1, -1, 2)
    und = cv2.fisheye.undistortPoints(
        src, cam.intrinsic_matrix, np.array(cam.distortion_coefficients),
        criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-14)).reshape(-1, 2)
    np.testing.assert_allclose(pts[front, :2] / pts[front, 2:], und, atol=1e-8)
    r, c, valid = cam.direction_to_pixel(dirs)
    np.testing.assert_allclose(c, cols, atol=F64_CHAIN_ATOL)
    np.testing.assert_allclose(r, rows, atol=F64_CHAIN_ATOL)


def test_axis_mapping_raw_feed_is_a_half_turn_about_the_axis():
    """A raw feed's pixel to the right of and below the principal point sees world -x and -y
    (docs/conventions.md), which OpenCV calls +X and +Y; a mirrored feed's sees +x."""
    for mirrored, sign_x in ((False, -1), (True, 1)):
        cam = Camera.from_intrinsics(640, 480, 500.0, 500.0, 300.0, 250.0, distortion=BROWN,
                                     mirrored=mirrored)
        d = cam.pixel_to_direction(np.array([250.0 + 100]), np.array([300.0 + 100]))[0]
        assert np.sign(d[0]) == sign_x and d[1] < 0 and d[2] > 0
        d0 = cam.pixel_to_direction(np.array([250.0]), np.array([300.0]))[0]
        np.testing.assert_allclose(d0, [0, 0, 1], atol=F64_CHAIN_ATOL)  # the principal point


def test_zero_distortion_is_the_undistorted_model_and_resizing_keeps_the_lens():
    plain = Camera.from_degrees(640, 480, 70, 55)
    brown = Camera.from_degrees(640, 480, 70, 55, model="opencv")
    fish = Camera.from_degrees(640, 480, 140, 110, model="fisheye")
    equi = Camera.from_degrees(640, 480, 140, 110, model="equidistant")
    rows, cols = _pixel_grid(plain)
    np.testing.assert_allclose(brown.pixel_to_direction(rows, cols),
                               plain.pixel_to_direction(rows, cols), atol=F64_CHAIN_ATOL)
    np.testing.assert_allclose(fish.pixel_to_direction(rows, cols),
                               equi.pixel_to_direction(rows, cols), atol=F64_CHAIN_ATOL)
    cam = Camera.from_intrinsics(800, 600, 612.0, 605.5, 411.3, 287.9, distortion=BROWN)
    half = cam.with_size(400, 300)
    np.testing.assert_allclose([half.fx, half.fy], [cam.fx / 2, cam.fy / 2], rtol=1e-12)
    # the same ray through the pixel edges of both sizes
    np.testing.assert_allclose(half.pixel_to_direction(np.array([-0.5]), np.array([-0.5])),
                               cam.pixel_to_direction(np.array([-0.5]), np.array([-0.5])),
                               atol=F64_CHAIN_ATOL)


def test_camera_dict_round_trip_and_checks():
    cam = Camera.from_intrinsics(800, 600, 612.0, 605.5, 411.3, 287.9, distortion=BROWN)
    back = Camera.from_dict(cam.to_dict())
    np.testing.assert_allclose(back.intrinsic_matrix, cam.intrinsic_matrix, rtol=1e-12)
    assert back.distortion == cam.distortion and back.model == "opencv"
    assert "distortion" not in Camera.from_degrees(800, 600, 62, 48).to_dict()
    with pytest.raises(UsageError, match="no distortion"):
        Camera.from_degrees(800, 600, 62, 48, distortion=BROWN)
    with pytest.raises(UsageError, match="takes 5"):
        Camera.from_degrees(800, 600, 62, 48, model="opencv", distortion=(0.1, 0.2))
    with pytest.raises(UsageError, match="inside the"):
        Camera.from_intrinsics(800, 600, 600.0, 600.0, 900.0, 300.0)
    with pytest.raises(UsageError, match="focal length"):
        Camera.from_intrinsics(800, 600, -600.0, 600.0, 400.0, 300.0)
    assert {"opencv", "fisheye"} <= set(CAMERA_MODELS)


def test_apertures_seen_through_barrel_distortion_are_wider():
    """Barrel distortion squeezes the edges in: the frame sees more than its undistorted
    pinhole's apertures, and a centred distortion-free camera sees exactly its apertures."""
    plain = Camera.from_degrees(640, 480, 70, 55)
    gx, gy, _ = plain.apertures_seen()
    assert gx == pytest.approx(plain.fov_x_rad, abs=F64_CHAIN_ATOL)
    assert gy == pytest.approx(plain.fov_y_rad, abs=F64_CHAIN_ATOL)
    barrel = Camera.from_degrees(640, 480, 70, 55, model="opencv",
                                 distortion=(-0.2, 0.0, 0.0, 0.0, 0.0))
    assert barrel.apertures_seen()[0] > plain.fov_x_rad + math.radians(2)


def test_distorted_camera_solid_angles_cover_what_it_sees():
    """The coverage's quadrature of a distorting camera equals the solid angle of the frame's
    directions measured on a fine grid of pixel cells (two independent sums)."""
    from camlight.coverage import _frame_quadrature
    cam = Camera.from_intrinsics(320, 240, 230.0, 230.0, 170.0, 112.0, distortion=BROWN)
    _, omega = _frame_quadrature(cam)
    n = 400
    rows, cols = np.meshgrid(np.linspace(-0.5, cam.height - 0.5, n + 1),
                             np.linspace(-0.5, cam.width - 0.5, n + 1), indexing="ij")
    d = cam.pixel_to_direction(rows, cols)
    # each cell as two spherical triangles (Van Oosterom and Strackee)
    def tri(a, b, c):
        num = np.abs(np.einsum("...i,...i", a, np.cross(b, c)))
        den = 1 + np.einsum("...i,...i", a, b) + np.einsum("...i,...i", b, c) + \
            np.einsum("...i,...i", a, c)
        return 2 * np.arctan2(num, den)
    a, b, c, e = d[:-1, :-1], d[:-1, 1:], d[1:, 1:], d[1:, :-1]
    total = float((tri(a, b, c) + tri(a, c, e)).sum())
    assert omega.sum() == pytest.approx(total, rel=1e-4)  # own tolerance: O(cell^2) quadrature


def test_the_pipeline_reads_a_distorted_frame_through_its_lens():
    """End to end: the simulated webcam films a room through a barrel lens; the pipeline with
    that lens puts the frame on the virtual mirror ball where the undistorted camera's frame
    lands (the same directions, the same radiance), and diffuse lighting agrees; the same
    frame taken for a plain pinhole lands bent, most at the frame's edges."""
    from conftest import APARTMENT

    from camlight.capture import simulate_webcam
    from camlight.envmap import read_panorama
    from camlight.pipeline import Pipeline, Settings

    pano = read_panorama(APARTMENT)
    plain = Camera.from_degrees(320, 240, 70.0, 55.0)
    barrel = Camera.from_degrees(320, 240, 70.0, 55.0, model="opencv",
                                 distortion=(-0.2, 0.03, 0.0, 0.0, 0.0))
    settings = Settings(angular_size=200, filter="fast")
    f_plain = simulate_webcam(pano, plain, hdr=True)
    f_barrel = simulate_webcam(pano, barrel, hdr=True)
    shown = {}
    for name, cam, frame in (("plain", plain, f_plain), ("barrel", barrel, f_barrel),
                             ("wrong", plain, f_barrel)):
        pipe = Pipeline(cam, settings)
        shown[name] = (pipe.shown_angular(frame.linear / frame.exposure), pipe.known,
                       pipe.process(frame.linear / frame.exposure).diffuse)
    both = shown["plain"][1] & shown["barrel"][1]
    assert shown["barrel"][1].sum() > 1.05 * shown["plain"][1].sum()  # barrel sees more
    ref = shown["plain"][0][both]

    def err(name):
        return float(np.median(np.abs(shown[name][0][both] - ref)) / np.median(ref))
    # through its own lens: resampling error only (8e-5 measured); taken for a pinhole: 2%
    assert err("barrel") < 0.002 and err("wrong") > 0.01 + 50 * err("barrel")
    d_ref = shown["plain"][2]
    d_err = np.abs(shown["barrel"][2] - d_ref).mean() / d_ref.mean()
    assert d_err < 0.05


def test_the_camera_model_literal_is_the_lens_registry():
    """`CameraModel` (a Literal, which cannot be derived) names the lens models camlight.camera
    registers, in their order (the command line's --projection choices are the registry)."""
    from typing import get_args

    from camlight.camera import CAMERA_MODELS, CameraModel

    shipped = tuple(n for n, lens in CAMERA_MODELS.items()
                    if type(lens).__module__.startswith("camlight.camera."))
    assert get_args(CameraModel) == shipped and len(shipped) >= 4
