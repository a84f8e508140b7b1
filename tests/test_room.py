"""Room capture: rotation from frames alone, the HDR room map, live from the room, the files
and the command line, on simulated sweeps of real panoramas (tests/data) and a real clip."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from camlight.camera import Camera
from camlight.errors import InputError
from camlight.evaluation import exact_lobe_maps, load_panorama
from camlight.room.accumulate import RoomAccumulator, coverage_figures
from camlight.room.capture import capture_room, codes_from_linear
from camlight.room.fill import RoomMapFill
from camlight.room.highlights import HighlightModel
from camlight.room.registration import (RotationTracker, angle_between_rad, kabsch_rotation,
                                        ransac_rotation, rotation_exp)
from camlight.room.roommap import RoomMap, room_paths
from camlight.room.sweep import SweepPath, simulate_sweep, sweep_path

from conftest import VIDEOS, envmap_path
from tolerances import F32_RTOL, F64_CHAIN_ATOL

ROOT = Path(__file__).resolve().parents[1]
SMALL = Camera.from_degrees(200, 150, 62.0, 48.0)


def camlight(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run([sys.executable, "-m", "camlight", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=300)


@pytest.fixture(scope="module")
def lobby_sweep():
    """The evaluation's 10 s sweep of the lobby, at 200 x 150 pixels (faster to simulate)."""
    pano = load_panorama(envmap_path("pmndrs_lobby"))
    return pano, simulate_sweep(pano, SMALL, SweepPath())


# -- rotation algebra --------------------------------------------------------------------------

def test_kabsch_and_ransac_recover_a_rotation_despite_noise_and_outliers(rng):
    truth = rotation_exp(rng.normal(size=3) * 0.4)
    a = rng.normal(size=(200, 3))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b = a @ truth.T + rng.normal(scale=1e-4, size=a.shape)
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    assert math.degrees(angle_between_rad(kabsch_rotation(a, b), truth)) < 0.01
    b[:60] = rng.normal(size=(60, 3))  # 30% outliers
    b[:60] /= np.linalg.norm(b[:60], axis=1, keepdims=True)
    r, inliers = ransac_rotation(a, b, math.radians(0.1), rng)
    assert math.degrees(angle_between_rad(r, truth)) < 0.01
    assert not inliers[:60].any() and inliers[60:].all()
    batched = kabsch_rotation(np.stack([a[60:], a[60:]]), np.stack([b[60:], a[60:]]))
    assert batched.shape == (2, 3, 3) and np.allclose(batched[1], np.eye(3), atol=F64_CHAIN_ATOL)
    assert np.allclose(np.linalg.det(batched), 1.0)


# -- the sweep ---------------------------------------------------------------------------------

def test_sweep_path_starts_home_and_covers_about_ninety_percent():
    path = SweepPath()
    yaw, pitch = sweep_path(path)
    assert path.frames == 300 and yaw[0] == 0 and pitch[0] == 0
    assert math.degrees(yaw.max()) == pytest.approx(160, abs=0.5)
    assert math.degrees(yaw.min()) == pytest.approx(-160, abs=0.5)
    assert math.degrees(pitch.max()) == pytest.approx(70, abs=0.5)
    assert math.degrees(pitch.min()) == pytest.approx(-40, abs=0.5)
    seen = np.zeros((64, 128), bool)
    from camlight.projections import get_projection
    dirs, _ = get_projection("latlong").pixel_directions(64, 128)
    cam = Camera.from_degrees(64, 48, 62.0, 48.0)
    for y, p in zip(yaw, pitch):
        seen |= replace(cam, yaw_rad=float(y), pitch_rad=float(p)).direction_to_pixel(dirs)[2]
    cov = coverage_figures(seen)
    assert 0.9 < cov["sphere"] < 0.96  # about 90%, the floor below unseen
    elevation = np.degrees(np.arcsin(dirs[..., 1]))
    band = (elevation > -30) & (elevation < 60)
    assert not seen[-3:].any() and seen[band].mean() > 0.99  # the floor unseen, the walls seen
    assert math.degrees(pitch[-1]) == pytest.approx(0, abs=3)  # own tolerance: degrees; home
    assert abs(yaw[-1]) < 0.1


