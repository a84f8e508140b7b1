"""Self-calibration from a sweep (camlight.room.selfcal): the estimator on exact synthetic
matches of a known camera, the tracker and estimator on a short simulated sweep through a
distorting lens, and `camlight capture`'s use of it (ROOM.json, --write-camera)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import cv2
import numpy as np
import pytest

from camlight import cli
from camlight.camera import Camera
from camlight.errors import InputError
from camlight.envmap import read_panorama
from camlight.io import read_camera
from camlight.room.registration import rotation_exp
from camlight.room.selfcal import (MAX_MEDIAN_PX_320, FrameMatches, calibration_matches,
                                   self_calibrate, track_matches)
from camlight.room.sweep import SweepPath, simulate_sweep
from tolerances import F64_CHAIN_RTOL

DATA = Path(__file__).parent / "data" / "envmaps"
#: the evaluation's sweep webcam with a cheap lens's barrel distortion
TRUE = Camera.from_degrees(320, 240, 62.0, 48.0, model="opencv",
                           distortion=(-0.06, 0.0, 0.0, 0.0, 0.0))
START = Camera.from_degrees(320, 240, 62.0, 48.0)


def _synthetic_matches(camera: Camera, n_pairs: int = 30, noise_px: float = 0.2,
                       seed: int = 0, axis: np.ndarray | None = None) -> list[FrameMatches]:
    """Points of a turning camera: random rays of frame a, turned by 5-15 degrees (about a
    random axis, or about `axis` either way), both imaged by `camera` (kept where both land
    inside), pixel noise added."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n_pairs):
        rows = rng.uniform(0, camera.height - 1, 200)
        cols = rng.uniform(0, camera.width - 1, 200)
        rays = camera.pixel_to_direction(rows, cols)
        if axis is None:
            turn_axis = rng.normal(size=3)
        else:
            turn_axis = np.asarray(axis, float) * rng.choice([-1.0, 1.0])
        axis_i = turn_axis / np.linalg.norm(turn_axis)
        turn = rotation_exp(axis_i * math.radians(rng.uniform(5, 15)))
        r2, c2, ok = camera.direction_to_pixel(rays @ turn.T)
        a = np.stack([cols, rows], -1)[ok] + rng.normal(0, noise_px, (ok.sum(), 2))
        b = np.stack([c2, r2], -1)[ok] + rng.normal(0, noise_px, (ok.sum(), 2))
        out.append(FrameMatches(i, i + 1, a, b))
    return out


@pytest.mark.parametrize("k1", [-0.06, 0.0, -0.15])
def test_estimator_recovers_focal_lengths_and_k1_from_exact_matches(k1):
    true = Camera.from_degrees(320, 240, 62.0, 48.0, model="opencv",
                               distortion=(k1, 0.0, 0.0, 0.0, 0.0))
    matches = _synthetic_matches(true)
    cal = self_calibrate(None, START, fov_given=False, matches=matches)
    cam = cal.camera
    # a quarter of the issue's 1 degree: the pairs' rotations come from the rays (Kabsch),
    # not from the pixels, which leaves a small bias where the distortion is strong
    assert math.degrees(abs(cam.fov_x_rad - true.fov_x_rad)) < 0.25
    assert math.degrees(abs(cam.fov_y_rad - true.fov_y_rad)) < 0.25
    assert abs(cam.distortion_coefficients[0] - k1) < 0.005
    assert cal.rms_px < 0.45   # 0.2 px per axis on each of two points: 0.4 px of length


def test_estimator_finds_the_aperture_without_a_start_and_moves_off_a_wrong_one():
    true = Camera.from_degrees(320, 240, 78.0, 62.0, model="opencv",
                               distortion=(-0.1, 0.0, 0.0, 0.0, 0.0))
    matches = _synthetic_matches(true, seed=4)
    found = self_calibrate(None, START, fov_given=False, matches=matches).camera
    assert math.degrees(abs(found.fov_x_rad - true.fov_x_rad)) < 0.2
    # from a stated field of view 6 degrees off (a box's rounded diagonal figure)
    wrong = Camera.from_degrees(320, 240, 72.0, 57.0)
    moved = self_calibrate(None, wrong, fov_given=True, matches=matches).camera
    assert math.degrees(abs(moved.fov_x_rad - true.fov_x_rad)) < 0.2


