"""CPU time per frame of `camlight live` on a 1280x720 video paced at 30 fps (the
target: at most 10% of one core end to end, decoding included).

    python benchmarks/bench_live_cpu.py [--seconds S] [--fps F] [--extrapolation MODE]

The 1280x720 clip is made on the fly from the repository's real 640x480 clip
(tests/data/video/box.mp4, upscaled, written with OpenCV's writer into a temporary folder and
deleted afterwards), so nothing big is committed. The live loop then runs in real time (the
source paced at the clip's rate, as `camlight live VIDEO --realtime`) with the default pipeline
and smoothing, no outputs. CPU time is the process's user + system time over every thread
(resource.getrusage), measured around the loop only: building the camera's operator happens
before. The baseline in the same process is decoding alone, paced the same way: the part of
the cost camlight does not own. Prints CPU ms per frame and the share of one core.
"""

from __future__ import annotations

import argparse
import io
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import cv2  # noqa: E402

from camlight.extrapolation import parse_extrapolation  # noqa: E402
from camlight.live import LiveOptions, run_live  # noqa: E402
from camlight.pipeline import Pipeline, Settings  # noqa: E402
from camlight.sources import SourceOptions, open_source  # noqa: E402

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
    """Decode the clip paced at `fps` as the live source does (frames, CPU s, wall s)."""
    src = open_source(str(path))
    period = 1.0 / fps
    n = 0
    c0, t0 = cpu_s(), time.perf_counter()
    while src.read() is not None:
        n += 1
        delay = t0 + n * period - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
    c1, t1 = cpu_s(), time.perf_counter()
    src.close()
    return n, c1 - c0, t1 - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="clip length (default 10)")
    ap.add_argument("--fps", type=float, default=30.0, help="clip rate (default 30)")
    ap.add_argument("--extrapolation", default=None, help="default: Settings()'s (prior)")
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

        frames_d, cpu_d, wall_d = paced_decode(clip, args.fps)
        print(f"decode alone, paced : {cpu_d / frames_d * 1e3:6.2f} ms CPU/frame, "
              f"{cpu_d / wall_d:6.1%} of one core ({frames_d} frames in {wall_d:.1f} s)")

        src = open_source(str(clip))
        c0, t0 = cpu_s(), time.perf_counter()
        result = run_live(src, pipeline, LiveOptions(realtime=True, quiet=True),
                          stdout=io.StringIO())
        cpu_l, wall_l = cpu_s() - c0, time.perf_counter() - t0
        frames_l = result.frames
        share = cpu_l / wall_l
        print(f"live end to end     : {cpu_l / max(frames_l, 1) * 1e3:6.2f} ms CPU/frame, "
              f"{share:6.1%} of one core ({frames_l} frames processed, {result.dropped} "
              f"dropped, in {wall_l:.1f} s; extrapolation {settings.extrapolation})")
        print(f"live / decode alone : {cpu_l / max(cpu_d, 1e-9):6.2f} x CPU; target <= 10% of "
              f"one core: {'met' if share <= 0.10 else 'MISSED'}")


if __name__ == "__main__":
    main()
