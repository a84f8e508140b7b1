"""Live exposure bracketing on the simulated webcam (the target: bracketing at the
camera's frame rate, one HDR estimate per bracket cycle).

    python benchmarks/bench_bracket.py [--resolution 640x480] [--ev -4,-2,0] [--cycles N]

Prints the time per bracket cycle split into reading the frames (the simulated camera renders
and encodes them: a real camera delivers them, and only decoding stays), probing the gains and
the motion-aware merge, the camera rate the bracketing itself could keep up with (frames per
cycle / (probe + merge + decode)), and `camlight live` end to end, paced at 30 fps and as fast
as possible, pipeline included. Medians; the load average is printed beside them.
"""

from __future__ import annotations

import argparse
import io
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from camlight.bracketing import BracketedSource  # noqa: E402
from camlight.live import LiveOptions, run_live  # noqa: E402
from camlight.pipeline import Pipeline, Settings  # noqa: E402
from camlight.sources import SourceOptions, _decode_bgr8_codes, open_source  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolution", default="640x480")
    ap.add_argument("--ev", default="-4,-2,0")
    ap.add_argument("--cycles", type=int, default=40)
    args = ap.parse_args()
    w, h = (int(v) for v in args.resolution.split("x"))
    options = SourceOptions(width=w, height=h, fps=30.0)
    src = BracketedSource(open_source("sim:demo", options), args.ev)
    n = len(src.ev)
    for _ in range(args.cycles):
        src.read()
    med = {k: float(np.median(v[3:]) * 1e3) for k, v in src.timings.items()}
    probes = [v for v in src.timings["probe"] if v > 1e-4]  # the cycles that probed
    med["probe"] = float(np.median(probes) * 1e3)
    probe_share = med["probe"] * len(probes) / len(src.timings["probe"])
    bgr = np.ascontiguousarray(src.inner.encoded(0)[..., ::-1])
    t0 = time.perf_counter()
    for _ in range(20):
        _decode_bgr8_codes(bgr)
    decode_ms = (time.perf_counter() - t0) / 20 * 1e3
    own = probe_share + med["merge"] + n * decode_ms
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; {w}x{h}, "
          f"EV {args.ev}, {args.cycles} cycles")
    print(f"per cycle: reading {med['read']:.1f} ms (simulated camera: rendering {n} frames), "
          f"probing {med['probe']:.1f} ms when it runs (the first 3 cycles, then every 15th: "
          f"{probe_share:.1f} ms a cycle on average), "
          f"merging {med['merge']:.1f} ms, decoding {decode_ms:.1f} ms a frame")
    print(f"bracketing alone keeps up with a camera at {1e3 * n / own:.0f} fps "
          f"({1e3 / own:.0f} HDR frames/s)")
    camera = options.camera(w, h)
    pipeline = Pipeline(camera, Settings())
    for realtime in (True, False):
        src = BracketedSource(open_source("sim:demo", options), args.ev)
        result = run_live(src, pipeline, LiveOptions(frames=args.cycles, realtime=realtime,
                                                     quiet=True, smooth_half_life_s=0.1),
                          stdout=io.StringIO())
        print(f"camlight live {'paced at 30 fps' if realtime else 'as fast as possible'}: "
              f"{result.fps:.1f} HDR estimates/s = {n * result.fps:.1f} camera frames/s, "
              f"latency median {result.latency_ms(50):.0f} ms, dropped {result.dropped}")
    print(f"load average now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    cv2.setNumThreads(cv2.getNumThreads())
    main()