def test_sweep_frames_follow_the_lagging_exposure(lobby_sweep):
    _, sweep = lobby_sweep
    assert sweep.codes.shape == (300, 150, 200, 3) and sweep.codes.dtype == np.uint8
    assert np.allclose(sweep.world_from_camera[0], np.eye(3))
    k = sweep.exposure
    assert k.max() / k.min() > 1.5  # the exposure follows the scene...
    assert np.abs(np.diff(np.log(k))).max() < 0.3  # ...lagging, not jumping


# -- registration ------------------------------------------------------------------------------

def test_rotations_from_frames_alone_match_the_truth(lobby_sweep):
    _, sweep = lobby_sweep
    tracker = RotationTracker(sweep.camera)
    for codes in sweep.codes:
        tracker.add(codes)
    est = tracker.rotations()
    errs = [math.degrees(angle_between_rad(r, t))
            for r, t in zip(est, sweep.world_from_camera) if r is not None]
    # the lobby's blank ceiling (at 200 px) cannot be registered: skipped, never misplaced
    assert len(errs) >= 0.7 * len(est)
    assert np.median(errs) < 0.5 and np.percentile(errs, 95) < 2.0 and max(errs) < 3.0, \
        (np.median(errs), np.percentile(errs, 95), max(errs))
    assert tracker.loop_closures > 0 and est[0] is not None and np.allclose(est[0], np.eye(3))


def test_a_blank_frame_is_skipped_not_stitched(lobby_sweep):
    _, sweep = lobby_sweep
    tracker = RotationTracker(sweep.camera)
    for codes in sweep.codes[:5]:
        tracker.add(codes)
    blank = tracker.add(np.full_like(sweep.codes[5], 128))
    assert blank.rotation is None and blank.status == "skipped"
    later = [tracker.add(c) for c in sweep.codes[6:30]]
    assert any(r.rotation is not None for r in later)  # relocalized
    for r, t in zip(later, sweep.world_from_camera[6:30]):
        if r.rotation is not None:
            assert math.degrees(angle_between_rad(r.rotation, t)) < 2.0


# -- accumulation: units, gains, HDR ----------------------------------------------------------

def test_accumulated_map_is_the_panorama_in_home_units(lobby_sweep):
    pano, sweep = lobby_sweep
    acc = RoomAccumulator(sweep.camera, rows=64)
    for codes, r in zip(sweep.codes, sweep.world_from_camera):
        acc.add(acc.reduce(codes), r)
    gains = np.array(acc.gains)[:, 1]
    # each frame's gain is found against the map built so far (its errors add up: below)
    np.testing.assert_allclose(gains, sweep.exposure / sweep.exposure[0], rtol=0.03)
    truth = pano.convert("latlong", 64).data * sweep.exposure[0]
    m = acc.merge
    ok = m.seen & ~m.clipped & (m.weight.min(axis=-1) > 1) & (truth.max(axis=-1) < 0.8) & \
        (truth.min(axis=-1) > 0.02)
    ratio = m.radiance[ok].sum(axis=0) / truth[ok].sum(axis=0)
    # the home frame's units in every channel; measured 0.98, 0.97, 0.96: the gain of each frame
    # is found against the map, and its small errors add up over 300 frames
    np.testing.assert_allclose(ratio, 1.0, atol=0.06)
    assert acc.coverage()["sphere"] > 0.9


