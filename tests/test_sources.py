"""Live sources: real decoding of video files and image sequences, the simulated webcam against
capture.simulate_webcam, cameras that do not open, the config file."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from camlight.capture import simulate_webcam
from camlight import sources
from camlight.colour import YUV420Frame, srgb_to_linear
from camlight.envmap import EnvMap
from camlight.errors import InputError
from camlight.io import read_hdr_image
from camlight.sources import (
    CONFIG_KEYS, DEMO_PANORAMA, SourceOpenError, SourceOptions, list_devices_hint, load_config,
    open_source, options_from_config,
)

from conftest import TEST_DATA as DATA
from tolerances import F32_ATOL, F32_CHAIN_RTOL

BOX = DATA / "video" / "box.mp4"


def write_video(path: Path, frames_rgb8: list[np.ndarray], fps: float = 30.0) -> Path:
    """Write RGB uint8 frames with OpenCV's encoder (MPEG-4 part 2 in .mp4, or MJPEG .avi)."""
    h, w = frames_rgb8[0].shape[:2]
    fourcc = "MJPG" if path.suffix == ".avi" else "mp4v"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), fps, (w, h))
    assert writer.isOpened(), "OpenCV cannot write video here"
    for f in frames_rgb8:
        writer.write(cv2.cvtColor(f, cv2.COLOR_RGB2BGR))
    writer.release()
    return path


def sim_frames(n: int, size=(160, 120), turn=0.0) -> list[np.ndarray]:
    src = open_source("sim:demo", SourceOptions(width=size[0], height=size[1],
                                                sim_turn_deg_s=turn))
    return [src.encoded(i) for i in range(n)]


# -- video files -------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["box.mp4", "cup.mp4"])
def test_real_video_decodes_to_linear_rgb_matching_opencv(name, monkeypatch):
    """Without PyAV, OpenCV decodes: the frames are OpenCV's own, decoded by table."""
    monkeypatch.setattr(sources._PyAVDecoder, "open", classmethod(lambda cls, path: None))
    path = DATA / "video" / name
    src = open_source(str(path))
    assert (src.kind, src.width, src.height, src.backend_name) == ("video", 640, 480,
                                                                   "OpenCV FFmpeg")
    frames = [src.read() for _ in range(5)]
    src.close()
    # an independent decode: OpenCV's BGR -> RGB, the sRGB formula (not the table)
    cap = cv2.VideoCapture(str(path))
    for i, frame in enumerate(frames):
        ok, bgr = cap.read()
        assert ok
        ref = srgb_to_linear(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB).astype(np.float32) / 255)
        assert frame.index == i
        assert frame.linear.dtype == np.float32 and frame.linear.shape == (480, 640, 3)
        np.testing.assert_allclose(frame.linear, ref, atol=F32_ATOL)
        assert frame.time_s == pytest.approx(i / src.nominal_fps)
        assert 0 < frame.exposure["mean_luminance"] < 1
    cap.release()


@pytest.mark.parametrize("name", ["box.mp4", "cup.mp4"])
def test_real_video_through_pyav_stays_planar_and_matches_opencv(name):
    """PyAV keeps 4:2:0 frames planar (converted only where read). Luma is the same stream's;
    only the chroma upsampling differs from OpenCV's (nearest here, FFmpeg's bicubic there),
    so every frame agrees with OpenCV's to a code or two on average, with no drift, and the
    frame count and rate are the same."""
    path = DATA / "video" / name
    src = open_source(str(path))
    assert src.backend_name == "PyAV"
    cap = cv2.VideoCapture(str(path))
    n = 0
    while True:
        frame = src.read()
        ok, bgr = cap.read()
        assert (frame is None) == (not ok), f"frame counts differ at {n}"
        if frame is None:
            break
        assert isinstance(frame.pixels, YUV420Frame)
        assert frame.index == n and frame.time_s == pytest.approx(n / src.nominal_fps)
        diff = np.abs(frame.pixels.rgb8.astype(np.int16)
                      - cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB).astype(np.int16))
        assert diff.mean() < 2.0 and np.percentile(diff, 99) <= 8, (n, diff.mean())
        n += 1
    assert src.nominal_fps == pytest.approx(cap.get(cv2.CAP_PROP_FPS))
    src.close()
    cap.release()
    assert n > 100


def test_pyav_video_loops_and_rewinds():
    src = open_source(str(DATA / "video" / "cup.mp4"), loop=True)
    first = src.read().pixels.rgb8.copy()
    while src.index < 217:
        assert src.read() is not None
    again = src.read()  # the loop starts over: the first frame again
    assert again is not None and again.index == 217
    np.testing.assert_array_equal(again.pixels.rgb8, first)
    src.close()


