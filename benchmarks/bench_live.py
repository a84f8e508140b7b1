"""Frames per second and latency of the live loop on a 640x480 video file, as fast as
possible, smoothing on, decoding included (the target: at least 200 fps).

    python benchmarks/bench_live.py [--video PATH] [--filter NAME] [--frames N] [--out DIR]

Prints: decoding alone (OpenCV + sRGB table), the pipeline alone per frame, and the live loop
end to end (capture thread decoding in parallel with the pipeline, smoothing, dominant light,
JSON record), without outputs, with --jsonl, and with --jsonl --out (the writer thread too).
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import numpy as np  # noqa: E402

from camlight.live import LiveOptions, run_live  # noqa: E402
from camlight.pipeline import Pipeline, Settings  # noqa: E402
from camlight.sources import SourceOptions, open_source  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: the repository's copy of the real clip (tests/data/README.md says where it comes from)
BOX = ROOT / "tests" / "data" / "video" / "box.mp4"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--video", type=Path, default=BOX)
    ap.add_argument("--filter", default=None, help="default: Settings().filter")
    ap.add_argument("--frames", type=int, default=None, help="default: the whole video")
    ap.add_argument("--smooth", type=float, default=0.1)
    ap.add_argument("--out", type=Path, default=None,
                    help="folder for the --out run (default: a temporary one)")
    ap.add_argument("--write-hz", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    settings = Settings() if args.filter is None else Settings(filter=args.filter)
    print(f"video {args.video}, filter {settings.filter}, smoothing half-life {args.smooth} s, "
          f"{os.cpu_count()} CPUs")

    # decoding alone
    src = open_source(str(args.video))
    t0, n = time.perf_counter(), 0
    frames = []
    while (f := src.read()) is not None and (args.frames is None or n < args.frames):
        n += 1
        if len(frames) < 20:
            frames.append(f.linear)
    decode_s = time.perf_counter() - t0
    src.close()
    print(f"decode only      : {n} frames {src.width}x{src.height}, "
          f"{decode_s / n * 1e3:6.2f} ms/frame ({n / decode_s:7.1f} fps)")

    # the pipeline alone
    camera = SourceOptions().camera(src.width, src.height)
    pipeline = Pipeline(camera, settings)
    pipeline.process(frames[0])
    t0 = time.perf_counter()
    for fr in frames:
        pipeline.process(fr)
    per = (time.perf_counter() - t0) / len(frames)
    print(f"pipeline only    : {per * 1e3:6.2f} ms/frame ({1 / per:7.1f} fps)")

    # the loop's own cost: the same loop with a pipeline that returns a ready estimate
    ready = pipeline.process(frames[0])

    class _Ready:
        camera, settings = pipeline.camera, pipeline.settings

        def process(self, frame, maps_only=False):
            return ready

    src = open_source(str(args.video))
    result = run_live(src, _Ready(), LiveOptions(smooth_half_life_s=args.smooth, jsonl=True,
                                                 frames=args.frames, realtime=False,
                                                 quiet=True), stdout=io.StringIO())
    print(f"loop, no pipeline: {result.fps:7.1f} fps (decoding in parallel, smoothing, "
          f"dominant light, JSON line): the ceiling the loop itself sets")

    # the loop end to end, three times each (this machine is shared: the spread is noise)
    out = args.out or Path(tempfile.mkdtemp(prefix="bench_live_"))
    modes = [("maps in memory only", {}), ("--jsonl", {"jsonl": True}),
             (f"--jsonl --out (latest at most {args.write_hz:g} Hz)",
              {"jsonl": True, "out_dir": out, "write_hz": args.write_hz})]
    for label, kw in modes:
        runs = []
        for _ in range(args.repeat):
            src = open_source(str(args.video))
            pipeline = Pipeline(camera, settings)
            opts = LiveOptions(smooth_half_life_s=args.smooth, frames=args.frames,
                               realtime=False, quiet=True, **kw)
            runs.append(run_live(src, pipeline, opts, stdout=io.StringIO()))
        best = max(runs, key=lambda r: r.fps)
        lat = np.asarray(best.latencies_ms)
        print(f"live end to end, {label}: {best.frames} frames, fps "
              f"{' / '.join(f'{r.fps:.0f}' for r in runs)} (best {best.fps:.1f}); latency "
              f"capture->output median {np.median(lat):.2f} ms, p95 "
              f"{np.percentile(lat, 95):.2f} ms; dropped {best.dropped}")


if __name__ == "__main__":
    main()
