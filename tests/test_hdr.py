"""HDR from an ordinary webcam (issue 13): EV stops, the motion-aware merge, the response
curve, `merge-hdr` / `calibrate-response` as a user runs them, live bracketing on the
simulated webcam, the absolute scale of linear frames, and the bracket evaluation."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from camlight import io
from camlight.colour import linear_to_srgb, luminance, srgb_to_linear
from camlight.errors import InputError, UsageError
from camlight.merge import (calibrate_response, gains_from_ev, merge_exposures,
                            merge_with_motion, parse_ev, read_response, trust_weights,
                            write_response)

from conftest import envmap_path
from tolerances import F32_ATOL, F32_LONG_RTOL, F32_RTOL, GAIN_RTOL

ROOT = Path(__file__).resolve().parents[1]


def camlight(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run([sys.executable, "-m", "camlight", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, env=env, timeout=300)


def encode(radiance, gain):
    return np.round(linear_to_srgb(np.clip(radiance * np.float32(gain), 0, 1)) * 255
                    ).astype(np.uint8)


@pytest.fixture(scope="module")
def studio_view():
    """What the evaluation's webcam, at 200 x 150, sees of the studio panorama's brightest
    region: unclipped radiance in the units of the protocol's exposure (EV 0), with a light far
    above 1."""
    from camlight.bracket_eval import brightest_yaw
    from camlight.capture import default_webcam, simulate_webcam
    from camlight.envmap import EnvMap

    pano = EnvMap(io.read_hdr_image(envmap_path("blender_studio")), "latlong")
    camera = default_webcam().with_size(200, 150)
    small = pano.convert("latlong", 64)
    shot = simulate_webcam(pano, camera, yaw_rad=brightest_yaw(small, camera), hdr=True)
    assert shot.linear.max() > 4.0  # a lamp that 8 bits clip
    return shot.linear


def test_ev_stops_are_checked():
    np.testing.assert_array_equal(parse_ev("-4,-2,0"), [-4, -2, 0])
    np.testing.assert_allclose(gains_from_ev([-4, -2, 0]), [1 / 16, 1 / 4, 1])
    for text, match in (("-2,-4", "increase strictly"), ("-2,nan", "finite"), ("", "empty"),
                        ("-2,,0", "empty"), ("a,b", "comma-separated"), ("0,0", "strictly"),
                        ("-40,0", "30")):
        with pytest.raises(UsageError, match=match):
            parse_ev(text)
    with pytest.raises(UsageError, match="3 EV stops for 2 frames"):
        parse_ev("-4,-2,0", 2)
    with pytest.raises(UsageError, match="--bracket"):
        parse_ev("1,0", option="--bracket")


def test_merge_keeps_ev0_units_and_recovers_the_lamp(studio_view):
    ev = [-4, -2, 0]
    frames = [encode(studio_view, g) for g in gains_from_ev(ev)]
    merged = merge_exposures(frames, gains_from_ev(ev))
    seen = merged.measured
    rel = np.abs(merged.radiance[seen] / studio_view[seen] - 1)  # per channel, dark ones too
    assert np.median(rel) < 0.03
    lamp = studio_view.max(axis=-1) > 1.0
    assert lamp.any() and seen[lamp].mean() > 0.99  # EV -4 does not clip it
    ratio = merged.radiance[lamp].sum() / studio_view[lamp].sum()
    assert ratio == pytest.approx(1.0, abs=0.02)
    ldr = merge_exposures(frames[-1:], [1.0])
    assert ldr.radiance[lamp].sum() / studio_view[lamp].sum() < 0.5  # what 8 bits give


def test_motion_keeps_the_newest_frame_where_exposures_disagree(studio_view):
    ev = [-4, -2, 0]
    gains = gains_from_ev(ev)
    frames = [encode(studio_view, g) for g in gains]
    static = merge_with_motion(frames, gains)
    assert static.motion.mean() < 0.002
    np.testing.assert_array_equal(static.radiance, merge_exposures(frames, gains).radiance)
    moved = studio_view.copy()
    moved[40:80, 60:110] = moved[40:80, 60:110][::-1, ::-1] * 3  # a person walked in
    frames[-1] = encode(moved, gains[-1])
    result = merge_with_motion(frames, gains)
    changed = np.abs(moved - studio_view).max(axis=-1) > 0.5 * studio_view.max(axis=-1)
    # where the newest frame and the one before it both measured the pixel, the move shows
    both = (trust_weights(frames[-1]) > 0).all(axis=-1) & (trust_weights(frames[1]) > 0).all(-1)
    assert (changed & both).sum() > 500
    assert result.motion[changed & both].mean() > 0.95
    assert result.motion[~changed].mean() < 0.01
    newest = merge_exposures(frames[-1:], gains[-1:])
    at = result.motion
    np.testing.assert_array_equal(result.radiance[at], newest.radiance[at])


def test_compiled_and_numpy_motion_give_the_same_result(studio_view, monkeypatch):
    import camlight.merge as merge

    if merge._numba_kernel() is None:
        pytest.skip("numba is not installed (pip install 'camlight[fast]')")
    gains = gains_from_ev([-4, -2, 0])
    moved = studio_view.copy()
    moved[20:60, 30:90] *= 0.2
    frames = [encode(studio_view, gains[0]), encode(moved, gains[1]), encode(studio_view, 1.0)]
    a = merge_with_motion(frames, gains, newest=1)
    monkeypatch.setitem(merge._KERNELS, "_motion_pass", None)
    b = merge_with_motion(frames, gains, newest=1)
    assert a.motion.any()
    np.testing.assert_array_equal(a.motion, b.motion)
    np.testing.assert_array_equal(a.radiance, b.radiance)
    np.testing.assert_array_equal(a.clipped, b.clipped)


def test_calibration_recovers_a_gamma_camera_and_round_trips(studio_view, tmp_path):
    ev = [-4, -3, -2, -1, 0]
    gamma = 2.2  # a camera that is not sRGB: a pure power law
    frames = [np.round(np.clip(studio_view * np.float32(g), 0, 1) ** (1 / gamma) * 255
                       ).astype(np.uint8) for g in gains_from_ev(ev)]
    response = calibrate_response(frames, ev)
    z = np.arange(24, 245)
    truth = (z / 255.0) ** gamma
    truth = truth * (srgb_to_linear(128 / 255) / (128 / 255) ** gamma)  # the documented scale
    # a response curve recovered from the brackets' 8-bit codes alone
    np.testing.assert_allclose(response.table[z].mean(axis=1), truth, rtol=0.05)
    assert response.table[128].mean() == pytest.approx(float(srgb_to_linear(128 / 255)),
                                                       rel=F32_RTOL)
    path = write_response(tmp_path / "r.json", response, {"ev": ev})
    back = read_response(path)
    np.testing.assert_array_equal(back.table, response.table)
    with pytest.raises(UsageError, match="at least 2"):
        calibrate_response(frames[:1], ev[:1])
    bad = tmp_path / "bad.json"
    table = np.repeat(np.linspace(0, 1, 256)[:, None], 3, axis=1)
    table[200] = 0.1
    bad.write_text(json.dumps({"table": table.tolist()}))
    with pytest.raises(InputError, match="not monotonic"):
        read_response(bad)


def _write_bracket(folder: Path, radiance, ev) -> list[Path]:
    paths = []
    for e, g in zip(ev, gains_from_ev(ev)):
        paths.append(io.write_png(folder / f"ev{e:+g}.png", encode(radiance, g)))
    return paths


def test_merge_hdr_and_calibrate_response_as_a_user_runs_them(studio_view, tmp_path):
    ev = [-4, -2, 0]
    frames = _write_bracket(tmp_path, studio_view, ev)
    r = camlight("calibrate-response", *frames, "--ev", "-4,-2,0", "--out", tmp_path / "cam.json")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "cam.png").exists() and read_response(tmp_path / "cam.json").name == "cam"
    r = camlight("merge-hdr", *frames, "--ev", "-4,-2,0", "--response", tmp_path / "cam.json",
                 "--out", tmp_path / "merged.exr")
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("\n") == 1 and "measured" in r.stderr
    merged = luminance(io.read_hdr_image(tmp_path / "merged.exr"))
    true = luminance(studio_view)
    seen = true > 0.005  # above 8-bit black at EV 0
    assert np.median(np.abs(merged[seen] / true[seen] - 1)) < 0.02


@pytest.mark.parametrize("case", ["sizes", "count", "order", "nan", "clipped", "response",
                                  "linear"])
def test_merge_hdr_refuses_bad_brackets_with_one_line_and_writes_nothing(case, tmp_path,
                                                                         studio_view):
    frames = _write_bracket(tmp_path, studio_view, [-4, -2, 0])
    ev = "--ev=-4,-2,0"
    extra = []
    if case == "sizes":
        io.write_png(frames[1], encode(studio_view[:100], 0.25))
    elif case == "count":
        ev = "--ev=-2,0"
    elif case == "order":
        ev = "--ev=0,-2,-4"
    elif case == "nan":
        ev = "--ev=-4,nan,0"
    elif case == "clipped":
        for f in frames:
            io.write_png(f, np.full((30, 40, 3), 255, np.uint8))
    elif case == "response":
        table = np.repeat(np.linspace(1, 0, 256)[:, None], 3, axis=1)
        (tmp_path / "r.json").write_text(json.dumps({"table": table.tolist()}))
        extra = ["--response", tmp_path / "r.json"]
    elif case == "linear":
        frames[0] = io.write_hdr_image(tmp_path / "lin.exr", studio_view)
    out = tmp_path / "out.exr"
    r = camlight("merge-hdr", *frames, ev, *extra, "--out", out)
    assert r.returncode in (1, 2), r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
    assert not out.exists()
    expected = {"sizes": "differ in size", "count": "2 EV stops for 3", "order": "increase",
                "nan": "finite", "clipped": "clipped or black", "response": "not monotonic",
                "linear": "linear HDR frame"}[case]
    assert expected in r.stderr


def test_simulated_webcam_honours_the_exposure_property():
    from camlight.sources import SourceOptions, open_source

    src = open_source("sim:demo", SourceOptions(width=80, height=60, sim_turn_deg_s=0.0))
    ev0 = src.read()
    assert src.set_exposure_ev(-2.0)
    dark = src.read()
    assert dark.exposure_ev == -2.0 and dark.codes is not None
    expected = encode(src._radiance(0.0), 0.25)  # the simulation encodes by a 16-bit table
    assert np.abs(dark.codes.astype(int) - expected).max() <= 1
    assert dark.exposure["mean_luminance"] < 0.4 * ev0.exposure["mean_luminance"]  # EV 0 clips


class _Deaf:
    """A source that takes exposure requests and changes nothing (many webcams do)."""

    def __init__(self, inner):
        self.inner = inner

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def set_exposure_ev(self, ev):
        return True


def test_bracketed_simulation_merges_in_ev0_units_and_a_deaf_camera_falls_back_to_ldr():
    from camlight.bracketing import BracketedSource
    from camlight.sources import SourceOptions, open_source

    options = SourceOptions(width=160, height=120, sim_turn_deg_s=0.0)
    warnings = []
    src = BracketedSource(open_source("sim:demo", options), "-4,-2,0", warn=warnings.append)
    frame = src.read()
    assert not warnings and frame.exposure["hdr"] and frame.codes is None
    np.testing.assert_allclose(src.measured, np.repeat([[1 / 16], [1 / 4], [1]], 3, axis=1),
                               rtol=GAIN_RTOL)
    truth = src.inner._radiance(0.0)
    seen = frame.linear.min(axis=-1) > 0.01
    assert np.median(np.abs(frame.linear[seen] / truth[seen] - 1)) < 0.01
    assert frame.linear.max() > 1.5 and truth.max() > 1.5  # beyond what 8 bits hold
    assert src.read().time_s == pytest.approx(5 / 30)  # one estimate per cycle of 3 frames
    deaf = BracketedSource(_Deaf(open_source("sim:demo", options)), "-4,-2,0",
                           warn=warnings.append)
    frame = deaf.read()
    assert len(warnings) == 1 and "ignores exposure control" in warnings[0]
    assert deaf.ldr and frame.codes is not None and frame.linear.max() <= 1.0
    deaf.read()
    assert len(warnings) == 1  # one line, then LDR


class _Controls:
    """What cv2.VideoCapture's property calls do to a UVC webcam's controls, for the camera
    backend's own code (no webcam here): get and set by property id, the refused ids
    answering False."""

    def __init__(self, refused=()):
        import cv2

        self.values = {cv2.CAP_PROP_AUTO_WB: 1.0, cv2.CAP_PROP_WB_TEMPERATURE: 4600.0,
                       cv2.CAP_PROP_EXPOSURE: 156.0, cv2.CAP_PROP_AUTO_EXPOSURE: 3.0}
        self.refused = set(refused)
        self.calls = []
        self._wb = (cv2.CAP_PROP_AUTO_WB, cv2.CAP_PROP_WB_TEMPERATURE)

    def get(self, prop):
        return self.values.get(prop, 0.0)

    def set(self, prop, value):
        self.calls.append((prop, value))
        if prop in self.refused:
            return False
        self.values[prop] = float(value)
        if prop == self._wb[0] and not value:
            self.values[self._wb[1]] = 6500.0  # a driver that resets it
        return True


def _camera(cap):
    from camlight.sources.cameras import CameraSource

    cam = object.__new__(CameraSource)  # the backend's methods on controls, not a device
    cam.cap, cam.backend_name, cam.device, cam.notes = cap, "V4L2", 0, []
    return cam


def test_a_cameras_white_balance_is_held_where_its_backend_allows():
    import cv2

    cap = _Controls()
    cam = _camera(cap)
    assert cam.hold_white_balance() is True
    assert cap.values[cv2.CAP_PROP_AUTO_WB] == 0.0
    assert cap.values[cv2.CAP_PROP_WB_TEMPERATURE] == 4600.0  # where the automatic one was
    assert cam.set_exposure_ev(-3.0) and cap.values[cv2.CAP_PROP_EXPOSURE] == round(156 / 8)
    refusing = _camera(_Controls(refused={cv2.CAP_PROP_AUTO_WB}))
    assert refusing.hold_white_balance() is False
    assert cv2.CAP_PROP_WB_TEMPERATURE not in [p for p, _ in refusing.cap.calls]


class _Balancing:
    """A source that takes exposure control but keeps its automatic white balance on."""

    def __init__(self, inner):
        self.inner = inner

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def hold_white_balance(self):
        return False


def test_a_bracket_says_when_the_white_balance_cannot_be_held(capsys):
    from camlight.bracketing import BracketedSource
    from camlight.cli.capture import _bracket
    from camlight.sources import SourceOptions, open_source

    options = SourceOptions(width=80, height=60, sim_turn_deg_s=0.0)
    warnings = []
    BracketedSource(open_source("sim:demo", options), "-4,0", warn=warnings.append)
    assert not warnings  # a simulation has no automatic balance to hold
    BracketedSource(_Balancing(open_source("sim:demo", options)), "-4,0",
                    warn=warnings.append)
    assert len(warnings) == 1 and "white balance" in warnings[0]
    said = []
    bracket, control = _bracket(_Balancing(open_source("sim:demo", options)), "auto",
                                said.append)
    assert control and bracket is not None
    assert any("automatic white balance on" in line for line in said), said


def test_live_bracket_on_the_simulation_and_a_video_that_cannot(tmp_path):
    from conftest import VIDEOS

    r = camlight("live", "--source", "sim:demo", "--resolution", "160x120", "--sim-turn", "0",
                 "--bracket", "-4,-2,0", "--frames", "2", "--jsonl", "--as-fast-as-possible",
                 "--size", "16", "--angular-size", "100")
    assert r.returncode == 0, r.stderr
    records = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(records) == 2 and records[0]["exposure"]["hdr"]
    assert records[0]["exposure"]["bracket_gains"] == [0.0625, 0.25, 1.0]
    assert "bracketed at EV -4,-2,0" in r.stderr and "warning" not in r.stderr
    r = camlight("live", "--source", VIDEOS[0], "--bracket", "-4,-2,0", "--frames", "2",
                 "--jsonl", "--size", "16", "--angular-size", "100")
    assert r.returncode == 0, r.stderr
    assert [l for l in r.stderr.splitlines() if "warning" in l] == [
        f"camlight live: warning: {VIDEOS[0]} takes no exposure control; live goes on in LDR, "
        f"without bracketing"]
    assert len(r.stdout.splitlines()) == 2
    r = camlight("live", "--source", "sim:demo", "--bracket=-4,nan", "--frames", "1")
    assert r.returncode == 2 and r.stderr.strip().endswith("must be finite numbers, got '-4,nan'")


def test_linear_frames_keep_their_absolute_scale_through_convert_and_lights(tmp_path,
                                                                            studio_view):
    """An HDR frame 100 times brighter gives maps, SH and lights 100 times brighter: the
    pipeline, the default (prior) fill and the dominant light are linear in the frame."""
    outs = []
    for scale in (1.0, 100.0):
        frame = io.write_hdr_image(tmp_path / f"f{scale:g}.exr", studio_view * np.float32(scale))
        out = tmp_path / f"out{scale:g}"
        r = camlight("convert", frame, "--out", out, "--size", "16", "--angular-size", "120")
        assert r.returncode == 0, r.stderr
        r = camlight("lights", out / "glossy.exr", "--json", out / "lights.json")
        assert r.returncode == 0, r.stderr
        outs.append(out)
    a, b = (io.read_hdr_image(o / "diffuse.exr") for o in outs)
    np.testing.assert_allclose(b, 100 * a, rtol=F32_LONG_RTOL, atol=F32_ATOL * b.max())
    sa, sb = (np.asarray(json.loads((o / "estimate.json").read_text())["sh_radiance"])
              for o in outs)
    np.testing.assert_allclose(sb, 100 * sa, rtol=F32_LONG_RTOL, atol=F32_ATOL * np.abs(sb).max())
    la, lb = (json.loads((o / "lights.json").read_text())["dominant"]["intensity"] for o in outs)
    assert lb == pytest.approx(100 * la, rel=F32_LONG_RTOL)


def test_bracket_evaluation_meets_the_targets_on_a_lamp(tmp_path):
    from camlight.bracket_eval import evaluate_bracket
    from camlight.capture import default_webcam
    from camlight.pipeline import Settings

    result = evaluate_bracket([envmap_path("blender_studio")], [[-4, -2, 0]],
                              camera=default_webcam().with_size(200, 150), truth_rows=32,
                              settings=Settings(output_size=16, angular_size=120))
    ldr, hdr = result.rows
    assert ldr["config"] == "ldr" and hdr["config"] == "bracket -4,-2,0"
    assert hdr["seen_median_rel_error"] < 0.05 and hdr["seen_fraction"] >= ldr["seen_fraction"]
    assert not hdr["darkest_clips_light"]
    assert hdr["light_power_fraction"] == pytest.approx(1.0, abs=0.2)
    assert ldr["darkest_clips_light"] and ldr["light_power_fraction"] < 0.5
    assert abs(hdr["dominant_intensity_error"]) < abs(ldr["dominant_intensity_error"])


def test_the_config_file_names_the_bracket_and_the_response(tmp_path, studio_view):
    import argparse

    from camlight.cli.live import _bracket_options
    from camlight.sources import load_config

    frames = [encode(studio_view, g) for g in gains_from_ev([-2, 0])]
    write_response(tmp_path / "cam.json", calibrate_response(frames, [-2, 0], name="cam"))
    (tmp_path / "camera.toml").write_text(f'bracket = "-4,-2,0"\nresponse = "{tmp_path}/cam.json"\n')
    config = load_config(tmp_path / "camera.toml")
    args = argparse.Namespace(bracket=None, response=None)
    ev, response = _bracket_options(args, config)
    np.testing.assert_array_equal(ev, [-4, -2, 0])
    assert response.name == "cam"
    args = argparse.Namespace(bracket="-1,0", response=None)  # the command line wins
    np.testing.assert_array_equal(_bracket_options(args, config)[0], [-1, 0])


def test_calibrate_response_refuses_flat_frames_and_writes_nothing(tmp_path):
    paths = [io.write_png(tmp_path / f"f{i}.png", np.full((20, 30, 3), v, np.uint8))
             for i, v in enumerate((40, 120))]
    r = camlight("calibrate-response", *paths, "--ev", "-2,0", "--out", tmp_path / "r.json")
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and "flat" in r.stderr, r.stderr
    assert not (tmp_path / "r.json").exists() and not (tmp_path / "r.png").exists()


def test_bracket_merge_stage_gives_the_merge_and_checks_its_input(studio_view):
    from camlight.merge import BracketMerge

    stage = BracketMerge("-4,-2,0")
    frames = [encode(studio_view, g) for g in gains_from_ev([-4, -2, 0])]
    np.testing.assert_array_equal(stage(frames),
                                  merge_exposures(frames, gains_from_ev([-4, -2, 0])).radiance)
    assert stage.last.clipped.shape == studio_view.shape[:2]
    with pytest.raises(InputError, match="2 frames for 3 EV stops"):
        stage(frames[:2])
    with pytest.raises(InputError, match="not one frame"):
        stage(frames[0])


def test_the_merge_plugs_into_the_pipeline_as_a_frame_stage(studio_view):
    from camlight.capture import default_webcam
    from camlight.merge import BracketMerge
    from camlight.pipeline import Pipeline, Settings

    camera = default_webcam().with_size(200, 150)
    settings = Settings(output_size=16, angular_size=120)
    frames = [encode(studio_view, g) for g in gains_from_ev([-4, -2, 0])]
    staged = Pipeline(camera, settings, frame_stages=(BracketMerge("-4,-2,0"),))
    plain = Pipeline(camera, settings)
    a = staged.process(frames)
    b = plain.process(merge_exposures(frames, gains_from_ev([-4, -2, 0])).radiance)
    np.testing.assert_array_equal(a.diffuse, b.diffuse)
    np.testing.assert_array_equal(a.sh_radiance, b.sh_radiance)
    ldr = plain.process(merge_exposures(frames[-1:], [1.0]).radiance)
    assert a.sh_radiance[0].mean() > 1.2 * ldr.sh_radiance[0].mean()  # the lamp's power counts