def test_a_sweep_that_only_turns_gets_square_pixels_and_one_that_nods_its_own():
    """A pure yaw moves no point's row by anything fy scales: from a start with fy 20% long,
    the fit ends with square pixels (fx = fy within 0.5%) instead of wandering; pairs turned
    about every axis measure a lens's own 3% aspect (within 0.3%) against the prior's 1%."""
    square = Camera.from_intrinsics(320, 240, 266.0, 266.0, 159.5, 119.5, model="opencv",
                                    distortion=(-0.06, 0.0, 0.0, 0.0, 0.0))
    yaw_only = _synthetic_matches(square, seed=5, axis=np.array([0.0, 1.0, 0.0]))
    start = Camera.from_intrinsics(320, 240, 266.0, 1.2 * 266.0, 159.5, 119.5)
    found = self_calibrate(None, start, fov_given=True, matches=yaw_only).camera
    assert math.degrees(abs(found.fov_x_rad - square.fov_x_rad)) < 0.25
    assert found.fy == pytest.approx(found.fx, rel=0.005)
    wide = Camera.from_intrinsics(320, 240, 266.0, 1.03 * 266.0, 159.5, 119.5, model="opencv",
                                  distortion=(-0.06, 0.0, 0.0, 0.0, 0.0))
    nodding = self_calibrate(None, START, fov_given=True,
                             matches=_synthetic_matches(wide, seed=6)).camera
    assert nodding.fy / nodding.fx == pytest.approx(1.03, abs=0.003)


def test_a_camera_that_moves_past_near_things_is_refused():
    """Points 0.5-3 m away seen by a camera that also moves 0.15 m between frames (a handheld
    clip, not a turn in place): no rotation maps one frame onto the other, the fit's error
    stays pixels wide, and the self-calibration says so (one InputError) instead of
    returning a lens bent to absorb the parallax."""
    rng = np.random.default_rng(7)
    out = []
    for i in range(30):
        rows, cols = rng.uniform(0, 239, 200), rng.uniform(0, 319, 200)
        points = TRUE.pixel_to_direction(rows, cols) * rng.uniform(0.5, 3.0, (200, 1))
        axis = rng.normal(size=3)
        turn = rotation_exp(axis / np.linalg.norm(axis) * math.radians(rng.uniform(5, 15)))
        moved = (points - rng.normal(size=3) / math.sqrt(3) * 0.15) @ turn.T
        r2, c2, ok = TRUE.direction_to_pixel(moved / np.linalg.norm(moved, axis=1)[:, None])
        out.append(FrameMatches(i, i + 1, np.stack([cols, rows], -1)[ok],
                                np.stack([c2, r2], -1)[ok]))
    with pytest.raises(InputError, match="fit no camera turning about its centre"):
        self_calibrate(None, START, matches=out)


