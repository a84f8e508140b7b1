"""A real webcam's defects in the simulators (camlight.capture.CameraEffects, the sweep of
camlight.room.sweep): each does what its definition says, measured on the frames, with OpenCV
as the oracle of the lens model and of the JPEG codec."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from camlight.camera import Camera
from camlight.capture import CameraEffects, GreyWorldBalance, WebcamSimulator
from camlight.colour import SRGB_DECODE_LUT
from camlight.envmap import EnvMap
from camlight.errors import UsageError
from camlight.evaluation import load_panorama
from camlight.room.capture import SweepBracket
from camlight.room.sweep import SweepPath, simulate_sweep

from conftest import envmap_path
from tolerances import F32_RTOL, F64_CHAIN_ATOL, GAIN_RTOL, PIXEL_ATOL

CAM = Camera.from_degrees(160, 120, 62.0, 48.0)
#: a yaw-only sweep (no nods): the yaw rate at frame 0 is yaw_max 2 pi / seconds
YAW_ONLY = SweepPath(seconds=4.0, yaw_max_deg=80.0, pitch_up_deg=0.0, pitch_down_deg=0.0,
                     nods=0, noise_std=0.0)


def _line_panorama(width: int = 4096) -> EnvMap:
    """Grey 0.5 everywhere but a black meridian 0.9 degrees wide (two pixels of `CAM`) at
    azimuth 0 (+z)."""
    data = np.full((width // 2, width, 3), 0.5, np.float32)
    data[:, width // 2 - 5:width // 2 + 5] = 0.0
    return EnvMap(data, "latlong")


def _dip(codes_row: np.ndarray) -> np.ndarray:
    """The deficit of light along a row of codes below the grey background (linear)."""
    lin = SRGB_DECODE_LUT[codes_row[:, 1]]
    return np.maximum(np.median(lin) - lin, 0.0)


def test_parse_names_and_refuse_unknown_ones():
    real = CameraEffects.parse("realistic")
    assert set(real.names) == {"blur", "vignetting", "distortion", "jpeg", "awb"}
    assert real.exposure_s == pytest.approx(1 / 60) and real.distortion[0] == -0.06
    assert real.jpeg_quality == 80 and real.vignetting == 0.30 and real.awb_rate > 0
    assert CameraEffects.parse("none").names == ()
    assert CameraEffects.parse("rolling-shutter").readout_s > 0
    with pytest.raises(UsageError, match="blur, rolling-shutter"):
        CameraEffects.parse("blur,fisheye")
    for bad in (dict(vignetting=1.0), dict(jpeg_quality=101), dict(exposure_s=-1.0),
                dict(distortion=(0.1, float("nan"), 0, 0, 0)), dict(awb_rate=2.0)):
        with pytest.raises(UsageError):
            CameraEffects(**bad)


def test_motion_blur_length_is_angular_speed_times_exposure():
    pano = _line_panorama()
    exposure = 1 / 30
    sharp = simulate_sweep(pano, CAM, YAW_ONLY)
    blurred = simulate_sweep(pano, CAM, YAW_ONLY, effects=CameraEffects(exposure_s=exposure))
    rate = math.radians(YAW_ONLY.yaw_max_deg) * 2 * math.pi / YAW_ONLY.seconds  # rad/s at t=0
    fx = CAM.width / (2 * math.tan(CAM.fov_x_rad / 2))  # pixels per radian at the centre
    expected = rate * exposure * fx
    row = CAM.height // 2
    cols = np.arange(CAM.width)

    def spread(dip):  # the variance of the deficit along the row, pixels^2
        mean = (dip * cols).sum() / dip.sum()
        return (dip * (cols - mean) ** 2).sum() / dip.sum()

    # a box of length L smeared over the line (a box of width a) has variance (L^2 + a^2) / 12
    line = spread(_dip(sharp.codes[0, row]))
    assert 12 * line < 2.5 ** 2  # the line itself, two pixels wide
    measured = math.sqrt(12 * (spread(_dip(blurred.codes[0, row])) - line))
    assert expected > 8 and measured == pytest.approx(expected, rel=0.05)
    # the true rotation of a frame is the middle of its exposure: the smear is centred there
    dip = _dip(blurred.codes[0, row])
    centre = (dip * np.arange(dip.size)).sum() / dip.sum()
    assert abs(centre - (CAM.width - 1) / 2) < 0.5


def test_a_darker_frame_of_a_bracket_is_blurred_for_its_shorter_exposure():
    # a webcam's exposure control is its exposure time: a frame 3 EV darker is open 1/8 as
    # long, so its smear is 1/8 of the level's (before, every frame had the level's)
    pano = _line_panorama()
    exposure = 1 / 30
    sweep = simulate_sweep(pano, CAM, YAW_ONLY, effects=CameraEffects(exposure_s=exposure),
                           exposure=SweepBracket("0,-3"))
    assert sweep.exposure_ev[:3].tolist() == [0.0, -3.0, 0.0]
    rate = math.radians(YAW_ONLY.yaw_max_deg) * 2 * math.pi / YAW_ONLY.seconds
    fx = CAM.width / (2 * math.tan(CAM.fov_x_rad / 2))
    expected = rate * exposure * fx
    row, cols = CAM.height // 2, np.arange(CAM.width)

    def length(frame):  # the smear's length over the line's own two pixels (box variances)
        dip = _dip(sweep.codes[frame, row])
        mean = (dip * cols).sum() / dip.sum()
        var = (dip * (cols - mean) ** 2).sum() / dip.sum()
        return math.sqrt(max(12 * var - 2.0 ** 2, 0.0))

    assert length(0) == pytest.approx(expected, rel=0.1)
    assert length(2) == pytest.approx(expected, rel=0.1)
    assert length(1) < expected / 8 + 1.0


def test_rolling_shutter_slants_a_vertical_line_by_the_readout_time():
    pano = _line_panorama()
    readout = 1 / 30
    sweep = simulate_sweep(pano, CAM, YAW_ONLY, effects=CameraEffects(readout_s=readout))
    rate = math.radians(YAW_ONLY.yaw_max_deg) * 2 * math.pi / YAW_ONLY.seconds
    fx = CAM.width / (2 * math.tan(CAM.fov_x_rad / 2))
    cols = np.arange(CAM.width)
    centres = []
    for row in (4, CAM.height - 5):
        dip = _dip(sweep.codes[0, row])
        centres.append((dip * cols).sum() / dip.sum())
    # rows 4 and H - 5 are read (H - 9) / (H - 1) of the readout apart
    expected = rate * readout * (CAM.height - 9) / (CAM.height - 1) * fx
    # a positive yaw turns the camera toward +x, so the scene moves toward -x in its frame:
    # to the image right (a raw frame's columns grow toward -x) in the later (lower) rows
    assert expected > 5 and centres[1] - centres[0] == pytest.approx(expected, rel=0.05)


def test_vignetting_falls_to_its_corner_fraction():
    flat = EnvMap(np.full((64, 128, 3), 1.0, np.float32), "latlong")
    effects = CameraEffects(vignetting=0.3)
    sim = WebcamSimulator(flat, CAM, supersample=1, effects=effects)
    rad = sim.radiance()[..., 1]
    for r, c in ((0, 0), (0, -1), (-1, 0), (-1, -1)):
        assert rad[r, c] == pytest.approx(0.7, rel=F32_RTOL)
    assert rad[CAM.height // 2, CAM.width // 2] > 0.999
    # cos^n of the angle off the axis: at the edge's middle it is between the two
    v = effects.vignette(CAM)
    x = math.tan(CAM.fov_x_rad / 2) * (CAM.width - 1) / CAM.width
    corner_cos = 1 / math.sqrt(1 + x * x + (math.tan(CAM.fov_y_rad / 2)
                                            * (CAM.height - 1) / CAM.height) ** 2)
    n = math.log(0.7) / math.log(corner_cos)
    assert v[CAM.height // 2, 0] == pytest.approx((1 / math.sqrt(1 + x * x +
                                                    (math.tan(CAM.fov_y_rad / 2) / CAM.height)
                                                    ** 2)) ** n, rel=F32_RTOL)
    # through the sweep's 8-bit frames, too: the corners 30% darker than the centre
    sweep = simulate_sweep(flat, CAM, SweepPath(seconds=0.2, noise_std=0.0), effects=effects)
    lin = SRGB_DECODE_LUT[sweep.codes[0, ..., 1]]
    assert lin[0, 0] / lin[CAM.height // 2, CAM.width // 2] == pytest.approx(0.7, abs=0.01)


@pytest.mark.parametrize("mirrored", [False, True])
def test_distortion_matches_opencv_project_points(mirrored):
    cam = Camera.from_degrees(160, 120, 62.0, 48.0, mirrored=mirrored)
    coeffs = (-0.06, 0.01, 0.002, -0.001, 0.003)
    effects = CameraEffects(distortion=coeffs)
    rays = effects.pixel_rays(cam)
    # OpenCV's camera frame: x toward the image right, y down, z forward
    pts = np.stack([rays[..., 0] if mirrored else -rays[..., 0], -rays[..., 1], rays[..., 2]],
                   -1).reshape(-1, 1, 3)
    fx = cam.width / (2 * math.tan(cam.fov_x_rad / 2))
    fy = cam.height / (2 * math.tan(cam.fov_y_rad / 2))
    k = np.array([[fx, 0, (cam.width - 1) / 2], [0, fy, (cam.height - 1) / 2], [0, 0, 1]])
    uv, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), k, np.array(coeffs))
    rows, cols = np.meshgrid(np.arange(cam.height), np.arange(cam.width), indexing="ij")
    np.testing.assert_allclose(uv.reshape(cam.height, cam.width, 2),
                               np.stack([cols, rows], -1), atol=PIXEL_ATOL)
    # barrel distortion: the corners see farther off the axis than the pinhole's
    plain = cam.pixel_directions()
    assert rays[0, 0, 2] < plain[0, 0, 2]
    assert np.allclose(rays[cam.height // 2, cam.width // 2], plain[cam.height // 2,
                                                                    cam.width // 2], atol=1e-3)


def test_distorted_frame_shows_a_point_where_opencv_projects_it():
    h, w = 512, 1024
    data = np.full((h, w, 3), 0.2, np.float32)
    # a bright spot at azimuth phi, elevation e (lat-long, docs/conventions.md)
    j, i = 449, 205
    data[i - 1:i + 2, j - 1:j + 2] = 50.0
    pano = EnvMap(data, "latlong")
    coeffs = (-0.06, 0.0, 0.0, 0.0, 0.0)
    sim = WebcamSimulator(pano, CAM, supersample=1, effects=CameraEffects(distortion=coeffs))
    rad = sim.radiance()[..., 1] - 0.2
    rows, cols = np.nonzero(rad > 0.5)
    wts = rad[rows, cols]
    found = np.array([(cols * wts).sum() / wts.sum(), (rows * wts).sum() / wts.sum()])
    phi = 2 * math.pi * ((j + 0.5) / w - 0.5)
    e = math.pi * (0.5 - (i + 0.5) / h)
    d = np.array([-math.sin(phi) * math.cos(e), math.sin(e), math.cos(phi) * math.cos(e)])
    fx = CAM.width / (2 * math.tan(CAM.fov_x_rad / 2))
    fy = CAM.height / (2 * math.tan(CAM.fov_y_rad / 2))
    k = np.array([[fx, 0, (CAM.width - 1) / 2], [0, fy, (CAM.height - 1) / 2], [0, 0, 1]])
    uv, _ = cv2.projectPoints(np.array([[[-d[0], -d[1], d[2]]]]), np.zeros(3), np.zeros(3), k,
                              np.array(coeffs))
    pinhole, _ = cv2.projectPoints(np.array([[[-d[0], -d[1], d[2]]]]), np.zeros(3),
                                   np.zeros(3), k, np.zeros(5))
    assert np.linalg.norm(uv.ravel() - pinhole.ravel()) > 1  # the distortion moved it
    assert np.linalg.norm(found - uv.ravel()) < 0.3


def test_jpeg_frames_decode_with_8x8_blocking():
    pano = load_panorama(envmap_path("pmndrs_lobby"))
    cam = Camera.from_degrees(320, 240, 62.0, 48.0)
    plain = simulate_sweep(pano, cam, SweepPath(seconds=0.2))
    jpeg = simulate_sweep(pano, cam, SweepPath(seconds=0.2),
                          effects=CameraEffects(jpeg_quality=80))
    a, b = plain.codes[0].astype(np.float64), jpeg.codes[0].astype(np.float64)
    assert jpeg.codes.dtype == np.uint8 and jpeg.codes.shape == plain.codes.shape
    psnr = 10 * math.log10(255 ** 2 / np.mean((a - b) ** 2))
    assert 28 < psnr < 45  # lossy, as JPEG at quality 80 is, and still the same picture
    # blocking: the error's jumps across 8 x 8 block edges exceed those inside blocks
    err = np.abs(np.diff(b - a, axis=1)).mean(axis=(0, 2))
    edges = err[7::8]
    inside = np.delete(err, np.arange(7, err.size, 8))
    assert edges.mean() > 1.2 * inside.mean()


def test_grey_world_white_balance_lags_at_its_rate():
    rate = 0.25
    awb = GreyWorldBalance(rate)
    warm = np.ones((4, 4, 3), np.float32) * np.float32([1.5, 1.0, 0.6])
    cool = np.ones((4, 4, 3), np.float32) * np.float32([0.6, 1.0, 1.5])
    for _ in range(3):
        settled = awb.gains(warm)
    np.testing.assert_allclose(settled, GreyWorldBalance.target(warm), rtol=F32_RTOL)
    t0, t1 = np.log(GreyWorldBalance.target(warm)), np.log(GreyWorldBalance.target(cool))
    for n in range(6):  # the gains close the gap as 1 - (1 - rate)^n, not at once
        g = awb.gains(cool)
        np.testing.assert_allclose(np.log(g), t1 + (1 - rate) ** n * (t0 - t1), atol=F64_CHAIN_ATOL)
    # a balanced mean colour is grey with the same luminance
    balanced = cool[0, 0] * GreyWorldBalance.target(cool)
    assert np.ptp(balanced) < 1e-6
    # in the sweep: frame i is the unbalanced frame times its gains (where nothing clipped)
    pano = load_panorama(envmap_path("blender_sunrise"))
    path = SweepPath(seconds=1.0, noise_std=0.0)
    plain = simulate_sweep(pano, CAM, path)
    wb = simulate_sweep(pano, CAM, path, effects=CameraEffects(awb_rate=0.15))
    assert np.ptp(wb.white_balance[:, 0]) > 0.01 and np.allclose(plain.white_balance, 1.0)
    i = 20
    lin_plain = SRGB_DECODE_LUT[plain.codes[i]]
    lin_wb = SRGB_DECODE_LUT[wb.codes[i]]
    ok = (plain.codes[i] > 30).all(-1) & (wb.codes[i] < 240).all(-1) & \
        (plain.codes[i] < 240).all(-1)
    ratio = np.median(lin_wb[ok] / lin_plain[ok], axis=0)
    np.testing.assert_allclose(ratio, wb.white_balance[i], rtol=GAIN_RTOL)


def test_a_bracketed_sweep_holds_the_white_balance_its_first_frame_settled_on():
    """The capture turns a camera's automatic white balance off with its exposure: a
    bracket's stops differ in exposure alone. An LDR sweep's balance keeps lagging."""
    from camlight.room.capture import SweepBracket

    pano = load_panorama(envmap_path("blender_sunrise"))
    path = SweepPath(seconds=1.0, noise_std=0.0)
    effects = CameraEffects(awb_rate=0.15)
    ldr = simulate_sweep(pano, CAM, path, effects=effects)
    held = simulate_sweep(pano, CAM, path, effects=effects, exposure=SweepBracket("auto"))
    assert np.ptp(ldr.white_balance[:, 0]) > 0.01
    assert (held.exposure_ev < 0).any()
    np.testing.assert_array_equal(held.white_balance, np.repeat(held.white_balance[:1],
                                                                len(held.codes), axis=0))
    np.testing.assert_allclose(held.white_balance[0], ldr.white_balance[0], rtol=F32_RTOL)
    assert np.ptp(held.white_balance[0]) > 0.01  # settled on the sunrise, not left at 1


# -- registration against the defects ------------------------------------------------------------

def test_photometric_alignment_recovers_a_turn_and_refuses_a_blank_wall():
    from camlight.room.registration import PhotometricAligner, angle_between_rad

    pano = load_panorama(envmap_path("pmndrs_lobby"))
    cam = Camera.from_degrees(200, 150, 62.0, 48.0)
    sim = WebcamSimulator(pano, cam, supersample=1)
    a = sim.frame(0.0, rng=np.random.default_rng(1)).encoded
    # the panorama turned by -2 degrees: the camera turned by +2 degrees about +y
    rad = sim.radiance(-math.radians(2.0)) * np.float32(1.3)  # and a brighter exposure
    b = sim.codes(rad * np.float32(sim.exposure_for(sim.radiance(0.0))),
                  np.random.default_rng(2))
    aligner = PhotometricAligner(cam)
    truth = Camera.from_degrees(200, 150, 62.0, 48.0, yaw_deg=2.0).world_from_camera
    fit = aligner.align(aligner.images(a), aligner.images(b), np.eye(3))
    assert fit.rotation is not None
    assert math.degrees(angle_between_rad(fit.rotation, truth)) < 0.05
    blank = np.full_like(a, 128)
    refused = aligner.align(aligner.images(a), aligner.images(blank), np.eye(3))
    assert refused.rotation is None  # never stitched at a guess


def test_vignetting_is_measured_from_tracked_frames():
    from camlight.room.registration import PhotometricAligner

    pano = load_panorama(envmap_path("pmndrs_lobby"))
    sweep = simulate_sweep(pano, CAM, SweepPath(seconds=2.0),
                           effects=CameraEffects(vignetting=0.3))
    aligner = PhotometricAligner(CAM)
    ims = [aligner.images(c) for c in sweep.codes[:20]]
    r = sweep.world_from_camera
    num = den = 0.0
    for i in range(1, 20):
        n, d = aligner.vignetting_evidence(ims[i - 1], ims[i], r[i - 1].T @ r[i])
        num, den = num + n, den + d
    # V = (1 + x^2 + y^2)^-c with V = 0.7 at the corner pixels
    sx, sy = CAM.image_scales
    corner = ((1 - 1 / CAM.width) * sx) ** 2 + ((1 - 1 / CAM.height) * sy) ** 2
    assert num / den == pytest.approx(-math.log(0.7) / math.log1p(corner), rel=0.1)


def test_eval_sweep_self_calibrates_a_lens_the_capture_is_not_told():
    """A sweep filmed through a barrel lens (k1 -0.06) that the capture takes for a pinhole
    registers each turn short; captured with the camera found from the default 10 s sweep
    itself (as `camlight capture` does without --fov), k1 is recovered and the rotations come
    out right. Without it the median rotation error is over a degree. (A 6 s sweep of this
    room is too short to calibrate from: k1 -0.042 there.)"""
    from camlight.room.evaluation import evaluate_sweep

    lens = CameraEffects.parse("distortion")
    runs = {sc: evaluate_sweep([envmap_path("pmndrs_lobby")], highlights="shipped",
                               effects=lens, self_calibrate=sc, keep_maps=False).sweeps[0]
            for sc in (False, True)}
    assert runs[False]["capture_camera"] is None
    found = runs[True]["capture_camera"]
    assert found["model"] == "opencv"
    assert found["distortion"][0] == pytest.approx(lens.distortion[0], abs=0.02)
    assert runs[False]["rotation_median_deg"] > 0.5
    assert runs[True]["rotation_median_deg"] < 0.5 * runs[False]["rotation_median_deg"]


def _small_sun(row: int, col: int, value: float = 0.5) -> EnvMap:
    """A 512 x 1024 lat-long room of radiance 0.1 with a 2 x 2-pixel sun (0.7 degrees)."""
    data = np.full((512, 1024, 3), 0.1, np.float32)
    data[row:row + 2, col:col + 2] = value
    return EnvMap(data, "latlong")


@pytest.mark.parametrize("offset", [0, 1])
def test_a_coarse_cameras_pixels_integrate_a_sun_smaller_than_them(offset):
    """A 70 x 40 camera's pixel (0.9 degrees) holds a 0.7-degree sun: the pixel is the area
    mean of what falls on it, so the frame holds the sun's energy wherever it falls. One ray a
    pixel (the simulator before `pixel_samples`) read the sun at a point: 1.7 and 2.3 times its
    energy at these two offsets."""
    cam = Camera.from_degrees(70, 40, 62.0, 48.0)
    home = cam.pixel_to_direction(np.array(19.5), np.array(34.5))  # the frame's centre
    phi, elev = math.atan2(-home[0], home[2]), math.asin(home[1])
    col = int(phi * 1024 / (2 * math.pi) + 512) + offset
    row = int(256 - elev * 512 / math.pi) + offset
    sweep = simulate_sweep(_small_sun(row, col), cam,
                           SweepPath(seconds=0.2, noise_std=0.0))
    linear = SRGB_DECODE_LUT[sweep.codes[0]].mean(axis=-1) / sweep.exposure[0]
    rr, cc = np.meshgrid(np.arange(40), np.arange(70), indexing="ij")
    d = cam.pixel_to_direction(rr, cc)
    # a pixel's solid angle: the cross product of its neighbours' ray differences
    omega = np.linalg.norm(np.cross(np.gradient(d, axis=0), np.gradient(d, axis=1)), axis=-1)
    sun_energy = 4 * 0.4 * (math.pi / 512) * (2 * math.pi / 1024) * math.cos(elev)
    background = np.median(linear)  # 0.1 as the 8-bit code decodes it
    seen = float(((linear - background) * omega).sum())
    assert seen == pytest.approx(sun_energy, rel=0.15), (seen / sun_energy)