def test_a_lamp_clipped_at_home_is_recovered_from_a_darker_frame():
    cam = Camera.from_degrees(120, 90, 62.0, 48.0)
    acc = RoomAccumulator(cam, rows=64)
    base = np.full((90, 120, 3), 0.2, np.float32)
    base[30:60, 45:75] = 6.0  # a lamp (15 degrees) six times the home exposure's clip level
    rng = np.random.default_rng(3)

    def codes(gain):
        from camlight.colour import linear_to_srgb
        enc = linear_to_srgb(np.clip(base * gain, 0, 1)) + rng.normal(0, 0.5 / 255, base.shape)
        return np.clip(np.round(enc * 255), 0, 255).astype(np.uint8)

    acc.add(acc.reduce(codes(1.0)), np.eye(3))
    assert acc.merge.clipped.any()
    used = acc.add(acc.reduce(codes(0.1)), np.eye(3))  # the exposure dropped toward the lamp
    np.testing.assert_allclose(used, 0.1, rtol=0.03)
    rad = acc.merge.radiance
    assert rad.max() == pytest.approx(6.0, rel=0.05) and not acc.merge.clipped.any()


# -- the room map: capture, files, bad input ---------------------------------------------------

@pytest.fixture(scope="module")
def lobby_floors(lobby_sweep):
    """The lobby's room with the lights that clipped in every frame kept at their floors."""
    _, sweep = lobby_sweep
    return capture_room(list(sweep.codes), sweep.camera, rows=64, highlights=False)


@pytest.fixture(scope="module")
def lobby_room(lobby_floors):
    """The same capture as `capture_room` makes it by default: clipped lights raised."""
    return lobby_floors.raised(HighlightModel.shipped())


def test_capture_records_frames_rotations_gains_and_coverage(lobby_room, lobby_sweep):
    info = lobby_room.info
    assert info["frames"] == 300 and info["frames_used"] >= 210
    assert info["frames_used"] + info["frames_skipped"] == 300
    assert 0.6 < info["coverage_sphere"] < 0.97
    assert lobby_room.coverage.min() == 0 and lobby_room.coverage.max() == 1
    unseen = lobby_room.coverage == 0
    assert np.all(lobby_room.radiance[unseen] > 0)  # the prior's fill, never black
    frame = info["per_frame"][60]
    r = np.asarray(frame["rotation"])
    assert math.degrees(angle_between_rad(r, lobby_sweep[1].world_from_camera[60])) < 2.0
    assert len(frame["gain"]) == 3


def test_room_files_round_trip_all_or_nothing(lobby_room, tmp_path):
    paths = lobby_room.save(tmp_path / "ROOM.exr")
    assert [p.name for p in paths] == ["ROOM.exr", "ROOM.json", "ROOM.coverage.png"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in paths)
    back = RoomMap.load(tmp_path / "ROOM.exr")
    np.testing.assert_allclose(back.radiance, lobby_room.radiance, rtol=F32_RTOL)
    np.testing.assert_array_equal(back.coverage, lobby_room.coverage)
    assert back.camera.to_dict() == pytest.approx(lobby_room.camera.to_dict())
    assert json.loads(paths[1].read_text())["map"]["frame"].startswith("home pose")
    blocked = tmp_path / "blocked"
    blocked.mkdir()
    (blocked / "ROOM.coverage.png").mkdir()  # the last of the three cannot be written
    with pytest.raises(Exception):
        lobby_room.save(blocked / "ROOM.exr")
    assert sorted(p.name for p in blocked.iterdir()) == ["ROOM.coverage.png"]


def test_bad_room_maps_are_refused_with_a_clear_error(lobby_room, tmp_path):
    from conftest import write_unchecked_exr

    lobby_room.save(tmp_path / "ok.exr")
    nan = lobby_room.radiance.copy()
    nan[3, 3] = np.nan
    for name, data in (("nan", nan), ("square", lobby_room.radiance[:, :64])):
        write_unchecked_exr(tmp_path / f"{name}.exr", data)
        (tmp_path / f"{name}.json").write_text((tmp_path / "ok.json").read_text())
        with pytest.raises(InputError):
            RoomMap.load(tmp_path / f"{name}.exr")
    (tmp_path / "alone.exr").write_bytes((tmp_path / "ok.exr").read_bytes())
    with pytest.raises(InputError, match="alone.json is missing"):
        RoomMap.load(tmp_path / "alone.exr")
    room = RoomMap.load(tmp_path / "ok.exr")
    with pytest.raises(InputError, match="capture the room with this camera"):
        room.check_camera(Camera.from_degrees(640, 480, 78.0, 58.0))
    room.check_camera(Camera.from_degrees(640, 480, 62.0, 48.0))  # another size is fine


