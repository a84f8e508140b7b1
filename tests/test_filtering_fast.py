"""The fast filter against the exact reference: every extrapolation mode, real panoramas through
the simulated webcam, bit-identical repeats, the angular-map interface, bad frames."""

from __future__ import annotations

import numpy as np
import pytest

from camlight.camera import Camera
from camlight.capture import default_webcam, simulate_webcam
from camlight.envmap import EnvMap
from camlight.errors import InputError
from camlight.extrapolation import Extrapolation
from camlight.filtering import exact_filter, make_filter
from camlight.io import read_hdr_image
from camlight.pipeline import Pipeline, Settings
from camlight.projections import get_projection

from conftest import ENVMAPS
from tolerances import F32_CHAIN_ATOL, F32_RTOL, FAST_ALPHA_ATOL

ANG = get_projection("angular")


def rel_rmse(a, b, valid):
    """Relative RMSE of maps a against b over the valid pixels, all channels."""
    return float(np.sqrt(np.mean((a[valid] - b[valid]) ** 2)) / np.sqrt(np.mean(b[valid] ** 2)))


def textured_frame(h, w, seed=7):
    """Smooth gradients, sharp edges, a bright window and fine noise: what a room looks like."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w] / np.array([h, w])[:, None, None]
    frame = np.stack([0.2 + 0.3 * xx, 0.15 + 0.2 * yy, 0.1 + 0.1 * xx * yy], axis=-1)
    frame[h // 5: h // 2, w // 8: w // 3] = (1.0, 0.95, 0.8)      # a window
    frame[(xx > 0.7) & (yy > 0.6)] *= 0.3                          # a dark corner
    frame += rng.normal(0, 0.02, frame.shape)
    return np.clip(frame, 0, None).astype(np.float32)


@pytest.mark.parametrize("extrapolation", [Extrapolation("average"),
                                           Extrapolation("constant", {"rgb": (0.3, 0.1, 0.05)}),
                                           Extrapolation("border")])
@pytest.mark.parametrize("mirrored", [False, True])
def test_fast_matches_reference_in_every_mode(extrapolation, mirrored):
    cam = Camera.from_degrees(160, 120, 70, 55, mirrored=mirrored, yaw_deg=10, pitch_deg=-5)
    frame = textured_frame(120, 160)
    common = dict(angular_size=160, output_size=24, glossy_exponent=24.0,
                  extrapolation=extrapolation)
    fast = Pipeline(cam, Settings(filter="fast", **common)).process(frame)
    ref = Pipeline(cam, Settings(filter="reference", **common)).process(frame)
    _, valid = ANG.pixel_directions(24, 24)
    # the targets are 5e-3 and 2e-2 at the paper's settings; this small camera,
    # coarser map and the border mode's large extrapolated area are harder
    assert rel_rmse(fast.diffuse, ref.diffuse, valid) < 2e-3
    assert rel_rmse(fast.glossy, ref.glossy, valid) < 1e-2
    np.testing.assert_allclose(fast.alpha, ref.alpha, atol=FAST_ALPHA_ATOL)
    np.testing.assert_allclose(fast.alpha_glossy, ref.alpha_glossy, atol=FAST_ALPHA_ATOL)
    np.testing.assert_allclose(fast.filtered.centre_p, ref.filtered.centre_p, rtol=1e-3)
    assert fast.filtered.centre_alpha == pytest.approx(ref.filtered.centre_alpha,
                                                       abs=FAST_ALPHA_ATOL)
    np.testing.assert_allclose(fast.sh_radiance, ref.sh_radiance, rtol=2e-3, atol=2e-3)
    if extrapolation.prefill:
        assert np.all(fast.alpha == 0)


@pytest.mark.parametrize("index", [0, 5])
def test_real_panoramas_at_the_papers_settings(index):
    """800 x 600 webcam -> 600 x 600 angular map -> 64 x 64: the issue's targets are 0.5 %
    (diffuse) and 2 % (glossy); the fast filter is far inside them."""
    pano = EnvMap(read_hdr_image(ENVMAPS[index]))
    pano = EnvMap(pano.data[::2, ::2])  # the webcam's 0.08-degree pixels need no more
    cam = default_webcam()
    frame = simulate_webcam(pano, cam, yaw_rad=0.7).linear
    pipe = Pipeline(cam, Settings())
    est = pipe.process(frame)
    ang, mask = Pipeline(cam, Settings(filter="montecarlo")).angular_map(frame)
    exact = exact_filter(EnvMap(ang, "angular"), 64, 32.0, known=mask)
    diffuse, glossy = Settings().extrapolation.apply(exact, ang, mask)
    _, valid = ANG.pixel_directions(64, 64)
    assert rel_rmse(est.diffuse, diffuse, valid) < 1e-3
    assert rel_rmse(est.glossy, glossy, valid) < 4e-3
    # the shown angular map is the paper's one on the known directions
    np.testing.assert_allclose(est.angular.data[mask], ang[mask], atol=F32_CHAIN_ATOL)
    assert np.all(est.angular.data[~mask] == 0)


def test_identical_frames_bit_identical_and_maps_only():
    cam = Camera.from_degrees(160, 120, 62, 48)
    pipe = Pipeline(cam, Settings(angular_size=150, output_size=32))
    frame = textured_frame(120, 160)
    a = pipe.process(frame)
    b = pipe.process(frame.copy())
    c = pipe.process(frame, maps_only=True)
    for x in (b, c):
        assert np.array_equal(a.diffuse, x.diffuse) and np.array_equal(a.glossy, x.glossy)
        assert np.array_equal(a.sh_radiance, x.sh_radiance)
        assert np.array_equal(a.filtered.p_glossy, x.filtered.p_glossy)
    assert c.angular is None and a.angular is not None
    assert not a.alpha.flags.writeable  # shared across frames: read-only
    # a second pipeline for the same camera reuses the operator
    assert Pipeline(cam, Settings(angular_size=150, output_size=32)).operator is pipe.operator


def test_fast_filter_on_an_angular_map_matches_reference():
    """The registry's interface: a given angular map and mask, cells of its own pixels."""
    m = 128
    dirs, valid = ANG.pixel_directions(m, m)
    known = valid & (dirs[..., 2] > 0.3) & (dirs[..., 1] < 0.6)
    image = np.where(known[..., None], 0.5 + 0.4 * dirs[..., [0, 1, 2]] ** 2, 0)
    image = image.astype(np.float32)
    image[40:48, 60:70] = 5.0
    fast = make_filter("fast", output_size=16, glossy_exponent=16.0).filter(image, known)
    ref = exact_filter(EnvMap(image, "angular"), 16, 16.0, known=known)
    _, out_valid = ANG.pixel_directions(16, 16)
    np.testing.assert_allclose(fast.alpha_diffuse, ref.alpha_diffuse, atol=FAST_ALPHA_ATOL)
    np.testing.assert_allclose(fast.alpha_glossy, ref.alpha_glossy, atol=FAST_ALPHA_ATOL)
    for lobe in ("diffuse", "glossy"):  # compare (1 - alpha) P: P alone is ill-posed at alpha ~ 1
        q_fast, q_ref = ((1 - getattr(r, f"alpha_{lobe}"))[..., None] * getattr(r, f"p_{lobe}")
                         for r in (fast, ref))
        assert rel_rmse(q_fast, q_ref, out_valid) < (2e-3 if lobe == "diffuse" else 2e-2)


