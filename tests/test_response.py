"""The camera's response curve (camlight.response; docs/camera.md, "The response curve"): the
family's own invariants, the simulator's response effect, the curve's self-calibration from a
simulated bracketed sweep of a bundled panorama (and two wrong variants that fail), the room
it decodes, CAMERA.json with and without a curve, and `camlight capture`'s use of it."""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from camlight import cli
from camlight.camera import Camera
from camlight.capture import REALISTIC_EFFECTS, CameraEffects
from camlight.colour import SRGB_DECODE_LUT
from camlight.errors import InputError, UsageError
from camlight.evaluation import load_panorama
from camlight.io import CAMERA_VERSION, camera_document, read_camera, write_json
from camlight.response import (WEBCAM_RESPONSE, ResponseCurve, camera_response, curve_errors,
                               parse_response)
from camlight.room.capture import SweepBracket
from camlight.room.evaluation import _latlong, _true_rotation_merge
from camlight.room.selfcal import (estimate_vignetting, fit_response, response_from_sweep,
                                   response_pairs, track_matches)
from camlight.room.registration import PhotometricAligner, RotationTracker, angle_between_rad
from camlight.room.sweep import SweepPath, simulate_sweep
from tolerances import F64_CHAIN_ATOL, RESPONSE_RMS

DATA = Path(__file__).parent / "data" / "envmaps"
CAMERA = Camera.from_degrees(320, 240, 62.0, 48.0)
#: a short sweep (4 s, +-45 degrees, one nod), the evaluation's pace
PATH = SweepPath(seconds=4.0, fps=30.0, yaw_max_deg=45.0, pitch_up_deg=30, pitch_down_deg=-25,
                 nods=1, ramp=0.1)
WEBCAM = CameraEffects(response=WEBCAM_RESPONSE)


@pytest.fixture(scope="module")
def lobby():
    return load_panorama(DATA / "pmndrs_lobby.exr")


@pytest.fixture(scope="module")
def bracketed(lobby):
    """The lobby swept by a webcam with a non-sRGB curve, EV 0 alternating with -3."""
    return simulate_sweep(lobby, CAMERA, PATH, rng=np.random.default_rng(1), effects=WEBCAM,
                          exposure=SweepBracket("0,-3"))


def test_the_family_keeps_its_ends_and_inverts_itself():
    curves = [ResponseCurve(), ResponseCurve("gamma", (2.2,)), WEBCAM_RESPONSE,
              ResponseCurve("polynomial", (0.2, 0.5, 0.3))]
    m = np.linspace(0.0, 1.0, 101)
    for c in curves:
        g = c.linear(m)
        assert g[0] == 0.0 and g[-1] == pytest.approx(1.0, abs=F64_CHAIN_ATOL)
        assert np.all(np.diff(g) >= 0)
        # the simulator's encoding is the decoding's inverse, to well within a code
        assert np.abs(c.encode(g) - m).max() < 0.1 / 255
        assert ResponseCurve.from_dict(json.loads(json.dumps(c.to_dict()))) == c
    assert np.array_equal(ResponseCurve().table(), SRGB_DECODE_LUT.astype(np.float32))
    # the simulated webcam is darker than sRGB at mid grey: code 128 is 0.11 of white
    assert WEBCAM_RESPONSE.table()[128] == pytest.approx(0.108, abs=0.002)
    assert parse_response("gamma-shoulder:1.9,0.8") == WEBCAM_RESPONSE


@pytest.mark.parametrize("bad, words", [
    (("polynomial", (3.0, -2.0)), "not monotonic"),
    (("polynomial", (0.5, 0.4)), "must map to 1"),
    (("gamma", (-1.0,)), "must be > 0"),
    (("gamma", ()), "expected 1 parameter"),
    (("magic", ()), "srgb, gamma, gamma-shoulder, polynomial"),
])
def test_impossible_curves_are_refused_in_one_line(bad, words):
    with pytest.raises(InputError, match=words) as err:
        ResponseCurve(*bad)
    assert "\n" not in str(err.value)
    with pytest.raises(UsageError):
        parse_response("polynomial:3,-2")


def test_the_response_effect_is_its_own_and_not_in_realistic():
    effects = CameraEffects.parse("response")
    assert effects.names == ("response",) and effects.response == WEBCAM_RESPONSE
    assert "response" not in REALISTIC_EFFECTS
    assert CameraEffects.parse("realistic").response.is_srgb
    with pytest.raises(UsageError):
        CameraEffects(response="gamma")


