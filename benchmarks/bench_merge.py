"""Time of merging a bracket of three 800 x 600 frames into radiance (the target: at most
3 ms), before and after the one-pass merge, in one process on the same frames.

    python benchmarks/bench_merge.py [--panorama PATH] [--ev -4,-2,0] [--repeats N]

The frames are what the evaluation's webcam (800 x 600, 62 x 48 degrees) records of a test
panorama with the sun in view, at each EV of the bracket (clipped, sRGB, 8 bits). "before" is the
OpenCV path (six 256-entry lookups of the whole frame, four additions, a masked division: each a
pass over 5.8 MB of float32), which is also what runs without numba; "after" is the compiled pass
that reads each code once and writes each output once. Both give the same floats (checked here
and in tests/test_merge.py). Medians of `--repeats` runs; the load average is printed beside
them, since the machine is shared.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import numpy as np  # noqa: E402

from camlight import merge  # noqa: E402
from camlight.capture import simulate_webcam  # noqa: E402
from camlight.colour import linear_to_srgb  # noqa: E402
from camlight.envmap import EnvMap  # noqa: E402
from camlight.io import read_hdr_image  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SUNRISE = ROOT / "tests" / "data" / "envmaps" / "blender_sunrise.exr"


def median_ms(fn, repeats: int) -> float:
    fn()  # warm: compilation, first-touch of memory
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times) * 1e3)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--panorama", type=Path, default=SUNRISE)
    ap.add_argument("--yaw", type=float, default=45.0, help="degrees (default 45: the sun)")
    ap.add_argument("--ev", default="-4,-2,0")
    ap.add_argument("--repeats", type=int, default=50)
    args = ap.parse_args()
    evs = [float(v) for v in args.ev.split(",")]
    pano = EnvMap(read_hdr_image(args.panorama), "latlong")
    radiance = simulate_webcam(pano, yaw_rad=math.radians(args.yaw), hdr=True).linear
    gains = 2.0 ** np.asarray(evs)
    frames = [np.round(linear_to_srgb(np.clip(radiance * g, 0, 1)) * 255).astype(np.uint8)
              for g in gains]
    codes = [merge._as_codes(f) for f in frames]
    k = merge._as_gains(gains, len(frames))
    kernel = merge._numba_kernel()
    before = median_ms(lambda: merge._merge_opencv(codes, k, merge.Response.srgb()), args.repeats)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; "
          f"{len(frames)} frames {frames[0].shape[1]}x{frames[0].shape[0]}, EV {args.ev}")
    print(f"before (OpenCV lookups):      {before:7.2f} ms")
    if kernel is None:
        print("after: numba is not installed (pip install 'camlight[fast]')")
        return
    after = median_ms(lambda: merge._merge_numba(kernel, codes, k, merge.Response.srgb()),
                      args.repeats)
    public = median_ms(lambda: merge.merge_exposures(frames, gains), args.repeats)
    a = merge._merge_numba(kernel, codes, k, merge.Response.srgb())
    b = merge._merge_opencv(codes, k, merge.Response.srgb())
    same = (np.array_equal(a.radiance, b.radiance) and np.array_equal(a.weight, b.weight)
            and np.array_equal(a.clipped, b.clipped))
    print(f"after (one compiled pass):    {after:7.2f} ms  ({before / after:.1f}x faster)")
    print(f"merge_exposures (checks too): {public:7.2f} ms")
    print(f"same floats: {same}; clipped in every exposure: {100 * b.clipped.mean():.2f}% of "
          f"pixels; load average now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