def test_bad_frames():
    cam = Camera.from_degrees(80, 60, 62, 48)
    pipe = Pipeline(cam, Settings(angular_size=100, output_size=16))
    frame = np.full((60, 80, 3), 0.2, np.float32)
    frame[20:40, 30:50] = np.nan  # the frame is checked where the filter reads it
    with pytest.raises(InputError, match="NaN"):
        pipe.process(frame)
    with pytest.raises(InputError, match="80x60"):
        pipe.process(np.zeros((61, 80, 3), np.float32))
    with pytest.raises(ValueError, match="unknown filter"):
        Settings(filter="fastest")


def test_camera_that_covers_no_angular_pixel():
    """A 10-degree camera on a 32 x 32 angular map: nothing known; every filter agrees."""
    cam = Camera.from_degrees(64, 48, 10, 8)
    frame = np.full((48, 64, 3), 0.5, np.float32)
    for name in ("fast", "reference"):
        est = Pipeline(cam, Settings(angular_size=32, output_size=8, filter=name)).process(frame)
        assert est.filtered.centre_alpha == 1.0 and np.all(est.diffuse == 0)


def test_fast_filter_white_furnace_on_a_full_map():
    m = 64
    _, valid = ANG.pixel_directions(m, m)
    image = np.where(valid[..., None], np.float32(0.8), 0).astype(np.float32)
    res = make_filter("fast", output_size=16).filter(image, valid)
    _, out_valid = ANG.pixel_directions(16, 16)
    np.testing.assert_allclose(res.p_diffuse[out_valid], 0.8, rtol=F32_RTOL)
    np.testing.assert_allclose(res.p_glossy[out_valid], 0.8, rtol=F32_RTOL)
    assert np.all(res.alpha_diffuse == 0) and res.centre_alpha == 0.0
