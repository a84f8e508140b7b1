"""Faults: a live run killed (SIGKILL, SIGTERM twice) under a polling reader, a full disk, an
output on another filesystem, stale temporaries, streams that never answer or stall, and the
library's boundary (frames of the wrong type, impossible settings)."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from camlight import Camera, CamlightError, EnvMap
from camlight.errors import InputError, UsageError
from camlight.io import TEMP_PREFIX, read_frame, read_hdr_image, write_hdr_image

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
ENV = {**os.environ, "PYTHONPATH": str(SRC), "XDG_CONFIG_HOME": "/nonexistent-camlight"}
ENV.pop("CAMLIGHT_CONFIG", None)


def _camlight(*args) -> list[str]:
    return [sys.executable, "-m", "camlight", *map(str, args)]


# -- live under a polling reader, killed ------------------------------------------------------

_READER = r"""
import json, sys, time
from pathlib import Path
import cv2
from camlight.io import read_hdr_image
out = Path(sys.argv[1]); reads = 0; errors = []; frames = set()
(out.parent / "READY").touch()
while not (out.parent / "STOP").exists():
    if not (out / "estimate.json").exists():
        time.sleep(0.002); continue
    try:
        frames.add(json.loads((out / "estimate.json").read_text())["frame"])
        for name in ("diffuse.exr", "glossy.exr", "radiance.exr"):
            read_hdr_image(out / name)
        for name in ("diffuse.png", "radiance.png", "known.png"):
            assert cv2.imread(str(out / name)) is not None, name
        reads += 1
    except Exception as exc:
        errors.append(f"{type(exc).__name__}: {exc}")
