"""Camera models: round trips, widening, orientation, impossible apertures, border clamp."""

from __future__ import annotations

import math

import numpy as np
import pytest

from camlight.camera import Camera, parse_fov
from camlight.errors import UsageError
from tolerances import F64_ATOL, F64_CHAIN_ATOL, PIXEL_ATOL


@pytest.mark.parametrize("model,widen", [("pinhole", 1.0), ("pinhole", 1.5),
                                         ("equidistant", 1.0), ("equidistant", 3.0)])
@pytest.mark.parametrize("mirrored", [False, True])
def test_pixel_direction_round_trip(model, widen, mirrored):
    cam = Camera.from_degrees(64, 48, 62, 48, model=model, widen=widen, mirrored=mirrored,
                              yaw_deg=20, pitch_deg=-10, roll_deg=5)
    rows, cols = np.meshgrid(np.arange(48), np.arange(64), indexing="ij")
    dirs = cam.pixel_to_direction(rows, cols)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=-1), 1.0, atol=F64_ATOL)
    r, c, valid = cam.direction_to_pixel(dirs)
    assert valid.all()
    np.testing.assert_allclose(r, rows, atol=1e-7)  # own tolerance: pixels via a lens
    np.testing.assert_allclose(c, cols, atol=1e-7)  # own tolerance: as above


def test_equidistant_edge_angle_is_half_the_widened_aperture():
    cam = Camera.from_degrees(100, 100, 60, 60, model="equidistant", widen=3.0)
    # the left edge of the frame (column -1/2) is 90 degrees off axis: 3 x 60 / 2
    d = cam.pixel_to_direction(49.5, -0.5)
    assert math.degrees(math.acos(d[2])) == pytest.approx(90.0, abs=F64_CHAIN_ATOL)
    assert d[0] > 0.99  # raw frame: the left edge looks toward +x


def test_orientation_signs():
    d = Camera.from_degrees(101, 101, 60, 60, yaw_deg=90).pixel_to_direction(50, 50)
    np.testing.assert_allclose(d, [1, 0, 0], atol=F64_ATOL)     # positive yaw turns toward +x
    d = Camera.from_degrees(101, 101, 60, 60, pitch_deg=90).pixel_to_direction(50, 50)
    np.testing.assert_allclose(d, [0, 1, 0], atol=F64_ATOL)     # positive pitch looks up


@pytest.mark.parametrize("fov", [0.0, -10.0, 180.0, 200.0, float("nan")])
def test_impossible_pinhole_aperture(fov):
    with pytest.raises(UsageError, match="field of view"):
        Camera.from_degrees(64, 48, fov, 40)


def test_widening_past_180_needs_equidistant():
    with pytest.raises(UsageError, match="pinhole"):
        Camera.from_degrees(64, 48, 62, 48, widen=3)
    Camera.from_degrees(64, 48, 62, 48, widen=3, model="equidistant")
    with pytest.raises(UsageError):
        Camera.from_degrees(64, 48, 200, 48, widen=2, model="equidistant")


def test_parse_fov():
    assert parse_fov("62x48") == (62.0, 48.0)
    with pytest.raises(UsageError, match="horizontal and vertical"):
        parse_fov("90")
    with pytest.raises(UsageError, match="62x48"):
        parse_fov("wide")


def test_border_pixel_is_radial_clamp():
    cam = Camera.from_degrees(80, 60, 62, 48)
    # behind the camera, toward +x: a raw frame shows +x on its left: the left border, middle row
    rows, cols = cam.border_pixel(np.array([[1.0, 0.0, -1.0]]) / math.sqrt(2))
    assert cols[0] == pytest.approx(0.0) and rows[0] == pytest.approx(29.5)
    # straight up and behind: top border, middle column
    rows, cols = cam.border_pixel(np.array([[0.0, 1.0, -0.2]]))
    assert rows[0] == pytest.approx(0.0) and cols[0] == pytest.approx(39.5)
    # inside the frame: the pixel itself
    d = cam.pixel_to_direction(10, 20)
    rows, cols = cam.border_pixel(d[None])
    assert rows[0] == pytest.approx(10) and cols[0] == pytest.approx(20)


