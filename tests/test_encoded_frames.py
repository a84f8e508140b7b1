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
from camlight.colour import SRGB_DECODE_LUT, EncodedFrame, YUV420Frame, bt601_rgb8, luminance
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
    assert isinstance(frame.pixels, EncodedFrame)  # with PyAV, a YUV420Frame
    rgb = frame.pixels.rgb8
    linear = SRGB_DECODE_LUT[rgb]
    assert np.array_equal(frame.linear, linear) and np.array_equal(frame.codes, rgb)
    sub8 = rgb[::4, ::4].max(axis=-1)
    assert frame.exposure == {
        "mean_luminance": float(luminance(linear[::4, ::4]).mean()),
        "clipped_fraction": float(np.count_nonzero(sub8 == 255) / sub8.size),
        "dark_fraction": float(np.count_nonzero(sub8 <= 4) / sub8.size)}


def test_bt601_conversion_is_opencvs_for_every_yuv():
    """bt601_rgb8 against cv2.cvtColor(COLOR_YUV2RGB_I420) for all 256^3 (Y, U, V): each
    chroma sample of a 512 x 512 frame is one (U, V) pair, its 2 x 2 luma block four Y codes,
    and 64 frames cover every Y."""
    u, v = np.meshgrid(np.arange(256, dtype=np.uint8), np.arange(256, dtype=np.uint8),
                       indexing="ij")
    up_u = np.repeat(np.repeat(u, 2, 0), 2, 1)
    up_v = np.repeat(np.repeat(v, 2, 0), 2, 1)
    for y0 in range(0, 256, 4):
        y = np.empty((512, 512), np.uint8)
        y[0::2, 0::2], y[0::2, 1::2], y[1::2, 0::2], y[1::2, 1::2] = y0, y0 + 1, y0 + 2, y0 + 3
        i420 = np.concatenate([y, u.reshape(128, 512), v.reshape(128, 512)])
        assert np.array_equal(bt601_rgb8(y, up_u, up_v),
                              cv2.cvtColor(i420, cv2.COLOR_YUV2RGB_I420)), y0
    # video levels: 16 is black, 235 white, and the chroma of grey is 128
    assert bt601_rgb8(np.array([16, 235]), np.array([128, 128]),
                      np.array([128, 128])).tolist() == [[0, 0, 0], [255, 255, 255]]


@pytest.mark.parametrize("h, w", [(48, 80), (54, 96), (47, 63)])
def test_yuv420_frames_convert_alone_as_in_the_whole_frame(h, w, rng):
    """Any pixel of a 4:2:0 frame converts alone exactly as in the whole frame (odd sizes go
    through the formula, even ones through OpenCV), and every 4th pixel for the statistics."""
    y = rng.integers(0, 256, (h, w), dtype=np.uint8)
    u, v = (rng.integers(0, 256, ((h + 1) // 2, (w + 1) // 2), dtype=np.uint8) for _ in "uv")
    frame = YUV420Frame(y, u, v)
    rows, cols = np.arange(h) // 2, np.arange(w) // 2
    ref = bt601_rgb8(y, u[rows][:, cols], v[rows][:, cols])
    assert np.array_equal(frame.rgb8, ref) and np.array_equal(frame.codes, ref)
    assert np.array_equal(frame.linear, SRGB_DECODE_LUT[ref])
    assert np.array_equal(frame.sample_rgb8(4), ref[::4, ::4])
    with pytest.raises(ValueError, match="chroma planes"):
        YUV420Frame(y, u[:-1], v)
    import pickle  # frames travel to other processes (e.g. batch workers) whole
    again = pickle.loads(pickle.dumps(frame))
    assert isinstance(again, YUV420Frame) and np.array_equal(again.rgb8, ref)


@pytest.mark.parametrize("camera, mode", [
    (Camera.from_degrees(80, 60, 62, 48), "prior"),
    (Camera.from_degrees(96, 54, 78, 44, mirrored=True, yaw_deg=30), "average"),
    (Camera.from_degrees(64, 48, 90, 70, model="equidistant", widen=2), "border"),  # prefill
])
def test_yuv420_frames_give_bit_identical_estimates(camera, mode, rng):
    """The pipeline converts only the gathered pixels of a planar frame; the estimate is the
    one of its whole-frame conversion, bit for bit, and the whole frame is never converted."""
    pipe = Pipeline(camera, Settings(extrapolation=Extrapolation(mode), **SMALL))
    h, w = camera.height, camera.width
    for _ in range(3):
        planes = (rng.integers(0, 256, (h, w), dtype=np.uint8),
                  rng.integers(0, 256, (h // 2, w // 2), dtype=np.uint8),
                  rng.integers(0, 256, (h // 2, w // 2), dtype=np.uint8))
        frame = YUV420Frame(*planes)
        ea = pipe.process(frame, maps_only=True)
        assert frame._rgb8 is None and frame._linear is None
        eb = pipe.process(YUV420Frame(*planes).linear, maps_only=True)
        for name in ("diffuse", "glossy", "sh_radiance"):
            assert np.array_equal(getattr(ea, name), getattr(eb, name)), name