def test_the_simulator_encodes_by_the_curve(lobby, bracketed):
    """A frame of the webcam sweep is the sRGB sweep's frame re-encoded by the webcam's curve
    (same radiance, exposure and noise seed: within the noise's codes)."""
    plain = simulate_sweep(lobby, CAMERA, SweepPath(seconds=0.1, fps=30.0, noise_std=0.0))
    webcam = simulate_sweep(lobby, CAMERA, SweepPath(seconds=0.1, fps=30.0, noise_std=0.0),
                            effects=WEBCAM)
    lin = SRGB_DECODE_LUT[plain.codes[0]]
    expected = np.round(WEBCAM_RESPONSE.encode(lin) * 255)
    ok = (plain.codes[0] > 20) & (plain.codes[0] < 240)  # where one sRGB code is fine enough
    assert np.abs(webcam.codes[0][ok].astype(float) - expected[ok]).max() <= 2
    assert np.abs(webcam.codes[0].astype(float) - plain.codes[0]).mean() > 10


def test_a_bracketed_sweep_recovers_the_curve_and_wrong_fits_do_not(bracketed):
    """The curve fitted from the sweep's overlaps (the darker frames at their known stops) is
    within RESPONSE_RMS of the simulated one; fitting the same observations with every
    exposure ratio fixed at 1 (which finds nothing better than sRGB), or assuming sRGB, is
    off by four times that or more."""
    frames, evs = list(bracketed.codes), bracketed.exposure_ev
    fit = response_from_sweep(frames, CAMERA, exposure_ev=evs)
    err = curve_errors(fit.curve, WEBCAM_RESPONSE)
    assert err["rms"] < RESPONSE_RMS and err["max"] < 2 * RESPONSE_RMS, err
    assert fit.known_pairs >= 10 and not fit.anchored and fit.curve.kind == "polynomial"
    ref = [i for i, e in enumerate(evs) if e == 0]
    refs = [frames[i] for i in ref]
    matches = track_matches(refs)
    pairs = response_pairs(frames, CAMERA, matches, reference=ref, exposure_ev=evs,
                           vignetting=estimate_vignetting(refs, matches, CAMERA))
    assert curve_errors(fit_response(pairs).curve, WEBCAM_RESPONSE)["rms"] < RESPONSE_RMS
    try:  # no curve explains those pairs better than sRGB: the fit keeps sRGB
        ones = fit_response([p._replace(log_ratio=0.0) for p in pairs]).curve
    except InputError:
        ones = ResponseCurve()
    assert curve_errors(ones, WEBCAM_RESPONSE)["rms"] > 4 * RESPONSE_RMS
    assert curve_errors(ResponseCurve(), WEBCAM_RESPONSE)["rms"] > 4 * RESPONSE_RMS


def test_decoding_by_the_fitted_curve_measures_the_room_and_srgb_does_not(lobby, bracketed):
    """The sweep accumulated at its true rotations, decoded by the fitted curve, has the
    truth's contrast as well as the true curve does (scale-invariant log RMS over the
    directions seen unclipped, measured 0.22 for both: the 64-row map's own resampling), and
    the sRGB decoding does not (0.40: more than 1.5 times as far)."""
    fit = response_from_sweep(list(bracketed.codes), CAMERA, exposure_ev=bracketed.exposure_ev)
    truth = _latlong(lobby, 64).mean(axis=-1)

    def log_rms(curve):
        merged = _true_rotation_merge(bracketed, 64, curve)
        rad = merged.radiance.mean(axis=-1)
        ok = merged.seen & ~merged.clipped & (rad > 0) & (truth > 0)
        d = np.log(rad[ok]) - np.log(truth[ok])
        return float(np.sqrt(np.mean((d - np.median(d)) ** 2)))

    fitted, srgb, known = log_rms(fit.curve), log_rms(None), log_rms(WEBCAM_RESPONSE)
    assert fitted < 1.05 * known, (fitted, srgb, known)
    assert srgb > 1.5 * fitted, (fitted, srgb, known)


def test_a_fixed_exposure_keeps_srgb_in_one_line(lobby):
    path = SweepPath(**{**PATH.__dict__, "exposure_rate": 0.0})
    fixed = simulate_sweep(lobby, CAMERA, path, rng=np.random.default_rng(1), effects=WEBCAM)
    with pytest.raises(InputError, match="hardly changed.*keeping sRGB") as err:
        response_from_sweep(list(fixed.codes), CAMERA)
    assert "\n" not in str(err.value)


def test_camera_json_round_trip_with_and_without_a_curve(tmp_path):
    cam = Camera.from_degrees(64, 48, 60.0, 46.0)
    curve = ResponseCurve("polynomial", (0.1, 0.6, 0.3))
    with_curve = write_json(tmp_path / "with.json", camera_document(cam, response=curve.to_dict()))
    without = write_json(tmp_path / "without.json", camera_document(cam))
    for path in (with_curve, without):
        np.testing.assert_allclose(read_camera(path).intrinsic_matrix, cam.intrinsic_matrix,
                                   atol=F64_CHAIN_ATOL)
    assert camera_response(with_curve) == curve
    assert camera_response(without) is None  # a file written before curves were: sRGB


CAM = Camera.from_degrees(64, 48, 60.0, 46.0)


