"""The live loop and `camlight live`: real decoding, atomic outputs under a polling reader,
smoothing against flicker, faults with their exit codes, the JSONL stream."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from camlight.errors import UsageError
from camlight.extrapolation import Extrapolation
from camlight.io import read_hdr_image, write_hdr_image
from camlight.live import (
    EXIT_SOURCE_LOST, ExponentialSmoother, FRAME_FILES, LiveOptions, MAP_FILES, run_live,
)
from camlight.pipeline import Pipeline, Settings
from camlight.sources import Source, SourceLostError, SourceOptions, open_source

from test_sources import BOX, sim_frames, write_video
from tolerances import F32_CHAIN_RTOL, F64_ATOL, JSON_ATOL

SRC = Path(__file__).parents[1] / "src"
# The loop, not the filter: small Monte Carlo maps need no per-camera preparation (the fast
# filter's operator takes seconds to build in every new process); one test runs the default.
FAST = ["--size", "16", "--samples", "8", "--filter", "montecarlo", "--quiet"]


def small_settings(**kw) -> Settings:
    return Settings(angular_size=96, output_size=16, samples=16, **kw)


def live(*args, timeout=60, env=None, **kw) -> subprocess.CompletedProcess:
    env = {**(os.environ if env is None else env), "PYTHONPATH": str(SRC),
           "XDG_CONFIG_HOME": "/nonexistent-camlight"}
    env.pop("CAMLIGHT_CONFIG", None)
    return subprocess.run([sys.executable, "-m", "camlight", "live", *map(str, args)],
                          capture_output=True, text=True, timeout=timeout, env=env, **kw)


@pytest.fixture(scope="module")
def video(tmp_path_factory) -> Path:
    """A 12-frame 160x120 video of the simulated webcam turning, written by OpenCV."""
    path = tmp_path_factory.mktemp("video") / "turning.mp4"
    return write_video(path, sim_frames(12, turn=90.0), fps=30)


# -- the command end to end ----------------------------------------------------------------

def test_jsonl_is_one_json_line_per_frame_and_nothing_else(video, tmp_path):
    out = tmp_path / "out"
    r = live("--source", video, "--jsonl", "--out", out, "--fov", "62x48", "--size", "16",
             "--quiet")  # the default filter
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert len(lines) == 12  # a file as fast as possible: every frame, none dropped
    records = [json.loads(line) for line in lines]
    assert [rec["frame"] for rec in records] == list(range(12))
    for rec in records:
        assert np.asarray(rec["sh_radiance"]).shape == (9, 3)
        d = np.asarray(rec["dominant_light"]["direction"])
        assert np.linalg.norm(d) == pytest.approx(1, abs=1e-5)  # own tolerance: 7 decimals
        assert len(rec["dominant_light"]["rgb"]) == 3
        assert {"mean_luminance", "clipped_fraction", "dark_fraction"} <= rec["exposure"].keys()
        assert rec["dropped"] == 0 and rec["latency_ms"] > 0
    assert records[5]["time_s"] == pytest.approx(5 / 30, abs=1e-3)
    # end of the video: exit 0 and the last frame's outputs in place, whole
    est = json.loads((out / "estimate.json").read_text())
    assert est["frame"] == 11
    np.testing.assert_allclose(est["sh_radiance"], records[-1]["sh_radiance"], atol=JSON_ATOL)
    for name in MAP_FILES:
        assert (out / name).stat().st_size > 0
    # private by default: no picture of what the camera faced
    assert not any((out / name).exists() for name in FRAME_FILES)
    assert read_hdr_image(out / "diffuse.exr").shape == (16, 16, 3)
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary left


def test_real_640x480_video_with_status_line(tmp_path):
    r = live("--source", BOX, "--frames", "4", "--size", "16", "--samples", "8",
             "--filter", "montecarlo", "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout == ""
    assert "assuming 62x48 deg" in r.stderr  # the field of view of a file must be stated
    assert "4 frames in" in r.stderr and "latency median" in r.stderr
    assert json.loads((tmp_path / "estimate.json").read_text())["camera"]["width"] == 640


def test_keep_frames_adds_the_cameras_images(video, tmp_path):
    r = live("--source", video, "--out", tmp_path, "--keep-frames", "--frames", "2", *FAST)
    assert r.returncode == 0, r.stderr
    for name in (*MAP_FILES, *FRAME_FILES):
        assert (tmp_path / name).stat().st_size > 0, name
    assert read_hdr_image(tmp_path / "angular.exr").shape[2] == 3


def test_every_n_writes_numbered_folders(video, tmp_path):
    r = live("--source", video, "--out", tmp_path, "--every", "5", *FAST)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "frame_000000", "frame_000005", "frame_000010"]
    assert json.loads((tmp_path / "frame_000005" / "estimate.json").read_text())["frame"] == 5


def test_reader_polling_the_folder_never_sees_a_corrupt_file(tmp_path):
    """A separate process reads the maps in a loop while live rewrites them as fast as it can.
    (Checked to fail: with io.atomic_write and outputs writing in place, the reader meets
    EXR_ERR_BAD_CHUNK_LEADER within a second.)"""
    out = tmp_path / "out"
    reader = subprocess.Popen(
        [sys.executable, "-c", _READER, str(out)], stdout=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONPATH": str(SRC)})
    try:
        r = live("--source", "sim:demo", "--resolution", "160x120", "--frames", "60",
                 "--realtime", "--out", out, "--size", "32", "--samples", "8", "--filter",
                 "montecarlo", "--write-hz", "0", "--quiet")  # 2 s, rewritten all the time
        assert r.returncode == 0, r.stderr
    finally:
        (tmp_path / "out" / "STOP").touch()
        stdout, _ = reader.communicate(timeout=30)
    report = json.loads(stdout)
    assert report["errors"] == [], report["errors"][:3]
    assert report["reads"] >= 20  # it really read while the files were being replaced
    assert len(report["frames_seen"]) >= 3


_READER = r"""
import json, sys, time
from pathlib import Path
from camlight.io import read_hdr_image
import cv2
out = Path(sys.argv[1]); reads = 0; errors = []; seen = set()
while not (out / "STOP").exists():
    if not (out / "estimate.json").exists():
        time.sleep(0.001); continue
    try:
        est = json.loads((out / "estimate.json").read_text())
        seen.add(est["frame"])
        for name in ("diffuse.exr", "glossy.exr"):
            img = read_hdr_image(out / name)
            assert img.shape == (32, 32, 3), img.shape
        for name in ("diffuse.png", "glossy.png"):
            assert cv2.imread(str(out / name)) is not None, name
        reads += 1
    except Exception as exc:
        errors.append(f"{type(exc).__name__}: {exc}")
