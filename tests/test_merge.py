"""The radiance merge: response curves, trust weights, exposure merging, gains, accumulation."""

from __future__ import annotations

import numpy as np
import pytest

from camlight.colour import linear_to_srgb, srgb_to_linear
from camlight.errors import InputError, UsageError
from camlight.merge import (CLIP_CODE, RadianceAccumulator, Response, merge_exposures,
                            relative_gain, trust_table, trust_weights)
from tolerances import F32_CHAIN_RTOL, F32_RTOL, GAIN_RTOL, ZERO_FLOOR_ATOL


def encode(radiance, gain, rng=None, noise=0.0):
    """What an 8-bit sRGB camera records of `radiance` at `gain` (clipped, quantized)."""
    e = linear_to_srgb(np.clip(radiance * gain, 0.0, 1.0))
    if noise:
        e = e + rng.normal(0.0, noise, e.shape).astype(np.float32)
    return np.clip(np.round(e * 255.0), 0, 255).astype(np.uint8)


@pytest.fixture
def hdr_scene(rng):
    """Radiance over five decades, log-uniform, (60, 80, 3)."""
    return np.exp(rng.uniform(np.log(1e-3), np.log(40.0), (60, 80, 3))).astype(np.float32)


def test_srgb_response_is_the_srgb_decoding():
    codes = np.arange(256, dtype=np.uint8).reshape(1, 256, 1).repeat(3, axis=2)
    lin = Response.srgb().linearize(codes)
    np.testing.assert_allclose(lin[0, :, 1], srgb_to_linear(np.arange(256) / 255.0), rtol=F32_RTOL)
    assert lin[0, 255, 0] == 1.0 and lin[0, 0, 2] == 0.0


def test_response_refuses_non_monotonic_and_wrong_shapes():
    table = np.linspace(0, 1, 256)
    table[100] = 0.9
    with pytest.raises(InputError, match="not monotonic"):
        Response(table)
    with pytest.raises(InputError, match="256 values"):
        Response(np.linspace(0, 1, 255))
    with pytest.raises(InputError, match="finite"):
        Response(np.full(256, np.nan))
    back = Response.from_dict(Response(np.linspace(0, 2, 256), "lab").to_dict())
    assert back.name == "lab" and back.table[255, 0] == pytest.approx(2.0)


def test_trust_is_zero_at_clipped_and_black_codes_and_one_in_between():
    w = trust_table()
    assert w[CLIP_CODE:].max() == 0 and w[:4].max() == 0
    assert np.all(w[40:200] == 1.0)
    assert np.all(np.diff(w[:128]) >= 0) and np.all(np.diff(w[128:]) <= 0)
    codes = np.array([[[0, 128, 255]]], np.uint8)
    np.testing.assert_array_equal(trust_weights(codes), [[[0.0, 1.0, 0.0]]])


def test_bracket_recovers_radiance_where_one_exposure_is_unclipped(hdr_scene, rng):
    gains = 2.0 ** np.array([-6.0, -3.0, 0.0])
    frames = [encode(hdr_scene, g, rng, noise=0.5 / 255) for g in gains]
    merged = merge_exposures(frames, gains)
    measured = merged.weight.min(axis=-1) > 0
    assert measured.mean() > 0.9
    rel = np.abs(merged.radiance / hdr_scene - 1)[measured]
    assert np.median(rel) < 0.02, np.median(rel)
    # where even the darkest frame clipped, the value is the darkest frame's floor, flagged
    over = (hdr_scene * gains[0] > 1.0).any(axis=-1)
    assert merged.clipped[over].all() and not merged.clipped[~over & measured].any()
    assert np.all(merged.radiance[over] <= hdr_scene[over] * 1.01 + 1e-6)


def test_one_ldr_frame_merges_to_its_own_linear_values(rng):
    frame = rng.integers(20, 230, (8, 9, 3)).astype(np.uint8)
    merged = merge_exposures([frame], [1.0])
    np.testing.assert_allclose(merged.radiance, Response.srgb().linearize(frame), rtol=F32_RTOL)
    half = merge_exposures([frame], [0.5])  # the same codes at half the gain: twice the radiance
    np.testing.assert_allclose(half.radiance, 2 * merged.radiance, rtol=F32_RTOL)


def test_bad_brackets_are_refused():
    a = np.zeros((4, 4, 3), np.uint8)
    with pytest.raises(InputError, match="differ in size"):
        merge_exposures([a, np.zeros((4, 5, 3), np.uint8)], [0.5, 1.0])
    with pytest.raises(UsageError, match="expected 2 gains"):
        merge_exposures([a, a], [0.25, 0.5, 1.0])
    with pytest.raises(UsageError, match="finite"):
        merge_exposures([a, a], [np.nan, 1.0])
    with pytest.raises(InputError, match="uint8"):
        merge_exposures([a.astype(np.float32)], [1.0])