def test_written_video_ends_with_none_after_every_frame(tmp_path):
    frames = sim_frames(6)
    path = write_video(tmp_path / "sim.mp4", frames, fps=25)
    src = open_source(str(path))
    got = []
    while (f := src.read()) is not None:
        got.append(f)
    assert [f.index for f in got] == list(range(6))
    assert src.nominal_fps == pytest.approx(25)
    # lossy MPEG-4 at this size: within a few 8-bit codes of what was encoded
    decoded = np.round(np.clip(np.stack([f.linear for f in got]), 0, 1) ** (1 / 2.2) * 255)
    approx = np.round(np.clip(srgb_to_linear(np.stack(frames) / 255.0), 0, 1) ** (1 / 2.2) * 255)
    assert np.abs(decoded - approx).mean() < 6


def test_looped_video_restarts_and_its_clock_keeps_going(tmp_path):
    path = write_video(tmp_path / "loop.avi", sim_frames(3), fps=10)
    src = open_source(str(path), loop=True)
    frames = [src.read() for _ in range(7)]
    assert all(f is not None for f in frames)
    assert [f.index for f in frames] == list(range(7))
    np.testing.assert_allclose(frames[3].linear, frames[0].linear, atol=F32_ATOL)


def test_unreadable_and_missing_videos_say_so(tmp_path):
    bad = tmp_path / "bad.mp4"
    bad.write_bytes(b"this is not a video" * 100)
    with pytest.raises(InputError, match="not a video OpenCV can decode"):
        open_source(str(bad))
    with pytest.raises(InputError, match="no such file"):
        open_source(str(tmp_path / "missing.mp4"))
    empty = tmp_path / "empty.mp4"
    empty.write_bytes(b"")
    with pytest.raises(InputError, match="not a video"):
        open_source(str(empty))


# -- image sequences -----------------------------------------------------------------------

def test_image_glob_reads_files_in_sorted_order(tmp_path):
    levels = [200, 10, 90]
    for i, v in enumerate(levels):  # names sort as 0, 1, 2
        cv2.imwrite(str(tmp_path / f"shot_{i:02d}.png"), np.full((20, 30, 3), v, np.uint8))
    src = open_source(str(tmp_path / "shot_*.png"), SourceOptions(fps=5))
    assert (src.kind, src.width, src.height) == ("images", 30, 20)
    values = []
    while (f := src.read()) is not None:
        values.append(float(f.linear[0, 0, 0]))
        assert f.time_s == pytest.approx(f.index / 5)
    np.testing.assert_allclose(values, srgb_to_linear(np.array(levels) / 255.0),
                               rtol=F32_CHAIN_RTOL)
    # a folder is the same sequence
    assert open_source(str(tmp_path)).describe().endswith("(3 images)")


def test_image_sequence_faults(tmp_path):
    with pytest.raises(InputError, match="no image files match"):
        open_source(str(tmp_path / "*.png"))
    cv2.imwrite(str(tmp_path / "a.png"), np.zeros((20, 30, 3), np.uint8))
    cv2.imwrite(str(tmp_path / "b.png"), np.zeros((10, 30, 3), np.uint8))
    (tmp_path / "c.png").write_bytes(b"junk")
    src = open_source(str(tmp_path / "*.png"))
    src.read()
    with pytest.raises(InputError, match="started at 30x20"):
        src.read()
    src.index = 2
    with pytest.raises(InputError, match="c.png: not an image"):
        src.read()


def test_exposure_statistics_count_clipped_and_dark_pixels(tmp_path):
    img = np.full((40, 40, 3), 128, np.uint8)
    img[:, :20] = 255   # half clipped
    img[:8, 20:] = 0    # a tenth black (rows 0 and 4 of the sampled 0, 4, ..., 36)
    cv2.imwrite(str(tmp_path / "x.png"), img)
    f = open_source(str(tmp_path / "x.png")).read()
    assert f.exposure["clipped_fraction"] == pytest.approx(0.5)
    assert f.exposure["dark_fraction"] == pytest.approx(0.1)


# -- the simulated webcam ----------------------------------------------------------------------

@pytest.mark.parametrize("mirrored", [False, True])
def test_simulated_webcam_matches_simulate_webcam(mirrored):
    """The fast lat-long shift must equal turning the panorama (capture.simulate_webcam with
    one sample per pixel); a wrong sign of the yaw would fail at 40 and 200 degrees."""
    opts = SourceOptions(width=96, height=72, sim_turn_deg_s=40 * 30, mirrored=mirrored)
    src = open_source("sim:demo", opts)
    pano = EnvMap(read_hdr_image(DEMO_PANORAMA), "latlong")
    for index in (0, 1, 5):
        yaw = src.frame_yaw(index)
        ref = simulate_webcam(pano, src.camera, yaw_rad=yaw, supersample=1, hdr=True)
        mine = src._radiance(yaw) / src.exposure
        want = ref.linear / ref.exposure
        np.testing.assert_allclose(mine, want, atol=2e-3 * float(want.mean()))
    assert math.degrees(src.frame_yaw(5)) == pytest.approx(200)


