"""The fast resampler: agreement with the accurate conversion, directions landing where they
belong (seams included), energy, the cache, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from camlight.envmap import EnvMap
from camlight.errors import InputError
from camlight.projections import get_projection
from camlight.resample import resample, resampler
from tolerances import F32_ATOL


def direction_map(projection, size):
    """A map whose RGB radiance is 1.5 + the pixel's direction: smooth, and it says where it
    came from."""
    proj = get_projection(projection)
    h, w = proj.shape_for(size)
    dirs, valid = proj.pixel_directions(h, w)
    return EnvMap(np.where(valid[..., None], 1.5 + dirs, 0).astype(np.float32), projection)


@pytest.mark.parametrize("source,size_in,target,size_out", [
    ("angular", 300, "latlong", 128), ("latlong", 128, "cube", 48),
    ("latlong", 128, "angular", 200), ("cube", 64, "latlong", 96),
    ("latlong", 96, "mirrorball", 160),
])
def test_directions_land_where_they_belong(source, size_in, target, size_out):
    out = resample(direction_map(source, size_in), target, size_out)
    expect = direction_map(target, size_out)
    _, valid = get_projection(target).pixel_directions(*out.shape)
    err = np.abs(out.data - expect.data)[valid]
    # bilinear on a smooth map: small everywhere, the lat-long seam and cube edges included
    assert np.percentile(err, 99) < 0.03 and err.max() < 0.2
    assert np.all(out.data[~valid] == 0)
    # energy (the integral of L) within half a percent for this smooth map
    np.testing.assert_allclose(out.energy(), expect.energy(), rtol=5e-3)


def test_agrees_with_accurate_convert_and_carries_a_mask_channel():
    env = direction_map("latlong", 64)
    ang_fast = resample(env, "angular", 128, supersample=2)
    ang_slow = env.convert("angular", 128)
    _, valid = get_projection("angular").pixel_directions(128, 128)
    assert np.abs(ang_fast.data - ang_slow.data)[valid].mean() < 0.01
    r = resampler("latlong", (64, 128), "angular", 128)
    rgba = np.dstack([env.data, np.ones((64, 128), np.float32)])
    out = r(rgba)
    assert out.shape == (128, 128, 4)
    np.testing.assert_allclose(out[valid][:, 3], 1.0, atol=F32_ATOL)
    assert r is resampler("latlong", (64, 128), "angular", 128)


def test_bad_input():
    r = resampler("angular", (32, 32), "latlong", 16)
    with pytest.raises(InputError, match="shape"):
        r(np.zeros((16, 32, 3), np.float32))
    with pytest.raises(InputError, match="reads angular"):
        r(EnvMap(np.zeros((16, 32, 3), np.float32)))
    with pytest.raises(InputError):
        resampler("angular", (32, 32), "latlong", 0)