print(json.dumps({"reads": reads, "errors": errors[:5], "frames": len(frames)}))
"""

LIVE = ("live", "--source", "sim:demo", "--resolution", "160x120", "--realtime", "--size", "16",
        "--angular-size", "96", "--write-hz", "0", "--quiet")


def _wait_for_frames(out: Path, frames: int, timeout_s: float = 60) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if json.loads((out / "estimate.json").read_text())["frame"] >= frames:
                return
        except (OSError, ValueError, KeyError):
            pass
        time.sleep(0.05)
    raise AssertionError(f"live wrote no frame {frames} in {timeout_s} s")


def _outputs_valid(out: Path) -> int:
    est = json.loads((out / "estimate.json").read_text())
    for name in ("diffuse.exr", "glossy.exr", "alpha.exr", "radiance.exr"):
        assert np.isfinite(read_hdr_image(out / name)).all()
    for name in ("diffuse.png", "glossy.png", "alpha.png", "known.png", "radiance.png"):
        assert cv2.imread(str(out / name)) is not None, name
    return est["frame"]


@pytest.mark.skipif(sys.platform.startswith("win"), reason="POSIX signals")
def test_live_killed_and_terminated_mid_run_under_a_polling_reader(tmp_path):
    """SIGKILL mid-run, then a run stopped by two SIGTERMs in a row: every read of a separate
    polling process is a complete file, the outputs are valid after each, the second SIGTERM
    during the shutdown does not abort it (exit 143, not 134), and the temporaries that the
    killed run left are removed by the next run."""
    out = tmp_path / "out"
    reader = subprocess.Popen([sys.executable, "-c", _READER, str(out)], stdout=subprocess.PIPE,
                              text=True, env=ENV)
    deadline = time.monotonic() + 60
    while not (tmp_path / "READY").exists() and time.monotonic() < deadline:
        time.sleep(0.02)  # the reader polls before live writes anything
    try:
        proc = subprocess.Popen(_camlight(*LIVE, "--out", out), env=ENV,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        _wait_for_frames(out, 10)
        proc.kill()
        _, stderr = proc.communicate(timeout=20)
        assert proc.returncode == -signal.SIGKILL, stderr
        killed_at = _outputs_valid(out)
        # a temporary as a kill mid-write leaves it (the moment is too short to hit by chance)
        stale = out / f"{TEMP_PREFIX}{proc.pid}-.abc123"
        stale.mkdir()
        (stale / "diffuse.exr").write_bytes(b"half a file")

        proc = subprocess.Popen(_camlight(*LIVE, "--out", out), env=ENV,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        _wait_for_frames(out, killed_at + 10)  # this run's frames count from 0 again
        proc.send_signal(signal.SIGTERM)
        proc.send_signal(signal.SIGTERM)  # again, while it shuts down
        _, stderr = proc.communicate(timeout=30)
        # 143; or, where the second came after the shutdown was complete and its line out,
        # the default SIGTERM (a shell sees 143 too)
        assert proc.returncode == 143 or (proc.returncode == -signal.SIGTERM and
                                          "terminated; the outputs are intact" in stderr), \
            f"exit {proc.returncode}: {stderr}"
        assert "Traceback" not in stderr and "Fatal" not in stderr, stderr
        assert len([line for line in stderr.splitlines() if line.strip()]) == 1, stderr
        _outputs_valid(out)
        assert not stale.exists()
        assert [p.name for p in out.iterdir() if p.name.startswith(TEMP_PREFIX)] == []
    finally:
        (tmp_path / "STOP").touch()
        stdout, _ = reader.communicate(timeout=60)
    report = json.loads(stdout)
    assert report["errors"] == [], report["errors"]
    assert report["reads"] >= 5 and report["frames"] >= 3, report  # it read while live wrote


# -- disk full, another filesystem, stale temporaries -----------------------------------------

_LIMITED = r"""
import resource, signal, sys
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)   # a write past the limit fails with EFBIG
resource.setrlimit(resource.RLIMIT_FSIZE, (int(sys.argv[1]), int(sys.argv[1])))
from camlight.cli import main
sys.exit(main(sys.argv[2:]))
"""


def _tree(root: Path) -> dict:
    return {str(p.relative_to(root)): p.read_bytes() if p.is_file() else None
            for p in sorted(root.rglob("*"))}


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_FSIZE")
@pytest.mark.parametrize("command", ["convert", "combine", "export", "export-folder"])
def test_a_full_disk_leaves_the_old_outputs_intact(tmp_path, command):
    """Writing stops with EFBIG after 16 KiB (a file size limit: the same refusal a full disk
    gives, ENOSPC): one error line, exit 1, every earlier output as it was, no temporary
    left."""
    frame = tmp_path / "frame.png"
    cv2.imwrite(str(frame), np.random.default_rng(1).integers(0, 256, (48, 64, 3), np.uint8))
    pano = tmp_path / "pano.exr"
    write_hdr_image(pano, np.random.default_rng(2).random((64, 128, 3)).astype(np.float32) + .1)
    out = tmp_path / "out"
    out.mkdir()
    argv = {"convert": ["convert", frame, "--fov", "62x48", "--size", "8", "--angular-size",
                        "96", "--out", out],
            "combine": ["combine", pano, pano, "--out", out / "diffuse.exr"],
            "export": ["export", pano, "--format", "latlong", "--out", out / "diffuse.exr"],
            "export-folder": ["export", pano, "--format", "cube-faces", "--size", "128",
                              "--out", out]}[command]
    if command == "export-folder":  # an earlier export in the folder
        assert subprocess.run(_camlight(*argv), env=ENV, capture_output=True).returncode == 0
    else:
        write_hdr_image(out / "diffuse.exr", np.ones((8, 16, 3), np.float32))
        (out / "estimate.json").write_text('{"earlier": true}\n')
    before = _tree(tmp_path)
    r = subprocess.run([sys.executable, "-c", _LIMITED, str(16 << 10), *map(str, argv)],
                       env=ENV, capture_output=True, text=True, timeout=120)
    assert r.returncode == 1, r.stderr
    # progress lines may come first (the failure is in the writing, after the work); the
    # error is one line, the last
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    errors = [line for line in lines if "error" in line.lower()]
    assert errors == lines[-1:] and "cannot be written" in lines[-1], r.stderr
    assert TEMP_PREFIX not in lines[-1]  # it names the file, not a temporary
    assert _tree(tmp_path) == before


def _other_filesystem(tmp_path: Path) -> Path:
    """A folder on another filesystem than tmp_path where there is one (/dev/shm, a tmpfs),
    else beside it: through a symlink, the case of a Docker volume or a USB disk."""
    shm = Path("/dev/shm")
    if shm.is_dir() and os.access(shm, os.W_OK) and \
            os.stat(shm).st_dev != os.stat(tmp_path).st_dev:
        import tempfile
        return Path(tempfile.mkdtemp(prefix="camlight-test-", dir=shm))
    (tmp_path / "elsewhere").mkdir()
    return tmp_path / "elsewhere"


def test_outputs_through_a_symlink_to_another_filesystem(tmp_path):
    """convert and export write into a folder on another filesystem reached by a symlink: the
    temporaries are made inside the target, so no rename crosses filesystems (EXDEV), the
    link stays a link, and nothing is left in the parent folder."""
    import shutil

    target = _other_filesystem(tmp_path)
    try:
        frame = tmp_path / "frame.png"
        cv2.imwrite(str(frame), np.full((48, 64, 3), 120, np.uint8))
        pano = tmp_path / "pano.exr"
        write_hdr_image(pano, np.full((16, 32, 3), 0.5, np.float32))
        (target / "maps").mkdir()
        (target / "faces").mkdir()
        (tmp_path / "maps").symlink_to(target / "maps")
        (tmp_path / "faces").symlink_to(target / "faces")
        for argv in (["convert", frame, "--fov", "62x48", "--size", "8", "--angular-size",
                      "48", "--out", tmp_path / "maps"],
                     ["export", pano, "--format", "cube-faces", "--out", tmp_path / "faces"],
                     ["export", pano, "--format", "cube-faces", "--out", tmp_path / "faces"]):
            r = subprocess.run(_camlight(*argv), env=ENV, capture_output=True, text=True,
                               timeout=120)
            assert r.returncode == 0, r.stderr
        assert (tmp_path / "maps").is_symlink() and (tmp_path / "faces").is_symlink()
        assert (target / "maps" / "diffuse.exr").is_file()
        assert sorted(p.name for p in (target / "faces").iterdir()) == sorted(
            ["manifest.json", "nx.exr", "ny.exr", "nz.exr", "px.exr", "py.exr", "pz.exr"])
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
            ["faces", "frame.png", "maps", "pano.exr"] + (["elsewhere"] if target.parent ==
                                                           tmp_path else []))
        assert not [p for p in target.rglob("*") if p.name.startswith(TEMP_PREFIX)]
    finally:
        if target.parent != tmp_path:
            shutil.rmtree(target, ignore_errors=True)


def test_stale_temporaries_of_dead_processes_are_cleaned_and_nothing_else(tmp_path):
    from camlight.io import clean_stale_temporaries

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    (tmp_path / f"{TEMP_PREFIX}{dead}-.x1").mkdir()
    (tmp_path / f"{TEMP_PREFIX}{dead}-diffuse.x2.exr").write_text("half")
    alive = tmp_path / f"{TEMP_PREFIX}{os.getppid()}-.x3"   # a running process's: kept
    alive.mkdir()
    (tmp_path / ".diffuse.abc.exr").write_text("not camlight's naming: kept")
    (tmp_path / "notes.txt").write_text("kept")
    assert clean_stale_temporaries(tmp_path) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [alive.name, ".diffuse.abc.exr", "notes.txt"])


# -- streams ----------------------------------------------------------------------------------

def _server(handler) -> tuple[socket.socket, int]:
    srv = socket.socket()
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    srv.bind(("127.0.0.1", 0))
    srv.listen(4)

    def serve():
        conns = []
        while True:
            try:
                conn, _ = srv.accept()
            except OSError:
                break
            conns.append(conn)
            threading.Thread(target=handler, args=(conn,), daemon=True).start()
        for c in conns:
            c.close()
    threading.Thread(target=serve, daemon=True).start()
    return srv, srv.getsockname()[1]


def test_a_stream_server_that_never_answers_fails_within_the_stated_5_s():
    from camlight.sources import SourceOpenError, SourceOptions, open_source

    srv, port = _server(lambda conn: time.sleep(60))  # accepts, never answers
    try:
        t0 = time.monotonic()
        with pytest.raises(SourceOpenError, match="within 5 s"):
            open_source(f"http://127.0.0.1:{port}/cam.mjpg", SourceOptions())
        took = time.monotonic() - t0
    finally:
        srv.close()
    assert took < 15, f"{took:.1f} s: FFmpeg's own 30 s timeout, not the stated 5 s"


def _mjpeg_then_stall(frames: int):
    ok, jpg = cv2.imencode(".jpg", np.full((48, 64, 3), 128, np.uint8))
    part = (b"--frame\r\nContent-Type: image/jpeg\r\nContent-Length: "
            + str(len(jpg)).encode() + b"\r\n\r\n" + jpg.tobytes() + b"\r\n")

    def handler(conn):
        conn.recv(4096)
        conn.sendall(b"HTTP/1.0 200 OK\r\nContent-Type: multipart/x-mixed-replace; "
                     b"boundary=frame\r\n\r\n" + part * frames)
        time.sleep(60)  # then nothing: a stalled stream
    return handler


def test_a_stalled_stream_is_lost_after_the_stated_3_s_and_says_so(capfd):
    from camlight.sources import SourceLostError, SourceOptions, open_source

    srv, port = _server(_mjpeg_then_stall(5))
    try:
        source = open_source(f"http://127.0.0.1:{port}/cam.mjpg", SourceOptions())
        got = 0
        t0 = time.monotonic()
        with pytest.raises(SourceLostError) as err:
            while True:
                source.read()
                got += 1
                t0 = time.monotonic()
        stalled = time.monotonic() - t0
        source.close()
    finally:
        srv.close()
    assert 1 <= got <= 5
    assert "stopped delivering" in str(err.value) and "3 s" in str(err.value), err.value
    assert stalled < 10, f"{stalled:.1f} s to notice a stalled stream, not the stated 3 s"
    assert "WARN" not in capfd.readouterr().err  # OpenCV's own lines stay quiet


# -- the library's boundary -------------------------------------------------------------------

@pytest.fixture(scope="module")
def pipeline():
    from camlight.pipeline import Pipeline, Settings
    return Pipeline(Camera.from_degrees(64, 48, 62, 48), Settings(angular_size=48,
                                                                  output_size=8))


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.bool_, np.int32])
def test_integer_frames_are_refused_with_how_to_read_one(pipeline, dtype):
    frame = np.ones((48, 64, 3), dtype)
    for call in (pipeline.process, lambda f: pipeline.process(f, maps_only=True)):
        with pytest.raises(InputError, match="read_frame"):
            call(frame)


def test_an_opencv_frame_read_through_read_frame_is_linear_rgb(tmp_path, pipeline):
    """The fix's point: cv2.imread gives BGR 0..255; read_frame gives linear RGB in 0..1."""
    rgb8 = np.zeros((48, 64, 3), np.uint8)
    rgb8[..., 0] = 200  # red
    cv2.imwrite(str(tmp_path / "f.png"), rgb8[..., ::-1])
    frame = read_frame(tmp_path / "f.png")
    assert frame.dtype == np.float32 and frame.max() <= 1.0
    assert frame[..., 0].mean() == pytest.approx(((200 / 255 + 0.055) / 1.055) ** 2.4,
                                                    rel=1e-4)  # own tolerance: linear, not BGR
    assert frame[..., 2].max() == 0.0
    est = pipeline.process(frame)
    assert est.diffuse[..., 0].max() > 0 and est.diffuse[..., 2].max() == 0