def test_camera_models_are_registered_objects_with_project_and_unproject():
    """Pinhole and equidistant are LensModels in CAMERA_MODELS; a new one plugs in by
    registering (here the stereographic lens, r = 2 tan(theta / 2)) and round-trips."""
    import math as _math

    from camlight.camera import CAMERA_MODELS, LensModel, register_camera_model

    assert set(CAMERA_MODELS) >= {"pinhole", "equidistant"}
    for name, lens in CAMERA_MODELS.items():
        assert lens.name == name
        sx, sy = lens.scale(1.0), lens.scale(0.8)
        p, q = np.meshgrid(np.linspace(-1, 1, 7), np.linspace(-1, 1, 5))
        d = lens.unproject(p, q, sx, sy)
        np.testing.assert_allclose(np.linalg.norm(d, axis=-1), 1.0, atol=F64_ATOL)
        p2, q2, front = lens.project(d[..., 0], d[..., 1], d[..., 2], sx, sy)
        assert front.all()
        np.testing.assert_allclose(p2, p, atol=F64_ATOL)
        np.testing.assert_allclose(q2, q, atol=F64_ATOL)

    class Stereographic(LensModel):
        name = "stereographic-test"
        max_aperture = 2 * _math.pi

        def scale(self, fov_rad):
            return 2 * _math.tan(fov_rad / 4)

        def unproject(self, p, q, sx, sy):
            a, b = p * sx, q * sy
            r2 = a * a + b * b
            return np.stack([4 * a, 4 * b, 4 - r2], axis=-1) / (4 + r2)[..., None]

        def project(self, x, y, z, sx, sy):
            k = 2 / (1 + z)
            return x * k / sx, y * k / sy, z > -1 + 1e-12

    register_camera_model(Stereographic())
    try:
        cam = Camera.from_degrees(64, 48, 150, 120, model="stereographic-test")
        rows, cols = np.mgrid[0:48:7, 0:64:9]
        r2, c2, ok = cam.direction_to_pixel(cam.pixel_to_direction(rows, cols))
        assert ok.all()
        np.testing.assert_allclose(r2, rows, atol=F64_CHAIN_ATOL)
        np.testing.assert_allclose(c2, cols, atol=F64_CHAIN_ATOL)
    finally:
        del CAMERA_MODELS["stereographic-test"]
    with pytest.raises(UsageError, match="pinhole, equidistant"):
        Camera.from_degrees(64, 48, 60, 45, model="fisheye-unknown")


def test_camera_dict_round_trip():
    """`Camera.from_dict` reads back what `to_dict` wrote (the files' camera: estimate.json,
    ROOM.json): the same pixels for the same directions, mirroring and orientation kept."""
    cam = Camera.from_degrees(96, 54, 78, 44, model="equidistant", mirrored=True, widen=1.5,
                              yaw_deg=30, pitch_deg=-10, roll_deg=5)
    back = Camera.from_dict(cam.to_dict())
    assert (back.width, back.height, back.model, back.mirrored, back.widen) == \
        (96, 54, "equidistant", True, 1.5)
    dirs = cam.pixel_directions().reshape(-1, 3)[::97]
    np.testing.assert_allclose(back.direction_to_pixel(dirs)[0], cam.direction_to_pixel(dirs)[0],
                               atol=PIXEL_ATOL)
    np.testing.assert_allclose(back.direction_to_pixel(dirs)[1], cam.direction_to_pixel(dirs)[1],
                               atol=PIXEL_ATOL)
    with pytest.raises(KeyError):
        Camera.from_dict({"width": 4, "height": 3, "fov_x_deg": 60})


@pytest.mark.parametrize("model,fov", [("pinhole", (62, 48)), ("pinhole", (150, 120)),
                                       ("equidistant", (62, 48)), ("equidistant", (340, 300))])
def test_corners_bound_view_is_true_only_where_it_holds(model, fov):
    """A model that says its corners bound the view (the room capture skips directions outside
    that cone) must see nothing beyond the corner pixel's angle off the axis; the equidistant
    lens whose half diagonal passes 180 degrees really does see beyond it (the corner direction
    folds back), so it must not say so."""
    cam = Camera.from_degrees(64, 48, *fov, model=model)
    rows, cols = np.mgrid[0:48, 0:64]
    dirs = cam.pixel_to_direction(rows.ravel().astype(float), cols.ravel().astype(float))
    axis = cam.pixel_to_direction(np.array([23.5]), np.array([31.5]))[0]
    angles = np.arccos(np.clip(dirs @ axis, -1, 1))
    corner = np.arccos(np.clip(dirs[0] @ axis, -1, 1))
    bounded = bool(angles.max() <= corner + 1e-9)
    if cam.lens.corners_bound_view:
        assert bounded
    if model == "equidistant" and fov[0] > 180:
        assert not bounded and not cam.lens.corners_bound_view