print(json.dumps({"reads": reads, "errors": errors, "frames_seen": sorted(seen)}))
"""


def test_camera_that_does_not_open_exits_3_with_how_to_list_devices():
    r = live("--source", "42", "--frames", "1", timeout=20)
    assert r.returncode == 3
    assert "camera 42" in r.stderr
    if sys.platform.startswith("linux"):
        assert "v4l2-ctl --list-devices" in r.stderr and "ls /dev/video*" in r.stderr
    assert "Traceback" not in r.stderr and r.stdout == ""


def test_unreadable_video_is_one_clear_line(tmp_path):
    bad = tmp_path / "clip.mp4"
    bad.write_bytes(os.urandom(4096))
    r = live("--source", bad, "--out", tmp_path / "out", "--fov", "62x48")
    assert r.returncode == 1
    assert "not a video OpenCV can decode" in r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()  # nothing half-written


def test_bad_options_are_usage_errors_and_a_bad_config_bad_input(tmp_path):
    r = live("--source", "sim:demo", "--smooth", "-1")
    assert r.returncode == 2 and "--smooth" in r.stderr
    r = live("--source", "sim:demo", "--filter", "nope")
    assert r.returncode == 2 and "montecarlo" in r.stderr
    r = live("--source", "sim:demo", "--every", "3")
    assert r.returncode == 2 and "--every needs --out" in r.stderr
    cfg = tmp_path / "camera.toml"
    cfg.write_text("zoom = 3\n")
    r = live("--config", cfg, "--source", "sim:demo")
    assert r.returncode == 1 and f"{cfg}: unknown key 'zoom'" in r.stderr  # docs/live.md
    assert "Traceback" not in r.stderr


def test_config_file_gives_source_and_camera(tmp_path, video):
    cfg = tmp_path / "camera.toml"
    cfg.write_text(f'source = "{video}"\nfov = "70x50"\nmirrored = true\n')
    r = live("--config", cfg, "--out", tmp_path / "out", "--frames", "2", *FAST)
    assert r.returncode == 0, r.stderr
    cam = json.loads((tmp_path / "out" / "estimate.json").read_text())["camera"]
    assert cam["mirrored"] is True and cam["fov_x_deg"] == pytest.approx(70)
    r = live("--config", cfg, "--no-mirrored", "--fov", "80x60", "--out", tmp_path / "o2",
             "--frames", "1", *FAST)  # the command line wins
    cam = json.loads((tmp_path / "o2" / "estimate.json").read_text())["camera"]
    assert cam["mirrored"] is False and cam["fov_y_deg"] == pytest.approx(60)


@pytest.mark.skipif(sys.platform.startswith("win"), reason="POSIX signals")
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_ctrl_c_stops_cleanly_with_outputs_intact(tmp_path, sig, code):
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(SRC), "XDG_CONFIG_HOME": "/nonexistent-camlight"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "camlight", "live", "--source", "sim:demo", "--resolution",
         "160x120", "--out", str(out), "--jsonl", *FAST], stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.monotonic() + 30
    while not (out / "estimate.json").exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=20)
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr
    lines = stdout.splitlines()
    assert lines and all(json.loads(line)["frame"] >= 0 for line in lines)  # whole lines only
    est = json.loads((out / "estimate.json").read_text())
    assert est["frame"] <= json.loads(lines[-1])["frame"]
    assert read_hdr_image(out / "diffuse.exr").shape == (16, 16, 3)


def test_preview_without_its_window_module_is_a_clear_error(monkeypatch):
    from camlight.cli import live as cli_live
    monkeypatch.setitem(sys.modules, "camlight.render.window", None)  # import fails
    with pytest.raises(UsageError, match=r"--preview needs .*camlight\[gl\]"):
        cli_live._preview_window()


# -- the loop as a library -----------------------------------------------------------------

class _CameraThatUnplugs(Source):
    """Stands in for a camera whose cable is pulled after `good` frames (no camera here):
    real decoded frames of a video, then the SourceLostError a CameraSource raises."""

    kind = "camera"
    realtime_default = True

    def __init__(self, video: Path, good: int):
        self.inner = open_source(str(video))
        self.width, self.height, self.nominal_fps = self.inner.width, self.inner.height, 30.0
        self.good, self.index, self.notes = good, 0, []

    def read(self):
        if self.index >= self.good:
            raise SourceLostError("camera 0 stopped delivering frames (unplugged?)")
        self.index += 1
        return self.inner.read()

    def describe(self):
        return "camera 0 (test)"


def test_camera_lost_mid_run_exits_4_and_keeps_the_last_outputs(video, tmp_path):
    src = _CameraThatUnplugs(video, good=5)
    pipeline = Pipeline(SourceOptions().camera(src.width, src.height), small_settings())
    result = run_live(src, pipeline, LiveOptions(out_dir=tmp_path, quiet=True,
                                                 realtime=False))
    assert result.exit_code == EXIT_SOURCE_LOST == 4
    assert "unplugged" in result.message
    est = json.loads((tmp_path / "estimate.json").read_text())
    assert est["frame"] <= 4 and result.frames >= 1
    assert read_hdr_image(tmp_path / "glossy.exr").shape == (16, 16, 3)


def test_the_hook_is_applied_to_every_estimate(video):
    src = open_source(str(video))
    pipeline = Pipeline(SourceOptions().camera(src.width, src.height), small_settings(seed=1))
    plain, doubled = [], []
    run_live(src, pipeline, LiveOptions(frames=3, quiet=True, smooth_half_life_s=0),
             on_record=plain.append)
    src = open_source(str(video))
    pipeline = Pipeline(SourceOptions().camera(src.width, src.height), small_settings(seed=1))
    run_live(src, pipeline, LiveOptions(frames=3, quiet=True, smooth_half_life_s=0),
             hook=lambda e: replace(e, sh_radiance=2 * e.sh_radiance),
             on_record=doubled.append)
    for a, b in zip(plain, doubled):
        np.testing.assert_allclose(b["sh_radiance"], 2 * np.asarray(a["sh_radiance"]),
                                   rtol=F32_CHAIN_RTOL, atol=JSON_ATOL)


def test_smoothing_lowers_flicker_on_a_noisy_static_scene():
    """A still simulated webcam with sensor noise, through the paper's Monte Carlo filter
    (fresh directions every frame: the flicker smoothing is for; the fast filter only passes
    the sensor noise on, averaged over thousands of pixels). Half-life 0.5 s at 30 fps gives w = 1 - 2^(-1/15) = 0.045 and an expected
    standard-deviation ratio sqrt(w / (2 - w)) = 0.15 for independent noise."""
    def flicker(half_life):
        src = open_source("sim:demo", SourceOptions(width=96, height=72, sim_turn_deg_s=0,
                                                    sim_noise=0.03, seed=5, fps=30))
        pipeline = Pipeline(src.camera, small_settings(seed=7, filter="montecarlo",
                                                       extrapolation=Extrapolation("average")))
        recs = []
        run_live(src, pipeline, LiveOptions(frames=70, quiet=True, realtime=False,
                                            smooth_half_life_s=half_life),
                 on_record=recs.append)
        sh = np.asarray([r["sh_radiance"] for r in recs[30:]])  # past 2 half-lives
        return sh.std(axis=0)

    raw_std = flicker(0.0)
    smooth_std = flicker(0.5)
    ratio = float(np.linalg.norm(smooth_std) / np.linalg.norm(raw_std))
    assert raw_std[0].min() > 0.01  # the scene does flicker without smoothing
    # the Monte Carlo flicker is heavy-tailed and 40 frames are few: a loose bound on 0.15
    assert ratio < 0.4, ratio


def test_smoother_half_life_is_in_seconds_whatever_the_frame_rate():
    for fps in (10, 100):
        s = ExponentialSmoother(0.2)
        s.update(0.0, {"x": np.zeros(1)})
        value = None
        for i in range(1, int(0.2 * fps) + 1):  # a step to 1, followed for one half-life
            value = s.update(i / fps, {"x": np.ones(1)})["x"][0]
        assert value == pytest.approx(0.5, abs=F64_ATOL)
    off = ExponentialSmoother(0.0)
    off.update(0.0, {"x": np.zeros(2)})
    np.testing.assert_array_equal(off.update(0.01, {"x": np.ones(2)})["x"], [1, 1])
    # the clock going back (a looped video) starts over
    s = ExponentialSmoother(1.0)
    s.update(5.0, {"x": np.zeros(1)})
    assert s.update(0.0, {"x": np.full(1, 3.0)})["x"][0] == 3.0


@pytest.mark.parametrize("mirrored", [False, True])
def test_lamp_at_the_users_right_is_the_dominant_light_on_the_right(tmp_path, mirrored):
    """A panorama dark but for a lamp at the user's right (+x) in front of the display, seen
    by the (raw or mirrored) simulated webcam: the dominant light must point to +x."""
    h, w = 128, 256
    pano = np.full((h, w, 3), 0.02, np.float32)
    # lat-long: omega = (-sin(phi) cos(e), sin(e), cos(phi) cos(e)); +x at phi = -20 deg
    phi, e = math.radians(-20), math.radians(8)
    col = int(((phi / (2 * math.pi)) + 0.5) * w)
    row = int((0.5 - e / math.pi) * h)
    pano[row - 3:row + 3, col - 3:col + 3] = 50.0
    path = write_hdr_image(tmp_path / "lamp.exr", pano)
    src = open_source(f"sim:{path}", SourceOptions(width=96, height=72, sim_turn_deg_s=0,
                                                   mirrored=mirrored))
    pipeline = Pipeline(src.camera, small_settings(seed=0))
    recs = []
    run_live(src, pipeline, LiveOptions(frames=2, quiet=True, realtime=False),
             on_record=recs.append)
    d = np.asarray(recs[-1]["dominant_light"]["direction"])
    want = np.array([math.sin(-phi) * math.cos(e), math.sin(e), math.cos(phi) * math.cos(e)])
    assert d[0] > 0.15
    assert float(d @ want) > math.cos(math.radians(25))
    sh = np.asarray(recs[-1]["sh_radiance"])
    assert sh[3].sum() > 0  # the L1 x coefficient (three.js order: y, z, x) agrees


def test_reader_closing_the_jsonl_pipe_stops_live_quietly():
    env = {**os.environ, "PYTHONPATH": str(SRC), "XDG_CONFIG_HOME": "/nonexistent-camlight"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "camlight", "live", "--source", "sim:demo", "--resolution",
         "160x120", "--jsonl", *FAST], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, env=env)
    assert json.loads(proc.stdout.readline())["frame"] == 0
    proc.stdout.close()  # the consumer goes away, as `| head -1` does
    _, stderr = proc.communicate(timeout=20)
    assert proc.returncode == 0, stderr
    assert "Traceback" not in stderr and "BrokenPipe" not in stderr


def test_realtime_keeps_only_the_newest_frame_and_counts_drops(video):
    """A file paced at its 30 fps with a pipeline that takes 100 ms a frame: no backlog, the
    loop sees the newest frame each time, and every frame is either processed or dropped."""
    src = open_source(str(video))
    pipeline = Pipeline(SourceOptions().camera(src.width, src.height), small_settings())
    seen = []

    def slow(estimate):
        time.sleep(0.1)
        return estimate

    result = run_live(src, pipeline, LiveOptions(quiet=True, realtime=True), hook=slow,
                      on_record=seen.append)
    indices = [r["frame"] for r in seen]
    assert indices == sorted(set(indices)) and indices[-1] == 11  # the last frame is processed
    assert result.dropped > 0 and result.frames + result.dropped == 12
    assert seen[-1]["dropped"] == result.dropped


@pytest.mark.skipif(not shutil.which("xvfb-run"), reason="needs xvfb-run")
def test_preview_window_runs_under_xvfb(video):
    """--preview opens the real GL window (glfw + moderngl on Mesa) on a virtual display."""
    env = {**os.environ, "PYTHONPATH": str(SRC), "XDG_CONFIG_HOME": "/nonexistent-camlight"}
    r = subprocess.run(["xvfb-run", "-a", sys.executable, "-m", "camlight", "live",
                        "--source", str(video), "--fov", "62x48", "--frames", "3", "--preview",
                        *FAST], capture_output=True, text=True, timeout=90, env=env)
    if r.returncode != 0 and "could not" in r.stderr and "display" in r.stderr.lower():
        pytest.skip(f"no usable virtual display: {r.stderr.strip()}")
    assert r.returncode == 0, r.stderr


def test_preview_without_a_display_is_one_clear_line(video):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    r = live("--source", video, "--fov", "62x48", "--preview", env=env)
    assert r.returncode != 0
    assert "display" in r.stderr and "Traceback" not in r.stderr


def test_live_adds_a_key_light_map(tmp_path):
    """`live --add-map`: a key light the designer adds lights every frame from its side."""
    import json
    import subprocess
    import sys

    from camlight.io import write_hdr_image
    from camlight.projections import get_projection

    dirs, _ = get_projection("latlong").pixel_directions(64, 128)
    key = np.where((dirs @ np.array([1.0, 0.0, 0.0]))[..., None] > 0.95, 50.0, 0.0)
    write_hdr_image(tmp_path / "key.exr", np.broadcast_to(key, (64, 128, 3)).astype(np.float32))
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=str(root / "src"))

    def sh_x(*extra):
        r = subprocess.run([sys.executable, "-m", "camlight", "live", "--source", "sim:demo",
                            "--frames", "2", "--jsonl", "--quiet", "--smooth", "0", *extra],
                           capture_output=True, text=True, env=env, timeout=300)
        assert r.returncode == 0, r.stderr
        return json.loads(r.stdout.splitlines()[-1])["sh_radiance"][3][0]  # the x coefficient

    plain = sh_x()
    lit = sh_x("--add-map", str(tmp_path / "key.exr"), "--add-weights", "2")
    assert lit - plain > 1.0  # 2 x 50 over a 0.3 sr cap at +x: +x coefficient grows by ~13
    r = subprocess.run([sys.executable, "-m", "camlight", "live", "--source", "sim:demo",
                        "--add-map", str(tmp_path / "key.exr"), "--add-weights", "1,2"],
                       capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 2 and "one per map" in r.stderr and "Traceback" not in r.stderr


def test_one_thread_per_call_inside_and_what_was_there_after(video, monkeypatch):
    """`camlight live` runs its loop with OpenCV and every BLAS on one thread each (seen from
    the loop's records, on its own thread), and the process has what it had before once the
    block ends (here: 2 threads each, set on purpose, so that the test sees a change)."""
    import cv2
    from threadpoolctl import threadpool_info, threadpool_limits

    import camlight.live as live_module
    from camlight.cli import main
    from camlight.threads import one_thread_per_call

    def blas_threads():
        return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}

    seen = []
    real_run_live = live_module.run_live

    def spying_run_live(*args, **kwargs):  # the real loop; its records note the settings
        kwargs["on_record"] = lambda r: seen.append((cv2.getNumThreads(), blas_threads()))
        return real_run_live(*args, **kwargs)

    before_cv = cv2.getNumThreads()
    with threadpool_limits(limits=2, user_api="blas"):
        cv2.setNumThreads(2)
        try:
            monkeypatch.setattr(live_module, "run_live", spying_run_live)
            assert main(["live", "--source", str(video), "--frames", "3", *FAST]) == 0
            assert seen == [(1, {1})] * 3
            assert (cv2.getNumThreads(), blas_threads()) == (2, {2})
            with one_thread_per_call():
                assert (cv2.getNumThreads(), blas_threads()) == (1, {1})
            assert (cv2.getNumThreads(), blas_threads()) == (2, {2})
        finally:
            cv2.setNumThreads(before_cv)


def test_the_writer_thread_is_handed_no_pipeline():
    """The writer gets each estimate (it carries its frame, seen samples and fill: the
    radiance map needs nothing more) and, for the camera's images, the pipeline's mirror ball
    alone (`Pipeline.mirror_ball`), never the pipeline (issue 27)."""
    import inspect

    from camlight.live import LiveRun, _Writer

    params = inspect.signature(_Writer.submit).parameters
    assert "pipeline" not in params and list(params)[-1] == "mirror_ball"
    assert "self.pipeline)" not in inspect.getsource(LiveRun._write)