@pytest.mark.parametrize("value", [-0.5, np.nan, np.inf])
def test_negative_and_non_finite_frames_are_refused(pipeline, value):
    frame = np.full((48, 64, 3), 0.2, np.float32)
    frame[20:30, 20:40] = value  # where the camera sees
    for kwargs in ({}, {"maps_only": True}):
        with pytest.raises(CamlightError):
            pipeline.process(frame, **kwargs)


def test_impossible_library_arguments_are_camlight_errors_not_attribute_errors():
    from camlight.combine import combine_maps
    from camlight.extrapolation import Extrapolation
    from camlight.lights import extract_lights
    from camlight.pipeline import Pipeline, Settings

    for yaw in (np.nan, np.inf):
        with pytest.raises(UsageError, match="yaw"):
            Camera.from_degrees(64, 48, 62, 48, yaw_deg=yaw)
    with pytest.raises(UsageError, match="pitch"):
        Camera(64, 48, 1.0, 0.8, pitch_rad=float("nan"))
    with pytest.raises(UsageError, match="camera"):
        Pipeline(None)
    with pytest.raises(UsageError, match="settings"):
        Pipeline(Camera.from_degrees(64, 48, 62, 48), {"filter": "fast"})
    with pytest.raises(UsageError, match="EnvMap"):
        combine_maps([np.ones((8, 16, 3), np.float32)])
    with pytest.raises(UsageError, match="EnvMap"):
        extract_lights(np.ones((8, 16, 3), np.float32))
    for kw in ({"seed": -1}, {"seed": 1.5}, {"glossy_exponent": 1e308},
               {"glossy_exponent": float("nan")}, {"samples": 0}, {"extrapolation": "magic"},
               {"extrapolation": "constant:3e38"}, {"extrapolation": 3}):
        with pytest.raises(UsageError):
            Settings(**kw)
    assert Settings(extrapolation="average").extrapolation == Extrapolation("average")
    assert Settings(extrapolation="constant:1,2,3").extrapolation.options["rgb"] \
        == (1.0, 2.0, 3.0)
    assert isinstance(EnvMap(np.ones((8, 16, 3), np.float32), "latlong"), EnvMap)


