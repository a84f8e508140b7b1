"""The bracketed room sweep and what still clips: the exposure schedule, the simulated camera's
exposure range, a bracketed sweep written as real PNG files and read back by `camlight
capture`, the light's measured profile, and `eval --sweep`'s highlight methods."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from camlight.camera import Camera
from camlight.errors import UsageError
from camlight.evaluation import load_panorama
from camlight.projections import get_projection
from camlight.room.capture import (AUTO_STEP_EV, SweepBracket, _place_darker, capture_room,
                                   parse_bracket, slerp_rotation)
from camlight.room.evaluation import brightest_light, panorama_source
from camlight.room.highlights import ProfileEstimate
from camlight.room.registration import angle_between_rad, interpolate_rotation, rotation_exp
from camlight.room.roommap import RoomMap
from camlight.room.sweep import SweepPath, _world_from_camera, simulate_sweep, sweep_path

from conftest import envmap_path
from tolerances import F32_RTOL, F64_CHAIN_ATOL, F64_CHAIN_RTOL

ROOT = Path(__file__).resolve().parents[1]
SMALL = Camera.from_degrees(200, 150, 62.0, 48.0)
STOPS = (0.0, -3.0, -6.0)


def camlight(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run([sys.executable, "-m", "camlight", *map(str, args)],
                          capture_output=True, text=True, env=env, timeout=300)


@pytest.fixture(scope="module")
def lobby():
    return load_panorama(envmap_path("pmndrs_lobby"))


@pytest.fixture(scope="module")
def bracketed_sweep(lobby):
    """The lobby's 10 s sweep at 200 x 150, the camera's exposure alternating 0 with -3 and -6
    EV (the lobby's lamps clip in every frame of an LDR sweep)."""
    return simulate_sweep(lobby, SMALL, SweepPath(), exposure=SweepBracket(STOPS))


# -- the schedule ------------------------------------------------------------------------------

def test_parse_bracket_and_its_mistakes():
    assert parse_bracket("0,-3,-6") == STOPS and parse_bracket(" AUTO ") == "auto"
    assert parse_bracket("-1,-7") == (0.0, -6.0)  # relative to the stop nearest 0
    for bad in ("0", "x", "0,nan", "", "-2,-2"):
        with pytest.raises(UsageError):
            parse_bracket(bad)


def test_a_fixed_bracket_alternates_the_reference_with_each_darker_stop():
    b = SweepBracket(STOPS)
    evs = [b.next_ev() for _ in range(8)]
    assert evs == [0.0, -3.0, 0.0, -6.0, 0.0, -3.0, 0.0, -6.0]


def test_auto_goes_down_while_the_darkest_frame_clips_and_stops_at_the_shortest():
    b = SweepBracket("auto")
    lamp = np.zeros((40, 40, 3), np.uint8)
    lamp[10:20, 10:20] = 255  # 6% of the frame clipped, at every stop
    asked = []
    for _ in range(24):
        ev = b.next_ev()
        asked.append(ev)
        # a camera whose shortest exposure is 7.4 EV below its own level
        b.observe(lamp, max(ev, -7.4))
    assert asked[1] == -AUTO_STEP_EV and min(b.received) == pytest.approx(-7.4)
    # asked once beyond it (-9 came back as -7.4), never again
    first = next(i for i, e in enumerate(asked) if e < -7.4)
    assert all(e >= -7.4 - 1e-9 for e in asked[first + 1:])
    assert b.shortest == pytest.approx(-7.4) and b.deepest == pytest.approx(-7.4)
    assert all(e == 0 for e in asked[::2])
    # nothing clips any more (the lamp went out of view): the deepest stop is dropped again
    dark = np.zeros_like(lamp)
    for _ in range(120):
        ev = b.next_ev()
        b.observe(dark, max(ev, -7.4))
    assert b.stops == [-AUTO_STEP_EV]


def test_slerp_rotation_is_the_geodesic():
    a, b = rotation_exp(np.array([0.1, -0.3, 0.2])), rotation_exp(np.array([-0.2, 0.5, 0.1]))
    np.testing.assert_allclose(slerp_rotation(a, b, 0.0), a, atol=F64_CHAIN_ATOL)
    np.testing.assert_allclose(slerp_rotation(a, b, 1.0), b, atol=F64_CHAIN_ATOL)
    mid = slerp_rotation(a, b, 0.5)
    half = angle_between_rad(a, mid)
    assert half == pytest.approx(angle_between_rad(mid, b), rel=F64_CHAIN_RTOL)
    assert half == pytest.approx(angle_between_rad(a, b) / 2, rel=F64_CHAIN_RTOL)


def test_darker_frames_follow_the_sweeps_turn_between_their_neighbours():
    # a 5 s sweep's path, every other frame registered at its true rotation: each darker frame
    # in between is placed on the cubic through four registered frames; the slerp between
    # its two neighbours misses the turn's acceleration (0.39 degrees in the median; the
    # path's ramp in and out has a kink, where neither is exact)
    path = SweepPath(seconds=5.0)
    yaw, pitch = sweep_path(path)
    truth = _world_from_camera(yaw, pitch)
    order = list(range(0, path.frames, 2))
    darker = [(f, -6.0, None) for f in range(1, path.frames - 1, 2)]
    placed = _place_darker(darker, order, [truth[f] for f in order])
    assert [p[0] for p in placed] == [f for f, _, _ in darker]
    err = np.degrees([angle_between_rad(r, truth[f]) for f, _, r, _ in placed])
    slerp = np.degrees([angle_between_rad(slerp_rotation(truth[f - 1], truth[f + 1], 0.5),
                                          truth[f]) for f, _, _ in darker])
    assert np.median(slerp) > 0.3
    assert np.median(err) < 0.02
    assert np.percentile(err, 95) < 0.6 * np.percentile(slerp, 95)
    # a reference frame that did not register: the darker frames beside it are placed from
    # the registered frames around it (before, they were left out); two in a row that did
    # not: the turn over 6 frame intervals is not known, and the frame between is left out
    lost = [truth[f] for f in order]
    lost[30] = None
    beside = [order[30] - 1, order[30] + 1]
    placed = {p[0]: p[2] for p in _place_darker([(f, -6.0, None) for f in beside], order, lost)}
    assert sorted(placed) == beside
    for f in beside:
        assert math.degrees(angle_between_rad(placed[f], truth[f])) < 0.15
    lost[31] = None
    assert _place_darker([(order[30] + 1, -6.0, None)], order, lost) == []


@pytest.mark.parametrize("times, base", [([1.0, 1.0], 0), ([1.0, 2.0, 3.0], 0),
                                         ([1.0, math.nan], 0), ([1.0, 2.0], 2)])
def test_interpolate_rotation_refuses_times_it_cannot_interpolate(times, base):
    turn = [rotation_exp(np.array([0.0, 0.1 * k, 0.0])) for k in range(2)]
    with pytest.raises(UsageError, match="distinct finite time"):
        interpolate_rotation(turn, times, 1.5, base)


# -- the simulated camera's exposure -----------------------------------------------------------

def test_the_simulated_camera_brackets_within_its_exposure_range(bracketed_sweep):
    s = bracketed_sweep
    path = s.path
    evs = s.exposure_ev
    ref = evs == 0
    assert ref[0] and ref[::2].all() and np.count_nonzero(~ref) >= 140
    # every frame within the range: never shorter than 1/10,000 s (1 unit) against the home
    # frame's 1/60 s
    ratio = s.exposure / s.exposure[0]
    assert ratio.min() >= path.shortest_exposure / path.home_exposure * (1 - 1e-9)
    # a darker frame is the auto exposure's level times 2^ev: the level its last metering set,
    # which the reference after it keeps
    dark = np.flatnonzero(~ref)
    dark = dark[dark + 1 < evs.size]
    np.testing.assert_allclose(s.exposure[dark], s.exposure[dark + 1] * 2.0 ** evs[dark],
                               rtol=F64_CHAIN_RTOL)
    # the auto exposure meters the EV 0 frames only: the next reference follows the previous
    # one's metering as an LDR sweep's would
    ldr = simulate_sweep(load_panorama(envmap_path("pmndrs_lobby")), SMALL,
                         SweepPath(seconds=1.0, fps=10.0))
    br = simulate_sweep(load_panorama(envmap_path("pmndrs_lobby")), SMALL,
                        SweepPath(seconds=1.0, fps=10.0), exposure=SweepBracket((0.0, -4.0)))
    assert br.exposure[0] == ldr.exposure[0] and ldr.exposure_ev.tolist() == [0.0] * 10
    assert not np.allclose(br.exposure[2], ldr.exposure[2])  # frame 1 was not metered


# -- capture: real files in, a measured lamp out -----------------------------------------------

def _lamp_power(room_radiance, truth):
    mask = brightest_light(truth)
    omega = get_projection("latlong").solid_angles(*mask.shape)
    return [float((np.asarray(m, np.float64).mean(axis=-1) * omega)[mask].sum())
            for m in (room_radiance, truth)], mask


def test_bracketed_capture_from_png_files_measures_the_lamps(bracketed_sweep, lobby, tmp_path):
    from camlight.io import write_png

    s = bracketed_sweep
    shots = tmp_path / "shots"
    for i, codes in enumerate(s.codes):
        write_png(shots / f"{i:04d}.png", codes)
    out = tmp_path / "room" / "ROOM.exr"
    r = camlight("capture", "--source", shots / "*.png", "--fov", "62x48", "--rows", "64",
                 "--bracket", "0,-3,-6", "--clipped", "floor", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "alternate EV 0 with -3, -6 EV" in r.stderr
    info = json.loads(out.with_suffix(".json").read_text())
    assert info["bracket"]["stops_ev"] == [0.0, -3.0, -6.0]
    # the -3 EV frames are registered, the -6 EV ones placed between them
    assert info["bracket"]["frames_below_0"] == 150 and info["bracket"]["darker_frames"] == 75
    assert info["bracket"]["darker_frames_used"] >= 0.6 * 75
    assert info["frames_used"] >= 0.6 * 300
    room = RoomMap.load(out)
    truth = lobby.convert("latlong", 64).data * np.float32(s.exposure[0])
    # the same EV 0 frames alone (an LDR capture at half the rate) keep the lamps as floors
    ldr = capture_room(list(s.codes[::2]), s.camera, rows=64, highlights=False)
    (got, want), mask = _lamp_power(room.radiance, truth)
    (ldr_got, _), _ = _lamp_power(ldr.radiance, truth)
    assert ldr.clipped[mask].any() and ldr_got < 0.5 * want
    # measured: within 25%, the room capture's target (the accumulation's blur, the gains' drift)
    assert got == pytest.approx(want, rel=0.25)
    # what still clipped, raised by its profile: never below the floors
    r = camlight("capture", "--source", shots / "*.png", "--fov", "62x48", "--rows", "64",
                 "--bracket", "0,-3,-6", "--clipped", "profile", "--quiet", "--out",
                 tmp_path / "profile" / "ROOM.exr")
    assert r.returncode == 0 and r.stderr == "", r.stderr
    prof = json.loads((tmp_path / "profile" / "ROOM.json").read_text())
    assert prof["highlight_model"]["kind"] == "profile"
    raised = RoomMap.load(tmp_path / "profile" / "ROOM.exr").radiance
    assert (raised >= room.radiance * (1 - F32_RTOL)).all()


def test_capture_bracket_refusals(tmp_path, bracketed_sweep):
    from camlight.io import write_png

    for i, codes in enumerate(bracketed_sweep.codes[:4]):
        write_png(tmp_path / "shots" / f"{i}.png", codes)
    r = camlight("capture", "--source", tmp_path / "shots" / "*.png", "--bracket", "auto",
                 "--out", tmp_path / "room" / "ROOM.exr")
    assert r.returncode == 2 and "is a recording" in r.stderr and "Traceback" not in r.stderr
    r = camlight("capture", "--source", tmp_path / "shots" / "*.png", "--bracket", "0",
                 "--out", tmp_path / "room" / "ROOM.exr")
    assert r.returncode == 2 and "--bracket" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "room").exists()


def test_capture_bracket_auto_drives_the_simulated_camera(tmp_path):
    out = tmp_path / "ROOM.exr"
    r = camlight("capture", "--source", "sim:" + str(envmap_path("pmndrs_lobby")),
                 "--resolution", "160x120", "--fov", "62x48", "--frames", "120", "--rows",
                 "64", "--bracket", "auto", "--out", out)
    assert r.returncode == 0, r.stderr
    info = json.loads(out.with_suffix(".json").read_text())
    assert "bracketed sweep (auto)" in r.stderr
    assert info["bracket"]["frames_below_0"] == 60
    # the lobby's lamps clip at -3 EV: auto went further down, the deeper frames were placed
    assert min(info["bracket"]["stops_ev"]) <= -6 and info["bracket"]["darker_frames"] > 0
    # what still clipped is raised by its own profile by default, not by the LDR sweep's law
    assert info["highlight_model"]["kind"] == "profile"


# -- what still clips: the light's profile -----------------------------------------------------

@pytest.mark.parametrize("beta", [1.5, 2.0, 3.0])
def test_the_profile_continues_a_power_law_light_above_its_clip_level(beta):
    """A light whose radiance falls as r^(-2/beta) from its centre has A(L) ~ L^-beta; clipped
    at T, its energy above T is A(T) T beta / (beta - 1): the gain the profile gives. On map
    pixels (0.35 degrees) the fit sees a stepped profile: beta within 25% (steep lights come
    out less steep), the clipped energy within 20% of the pixels' own."""
    h, w = 512, 1024
    ll = get_projection("latlong")
    dirs, _ = ll.pixel_directions(h, w)
    omega = ll.solid_angles(h, w)
    axis = np.array([0.3, 0.2, 0.93])
    axis /= np.linalg.norm(axis)
    theta = np.arccos(np.clip(dirs @ axis, -1, 1))
    t0 = math.radians(20.0)
    lum = np.minimum((np.maximum(theta, 1e-6) / t0) ** (-2.0 / beta), 1e6)
    clip = 4.0
    clipped = lum >= clip
    floors = np.where(clipped, clip, lum)
    rad = np.repeat(floors[..., None], 3, axis=-1).astype(np.float32)
    est = ProfileEstimate(max_gain=1e3)
    out, records = est.apply(rad, np.repeat(clipped[..., None], 3, axis=-1))
    assert len(records) == 1 and records[0]["from"] == "profile"
    assert records[0]["beta"] == pytest.approx(beta, rel=0.25)
    true_e = float((lum * omega)[clipped].sum())
    got_e = float((out[..., 0] * omega)[clipped].sum())
    assert got_e == pytest.approx(true_e, rel=0.2)
    assert got_e > 1.2 * float((rad[..., 0] * omega)[clipped].sum())  # well above the floor
    # the cap: a steep light gets no more than max_gain, and never less than its floor
    capped, _ = ProfileEstimate(max_gain=1.2).apply(rad, np.repeat(clipped[..., None], 3, -1))
    assert capped[clipped].max() == pytest.approx(1.2 * clip, rel=F32_RTOL)


def test_a_clipped_spot_beside_a_brighter_measured_one_is_raised_to_it():
    rad = np.full((32, 64, 3), 0.1, np.float32)
    rad[10, 20:23] = 9.0  # a lamp measured by a darker frame
    clipped = np.zeros((32, 64, 3), bool)
    clipped[10:12, 23] = True  # its edge, seen clipped only at the brighter exposures
    rad[clipped] = 3.0
    out, records = ProfileEstimate().apply(rad, clipped)
    assert len(records) == 1 and records[0]["from"] == "neighbours"
    np.testing.assert_allclose(out[clipped], 9.0, rtol=F32_RTOL)


def test_a_light_across_the_seam_is_one_light():
    rad = np.full((32, 64, 3), 0.1, np.float32)
    clipped = np.zeros((32, 64, 3), bool)
    clipped[15:17, 0] = clipped[15:17, 63] = True
    rad[clipped] = 4.0
    _, records = ProfileEstimate().apply(rad, clipped)
    assert len(records) == 1 and records[0]["solid_angle_sr"] > 0


def test_the_oracle_gives_the_truth_to_what_clipped_and_keeps_what_was_measured(rng):
    from camlight.room._sweep_passes import _TruthOfClipped

    truth = rng.uniform(0.5, 50.0, (16, 32, 3)).astype(np.float32)
    measured = rng.uniform(0.1, 1.0, truth.shape).astype(np.float32)
    clipped = np.zeros(truth.shape, bool)
    clipped[4:6, 10:13, 0] = True   # a lamp clipped in red only
    clipped[9, 20] = True           # one clipped in every channel
    room = RoomMap(measured, np.ones(truth.shape[:2], np.float32), SMALL, {}, clipped=clipped)
    out = room.raised(_TruthOfClipped(truth))
    np.testing.assert_array_equal(out.radiance[clipped], truth[clipped])
    np.testing.assert_array_equal(out.radiance[~clipped], measured[~clipped])
    assert out.info["highlight_model"] == {"kind": "oracle"}
    assert out.info["clipped_lights"] == []


def test_panorama_sources_split():
    assert {panorama_source(n) for n in ("blender_city", "pmndrs_lobby")} == {"blender",
                                                                             "pmndrs"}


# -- eval --sweep ------------------------------------------------------------------------------

def test_eval_sweep_with_a_bracket_and_highlight_methods(tmp_path):
    pano = tmp_path / "pano"
    pano.mkdir()
    for name in ("pmndrs_lobby", "blender_studio"):
        (pano / f"{name}.exr").write_bytes(envmap_path(name).read_bytes())
    r = camlight("eval", "--sweep", "--sweep-seconds", "3", "--envmaps", pano, "--size", "32",
                 "--bracket", "0,-4", "--highlights", "floor,profile,split,oracle",
                 "--json", tmp_path / "sweep.json")
    assert r.returncode == 0, r.stderr
    assert "bracketed (0,-4) sweep" in r.stdout and "| **room: measured profile** |" in r.stdout
    data = json.loads((tmp_path / "sweep.json").read_text())
    configs = {row["config"] for row in data["rows"]}
    assert {"prior", "prior-split", "room[floor]", "room-true-rotations[profile]",
            "room[split]", "room-true-rotations[oracle]"} <= configs
    assert "| **room: truth where every frame clipped (oracle)** |" in r.stdout
    for sweep in data["sweeps"]:
        assert sweep["bracket"]["stops_ev"][0] == 0.0 and sweep["bracket"]["darker_frames"] > 0
        ratio = sweep["brightest"]["ratio"]
        assert set(ratio) == {"floor", "profile", "split", "oracle"}
        # a raised light holds at least its floor's power
        assert ratio["profile"] >= ratio["floor"] * (1 - 1e-6)
        assert len(sweep["rotation_errors_deg"]) <= sweep["frames_used"]
    r = camlight("eval", "--sweep", "--envmaps", pano, "--highlights", "guess")
    assert r.returncode == 2 and "--highlights" in r.stderr and "Traceback" not in r.stderr
    r = camlight("eval", "--sweep", "--envmaps", pano, "--highlights", tmp_path / "none.json")
    assert r.returncode == 1 and "--highlights" in r.stderr and "Traceback" not in r.stderr