def test_a_sweep_that_covers_almost_nothing_is_refused(lobby_sweep):
    _, sweep = lobby_sweep
    still = [sweep.codes[0]] * 30
    with pytest.raises(InputError, match=r"covered 7% of the sphere \(30 of 30 frames"):
        capture_room(still, sweep.camera, rows=64)
    with pytest.raises(InputError, match="no frames"):
        capture_room([], sweep.camera)


def test_codes_from_linear_inverts_the_sources_decoding():
    from camlight.colour import SRGB_DECODE_LUT
    codes = np.arange(256, dtype=np.uint8).reshape(16, 16)[..., None].repeat(3, -1)
    np.testing.assert_array_equal(codes_from_linear(SRGB_DECODE_LUT[codes]), codes)


# -- live from the room -----------------------------------------------------------------------

def _pipeline(room, camera, n=16, m=200):
    """The public pipeline with the room fill (the evaluation's exact filter, small sizes)."""
    from camlight.evaluation import ExactFilter
    from camlight.extrapolation import Extrapolation
    from camlight.pipeline import Pipeline, Settings
    settings = Settings(output_size=n, angular_size=m,
                        extrapolation=Extrapolation("room", {"room": room}))
    return Pipeline(camera, settings, filter=ExactFilter(n, 32.0, m))


def alpha_of_centre(camera):
    """The unseen fraction of the diffuse lobe about +z for `camera`, by brute force."""
    from camlight.projections import get_projection
    ll = get_projection("latlong")
    dirs = ll.pixel_directions(256, 512)[0].reshape(-1, 3)
    omega = ll.solid_angles(256, 512).ravel()
    k = np.maximum(dirs[:, 2], 0) * omega
    seen = camera.direction_to_pixel(dirs)[2]
    return float((k * ~seen).sum() / k.sum())


def test_room_fill_white_furnace_and_scaling():
    """A uniform room seen through a window of the same radiance: every final lobe is that
    radiance; a brighter window scales the room's part with it (the lamp switched on)."""
    cam = Camera.from_degrees(320, 240, 62.0, 48.0)
    room = RoomMap(np.full((32, 64, 3), 0.5, np.float32), np.ones((32, 64), np.float32), cam)
    pipe = _pipeline(room, cam)
    assert pipe.fill.name == "room" and pipe.settings.to_dict()["room"]["shape"] == [32, 64]
    valid = pipe.output_valid
    est = pipe.process(np.full((240, 320, 3), 0.5, np.float32))
    # a white furnace through the room fill and its 32 x 64 map, to 0.2 %
    np.testing.assert_allclose(est.diffuse[valid], 0.5, rtol=2e-3)
    np.testing.assert_allclose(est.glossy[valid], 0.5, rtol=2e-3)
    pre = pipe.fill.precomputed(pipe.geometry)
    assert pre.unmeasured.max() == 0  # every direction measured
    twice = pipe.process(np.full((240, 320, 3), 1.0, np.float32))
    np.testing.assert_allclose(twice.diffuse[valid], 1.0, rtol=2e-3)
    unmeasured = RoomMapFill(replace(room, coverage=np.zeros((32, 64), np.float32)))
    assert unmeasured.precomputed(pipe.geometry).unmeasured[8, 8] == \
        pytest.approx(alpha_of_centre(cam), abs=0.03)