def test_outlier_matches_are_dropped():
    matches = _synthetic_matches(TRUE, seed=2)
    rng = np.random.default_rng(9)
    bad = []
    for m in matches:  # a tenth of every pair's points matched to somewhere else
        b = m.points_b.copy()
        k = max(1, len(b) // 10)
        b[:k] = rng.uniform(0, 239, (k, 2))
        bad.append(FrameMatches(m.frame_a, m.frame_b, m.points_a, b))
    cal = self_calibrate(None, START, fov_given=False, matches=bad)
    assert math.degrees(abs(cal.camera.fov_x_rad - TRUE.fov_x_rad)) < 0.15
    assert abs(cal.camera.distortion[0] - TRUE.distortion[0]) < 0.01
    assert cal.points < 0.93 * sum(len(m.points_a) for m in bad)


def test_too_few_matches_is_one_clear_error():
    with pytest.raises(InputError, match="pairs of frames matched"):
        self_calibrate([np.zeros((240, 320, 3), np.uint8)] * 4, START)


@pytest.fixture(scope="module")
def short_sweep():
    """80 frames of a sweep through the distorting lens (a quarter of the default path's
    length, its pace and nods kept)."""
    pano = read_panorama(DATA / sorted(p.name for p in DATA.glob("*.exr"))[0])
    path = SweepPath(seconds=2.7, fps=30.0, yaw_max_deg=45.0, pitch_up_deg=30,
                     pitch_down_deg=-25, nods=1, ramp=0.1)
    return simulate_sweep(pano, TRUE, path, rng=np.random.default_rng(1))


def test_tracked_matches_of_a_simulated_sweep_calibrate_the_lens(short_sweep):
    """The matches tracked through the simulated frames are true (they reproject within a
    pixel through the true camera and true rotations) and calibrate it (the issue's targets:
    the horizontal field of view within 1 degree, k1 within 0.02)."""
    frames = list(short_sweep.codes)
    matches = track_matches(frames)
    assert len(matches) >= 10
    m = matches[len(matches) // 2]
    ra = TRUE.pixel_to_direction(m.points_a[:, 1], m.points_a[:, 0])
    turn = short_sweep.world_from_camera[m.frame_b].T @ short_sweep.world_from_camera[m.frame_a]
    rows, cols, _ = TRUE.direction_to_pixel(ra @ turn.T)
    err = np.hypot(cols - m.points_b[:, 0], rows - m.points_b[:, 1])
    assert np.median(err) < 0.5
    cal = self_calibrate(None, START, fov_given=False, matches=matches)
    assert math.degrees(abs(cal.camera.fov_x_rad - TRUE.fov_x_rad)) < 1.0
    assert abs(cal.camera.distortion[0] - TRUE.distortion[0]) < 0.02
    assert cal.rms_px < cal.rms_start_px


@pytest.fixture(scope="module")
def bracketed_blurred_sweep():
    """The default 10 s bracketed (auto) sweep of blender_city through the distorting lens,
    each frame blurred by a 1/60 s shutter (the darker stops' by theirs)."""
    from camlight.capture import CameraEffects
    from camlight.room.capture import SweepBracket

    pano = read_panorama(DATA / "blender_city.exr")
    return simulate_sweep(pano, START, SweepPath(), rng=np.random.default_rng(1),
                          exposure=SweepBracket("auto"),
                          effects=CameraEffects.parse("blur,distortion"))


def test_a_brackets_lens_is_calibrated_through_every_stop(bracketed_blurred_sweep):
    """Tracked through the EV 0 frames alone, the bracket's corners step two frames of the
    turn at a time, blurred, and few pairs survive; tracked through every frame, across the
    stops, they are many, true (they reproject through the true lens and rotations of the
    sweep's own frame numbers) and calibrate the lens within 0.3 degrees and 0.01 of k1."""
    sweep = bracketed_blurred_sweep
    evs = list(sweep.exposure_ev)
    home = [c for c, ev in zip(sweep.codes, evs) if ev == 0]
    reference = track_matches(home)
    matches = calibration_matches(sweep.codes, evs, reference)
    assert len(matches) > 5 * len(reference)
    assert any(evs[m.frame_a] != evs[m.frame_b] for m in matches)
    err = []
    for m in matches:
        ra = TRUE.pixel_to_direction(m.points_a[:, 1], m.points_a[:, 0])
        turn = sweep.world_from_camera[m.frame_b].T @ sweep.world_from_camera[m.frame_a]
        rows, cols, _ = TRUE.direction_to_pixel(ra @ turn.T)
        err.append(np.hypot(cols - m.points_b[:, 0], rows - m.points_b[:, 1]))
    assert np.median(np.concatenate(err)) < 0.5
    cal = self_calibrate(None, START, matches=matches).camera
    assert math.degrees(abs(cal.fov_x_rad - TRUE.fov_x_rad)) < 0.3
    assert abs(cal.distortion[0] - TRUE.distortion[0]) < 0.01


def test_a_bracket_whose_darker_frames_show_nothing_keeps_its_reference_matches(
        bracketed_blurred_sweep):
    """Darker frames too dark to track: the EV 0 frames' matches, counted in the sweep's
    frame numbers (each pair two EV 0 frames), and an LDR sweep's are its own."""
    sweep = bracketed_blurred_sweep
    evs = list(sweep.exposure_ev)
    codes = [c if ev == 0 else np.zeros_like(c) for c, ev in zip(sweep.codes, evs)]
    index = [i for i, ev in enumerate(evs) if ev == 0]
    reference = track_matches([codes[i] for i in index])
    assert reference
    matches = calibration_matches(codes, evs, reference)
    assert [(m.frame_a, m.frame_b) for m in matches] == \
        [(index[m.frame_a], index[m.frame_b]) for m in reference]
    assert all(evs[m.frame_a] == evs[m.frame_b] == 0 for m in matches)
    assert calibration_matches(codes, None, reference) == reference


def test_a_larger_frame_is_tracked_as_far_as_a_small_one():
    """The matches' pyramid grows a level per doubling of the width, so that a 640 x 480 frame
    follows a turn as far (in its own width) as a 320 x 240 one: a 5 s sweep of 80 degrees
    each way (the default sweep's pace) through the distorting lens, at 640 x 480, matched 4
    pairs of frames with the 320-wide frame's 3 levels, too few to calibrate from."""
    from camlight.room.matches import _pyramid_levels

    assert [_pyramid_levels(w) for w in (160, 320, 640, 1280, 1920)] == [3, 3, 4, 5, 6]
    true = Camera.from_degrees(640, 480, 62.0, 48.0, model="opencv",
                               distortion=(-0.06, 0.0, 0.0, 0.0, 0.0))
    pano = read_panorama(DATA / "blender_city.exr")
    sweep = simulate_sweep(pano, true, SweepPath(seconds=5.0, yaw_max_deg=80.0),
                           rng=np.random.default_rng(0))
    matches = track_matches(list(sweep.codes))
    assert len(matches) >= 10
    cal = self_calibrate(None, Camera.from_degrees(640, 480, 62.0, 48.0), matches=matches)
    assert math.degrees(abs(cal.camera.fov_x_rad - true.fov_x_rad)) < 0.5
    assert abs(cal.camera.distortion[0] - true.distortion[0]) < 0.01


def test_capture_calibrates_a_bracket_through_every_stop(tmp_path, capsys):
    """`camlight capture --bracket 0,-3` of a blurred sweep through the distorting lens, no
    field of view given: the lens is found from matches across both stops (more pairs than
    the EV 0 frames alone give), while the vignetting and the response curve are measured
    on the EV 0 frames' own matches (pairs at one exposure; frame numbers of the sweep)."""
    from camlight.capture import CameraEffects
    from camlight.room.capture import SweepBracket

    pano = read_panorama(DATA / "blender_city.exr")
    sweep = simulate_sweep(pano, START, SweepPath(), rng=np.random.default_rng(2),
                           exposure=SweepBracket("0,-3"),
                           effects=CameraEffects.parse("blur,distortion"))
    assert list(sweep.exposure_ev[:4]) == [0.0, -3.0, 0.0, -3.0]
    shots = tmp_path / "shots"
    shots.mkdir()
    for i, codes in enumerate(sweep.codes):
        cv2.imwrite(str(shots / f"f{i:03d}.png"), cv2.cvtColor(codes, cv2.COLOR_RGB2BGR))
    out = tmp_path / "room" / "ROOM.exr"
    code = cli.main(["capture", "--source", str(shots / "*.png"), "--bracket", "0,-3",
                     "--rows", "32", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 0, err
    assert f"calibrating the camera from the sweep's {len(sweep.codes)} frames" in err
    info = json.loads(out.with_suffix(".json").read_text())
    home = track_matches([c for c, ev in zip(sweep.codes, sweep.exposure_ev) if ev == 0])
    assert info["self_calibration"]["pairs"] > 2 * len(home)
    cam = Camera.from_dict(info["camera"])
    assert abs(cam.distortion[0] + 0.06) < 0.01
    assert info["self_calibration"]["fov_x_deg"] == pytest.approx(62.0, abs=0.5)
    assert info["self_calibration"]["vignetting"]["points"] > 0
    assert "response curve:" in err


def test_capture_self_calibrates_and_writes_the_camera(short_sweep, tmp_path, capsys):
    shots = tmp_path / "shots"
    shots.mkdir()
    for i, codes in enumerate(short_sweep.codes):
        cv2.imwrite(str(shots / f"f{i:03d}.png"), cv2.cvtColor(codes, cv2.COLOR_RGB2BGR))
    out = tmp_path / "room" / "ROOM.exr"
    cam_file = tmp_path / "room" / "CAMERA.json"
    code = cli.main(["capture", "--source", str(shots / "*.png"), "-o", str(out),
                     "--write-camera", str(cam_file)])
    err = capsys.readouterr().err
    assert "self-calibration: fx" in err, err
    assert code == 0, err
    info = json.loads(out.with_suffix(".json").read_text())
    cam = Camera.from_dict(info["camera"])
    assert cam.model == "opencv" and abs(cam.distortion[0] + 0.06) < 0.02
    assert info["self_calibration"]["pairs"] >= 10
    # the fit's median error, said and recorded: a turn in place, far under the refusal's bound
    median = info["self_calibration"]["median_px"]
    said = re.search(r"([0-9.]+) median, over", err)
    assert said and float(said.group(1)) == pytest.approx(median, abs=0.005 + 1e-4)
    assert 0 < median < 0.5 * MAX_MEDIAN_PX_320
    # the vignetting is measured and recorded (this sweep has none)
    assert info["self_calibration"]["vignetting"]["corner_falloff"] == pytest.approx(1, abs=0.05)
    written = read_camera(cam_file)
    np.testing.assert_allclose(written.intrinsic_matrix, cam.intrinsic_matrix, rtol=F64_CHAIN_RTOL)
    np.testing.assert_allclose(written.distortion, cam.distortion, rtol=F64_CHAIN_RTOL)
    assert json.loads(cam_file.read_text())["source"] == "self-calibration"
    # the room's camera is the one a later command given the room and no field of view uses
    frame = shots / "f000.png"
    assert cli.main(["convert", str(frame), "--room", str(out), "-o", str(tmp_path / "est"),
                     "--size", "16"]) == 0
    assert "no --fov given" not in capsys.readouterr().err
    est = json.loads((tmp_path / "est" / "estimate.json").read_text())
    assert est["camera"]["model"] == "opencv"
    assert est["camera"]["fov_x_deg"] == pytest.approx(info["camera"]["fov_x_deg"])
    # a stated camera is kept unless asked to refine it
    assert cli.main(["capture", "--source", str(shots / "*.png"), "-o",
                     str(tmp_path / "given" / "ROOM.exr"), "--fov", "62x48", "-q"]) == 0
    given = json.loads((tmp_path / "given" / "ROOM.json").read_text())
    assert given["camera"]["model"] == "pinhole" and "self_calibration" not in given


def test_vignetting_is_measured_from_the_overlaps(short_sweep):
    """30% corner vignetting (V = exp(w1 rho^2 + w2 rho^4), V(1) = 0.7) put on the simulated
    sweep's linear frames before their 8-bit encoding comes back within 5% at the corners;
    the unvignetted sweep gives none."""
    from camlight.colour import SRGB_DECODE_LUT, linear_to_srgb
    from camlight.room.selfcal import Vignetting, estimate_vignetting

    law = Vignetting(math.log(0.7) * 0.8, math.log(0.7) * 0.2, 0)
    rows, cols = np.meshgrid(np.arange(240), np.arange(320), indexing="ij")
    v = law.factor(TRUE, rows, cols)[..., None].astype(np.float32)
    assert law.factor(TRUE, np.array([-0.5]), np.array([-0.5]))[0] == pytest.approx(0.7)
    frames = [np.clip(np.round(linear_to_srgb(np.clip(SRGB_DECODE_LUT[c] * v, 0, 1)) * 255),
                      0, 255).astype(np.uint8) for c in short_sweep.codes]
    matches = track_matches(frames)
    found = estimate_vignetting(frames, matches, TRUE)
    assert found.corner_falloff == pytest.approx(0.7, abs=0.05)
    plain = estimate_vignetting(list(short_sweep.codes), track_matches(list(short_sweep.codes)),
                                TRUE)
    assert plain.corner_falloff == pytest.approx(1.0, abs=0.05)
