"""8-bit frames stay encoded until something reads them (camlight.colour.EncodedFrame): the
fast pipeline decodes only the pixels around its sample points, and must give exactly what
decoding the whole frame first gives; sources deliver them, with the same statistics."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from conftest import VIDEOS

from camlight import Pipeline, Settings
from camlight.camera import Camera
from camlight.colour import SRGB_DECODE_LUT, EncodedFrame, luminance
from camlight.extrapolation import Extrapolation
from camlight.filtering.fast import POINT_GRID
from camlight.sources import open_source

SMALL = dict(angular_size=120, output_size=16)


def whole_frame_linear(codes: np.ndarray, order: str) -> np.ndarray:
    """The old way: swap to RGB, then the sRGB table on every pixel."""
    rgb = codes[..., ::-1] if order == "bgr" else codes
    return SRGB_DECODE_LUT[np.ascontiguousarray(rgb)]


@pytest.mark.parametrize("camera, mode", [
    (Camera.from_degrees(80, 60, 62, 48), "prior"),
    (Camera.from_degrees(96, 54, 78, 44, mirrored=True, yaw_deg=30), "average"),
    (Camera.from_degrees(64, 48, 90, 70, model="equidistant", widen=2), "border"),  # prefill
])
def test_encoded_frames_give_bit_identical_estimates(camera, mode, rng):
    pipe = Pipeline(camera, Settings(extrapolation=Extrapolation(mode), **SMALL))
    for trial in range(4):
        codes = rng.integers(0, 256, (camera.height, camera.width, 3), dtype=np.uint8)
        if trial == 1:
            codes[:, :2] = 255  # saturated edges: the border pixels are read by the clamp
            codes[-2:] = 0
        for order in ("bgr", "rgb"):
            encoded = EncodedFrame(codes, order)
            linear = whole_frame_linear(codes, order)
            a, b = pipe.project(encoded), pipe.project(linear)
            assert np.array_equal(a.seen.radiance, b.seen.radiance)
            ea = pipe.process(EncodedFrame(codes, order), maps_only=True)
            eb = pipe.process(linear, maps_only=True)
            for name in ("diffuse", "glossy", "sh_radiance"):
                assert np.array_equal(getattr(ea, name), getattr(eb, name)), name
            # nothing of the whole frame was decoded for the maps ...
            assert encoded._linear is None
    # ... until an output asks: the estimate's angular map decodes it
    full = pipe.process(EncodedFrame(codes, "rgb"))
    assert np.array_equal(full.angular.data, pipe.process(whole_frame_linear(codes, "rgb")
                                                          ).angular.data)


def test_sample_points_are_on_the_subpixel_grid():
    pipe = Pipeline(Camera.from_degrees(80, 60, 62, 48), Settings(**SMALL))
    for coords in (pipe.operator.point_cols, pipe.operator.point_rows, pipe._map_x):
        scaled = coords.astype(np.float64) * POINT_GRID
        assert np.array_equal(scaled, np.round(scaled))


def test_encoded_frame_shapes_and_errors():
    grey = EncodedFrame(np.full((4, 5), 128, np.uint8))
    assert grey.shape == (4, 5, 3) and np.all(grey.linear == SRGB_DECODE_LUT[128])
    bgra = np.zeros((4, 5, 4), np.uint8)
    bgra[..., 2], bgra[..., 3] = 255, 7  # red, and an alpha that must be dropped
    red = EncodedFrame(bgra)
    assert red.rgb8[0, 0].tolist() == [255, 0, 0] and red.linear[0, 0].tolist() == [1, 0, 0]
    assert red.decode(bgra[:2, :2, :3]).shape == (2, 2, 3)
    with pytest.raises(TypeError):
        EncodedFrame(np.zeros((4, 5, 3), np.float32))
    with pytest.raises(ValueError):
        EncodedFrame(np.zeros((4, 5, 3), np.uint8), "yuv")
    pipe = Pipeline(Camera.from_degrees(80, 60, 62, 48), Settings(**SMALL))
    from camlight.errors import InputError
    with pytest.raises(InputError, match="frame is 5x4"):
        pipe.process(EncodedFrame(np.zeros((4, 5, 3), np.uint8)))


def test_video_frames_arrive_encoded_with_the_old_statistics():
    with open_source(str(VIDEOS[0])) as src:
        frame = src.read()
    assert isinstance(frame.pixels, EncodedFrame)
    bgr = frame.pixels.codes
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    linear = SRGB_DECODE_LUT[rgb]
    assert np.array_equal(frame.linear, linear) and np.array_equal(frame.codes, rgb)
    sub8 = rgb[::4, ::4].max(axis=-1)
    assert frame.exposure == {
        "mean_luminance": float(luminance(linear[::4, ::4]).mean()),
        "clipped_fraction": float(np.count_nonzero(sub8 == 255) / sub8.size),
        "dark_fraction": float(np.count_nonzero(sub8 <= 4) / sub8.size)}