def test_room_fill_is_the_room_over_the_unseen_part_of_each_lobe():
    """A room bright behind the display (z < 0) and dark in front: the lobes about -z are the
    bright radiance; the lobe about +z, whose unseen part reaches behind, gets some of it."""
    from camlight.projections import get_projection
    cam = Camera.from_degrees(320, 240, 62.0, 48.0)
    dirs, _ = get_projection("latlong").pixel_directions(64, 128)
    rad = np.where(dirs[..., 2:] < 0, 2.0, 0.1).repeat(3, -1).astype(np.float32)
    pipe = _pipeline(RoomMap(rad, np.ones((64, 128), np.float32), cam), cam, n=32)
    est = pipe.process(np.full((240, 320, 3), 0.1, np.float32))
    axes, valid = get_projection("angular").pixel_directions(32, 32)
    back = valid & (axes[..., 2] < -0.9)
    assert np.all(est.glossy[back] > 1.9)
    assert 0.1 < est.diffuse[16, 16, 0] < 1.0


def test_a_room_from_another_camera_is_refused(lobby_room):
    with pytest.raises(InputError, match="capture the room with this camera"):
        _pipeline(lobby_room, Camera.from_degrees(640, 480, 78.0, 58.0))


# -- one way to choose a room: the room fill's own option -------------------------------------

def _small_room(cam, value=0.5):
    return RoomMap(np.full((16, 32, 3), value, np.float32), np.ones((16, 32), np.float32), cam,
                   {"coverage_sphere": 0.5, "frames_used": 3})


def test_the_pipeline_has_no_room_case_only_each_fills_camera_check():
    """The pipeline asks every fill it builds or is given to check the camera
    (`Fill.check_camera`): the room's refuses another camera, and nothing in the pipeline
    names a room (no Settings field, no special case)."""
    import inspect

    from camlight.extrapolation import AverageFill, Extrapolation
    from camlight.pipeline import Pipeline, Settings

    checked = []

    class Checked(AverageFill):
        def check_camera(self, camera):
            checked.append(camera)

    cam = Camera.from_degrees(64, 48, 62.0, 48.0)
    pipe = Pipeline(cam, Settings(angular_size=60, output_size=8), fill=Checked())
    pipe.with_fill(Checked())
    projected = pipe.project(np.full((48, 64, 3), 0.5, np.float32))
    pipe.estimate(projected, pipe.filter_projected(projected), fill=Checked(), maps_only=True)
    assert checked == [cam, cam, cam]  # built with, swapped in, handed to one estimate
    assert "room" not in Settings.__dataclass_fields__
    with pytest.raises(TypeError):
        Settings(room=_small_room(cam))  # the second way is gone
    source = inspect.getsource(Pipeline)
    assert "FILLS" not in source and ".room" not in source
    spec = Extrapolation("room", {"room": _small_room(cam)})
    small = Settings(angular_size=60, output_size=8, extrapolation=spec)
    assert Pipeline(cam, small).fill.room is spec.options["room"]
    with pytest.raises(InputError, match="the room map: .*capture the room with this camera"):
        Pipeline(Camera.from_degrees(64, 48, 78.0, 58.0), small)
    with pytest.raises(InputError, match="capture the room with this camera"):
        pipe.estimate(projected, pipe.filter_projected(projected),
                      fill=RoomMapFill(_small_room(Camera.from_degrees(64, 48, 40.0, 30.0))))


