"""The exact reference filter: white furnace, one bright pixel against the analytic lobes, the
known mask's alpha by symmetry, and the Monte Carlo filter converging to it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from camlight.envmap import EnvMap
from camlight.filtering import MonteCarloFilter, exact_filter, exact_maps, make_filter
from camlight.projections import get_projection
from tolerances import F32_CHAIN_RTOL, F32_LONG_RTOL, ZERO_FLOOR_ATOL

ANG = get_projection("angular")


@pytest.mark.parametrize("projection,size", [("latlong", 48), ("angular", 96), ("cube", 24)])
def test_white_furnace_every_projection(projection, size):
    h, w = get_projection(projection).shape_for(size)
    env = EnvMap(np.full((h, w, 3), 0.37, np.float32), projection)
    diffuse, glossy = exact_maps(env, output_size=16, glossy_exponent=8.0)
    _, valid = ANG.pixel_directions(16, 16)
    np.testing.assert_allclose(diffuse[valid], 0.37, rtol=F32_CHAIN_RTOL)
    np.testing.assert_allclose(glossy[valid], 0.37, rtol=F32_CHAIN_RTOL)
    assert np.all(diffuse[~valid] == 0) and np.all(glossy[~valid] == 0)
    res = exact_filter(env, output_size=16, glossy_exponent=8.0)
    assert np.all(res.alpha_diffuse == 0) and res.centre_alpha == 0.0


def test_one_bright_pixel_gives_the_analytic_lobes():
    """A single lit pixel (direction w0, solid angle O, radiance E) on a black map:
    (1 - alpha) P = E O max(0, d.w0) / pi and E O (s+1)/(2 pi) max(0, d.w0)^s."""
    proj = get_projection("latlong")
    h, w = 64, 128
    data = np.zeros((h, w, 3), np.float32)
    row, col = 20, 77
    data[row, col] = (5.0, 2.0, 1.0)
    env = EnvMap(data)
    n, s = 16, 4.0
    diffuse, glossy = exact_maps(env, output_size=n, glossy_exponent=s)
    dirs, valid = proj.pixel_directions(h, w)
    w0 = dirs[row, col]
    omega0 = proj.solid_angles(h, w)[row, col]
    out_dirs, out_valid = ANG.pixel_directions(n, n)
    cos = np.clip(out_dirs @ w0, 0, None)
    # the quadrature normalizes by sum W Omega over the whole (known) sphere
    total_d = (np.clip(out_dirs.reshape(-1, 3) @ dirs.reshape(-1, 3).T, 0, None)
               @ proj.solid_angles(h, w).ravel()).reshape(n, n)
    total_g = (np.clip(out_dirs.reshape(-1, 3) @ dirs.reshape(-1, 3).T, 0, None) ** s
               @ proj.solid_angles(h, w).ravel()).reshape(n, n)
    np.testing.assert_allclose(total_d[out_valid], math.pi, rtol=2e-3)  # quadrature is fine
    expect_d = np.array([5.0, 2.0, 1.0]) * (omega0 * cos / total_d)[..., None]
    expect_g = np.array([5.0, 2.0, 1.0]) * (omega0 * cos**s / total_g)[..., None]
    np.testing.assert_allclose(diffuse[out_valid], expect_d[out_valid], rtol=F32_LONG_RTOL,
                               atol=ZERO_FLOOR_ATOL)
    np.testing.assert_allclose(glossy[out_valid], expect_g[out_valid], rtol=F32_LONG_RTOL,
                               atol=ZERO_FLOOR_ATOL)


def test_alpha_of_half_known_sphere():
    """Known = the upper hemisphere (y > 0): the diffuse lobe about +z is half unknown, a lobe
    about +y is fully known (alpha 0), about -y (almost) fully unknown."""
    proj = get_projection("latlong")
    h, w = 64, 128
    dirs, _ = proj.pixel_directions(h, w)
    known = dirs[..., 1] > 0
    env = EnvMap(np.full((h, w, 3), 2.0, np.float32), known=known)
    res = exact_filter(env, output_size=32, glossy_exponent=32.0)
    assert res.centre_alpha == pytest.approx(0.5, abs=2e-3)
    np.testing.assert_allclose(res.centre_p, 2.0, rtol=F32_CHAIN_RTOL)
    out_dirs, valid = ANG.pixel_directions(32, 32)
    up = valid & (out_dirs[..., 1] > 0.99)
    down = valid & (out_dirs[..., 1] < -0.99)
    assert up.any() and down.any()
    assert np.all(res.alpha_diffuse[up] < 0.02) and np.all(res.alpha_glossy[up] < 1e-3)
    assert np.all(res.alpha_diffuse[down] > 0.98) and np.all(res.alpha_glossy[down] > 1 - 1e-6)
    # P is the mean over the known part of the lobe, however small: still the constant
    np.testing.assert_allclose(res.p_diffuse[valid & (res.alpha_diffuse < 1)], 2.0,
                               rtol=F32_CHAIN_RTOL)
    # the explicit mask overrides the map's own
    res_all = exact_filter(env, output_size=32, known=np.ones((h, w), bool))
    assert res_all.centre_alpha == 0.0


def test_montecarlo_converges_to_the_reference():
    """The mean of many Monte Carlo frames approaches the exact P and alpha (it is unbiased up
    to its nearest-pixel lookup)."""
    rng = np.random.default_rng(20081201)
    m, n = 192, 8
    dirs, valid = ANG.pixel_directions(m, m)
    image = np.where(valid[..., None],
                     (1.0 + 0.8 * dirs[..., :1] + 0.3 * dirs[..., 1:2] * np.array([1, 2, 3]))
                     .astype(np.float32), 0).astype(np.float32)
    known = valid & (dirs[..., 2] > -0.2) & (dirs[..., 0] < 0.6)
    exact = exact_filter(EnvMap(image, "angular"), n, 16.0, known=known)
    mc = MonteCarloFilter(n, samples=400, glossy_exponent=16.0)
    frames = [mc.filter(image * known[..., None], known, rng) for _ in range(20)]
    _, out_valid = ANG.pixel_directions(n, n)
    a_mc = np.mean([f.alpha_diffuse for f in frames], axis=0)
    # Monte Carlo noise: 400 samples a frame, averaged over 20 frames
    np.testing.assert_allclose(a_mc[out_valid], exact.alpha_diffuse[out_valid], atol=0.02)
    ok = out_valid & (exact.alpha_glossy < 0.5)
    g_mc = np.mean([f.p_glossy for f in frames], axis=0)
    np.testing.assert_allclose(g_mc[ok], exact.p_glossy[ok],  # Monte Carlo, as above
                               rtol=0.02, atol=0.01)  # own tolerance: Monte Carlo


def test_registry_and_bad_input():
    flt = make_filter("reference", output_size=8, samples=5, glossy_exponent=4.0)
    image = np.ones((32, 32, 3), np.float32)
    _, valid = ANG.pixel_directions(32, 32)
    res = flt.filter(image, valid, None)
    _, out_valid = ANG.pixel_directions(8, 8)
    np.testing.assert_allclose(res.p_diffuse[out_valid], 1.0, rtol=F32_CHAIN_RTOL)
    with pytest.raises(ValueError, match="known mask"):
        exact_filter(EnvMap(image, "angular"), 8, known=np.ones((4, 4), bool))
    with pytest.raises(ValueError, match="unknown filter"):
        make_filter("nope")


def test_exact_maps_and_the_reference_filter_are_exact_filter_itself():
    """One owner of the brute-force quadrature: `exact_maps` is `exact_filter` with every pixel
    known (whatever mask the map carries), `ReferenceFilter` is it on an angular map and its
    mask: the same bits."""
    rng = np.random.default_rng(4)
    data = rng.uniform(0.0, 3.0, (16, 32, 3)).astype(np.float32)
    mask = np.zeros((16, 32), bool)
    mask[:8] = True
    env = EnvMap(data, "latlong", known=mask)
    diffuse, glossy = exact_maps(env, output_size=16, glossy_exponent=8.0)
    every = exact_filter(env, 16, 8.0, known=np.ones((16, 32), bool))
    np.testing.assert_array_equal(diffuse, every.p_diffuse)
    np.testing.assert_array_equal(glossy, every.p_glossy)
    angular = rng.uniform(0.0, 3.0, (40, 40, 3)).astype(np.float32)
    known = np.zeros((40, 40), bool)
    known[:, :25] = True
    by_name = make_filter("reference", output_size=16, glossy_exponent=8.0).filter(angular, known)
    direct = exact_filter(EnvMap(angular, "angular"), 16, 8.0, known=known)
    for field in ("p_diffuse", "alpha_diffuse", "p_glossy", "alpha_glossy", "centre_p"):
        np.testing.assert_array_equal(getattr(by_name, field), getattr(direct, field))
    assert by_name.centre_alpha == direct.centre_alpha
