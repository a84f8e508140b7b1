"""Lights clipped in every frame of a sweep (camlight.room.highlights, the floors of
camlight.room.accumulate): honest floors, grouping, the gain model and its fit."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from camlight.camera import Camera
from camlight.colour import linear_to_srgb
from camlight.errors import InputError
from camlight.projections import get_projection
from camlight.room.accumulate import RoomAccumulator
from camlight.room.highlights import (HighlightModel, HighlightSample, clipped_lights,
                                      fit_highlight_model, highlight_samples)
from tolerances import F32_CHAIN_RTOL


def _codes(linear: np.ndarray) -> np.ndarray:
    return np.clip(np.round(linear_to_srgb(np.clip(linear, 0, 1)) * 255), 0, 255).astype(
        np.uint8)


def test_a_small_clipped_lamp_keeps_a_floor_that_is_a_lower_bound():
    """One 8x8-pixel lamp at 50x the clip level inside a dim frame: the reduced pixel over it
    clips, and its floor is the area mean of the clipped frame (lamp counted at 1): at most the
    true mean there, where the code 255 alone would claim 1 for the whole reduced pixel."""
    cam = Camera.from_degrees(320, 240, 62.0, 48.0)
    acc = RoomAccumulator(cam, rows=128)
    scene = np.full((240, 320, 3), 0.05, np.float32)
    scene[116:124, 156:164] = 50.0
    reduced = acc.reduce(_codes(scene))
    assert reduced.hot.size >= 1
    w, h = acc.sample_size
    true_mean = cv2.resize(scene, (w, h), interpolation=cv2.INTER_AREA).reshape(-1, 3)
    floors = reduced.floors()[reduced.hot]
    assert np.all(floors < 0.9)  # below the 1.0 of a clipped code: only part of it clipped
    assert np.all(floors > 0.05)  # above the dim surroundings: the lamp's clipped part counts
    assert np.all(floors <= true_mean[reduced.hot])  # a lower bound (the lamp is 50)
    acc.add(reduced, np.eye(3))
    clipped = acc.merge.clipped_channels
    assert clipped.any() and clipped.any(axis=-1).sum() == clipped.all(axis=-1).sum()
    assert acc.merge.radiance[clipped].max() < 0.9


def test_clipped_pixels_group_into_lights_across_the_seam_and_by_distance():
    h, w = 64, 128
    clipped = np.zeros((h, w), bool)
    clipped[30:32, 0:2] = True          # one lamp straddling the lat-long's seam ...
    clipped[30:32, w - 2:w] = True      # ... its other half
    clipped[10, 60] = clipped[10, 63] = True   # two bulbs 8 degrees apart: one light
    clipped[50, 100] = True             # far from both
    rad = np.ones((h, w, 3), np.float32)
    lights = clipped_lights(clipped, rad, group_deg=14.0)
    assert len(lights) == 3
    sizes = sorted(int(light.mask.sum()) for light in lights)
    assert sizes == [1, 2, 8]
    seam = next(light for light in lights if light.mask.sum() == 8)
    # lat-long centre +z, right toward -x: the seam is the -z meridian
    assert seam.direction[2] < -0.99
    omega = get_projection("latlong").solid_angles(h, w)
    assert seam.solid_angle_sr == pytest.approx(float(omega[seam.mask].sum()))
    assert len(clipped_lights(clipped, rad, group_deg=1.0)) == 4
    # 4 pixels (11 degrees) apart across the seam, on one edge and three pixels in from the
    # other: one light at 14 degrees (each grows 2 pixels, across the seam too), two at 5
    two = np.zeros((h, w), bool)
    two[20, 0] = two[20, w - 4] = True
    assert len(clipped_lights(two, rad, group_deg=14.0)) == 1
    assert len(clipped_lights(two, rad, group_deg=5.0)) == 2


def test_the_model_raises_only_channels_that_clipped_and_never_below_the_floor():
    h, w = 32, 64
    rad = np.full((h, w, 3), 0.5, np.float32)
    cc = np.zeros((h, w, 3), bool)
    cc[16, 20:22, 0] = True              # a red lamp: red clipped, green and blue measured
    cc[28, 5, :] = True                  # an isolated one-pixel glint: left at its floor
    cc[5:15, 40:60, :] = True            # a big clipped sky (about 0.3 sr)
    model = HighlightModel(intercept=-1.0, slope=-0.8, group_deg=5.0)
    out, lights = model.apply(rad, cc)
    assert len(lights) == 2
    small = min(lights, key=lambda r: r["solid_angle_sr"])
    big = max(lights, key=lambda r: r["solid_angle_sr"])
    assert small["gain"] == pytest.approx(math.exp(-1.0 - 0.8 * math.log(small["solid_angle_sr"])),
                                          rel=1e-3)
    assert big["gain"] == 1.0 and model.gain(10.0) == 1.0  # never below the floor
    np.testing.assert_allclose(out[16, 20:22, 0], 0.5 * small["gain"], rtol=F32_CHAIN_RTOL)
    np.testing.assert_array_equal(out[16, 20:22, 1:], 0.5)
    np.testing.assert_array_equal(out[28, 5], 0.5)
    np.testing.assert_array_equal(out[~cc.any(axis=-1)], rad[~cc.any(axis=-1)])


def test_the_fit_recovers_a_known_law_and_the_samples_measure_energy():
    rng = np.random.default_rng(1)
    omegas = np.exp(rng.uniform(-7, -1, 40))
    samples = [HighlightSample(f"p{i % 5}", float(o), 1.0, float(np.exp(-0.7 - 0.9 * np.log(o))),
                               0.1) for i, o in enumerate(omegas)]
    model = fit_highlight_model(samples, group_deg=10.0)
    assert model.intercept == pytest.approx(-0.7, abs=1e-6)  # own tolerance: a fit
    assert model.slope == pytest.approx(-0.9, abs=1e-6)  # own tolerance: a fit
    assert model.trained_on == ("p0", "p1", "p2", "p3", "p4")
    with pytest.raises(InputError):
        fit_highlight_model(samples[:1])
    # a lamp 20x its floor, on the map grid
    h, w = 32, 64
    truth = np.full((h, w, 3), 0.1, np.float32)
    floors = truth.copy()
    truth[10, 10:12] = 20.0
    floors[10, 10:12] = 1.0
    cc = np.zeros((h, w, 3), bool)
    cc[10, 10:12] = True
    cc[25, 40] = True  # a one-pixel glint: not a light, not a sample
    (s,) = highlight_samples("x", truth, floors, cc)
    assert s.true_energy / s.floor_energy == pytest.approx(20.0)
    omega = get_projection("latlong").solid_angles(h, w)
    assert s.energy_share == pytest.approx(40 * omega[10, 10] / float(
        (truth.mean(-1) * omega).sum()), rel=F32_CHAIN_RTOL)


def test_the_shipped_model_raises_a_bulb_more_than_a_window():
    model = HighlightModel.shipped()
    assert len(model.trained_on) == 19
    # a bulb and a softbox that clipped 100x above the room's median, a sky 10x above it
    bulb, softbox, sky = model.gain(0.002, 100.0), model.gain(0.03, 100.0), model.gain(0.5, 10.0)
    assert bulb > softbox > sky >= 1.0
    assert 10 < bulb < 200
    round_trip = HighlightModel.from_dict(model.to_dict())
    assert round_trip == model
    with pytest.raises(InputError, match="intercept"):
        HighlightModel.from_dict({"slope": 1})


def test_the_level_form_is_chosen_inside_the_training_set_and_recovers_its_law():
    """Lights whose true gain grows with their clip level over the map's median (T / m) as
    well as with their size: the fit's leave-one-panorama-out choice takes the level form and
    recovers all three coefficients; lights that all sit at the map's median keep the size
    law (level_slope 0, and no level_slope in the summary a ROOM.json records)."""
    rng = np.random.default_rng(2)
    omegas = np.exp(rng.uniform(-7, -1, 60))
    ratios = np.exp(rng.uniform(1, 7, 60))
    samples = [HighlightSample(f"p{i % 6}", float(o), 1.0,
                               float(np.exp(-2.5 - 0.7 * np.log(o) + 0.5 * np.log(r))), 0.1,
                               float(r)) for i, (o, r) in enumerate(zip(omegas, ratios))]
    model = fit_highlight_model(samples)
    assert (model.intercept, model.slope, model.level_slope) == pytest.approx(
        (-2.5, -0.7, 0.5), abs=1e-6)  # own tolerance: a noise-free fit
    size_only = fit_highlight_model(samples, forms=("size",))
    assert size_only.level_slope == 0.0 and "level_slope" not in size_only.summary()
    assert HighlightModel.from_dict(model.to_dict()) == model
    rounded = model.summary()["level_slope"]
    assert rounded == pytest.approx(0.5, abs=1e-5)  # own tolerance: the summary's 5 places
    with pytest.raises(InputError, match="form"):
        fit_highlight_model(samples, forms=("size", "colour"))
    # an old model file (no level_slope) reads as the size law
    old = {k: v for k, v in model.to_dict().items() if k != "level_slope"}
    assert HighlightModel.from_dict(old).level_slope == 0.0
    with pytest.raises(InputError, match="finite"):
        HighlightModel.from_dict({**model.to_dict(), "level_slope": float("nan")})


def test_the_level_form_raises_a_light_that_clipped_far_above_the_room_more():
    """Two lights of the same size, one whose floor sits 16x higher above the map's median:
    with level_slope 0.5 it gets 4x the gain of the other; the size law gives both the same."""
    h, w = 32, 64
    rad = np.full((h, w, 3), 0.1, np.float32)
    cc = np.zeros((h, w, 3), bool)
    rad[16, 10:12], cc[16, 10:12] = 1.0, True
    rad[16, 40:42], cc[16, 40:42] = 16.0, True
    law = HighlightModel(intercept=1.0, slope=0.0, group_deg=2.0, level_slope=0.5)
    out, records = law.apply(rad, cc)
    low, high = sorted(records, key=lambda r: r["gain"])
    assert high["gain"] / low["gain"] == pytest.approx(4.0, rel=1e-3)  # own: rounded records
    assert low["gain"] == pytest.approx(math.e * math.sqrt(1.0 / 0.1), rel=1e-3)
    np.testing.assert_allclose(out[16, 40, 0], 16.0 * high["gain"], rtol=1e-3)
    size = HighlightModel(intercept=1.0, slope=0.0, group_deg=2.0)
    _, recs = size.apply(rad, cc)
    assert [r["gain"] for r in recs] == [round(math.e, 4)] * 2