def test_room_flag_and_serve_room_switch_build_the_one_spec(tmp_path):
    """`--room` (convert, live, serve) and serve's room switch build the same spec, the room
    fill with the map as its option; estimate.json's settings say ``room`` with its summary
    after the fields, and the studio still shows the mode the room replaces."""
    from camlight.cli import build_parser
    from camlight.cli._common import settings_from_args
    from camlight.extrapolation import Extrapolation
    from camlight.pipeline import Pipeline
    from camlight.serve.hub import Hub

    cam = Camera.from_degrees(64, 48, 62.0, 48.0)
    _small_room(cam).save(tmp_path / "ROOM.exr")
    argv = ["--extrapolation", "border", "--size", "8", "--angular-size", "60"]
    args = build_parser().parse_args(["convert", "f.png", "-o", "o", "--room",
                                      str(tmp_path / "ROOM.exr"), *argv])
    flag = settings_from_args(args)
    room = flag.extrapolation.options["room"]
    assert flag.extrapolation == Extrapolation("room", {"room": room})
    assert str(flag.extrapolation) == "room"
    d = flag.to_dict()
    assert d["extrapolation"] == "room" and list(d)[-1] == "room"
    assert d["room"] == {"shape": [16, 32], "coverage_sphere": 0.5, "frames_used": 3}
    plain = settings_from_args(build_parser().parse_args(["convert", "f.png", "-o", "o", *argv]))
    assert str(plain.extrapolation) == "border" and plain.to_dict()["room"] is None
    hub = Hub(None, Pipeline(cam, plain), room=room)
    assert hub.settings_record["extrapolation"] == "border" and not hub.settings_record["room"]
    hub.reconfigure(room=True)
    switched, _, mode = hub._next
    assert switched.settings == flag and switched.settings.extrapolation.options["room"] is room
    assert switched.fill.room is room and str(mode) == "border"
    hub.pipeline, hub.mode = switched, mode  # the live loop's restart
    assert hub.settings_record["extrapolation"] == "border" and hub.settings_record["room"]
    hub.reconfigure(room=False)
    assert hub._next[0].settings == plain and hub._next[0].settings.extrapolation.mode == "border"
    started = Hub(None, Pipeline(cam, flag))  # serve --room: the room is the pipeline's
    assert started.room is room and started.settings_record["room"]
    assert started.settings_record["extrapolation"] == "prior"


def test_the_room_lights_the_home_view_better_than_one_frame(lobby_room, lobby_floors,
                                                            lobby_sweep):
    """The lobby's true diffuse and glossy maps at the home view: the room fill against the
    single-frame prior, both through the same pipeline and exact filter."""
    from camlight.capture import simulate_webcam
    from camlight.evaluation import Config, _extrapolations, metrics
    from camlight.pipeline import Settings

    pano, _ = lobby_sweep
    frame = simulate_webcam(pano, SMALL)
    true_d, true_g = exact_lobe_maps(pano.convert("latlong", 64), 32)
    pipe = _pipeline(lobby_room, SMALL, n=32)
    est = pipe.process(frame.linear)
    room = metrics(est.diffuse, est.glossy, true_d * frame.exposure, true_g * frame.exposure)
    ext = _extrapolations([Config("prior")], envmap_path("pmndrs_lobby"), None,
                          Settings())[0][Config("prior")]
    projected = pipe.project(frame.linear)
    single = pipe.estimate(projected, pipe.filter_projected(projected), fill=ext.fill())
    single = metrics(single.diffuse, single.glossy, true_d * frame.exposure,
                     true_g * frame.exposure)
    # measured: diffuse 0.063 against 0.13, rel-RMSE 0.15 against 0.41, glossy 0.28 against
    # 0.60, light 9 against 38 degrees (this small sweep loses the blank ceiling's frames)
    assert room["si_rmse_diffuse"] < 0.8 * single["si_rmse_diffuse"]
    assert room["si_rmse_glossy"] < 0.8 * single["si_rmse_glossy"]
    assert room["rel_rmse_diffuse"] < 0.6 * single["rel_rmse_diffuse"]
    assert room["light_angle_deg"] < 0.6 * single["light_angle_deg"]
    # the ceiling's lamps clip in every frame: raised from their floors (gains 3-55 here) they
    # give the lighting its shape and scale back (floors: glossy 0.45, rel-RMSE 0.22, 11 deg)
    lights = lobby_room.info["clipped_lights"]
    assert lights and all(r["gain"] >= 1 for r in lights) and max(r["gain"] for r in lights) > 3
    est = _pipeline(lobby_floors, SMALL, n=32).process(frame.linear)
    floors = metrics(est.diffuse, est.glossy, true_d * frame.exposure, true_g * frame.exposure)
    assert room["si_rmse_glossy"] < 0.8 * floors["si_rmse_glossy"]
    assert room["rel_rmse_diffuse"] < 0.8 * floors["rel_rmse_diffuse"]


# -- the command line --------------------------------------------------------------------------

