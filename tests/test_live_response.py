"""The live path decodes 8-bit frames by the camera's response curve (docs/camera.md, "The
response curve"): `EncodedFrame`/`YUV420Frame`'s decode table, the sources'
`SourceOptions.response`, serve's browser frames, and ``--camera CAMERA.json`` holding a
``response`` in `camlight convert` and `camlight live`."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from camlight import Camera, Pipeline, Settings, cli
from camlight.capture import WebcamSimulator
from camlight.colour import SRGB_DECODE_LUT, EncodedFrame, YUV420Frame, luminance
from camlight.envmap import read_panorama
from camlight.io import (DEMO_PANORAMA_FILE, camera_document, data_file, read_hdr_image,
                         write_hdr_image, write_json)
from camlight.response import WEBCAM_RESPONSE, ResponseCurve
from camlight.serve.hub import BrowserSource
from camlight.sources import SourceOptions, open_source

from test_sources import write_video
from tolerances import F32_CHAIN_RTOL, LIVE_RESPONSE_RTOL

CAMERA = Camera.from_degrees(96, 72, 62, 48)
SETTINGS = dict(angular_size=120, output_size=16, extrapolation="average")
FLAGS = ["--angular-size", "120", "--size", "16", "--extrapolation", "average"]


@pytest.fixture(scope="module")
def scene():
    """The demo panorama's simulated webcam frame: its true linear values in [0, 1] and
    their 8-bit codes through `WEBCAM_RESPONSE` (RGB)."""
    sim = WebcamSimulator(read_panorama(data_file(DEMO_PANORAMA_FILE)), CAMERA, supersample=1,
                          fast=True)
    radiance = sim.radiance(0.0)
    linear = np.clip(radiance * np.float32(sim.exposure_for(radiance)), 0, 1)
    codes = np.clip(np.round(WEBCAM_RESPONSE.encode(linear) * 255), 0, 255).astype(np.uint8)
    return linear.astype(np.float32), codes


def off_by(diffuse: np.ndarray, truth: np.ndarray, valid: np.ndarray) -> float:
    """The largest difference of two diffuse maps inside the disk, relative to the truth's
    brightest value."""
    return float(np.abs(diffuse[valid] - truth[valid]).max() / truth[valid].max())


def test_frames_decode_by_their_table_and_srgb_without_one(rng):
    codes = rng.integers(0, 256, (6, 8, 3), dtype=np.uint8)
    table = WEBCAM_RESPONSE.table()
    assert EncodedFrame(codes).table is SRGB_DECODE_LUT  # no table: sRGB's, the very one
    frame = EncodedFrame(codes, "rgb", table)
    np.testing.assert_array_equal(frame.linear, table[codes])
    np.testing.assert_array_equal(frame.decode(codes[:2]), table[codes[:2]])
    y, u, v = (rng.integers(16, 236, s, dtype=np.uint8) for s in ((6, 8), (3, 4), (3, 4)))
    yuv, srgb = YUV420Frame(y, u, v, table), YUV420Frame(y, u, v)
    np.testing.assert_array_equal(yuv.linear, table[srgb.rgb8])
    xs, ys = np.meshgrid(np.arange(8, dtype=np.float32), np.arange(6, dtype=np.float32))
    gather, _ = cv2.convertMaps(xs, ys, cv2.CV_16SC2, nninterpolation=True)
    np.testing.assert_array_equal(yuv.gather(gather, gather // 2), yuv.linear)
    assert not np.array_equal(yuv.linear, srgb.linear)
    with pytest.raises(ValueError, match=r"\(256,\) decode table"):
        EncodedFrame(codes, "rgb", table[:255])


def test_the_pipeline_reads_a_frame_by_its_curve(scene):
    linear, codes = scene
    pipe = Pipeline(CAMERA, Settings(**SETTINGS))
    truth = pipe.process(linear, maps_only=True)
    good = pipe.process(EncodedFrame(codes, "rgb", WEBCAM_RESPONSE.table()), maps_only=True)
    srgb = pipe.process(EncodedFrame(codes, "rgb"), maps_only=True)
    valid = pipe.output_valid
    assert off_by(good.diffuse, truth.diffuse, valid) < LIVE_RESPONSE_RTOL
    sh_scale = np.abs(truth.sh_radiance).max()
    assert np.abs(good.sh_radiance - truth.sh_radiance).max() < LIVE_RESPONSE_RTOL * sh_scale
    assert off_by(srgb.diffuse, truth.diffuse, valid) > 0.3  # sRGB is measurably off


@pytest.fixture(scope="module")
def files(scene, tmp_path_factory):
    """The frame as a PNG (its codes), the true linear frame as an EXR, and two CAMERA.json
    of the same camera: with the curve and without."""
    linear, codes = scene
    folder = tmp_path_factory.mktemp("live_response")
    shots = folder / "shots"
    shots.mkdir()
    for i in range(2):
        cv2.imwrite(str(shots / f"f{i}.png"), cv2.cvtColor(codes, cv2.COLOR_RGB2BGR))
    truth = write_hdr_image(folder / "truth.exr", linear)
    curve = write_json(folder / "curve.json",
                       camera_document(CAMERA, response=WEBCAM_RESPONSE.to_dict()))
    plain = write_json(folder / "plain.json", camera_document(CAMERA))
    return {"shots": shots, "png": shots / "f0.png", "truth": truth, "curve": curve,
            "plain": plain, "folder": folder}


def test_convert_with_a_curve_gives_the_true_frames_estimate(files, capsys):
    out = files["folder"]
    maps = {}
    for name, frame, cam in (("truth", files["truth"], files["plain"]),
                             ("curve", files["png"], files["curve"]),
                             ("srgb", files["png"], files["plain"])):
        assert cli.main(["convert", str(frame), "--camera", str(cam), *FLAGS,
                         "-o", str(out / f"convert_{name}")]) == 0, capsys.readouterr().err
        maps[name] = read_hdr_image(out / f"convert_{name}" / "diffuse.exr")
    valid = maps["truth"].max(axis=-1) > 0
    assert off_by(maps["curve"], maps["truth"], valid) < LIVE_RESPONSE_RTOL
    assert off_by(maps["srgb"], maps["truth"], valid) > 0.3


def test_live_on_an_image_folder_decodes_by_the_cameras_curve(files, scene, capsys):
    out = files["folder"]
    assert cli.main(["convert", str(files["truth"]), "--camera", str(files["plain"]), *FLAGS,
                     "-o", str(out / "live_truth")]) == 0
    truth = read_hdr_image(out / "live_truth" / "diffuse.exr")
    valid = truth.max(axis=-1) > 0
    found = {}
    for name in ("curve", "plain"):
        capsys.readouterr()
        assert cli.main(["live", "--source", str(files["shots"]), "--camera",
                         str(files[name]), *FLAGS, "--jsonl", "--quiet",
                         "--out", str(out / f"live_{name}")]) == 0
        records = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
        found[name] = (read_hdr_image(out / f"live_{name}" / "diffuse.exr"), records)
    assert off_by(found["curve"][0], truth, valid) < LIVE_RESPONSE_RTOL
    assert off_by(found["plain"][0], truth, valid) > 0.3
    # the exposure statistics decode by the same curve
    _, codes = scene
    want = float(luminance(WEBCAM_RESPONSE.table()[codes[::4, ::4]]).mean())
    got = found["curve"][1][-1]["exposure"]["mean_luminance"]
    assert got == pytest.approx(want, rel=F32_CHAIN_RTOL)
    assert found["plain"][1][-1]["exposure"]["mean_luminance"] != pytest.approx(want, rel=0.1)


def test_sources_stamp_their_frames_with_the_curve(files, tmp_path):
    table = WEBCAM_RESPONSE.table()
    with_curve = SourceOptions(response=WEBCAM_RESPONSE)
    assert with_curve.decode_table is not None
    assert SourceOptions().decode_table is None
    assert SourceOptions(response=ResponseCurve()).decode_table is None  # sRGB: as without
    video = write_video(tmp_path / "v.avi", [cv2.imread(str(files["png"]))[..., ::-1]] * 2)
    for spec in (str(files["shots"]), str(video)):
        src = open_source(spec, with_curve)
        try:
            frame = src.read()
        finally:
            src.close()
        np.testing.assert_array_equal(frame.pixels.table, table)
        np.testing.assert_array_equal(frame.linear, table[frame.codes])
    # the simulated webcam encodes by the stated curve, so its frames decode to the same light
    sim = {}
    for name, options in (("curve", with_curve), ("srgb", SourceOptions())):
        src = open_source("sim:demo", SourceOptions(width=96, height=72,
                                                    response=options.response))
        sim[name] = src.read()
        src.close()
    assert not np.array_equal(sim["curve"].codes, sim["srgb"].codes)
    assert sim["curve"].exposure["mean_luminance"] == pytest.approx(
        sim["srgb"].exposure["mean_luminance"], rel=0.02)  # own tolerance: 8-bit codes


def test_serves_browser_frames_decode_by_the_table(scene):
    _, codes = scene
    ok, png = cv2.imencode(".png", cv2.cvtColor(codes, cv2.COLOR_RGB2BGR))
    table = WEBCAM_RESPONSE.table()
    for given, want in ((table, table), (None, SRGB_DECODE_LUT)):
        browser = BrowserSource(96, 72, given)
        browser.push_jpeg(png.tobytes())
        frame = browser.read()
        browser.close()
        np.testing.assert_array_equal(frame.linear, want[codes])