def test_camera_json_with_a_curve_is_version_2(tmp_path):
    assert CAMERA_VERSION == 2
    assert camera_document(CAM)["version"] == 1
    assert camera_document(CAM, response=ResponseCurve().to_dict())["version"] == 1
    doc = camera_document(CAM, response=WEBCAM_RESPONSE.to_dict())
    assert doc["version"] == 2
    read_camera(write_json(tmp_path / "v2.json", doc))  # read back
    # a version 1 file with a curve (written before version 2 was) keeps its curve
    old = write_json(tmp_path / "v1.json", {**doc, "version": 1})
    read_camera(old)
    assert camera_response(old) == WEBCAM_RESPONSE
    newer = write_json(tmp_path / "v3.json", {**doc, "version": 3})
    with pytest.raises(InputError, match="version 3 is newer than this camlight reads"):
        read_camera(newer)


def _shots(sweep, folder: Path) -> str:
    folder.mkdir()
    for i, codes in enumerate(sweep.codes):
        cv2.imwrite(str(folder / f"f{i:03d}.png"), cv2.cvtColor(codes, cv2.COLOR_RGB2BGR))
    return str(folder / "*.png")


def test_capture_fits_the_curve_uses_it_and_writes_it(bracketed, tmp_path, capsys):
    shots = _shots(bracketed, tmp_path / "shots")
    out, cam_file = tmp_path / "room" / "ROOM.exr", tmp_path / "room" / "CAMERA.json"
    code = cli.main(["capture", "--source", shots, "--bracket", "0,-3", "--fov", "62x48",
                     "-o", str(out), "--write-camera", str(cam_file)])
    err = capsys.readouterr().err
    assert code == 0, err
    assert "response curve: polynomial" in err and "at known stops" in err, err
    info = json.loads(out.with_suffix(".json").read_text())
    found = ResponseCurve.from_dict(info["response"])
    assert curve_errors(found, WEBCAM_RESPONSE)["rms"] < RESPONSE_RMS
    assert info["response_fit"]["known_pairs"] >= 10
    assert camera_response(cam_file) == found
    assert json.loads(cam_file.read_text())["version"] == 2  # an older camlight refuses it
    # a given CAMERA.json's curve is used as is, and one without a curve means sRGB
    again = tmp_path / "again" / "ROOM.exr"
    assert cli.main(["capture", "--source", shots, "--bracket", "0,-3", "--camera",
                     str(cam_file), "-o", str(again), "-q"]) == 0
    info = json.loads(again.with_suffix(".json").read_text())
    assert ResponseCurve.from_dict(info["response"]) == found and "response_fit" not in info


def test_capture_refuses_a_falling_curve_in_camera_json(tmp_path, capsys):
    doc = camera_document(CAMERA.with_size(64, 48), response={"kind": "polynomial",
                                                               "params": [3.0, -2.0]})
    bad = write_json(tmp_path / "CAMERA.json", doc)
    out = tmp_path / "room" / "ROOM.exr"
    code = cli.main(["capture", "--source", str(tmp_path / "*.png"), "--camera", str(bad),
                     "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1, err
    assert "not monotonic" in err and str(bad) in err
    assert not (tmp_path / "room").exists()


def test_registration_decodes_by_the_known_curve_no_worse_than_by_srgb(lobby):
    """A 128x96 sweep (below photo_primary_width: every frame after the first registered by
    the photometric alignment) of a webcam with a non-sRGB curve, tracked with the frames
    decoded by the true curve and as sRGB: every frame registers either way, and the rotation
    errors by the curve are no worse (measured median 0.192 deg, p95 0.429 deg by the curve;
    0.193 and 0.429 as sRGB). The sRGB curve's table is the tracker's default, so a capture
    with no curve tracks as before."""
    cam = CAMERA.with_size(128, 96)
    path = SweepPath(**{**PATH.__dict__, "seconds": 3.0})
    sweep = simulate_sweep(lobby, cam, path, rng=np.random.default_rng(1), effects=WEBCAM)

    def errors(decode):
        tracker = RotationTracker(cam, decode=decode)
        for codes in sweep.codes:
            tracker.add(codes)
        assert tracker.photometric == len(sweep.codes) - 1
        rot = tracker.rotations()
        assert all(r is not None for r in rot)
        err = [math.degrees(angle_between_rad(r, t))
               for r, t in zip(rot, sweep.world_from_camera)]
        return float(np.median(err)), float(np.percentile(err, 95))

    known, srgb = errors(WEBCAM_RESPONSE.table()), errors(None)
    assert known[0] <= srgb[0] + 0.005 and known[1] <= srgb[1] + 0.005, (known, srgb)
    assert np.array_equal(PhotometricAligner(cam, decode=ResponseCurve().table())
                          .images(sweep.codes[5])[-1][0],
                          PhotometricAligner(cam).images(sweep.codes[5])[-1][0])
