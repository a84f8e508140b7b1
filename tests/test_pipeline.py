"""The paper's pipeline: which side a lamp lights, white furnace, Monte Carlo against a
brute-force integral, and the extrapolation blend."""

from __future__ import annotations

import math

import numpy as np
import pytest

from camlight.camera import Camera
from camlight.extrapolation import Extrapolation, parse_extrapolation
from camlight.filtering import MonteCarloFilter, make_filter
from camlight.pipeline import Pipeline, Settings
from camlight.projections import get_projection
from camlight.render import render_sphere
from tolerances import F32, F32_CHAIN_RTOL, F32_RTOL

ANG = get_projection("angular")


def lamp_frame(width=160, height=120, left=True):
    frame = np.full((height, width, 3), 0.02, np.float32)
    cols = slice(0, width // 5) if left else slice(width - width // 5, width)
    frame[height // 3: 2 * height // 3, cols] = 1.0
    return frame


def halves(image):
    n = image.shape[1]
    lum = image[..., :3].mean(axis=-1) if image.ndim == 3 else image
    return lum[:, n // 2:].sum(), lum[:, : n // 2].sum()   # (right = +x, left = -x)


@pytest.mark.parametrize("mirrored", [False, True])
@pytest.mark.parametrize("filter_name", ["fast", "montecarlo"])
def test_lamp_at_left_of_raw_frame_lights_plus_x(mirrored, filter_name):
    cam = Camera.from_degrees(160, 120, 62, 48, mirrored=mirrored)
    pipe = Pipeline(cam, Settings(filter=filter_name, samples=200, seed=3, angular_size=200,
                                  extrapolation=Extrapolation("constant", {"rgb": (0.0, 0.0, 0.0)})))
    est = pipe.process(lamp_frame(left=True))
    right, left = halves(est.angular.data)
    sphere, _ = render_sphere(est.diffuse, None, 64)
    s_right, s_left = halves(sphere)
    d_right, d_left = halves(est.diffuse)
    if mirrored:  # a mirrored feed shows the user's right on the image's right: lamp at -x
        assert left > 5 * right and s_left > 1.5 * s_right and d_left > 1.5 * d_right
    else:
        assert right > 5 * left and s_right > 1.5 * s_left and d_right > 1.5 * d_left


@pytest.mark.parametrize("seed", [0, 1, 12345])
@pytest.mark.parametrize("widen,model", [(1.0, "pinhole"), (3.0, "equidistant")])
def test_white_furnace_constant_frame(seed, widen, model):
    cam = Camera.from_degrees(80, 60, 62, 48, model=model, widen=widen)
    pipe = Pipeline(cam, Settings(seed=seed, angular_size=120, output_size=32,
                                  extrapolation=Extrapolation("average")))
    est = pipe.process(np.full((60, 80, 3), 0.37, np.float32))
    _, valid = ANG.pixel_directions(32, 32)
    np.testing.assert_allclose(est.diffuse[valid], 0.37, rtol=F32_RTOL)
    np.testing.assert_allclose(est.glossy[valid], 0.37, rtol=F32_RTOL)
    assert np.all(est.diffuse[~valid] == 0)


def test_constant_environment_gives_the_constant():
    """A fully known constant environment: every filter output equals it (alpha = 0)."""
    flt = MonteCarloFilter(output_size=16, samples=20)
    m = 64
    _, valid = ANG.pixel_directions(m, m)
    image = np.where(valid[..., None], np.float32(1.7), np.float32(0)).astype(np.float32)
    res = flt.filter(image, valid, np.random.default_rng(0))
    _, out_valid = ANG.pixel_directions(16, 16)
    np.testing.assert_allclose(res.p_diffuse[out_valid], 1.7, rtol=F32_RTOL)
    np.testing.assert_allclose(res.p_glossy[out_valid], 1.7, rtol=F32_RTOL)
    assert np.all(res.alpha_diffuse[out_valid] == 0)


def _brute_force(image, known, axes, exponent):
    """(1 - alpha) P = (1/norm) sum over known pixels of L lobe(axis . w) Omega, float64."""
    m = image.shape[0]
    dirs, valid = ANG.pixel_directions(m, m)
    omega = ANG.solid_angles(m, m)
    w = (omega * valid * known).reshape(-1)
    cos = np.clip(axes @ dirs.reshape(-1, 3).T, 0, None)
    lobe = cos ** exponent * (exponent + 1) / (2 * math.pi)
    return (lobe * w) @ image.reshape(-1, 3).astype(np.float64)


def test_monte_carlo_converges_to_brute_force_like_one_over_sqrt_n(apartment):
    m = 128
    angular = apartment.convert("angular", m)
    _, valid = ANG.pixel_directions(m, m)
    known = valid & (ANG.pixel_directions(m, m)[0][..., 2] > -0.2)  # a known split
    image = angular.data * known[..., None]
    n_out = 8
    dirs, out_valid = ANG.pixel_directions(n_out, n_out)
    axes = dirs[out_valid]
    truth = {"diffuse": _brute_force(image, known, axes, 1.0),
             "glossy": _brute_force(image, known, axes, 32.0)}
    errors = {"diffuse": [], "glossy": []}
    counts = (25, 400)
    for samples in counts:
        flt = MonteCarloFilter(output_size=n_out, samples=samples)
        sq = {"diffuse": 0.0, "glossy": 0.0}
        trials = 12
        for t in range(trials):
            res = flt.filter(image, known, np.random.default_rng(100 + t))
            for lobe, p, a in (("diffuse", res.p_diffuse, res.alpha_diffuse),
                               ("glossy", res.p_glossy, res.alpha_glossy)):
                est = ((1 - a[..., None]) * p)[out_valid]
                sq[lobe] += np.mean((est - truth[lobe]) ** 2) / trials
        for lobe in sq:
            errors[lobe].append(math.sqrt(sq[lobe]) / np.sqrt(np.mean(truth[lobe] ** 2)))
    for lobe, (e_few, e_many) in errors.items():
        ratio = e_few / e_many  # 16 x the samples: 1/sqrt(N) predicts 4
        assert 2.8 < ratio < 5.5, f"{lobe}: error ratio {ratio:.2f} for 16x samples ({errors})"
        assert e_many < 0.2


def test_blend_with_known_split():
    """final = (1 - alpha) P + alpha X on a frame whose lobes are partly outside the camera."""
    cam = Camera.from_degrees(120, 90, 90, 70)
    pipe = Pipeline(cam, Settings(seed=5, angular_size=150, output_size=24,
                                  extrapolation=parse_extrapolation("constant:0.5,0.25,2")))
    frame = np.random.default_rng(1).random((90, 120, 3)).astype(np.float32)
    est = pipe.process(frame)
    res = est.filtered
    x = np.array([0.5, 0.25, 2.0], np.float32)
    _, valid = ANG.pixel_directions(24, 24)
    a = res.alpha_diffuse[..., None]
    np.testing.assert_allclose(est.diffuse[valid], ((1 - a) * res.p_diffuse + a * x)[valid],
                               **F32)
    assert 0 < res.alpha_diffuse[valid].min() < 0.6 and res.alpha_diffuse[valid].max() == 1.0
    # directions behind the display see nothing: their maps are exactly X
    behind = valid & (ANG.pixel_directions(24, 24)[0][..., 2] < -0.9)
    np.testing.assert_allclose(est.diffuse[behind], np.broadcast_to(x, est.diffuse[behind].shape))


def test_average_mode_uses_diffuse_p_at_plus_z():
    cam = Camera.from_degrees(120, 90, 62, 48)
    pipe = Pipeline(cam, Settings(seed=2, angular_size=150, output_size=24,
                                  extrapolation=Extrapolation("average")))
    frame = np.full((90, 120, 3), 0.2, np.float32)
    frame[:, :, 0] = 0.6
    est = pipe.process(frame)
    behind = ANG.pixel_directions(24, 24)[0][..., 2] < -0.95
    np.testing.assert_allclose(est.diffuse[behind & (est.alpha == 1)][0],
                               est.filtered.centre_p, rtol=F32_RTOL)
    np.testing.assert_allclose(est.filtered.centre_p, [0.6, 0.2, 0.2], rtol=F32_CHAIN_RTOL)


def test_border_mode_fills_from_frame_border():
    cam = Camera.from_degrees(80, 60, 62, 48)
    frame = np.zeros((60, 80, 3), np.float32)
    frame[:, :3] = 1.0  # left border bright: the user's right (+x) on a raw frame
    pipe = Pipeline(cam, Settings(seed=1, angular_size=120, output_size=16,
                                  extrapolation=Extrapolation("border")))
    est = pipe.process(frame)
    assert np.all(est.alpha == 0)
    plus_x = est.diffuse_map.sample(np.array([1.0, 0.0, 0.0]))
    minus_x = est.diffuse_map.sample(np.array([-1.0, 0.0, 0.0]))
    assert plus_x[0] > 0.2 and minus_x[0] < 0.05


def test_fresh_directions_every_frame_but_seedable():
    cam = Camera.from_degrees(80, 60, 62, 48)
    frame = np.random.default_rng(0).random((60, 80, 3)).astype(np.float32)
    s = Settings(filter="montecarlo", seed=9, angular_size=100, output_size=16)
    a1 = Pipeline(cam, s).process(frame).diffuse
    p = Pipeline(cam, s)
    b1, b2 = p.process(frame).diffuse, p.process(frame).diffuse
    np.testing.assert_array_equal(a1, b1)          # same seed, same first frame
    assert not np.array_equal(b1, b2)              # the next frame draws fresh directions


def test_unknown_filter_lists_choices():
    with pytest.raises(ValueError, match="montecarlo"):
        make_filter("magic")
