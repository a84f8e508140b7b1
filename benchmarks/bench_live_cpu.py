"""CPU time per frame of `camlight live` on a 1280x720 video paced at 30 fps (the
target: at most 10% of one core end to end, decoding included).

    python benchmarks/bench_live_cpu.py [--seconds S] [--fps F] [--extrapolation MODE]

The 1280x720 clip is made on the fly from the repository's real 640x480 clip
(tests/data/video/box.mp4, upscaled, written with OpenCV's writer into a temporary folder and
deleted afterwards), so nothing big is committed. The live loop then runs in real time (the
source paced at the clip's rate, as `camlight live VIDEO --realtime`) with the default pipeline
and smoothing, no outputs. CPU time is the process's user + system time over every thread
(resource.getrusage), measured around the loop only: building the camera's operator happens
before, and one frame warms the pipeline. Three baselines run in the same process, paced the
same way and, like the live figure, with OpenCV and BLAS on one thread per call: OpenCV's
decoding alone (`cv2.VideoCapture.read`, BGR frames: what camlight's video source cost before
it used PyAV),
PyAV's decoding alone (one thread, the 4:2:0 planes as decoded: the floor of camlight's video
source), and the source alone (decoding, plus camlight's exposure statistics and its 8-bit
frame kept encoded). The live loop runs twice: as `run_live` alone runs it (OpenCV's and BLAS's
thread pools as they come), and as `camlight live` runs it (inside
`camlight.threads.one_thread_per_call`, the figure the target is about). Prints CPU ms per frame,
the share of one core, and the shares of the live total that each baseline is; `--json FILE`
keeps the figures.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
# the clip is made with OpenCV before camlight opens a capture: keep FFmpeg's chatter off
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")

import cv2  # noqa: E402

from camlight.extrapolation import parse_extrapolation  # noqa: E402
from camlight.live import LiveOptions, run_live  # noqa: E402
from camlight.pipeline import Pipeline, Settings  # noqa: E402
from camlight.sources import SourceOptions, open_source  # noqa: E402
from camlight.threads import one_thread_per_call  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BOX = ROOT / "tests" / "data" / "video" / "box.mp4"


def cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def make_clip(path: Path, seconds: float, fps: float, size=(1280, 720)) -> int:
    """Write `seconds` of 1280x720 video at `fps` from the repository's clip (looped)."""
    src = cv2.VideoCapture(str(BOX))
    frames = []
    while True:
        ok, f = src.read()
        if not ok:
            break
        frames.append(cv2.resize(f, size, interpolation=cv2.INTER_LINEAR))
    src.release()
    if not frames:
        raise SystemExit(f"cannot read {BOX}")
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, size)
    n = int(round(seconds * fps))
    for i in range(n):
        out.write(frames[i % len(frames)])
    out.release()
    return n


def paced_decode(path: Path, fps: float) -> tuple[int, float, float]:
    """Read the clip through camlight's source, paced at `fps` as the live loop does
    (frames, CPU s, wall s)."""
    src = open_source(str(path))
    try:
        return _paced(src.read, fps, lambda f: f is not None)
    finally:
        src.close()


def paced_opencv(path: Path, fps: float) -> tuple[int, float, float]:
    """OpenCV's decoding alone (`VideoCapture.read`, BGR frames), paced at `fps`."""
    cap = cv2.VideoCapture(str(path), cv2.CAP_FFMPEG)
    try:
        return _paced(cap.read, fps, lambda r: bool(r[0]))
    finally:
        cap.release()


def paced_pyav(path: Path, fps: float) -> tuple[int, float, float] | None:
    """PyAV's decoding alone (one thread, the 4:2:0 planes as decoded, no conversion), paced
    at `fps`: the floor of camlight's video source; None without PyAV."""
    try:
        import av
    except ImportError:
        return None
    container = av.open(str(path))
    stream = container.streams.video[0]
    stream.thread_type, stream.thread_count = "SLICE", 1
    frames = container.decode(stream)
    try:
        return _paced(lambda: next(frames, None), fps, lambda f: f is not None)
    finally:
        container.close()