# -- inputs silently misread ------------------------------------------------------------------

def _jpeg_with_orientation(image_bgr: np.ndarray, orientation: int) -> bytes:
    """A JPEG with an EXIF APP1 segment holding only the Orientation tag (0x0112)."""
    ok, buf = cv2.imencode(".jpg", image_bgr, [cv2.IMWRITE_JPEG_QUALITY, 95])
    tiff = (b"II*\x00" + (8).to_bytes(4, "little") + (1).to_bytes(2, "little")
            + (0x0112).to_bytes(2, "little") + (3).to_bytes(2, "little")
            + (1).to_bytes(4, "little") + orientation.to_bytes(2, "little") + b"\x00\x00"
            + (0).to_bytes(4, "little"))
    app1 = b"Exif\x00\x00" + tiff
    data = buf.tobytes()
    return data[:2] + b"\xff\xe1" + (len(app1) + 2).to_bytes(2, "big") + app1 + data[2:]


def test_a_phone_photo_is_turned_upright_by_its_exif_orientation(tmp_path):
    """Orientation 6: the sensor's rows must be turned 90 degrees clockwise to stand upright
    (a portrait photo): 64x48 stored, 48x64 shown, the stored top-left corner at the top
    right."""
    stored = np.full((48, 64, 3), 30, np.uint8)
    stored[:12, :12] = (0, 0, 255)  # red (BGR) in the stored top-left corner
    path = tmp_path / "portrait.jpg"
    path.write_bytes(_jpeg_with_orientation(stored, 6))
    frame = read_frame(path)
    assert frame.shape == (64, 48, 3)
    assert frame[:10, -10:, 0].mean() > 0.5 and frame[:10, -10:, 2].mean() < 0.1
    assert frame[:10, :10, 0].mean() < 0.1
    plain = tmp_path / "plain.jpg"
    plain.write_bytes(_jpeg_with_orientation(stored, 1))
    assert read_frame(plain).shape == (48, 64, 3)