def test_capture_command_from_an_image_sequence(lobby_sweep, tmp_path):
    from camlight.io import write_png

    _, sweep = lobby_sweep
    shots = tmp_path / "shots"
    for i, codes in enumerate(sweep.codes[:90]):
        write_png(shots / f"{i:04d}.png", codes)
    r = camlight("capture", "--source", shots / "*.png", "--fov", "62x48", "--out",
                 tmp_path / "room" / "ROOM.exr")
    assert r.returncode == 0, r.stderr
    exr, js, png = room_paths(tmp_path / "room" / "ROOM.exr")
    assert exr.is_file() and js.is_file() and png.is_file()
    info = json.loads(js.read_text())
    assert info["frames"] == 90 and info["frames_used"] >= 85
    assert "of the sphere" in r.stderr and r.stderr.strip().splitlines()[-1].count("wrote") == 1
    # the lobby's lamps clip in every frame: raised by default, kept as floors on request
    assert info["clipped_lights"] and "raised from their floors" in r.stderr
    r = camlight("capture", "--source", shots / "*.png", "--fov", "62x48", "--clipped",
                 "floor", "--quiet", "--out", tmp_path / "floor" / "ROOM.exr")
    assert r.returncode == 0, r.stderr
    assert "clipped_lights" not in json.loads((tmp_path / "floor" / "ROOM.json").read_text())
    raised, floor = (RoomMap.load(tmp_path / d / "ROOM.exr").radiance for d in ("room", "floor"))
    lamp = max(info["clipped_lights"], key=lambda r: r["gain"])
    assert raised.max() > 2 * floor.max() and lamp["gain"] > 2
    np.testing.assert_array_equal(raised.min(axis=-1) >= floor.min(axis=-1) - 1e-6, True)


def test_capture_of_a_handheld_clip_with_translation_reports_and_writes_nothing(tmp_path):
    box = next(p for p in VIDEOS if p.name == "box.mp4")
    r = camlight("capture", "--source", box, "--frames", "120", "--out", tmp_path / "ROOM.exr",
                 "--quiet")
    last = r.stderr.strip().splitlines()
    assert r.returncode == 1 and len(last) == 1, r.stderr
    assert "frames registered" in last[0] and "of the sphere" in last[0]
    assert "Traceback" not in r.stderr and not list(tmp_path.iterdir())


def test_capture_command_refuses_bad_arguments(tmp_path):
    r = camlight("capture", "--source", "nothing.mp4", "--out", tmp_path / "ROOM.png")
    assert r.returncode == 2 and "written as .exr" in r.stderr
    r = camlight("capture", "--source", tmp_path / "none.mp4", "--out", tmp_path / "ROOM.exr")
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert not list(tmp_path.iterdir())


def test_register_angles_round_trip(rng):
    from camlight.room.register import _angles
    for _ in range(20):
        yaw, pitch, roll = rng.uniform(-3, 3), rng.uniform(-1.4, 1.4), rng.uniform(-3, 3)
        cam = Camera(64, 48, 1.0, 0.8, yaw_rad=yaw, pitch_rad=pitch, roll_rad=roll)
        back = replace(cam, **dict(zip(("yaw_rad", "pitch_rad", "roll_rad"),
                                       _angles(cam.world_from_camera))))
        np.testing.assert_allclose(back.world_from_camera, cam.world_from_camera,
                                   atol=F64_CHAIN_ATOL)