def _paced(read, fps: float, ok) -> tuple[int, float, float]:
    period = 1.0 / fps
    n = 0
    c0, t0 = cpu_s(), time.perf_counter()
    while ok(read()):
        n += 1
        delay = t0 + n * period - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
    c1, t1 = cpu_s(), time.perf_counter()
    return n, c1 - c0, t1 - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="clip length (default 10)")
    ap.add_argument("--fps", type=float, default=30.0, help="clip rate (default 30)")
    ap.add_argument("--extrapolation", default=None, help="default: Settings()'s (prior)")
    ap.add_argument("--json", metavar="FILE", default=None, help="also write the figures here")
    args = ap.parse_args()
    settings = Settings() if args.extrapolation is None else \
        Settings(extrapolation=parse_extrapolation(args.extrapolation))
    with tempfile.TemporaryDirectory(prefix="camlight_bench_") as tmp:
        clip = Path(tmp) / "clip_1280x720.mp4"
        n = make_clip(clip, args.seconds, args.fps)
        print(f"clip: {n} frames 1280x720 at {args.fps:g} fps ({clip.stat().st_size / 1e6:.1f} MB, "
              f"temporary); {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
        src = open_source(str(clip))
        camera = SourceOptions().camera(src.width, src.height)
        src.close()
        pipeline = Pipeline(camera, settings)  # the per-camera precomputation, not timed
        src = open_source(str(clip))
        pipeline.process(src.read().pixels, maps_only=True)  # warm: neither loop pays for it
        src.close()

        # the baselines as the live figure runs: OpenCV and BLAS one thread per call
        with one_thread_per_call():
            frames_o, cpu_o, wall_o = paced_opencv(clip, args.fps)
            pyav = paced_pyav(clip, args.fps)
            frames_d, cpu_d, wall_d = paced_decode(clip, args.fps)
        print(f"OpenCV decode, paced: {cpu_o / frames_o * 1e3:6.2f} ms CPU/frame, "
              f"{cpu_o / wall_o:6.1%} of one core ({frames_o} frames in {wall_o:.1f} s)")
        if pyav is not None:
            frames_p, cpu_p, wall_p = pyav
            print(f"PyAV decode, paced  : {cpu_p / frames_p * 1e3:6.2f} ms CPU/frame, "
                  f"{cpu_p / wall_p:6.1%} of one core (one thread, 4:2:0 planes unconverted)")
        print(f"source alone, paced : {cpu_d / frames_d * 1e3:6.2f} ms CPU/frame, "
              f"{cpu_d / wall_d:6.1%} of one core (decode + exposure statistics)")

        def live(one_thread: bool) -> tuple[float, float, object]:
            src = open_source(str(clip))
            c0, t0 = cpu_s(), time.perf_counter()
            with one_thread_per_call() if one_thread else contextlib.nullcontext():
                result = run_live(src, pipeline, LiveOptions(realtime=True, quiet=True),
                                  stdout=io.StringIO())
            return cpu_s() - c0, time.perf_counter() - t0, result

        cpu_t, wall_t, result_t = live(False)
        share_t = cpu_t / wall_t
        print(f"live, thread pools  : {cpu_t / max(result_t.frames, 1) * 1e3:6.2f} ms CPU/frame, "
              f"{share_t:6.1%} of one core (OpenCV's and BLAS's pools as they come: run_live "
              f"alone)")
        cpu_l, wall_l, result = live(True)
        frames_l = result.frames
        share = cpu_l / wall_l
        print(f"live end to end     : {cpu_l / max(frames_l, 1) * 1e3:6.2f} ms CPU/frame, "
              f"{share:6.1%} of one core ({frames_l} frames processed, {result.dropped} "
              f"dropped, in {wall_l:.1f} s; extrapolation {settings.extrapolation}; as "
              f"`camlight live` runs it, one thread per call)")
        decode_share = cpu_o / wall_o
        print(f"live / thread pools : {cpu_l / max(cpu_t, 1e-9):6.2f} x CPU; live / OpenCV decode: "
              f"{cpu_l / max(cpu_o, 1e-9):.2f} x; target <= 10% of one core: "
              f"{'met' if share <= 0.10 else 'MISSED'}")
        if args.json:
            import json
            Path(args.json).write_text(json.dumps({
                "opencv_decode_ms_per_frame": cpu_o / frames_o * 1e3,
                "opencv_decode_core_share": decode_share,
                "pyav_decode_ms_per_frame": pyav and pyav[1] / pyav[0] * 1e3,
                "pyav_decode_core_share": pyav and pyav[1] / pyav[2],
                "source_ms_per_frame": cpu_d / frames_d * 1e3,
                "source_core_share": cpu_d / wall_d,
                "live_ms_per_frame": cpu_l / max(frames_l, 1) * 1e3,
                "live_thread_pools_ms_per_frame": cpu_t / max(result_t.frames, 1) * 1e3,
                "live_thread_pools_core_share": share_t,
                "live_core_share": share, "frames": frames_l, "dropped": result.dropped,
                "target_core_share": 0.10, "load_average_1min": os.getloadavg()[0],
                "cpus": os.cpu_count()}, indent=2) + "\n")


if __name__ == "__main__":
    main()