@pytest.mark.parametrize("size, expect", [
    ((64, 48), ["no --fov given"]),
    ((112, 63), ["no --fov given", "16:9", "1.78:1"]),
    ((512, 256), ["no --fov given", "lat-long panorama"]),
])
def test_convert_says_when_the_field_of_view_is_assumed_or_does_not_fit(tmp_path, capfd, size,
                                                                         expect):
    from camlight.cli import main

    frame = tmp_path / "f.png"
    cv2.imwrite(str(frame), np.full((size[1], size[0], 3), 100, np.uint8))
    assert main(["convert", str(frame), "--size", "8", "--angular-size", "48", "--out",
                 str(tmp_path / "out")]) == 0
    notes = [line for line in capfd.readouterr().err.splitlines() if "note:" in line]
    for text in expect:
        if text == "16:9":
            continue
        assert any(text in line for line in notes), notes
    assert len(notes) == (1 if size == (64, 48) else 2), notes
    capfd.readouterr()
    assert main(["convert", str(frame), "--fov", "62x48", "--size", "8", "--angular-size", "48",
                 "--out", str(tmp_path / "out2")]) == 0
    notes = [line for line in capfd.readouterr().err.splitlines() if "note:" in line]
    assert len(notes) == (0 if size == (64, 48) else 1), notes