def test_convert_with_the_room_and_its_mistakes(lobby_room, lobby_sweep, tmp_path):
    from camlight.capture import simulate_webcam
    from camlight.io import write_png

    pano, _ = lobby_sweep
    lobby_room.save(tmp_path / "room" / "ROOM.exr")
    turned = replace(SMALL, yaw_rad=math.radians(4.0), pitch_rad=math.radians(-2.0))
    write_png(tmp_path / "frame.png", simulate_webcam(pano, turned).encoded)
    r = camlight("convert", tmp_path / "frame.png", "--fov", "62x48", "--room",
                 tmp_path / "room" / "ROOM.exr", "--register", "--size", "32", "--out",
                 tmp_path / "out")
    assert r.returncode == 0, r.stderr
    est = json.loads((tmp_path / "out" / "estimate.json").read_text())
    assert est["settings"]["room"]["shape"] == [64, 128]
    # the webcam sat 4 degrees right and 2 down of the home pose: --register finds it
    assert est["camera"]["yaw_deg"] == pytest.approx(4.0, abs=1.0)  # own tolerance: a pose
    assert est["camera"]["pitch_deg"] == pytest.approx(-2.0, abs=1.0)  # own tolerance: a pose
    r = camlight("convert", tmp_path / "frame.png", "--fov", "62x48", "--register", "--out",
                 tmp_path / "no")
    assert r.returncode == 2 and "--register needs --room" in r.stderr
    r = camlight("convert", tmp_path / "frame.png", "--fov", "78x58", "--room",
                 tmp_path / "room" / "ROOM.exr", "--out", tmp_path / "other")
    assert r.returncode == 1 and "capture the room with this camera" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "other").exists()


def test_eval_sweep_command_rows_pictures_and_json(tmp_path):
    """`camlight eval --sweep` on one panorama with a short (3 s) sweep: the table, a picture,
    and the JSON with rotation errors, coverage and the three configs."""
    pano = tmp_path / "pano"
    pano.mkdir()
    (pano / "pmndrs_lobby.exr").write_bytes(envmap_path("pmndrs_lobby").read_bytes())
    r = camlight("eval", "--sweep", "--sweep-seconds", "3", "--envmaps", pano, "--size", "32",
                 "--out", tmp_path / "pics", "--json", tmp_path / "sweep.json")
    assert r.returncode == 0, r.stderr
    assert "\r" not in r.stderr  # progress into a pipe: whole lines (cli/_progress.py)
    assert "| **room: shipped law** |" in r.stdout and "rotation error" in r.stdout
    assert "| pmndrs_lobby | " in r.stdout  # the per-panorama table
    assert (tmp_path / "pics" / "pmndrs_lobby.sweep.png").is_file()
    data = json.loads((tmp_path / "sweep.json").read_text())
    # one panorama: nothing to leave it out of, the shipped highlight law
    assert {row["config"] for row in data["rows"]} == {"prior", "room[shipped]",
                                                       "room-true-rotations[shipped]"}
    sweep = data["sweeps"][0]
    assert sweep["frames"] == 90 and len(sweep["rotation_errors_deg"]) == sweep["frames_used"]
    assert sweep["rotation_median_deg"] < 1.0
    r = camlight("eval", "--sweep", "--widen", "2", "--envmaps", pano)
    assert r.returncode == 2 and "--sweep takes none of" in r.stderr


def test_a_sweep_into_a_clear_sky_registers_photometrically():
    """blender_sunrise: the first nod goes into a clear sky, where corners fail (the feature
    tracker alone lost the home stretch there and joined only the frames coming home at the
    end). The photometric alignment of the log-luminance pyramids carries the sweep through:
    (almost) every frame is placed during the sweep, anchored to home, and right."""
    from camlight.room.evaluation import default_sweep_camera
    pano = load_panorama(envmap_path("blender_sunrise"))
    sweep = simulate_sweep(pano, default_sweep_camera(), SweepPath())
    tracker = RotationTracker(sweep.camera)
    for codes in sweep.codes:
        tracker.add(codes)
    anchored = sum(1 for f in tracker.frames if f.rotation is not None and
                   f.keyframe is not None and tracker.keyframes[f.keyframe].segment == 0)
    est = tracker.rotations()
    placed = [i for i, r in enumerate(est) if r is not None]
    assert anchored >= 0.95 * len(est) and len(placed) >= anchored
    assert tracker.photometric > 30  # the sky's frames
    assert est[-1] is not None  # home again
    errs = [math.degrees(angle_between_rad(est[i], sweep.world_from_camera[i])) for i in placed]
    assert max(errs) < 1.5, max(errs)