def test_relative_gain_finds_exposure_and_white_balance_despite_outliers(hdr_scene, rng):
    ref_codes = encode(hdr_scene, 0.05)
    true = np.array([0.11, 0.08, 0.06])  # a warmer, brighter frame
    codes = encode(hdr_scene, true[None, None, :], rng, noise=0.5 / 255)
    codes[:10] = rng.integers(0, 256, codes[:10].shape)  # a person walked through
    ref_lin = Response.srgb().linearize(ref_codes) / 0.05
    gain = relative_gain(Response.srgb().linearize(codes), trust_weights(codes), ref_lin,
                         trust_weights(ref_codes))
    np.testing.assert_allclose(gain, true, rtol=GAIN_RTOL)
    assert relative_gain(ref_lin[:2, :2], np.ones((2, 2, 3)), ref_lin[:2, :2],
                         np.ones((2, 2, 3))) is None  # too few samples to tell


def test_accumulator_equals_the_bracket_merge_and_keeps_what_it_never_saw_at_zero(hdr_scene,
                                                                                  rng):
    gains = 2.0 ** np.array([-6.0, -3.0, 0.0])
    frames = [encode(hdr_scene, g, rng, noise=0.5 / 255) for g in gains]
    merged = merge_exposures(frames, gains)
    acc = RadianceAccumulator(hdr_scene.shape[:2] + (2,))  # a second, unseen half
    n = hdr_scene.shape[0] * hdr_scene.shape[1]
    index = np.arange(n) * 2
    for f, g in zip(frames, gains):
        acc.add(index, f.reshape(-1, 3), g)
    rad = acc.radiance.reshape(-1, 2, 3)
    np.testing.assert_allclose(rad[:, 0], merged.radiance.reshape(-1, 3), rtol=F32_CHAIN_RTOL,
                               atol=ZERO_FLOOR_ATOL)
    assert np.all(rad[:, 1] == 0) and acc.seen.reshape(-1, 2)[:, 0].all()
    assert not acc.seen.reshape(-1, 2)[:, 1].any()
    np.testing.assert_array_equal(acc.clipped.reshape(-1, 2)[:, 0], merged.clipped.ravel())


def test_radiance_at_is_the_map_read_at_those_samples(hdr_scene, rng):
    gains = 2.0 ** np.array([-6.0, 0.0])
    acc = RadianceAccumulator(hdr_scene.shape[:2] + (2,))
    n = hdr_scene.shape[0] * hdr_scene.shape[1]
    for g in gains:
        acc.add(np.arange(n) * 2, encode(hdr_scene, g, rng).reshape(-1, 3), g)
    acc.add(np.arange(n) * 2 + 1, encode(hdr_scene, 64.0, rng).reshape(-1, 3), 64.0)
    pick = rng.choice(2 * n, size=500, replace=False)  # merged, clipped-only and bound samples
    rad, w = acc.radiance_at(pick)
    np.testing.assert_array_equal(rad, acc.radiance.reshape(-1, 3)[pick])
    np.testing.assert_array_equal(w, acc.weight.reshape(-1, 3)[pick])
    assert acc.clipped.reshape(-1)[pick].any() and (w == 0).any() and (w > 0).any()


def test_compiled_merge_gives_the_same_floats_as_the_opencv_merge(hdr_scene, rng):
    """The numba pass and the OpenCV lookups sum in the same order: equal to the last bit,
    clipped floors and near-black fallbacks included, per-channel gains and a custom response."""
    import camlight.merge as merge

    kernel = merge._numba_kernel()
    if kernel is None:
        pytest.skip("numba is not installed (pip install 'camlight[fast]')")
    gains = 2.0 ** np.array([[-6.0, -6.2, -5.9], [-3.0, -3.0, -3.1], [0.0, 0.1, 0.0]])
    scene = hdr_scene.copy()
    scene[10:14, 10:20] *= 1000.0  # a lamp: clipped in every exposure
    frames = [encode(scene, g[None, None, :], rng, noise=0.5 / 255) for g in gains]
    for f in frames:
        f[:2] = 0  # black in every exposure somewhere
    response = Response(srgb_to_linear(np.arange(256) / 255.0) ** 1.1, "test")
    codes = [merge._as_codes(f) for f in frames]
    k = merge._as_gains(gains, 3)
    a = merge._merge_numba(kernel, codes, k, response)
    b = merge._merge_opencv(codes, k, response)
    assert b.clipped.any() and (b.weight == 0).any()
    np.testing.assert_array_equal(a.radiance, b.radiance)
    np.testing.assert_array_equal(a.weight, b.weight)
    np.testing.assert_array_equal(a.clipped, b.clipped)