def _bracket(tmp_path: Path, n: int) -> list[Path]:
    """n frames of one view at EV -n+1 .. 0 (the same noise, scaled): a bracket to merge."""
    rng = np.random.default_rng(4)
    scene = rng.random((96, 128, 3)) * 0.9 + 0.05
    frames = []
    for k in range(n):
        codes = np.clip(255 * (scene * 2.0 ** (k - n + 1)) ** 0.45, 0, 255).astype(np.uint8)
        frames.append(tmp_path / f"f{k}.png")
        cv2.imwrite(str(frames[-1]), codes)
    return frames


@pytest.mark.parametrize("command", ["merge-hdr", "calibrate-response"])
def test_a_disk_that_fills_between_two_outputs_leaves_neither(tmp_path, command):
    """merge-hdr --out --preview and calibrate-response --out --plot write two files; a disk
    (a real tmpfs, ENOSPC) with room for the first but not the second leaves neither, says so
    in one line, and leaves no temporary."""
    from disk_support import filled, small_disk

    frames = _bracket(tmp_path, 3)
    ev = "-2,-1,0"

    def argv(folder: Path) -> list:
        if command == "merge-hdr":
            return ["merge-hdr", *frames, "--ev", ev, "--out", folder / "m.exr",
                    "--preview", folder / "m.png"]
        return ["calibrate-response", *frames, "--ev", ev, "--out", folder / "r.json",
                "--plot", folder / "r.png"]
    roomy = tmp_path / "roomy"
    roomy.mkdir()
    r = subprocess.run(_camlight(*argv(roomy)), env=ENV, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    first, second = (sorted(roomy.iterdir(), key=lambda p: p.suffix != suffix)[0].stat().st_size
                     for suffix in ((".exr", ".png") if command == "merge-hdr"
                                    else (".json", ".png")))
    with small_disk(tmp_path / "disk", 4 << 20) as disk:
        out = disk / "out"
        out.mkdir()
        filled(disk, first + second // 2 + 8192)
        r = subprocess.run(_camlight(*argv(out)), env=ENV, capture_output=True, text=True,
                           timeout=120)
        left = sorted(p.name for p in out.iterdir())
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert r.returncode == 1 and len(lines) == 1, r.stderr
    assert "no space left" in lines[0].lower() or "cannot be written" in lines[0], lines
    assert "Traceback" not in r.stderr and TEMP_PREFIX not in lines[0]
    assert left == [], left  # neither output, no temporary


@pytest.mark.parametrize("how", ["directly", "through sub/../"])
def test_merge_hdr_preview_may_not_name_one_of_its_frames(tmp_path, how):
    frames = _bracket(tmp_path, 2)
    (tmp_path / "sub").mkdir()
    target = frames[1] if how == "directly" else tmp_path / "sub" / ".." / frames[1].name
    before = frames[1].read_bytes()
    for extra in (["--out", tmp_path / "m.exr", "--preview", target],):
        r = subprocess.run(_camlight("merge-hdr", *frames, "--ev", "-1,0", *extra), env=ENV,
                           capture_output=True, text=True, timeout=120)
        lines = [line for line in r.stderr.splitlines() if line.strip()]
        assert r.returncode == 2 and len(lines) == 1 and "overwrite" in lines[0], r.stderr
    assert frames[1].read_bytes() == before and not (tmp_path / "m.exr").exists()


def test_an_estimate_json_nested_deeply_reads_as_no_camera(tmp_path):
    """read_estimate_camera is a tolerant reader (a folder without a readable camera is a
    folder without one): 100k nested brackets, which Python's decoder answers with
    RecursionError, are no exception either."""
    from camlight.outputs import read_estimate_camera

    for text in ("[" * 100_000 + "]" * 100_000, '{"camera": ' * 100_000, "null", '"x"'):
        (tmp_path / "estimate.json").write_text(text)
        assert read_estimate_camera(tmp_path) is None