def test_one_simulator_gives_the_protocol_frames_and_the_live_ones():
    """capture.WebcamSimulator is the one simulated webcam: simulate_webcam is one of its
    frames, the LDR and HDR frames of one lookup are those of two separate calls (what the
    evaluation now does), and sim:PANORAMA's frames are its fast lookup's codes."""
    from camlight.camera import Camera
    from camlight.capture import WebcamSimulator
    from camlight.errors import UsageError

    pano = EnvMap(read_hdr_image(DEMO_PANORAMA), "latlong")
    cam = Camera.from_degrees(64, 48, 62.0, 48.0, mirrored=True, pitch_deg=8)
    sim = WebcamSimulator(pano, cam)
    radiance = sim.radiance(0.9)
    for hdr in (False, True):
        want = simulate_webcam(pano, cam, yaw_rad=0.9, hdr=hdr)
        got = sim.frame(0.9, hdr=hdr, radiance=radiance)
        np.testing.assert_array_equal(got.encoded, want.encoded)
        np.testing.assert_array_equal(got.linear, want.linear)
        assert got.exposure == want.exposure
    src = open_source("sim:demo", SourceOptions(width=64, height=48, sim_turn_deg_s=300))
    fast = src.simulator
    assert fast.fast and fast.camera == src.camera
    for index in (0, 3):
        exposed = fast.radiance(src.frame_yaw(index)) * np.float32(src.exposure)
        np.testing.assert_array_equal(src.encoded(index), fast.codes(exposed))
    with pytest.raises(UsageError, match="^fast: "):
        WebcamSimulator(pano, cam, supersample=2, fast=True)
    with pytest.raises(UsageError, match="^fast: "):
        WebcamSimulator(EnvMap(np.ones((8, 8, 3), np.float32), "angular"), cam, supersample=1,
                        fast=True)


def test_simulated_webcam_noise_is_seeded_and_frames_are_8_bit():
    a = open_source("sim:demo", SourceOptions(width=64, height=48, sim_noise=0.02, seed=3))
    b = open_source("sim:demo", SourceOptions(width=64, height=48, sim_noise=0.02, seed=3))
    fa, fb = a.read(), b.read()
    np.testing.assert_array_equal(fa.linear, fb.linear)
    clean = open_source("sim:demo", SourceOptions(width=64, height=48)).read()
    assert 0 < np.abs(fa.linear - clean.linear).mean() < 0.05
    # decoded like a camera's 8-bit frame: every value is one of the 256 sRGB codes
    from camlight.colour import SRGB_DECODE_LUT
    assert np.isin(fa.linear, SRGB_DECODE_LUT.astype(np.float32)).all()


def test_simulated_webcam_needs_a_latlong_panorama(tmp_path):
    from camlight.io import write_hdr_image
    square = write_hdr_image(tmp_path / "square.exr", np.ones((16, 16, 3), np.float32))
    with pytest.raises(InputError, match="lat-long panorama"):
        open_source(f"sim:{square}")


# -- cameras ---------------------------------------------------------------------------------

def test_camera_that_does_not_open_says_how_to_list_devices():
    with pytest.raises(SourceOpenError) as info:
        open_source("42")
    message = str(info.value)
    assert "camera 42" in message
    assert info.value.exit_code == 3
    import sys
    if sys.platform.startswith("linux"):
        assert "v4l2-ctl --list-devices" in message and "ls /dev/video*" in message
    assert list_devices_hint() in message


# -- config ------------------------------------------------------------------------------------

def test_config_file_states_the_camera_once(tmp_path):
    path = tmp_path / "camera.toml"
    path.write_text('source = 2\nfov = "78x44"\nresolution = "1280x720"\nfps = 60\n'
                    'mirrored = true\nexposure_lock = true\nwiden = 1.5\n')
    config = load_config(path)
    assert config["source"] == 2
    fields = options_from_config(config)
    opts = SourceOptions(**fields)
    assert opts.fov_deg == (78.0, 44.0) and (opts.width, opts.height) == (1280, 720)
    cam = opts.camera(1280, 720)
    assert cam.mirrored and cam.widen == 1.5
    assert math.degrees(cam.fov_x_rad) == pytest.approx(78)


def test_config_file_mistakes_are_named(tmp_path, monkeypatch):
    path = tmp_path / "camera.toml"
    path.write_text('fov = "78x44"\nzoom = 2\n')
    # bad input, exit 1 as docs/live.md says, naming the file
    with pytest.raises(InputError, match="unknown key 'zoom'; valid keys: " + ", ".join(CONFIG_KEYS)):
        load_config(path)
    path.write_text("mirrored = 1\n")
    with pytest.raises(InputError, match="mirrored should be bool"):
        load_config(path)
    path.write_text("fov = [\n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_config(path)
    path.write_text('fov = "78"\n')
    with pytest.raises(InputError, match=f"{path}: fov: give the horizontal"):
        options_from_config(load_config(path))
    with pytest.raises(InputError, match="no such config file"):
        load_config(tmp_path / "absent.toml")
    # no file at the default place is no config
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "nothing"))
    monkeypatch.delenv("CAMLIGHT_CONFIG", raising=False)
    assert load_config() == {}
