"""Measure `camlight lights` on real panoramas: power conservation of the median cut and the
dominant light's direction against the sun's (the luminance-weighted centroid of the pixels at
least half as bright as the brightest), with the time taken. Prints a table; asserts nothing.

    python benchmarks/lights_real.py [FOLDER_OF_EXR] [--count N]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from camlight.colour import LUMA_WEIGHTS
from camlight.combine import load_envmap
from camlight.lights import dominant_light, median_cut

# the repository's copy of real panoramas (tests/data/README.md); --envmaps takes any folder
DEFAULT = Path(__file__).resolve().parents[1] / "tests" / "data" / "envmaps"


def sun_reference(envmap) -> tuple[np.ndarray, float]:
    """Centroid direction of the pixels >= half the peak luminance, and their share of power."""
    dirs, _ = envmap.directions()
    lum = envmap.data @ LUMA_WEIGHTS
    omega = envmap.solid_angles()
    hot = lum >= 0.5 * lum.max()
    w = (lum * omega)[hot]
    vec = w @ dirs[hot]
    return vec / np.linalg.norm(vec), float(w.sum() / (lum * omega).sum())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", nargs="?", default=str(DEFAULT))
    ap.add_argument("--count", type=int, default=64)
    args = ap.parse_args()
    print(f"{'map':24s} {'size':>9s} {'N':>4s} {'power err':>10s} {'sun share':>9s} "
          f"{'dominant vs sun':>15s} {'dominant share':>14s} {'time s':>7s}")
    for path in sorted(Path(args.folder).glob("*.exr")):
        envmap = load_envmap(path)
        t0 = time.perf_counter()
        lights = median_cut(envmap, args.count)
        dom = dominant_light(envmap)
        dt = time.perf_counter() - t0
        total = sum(light.rgb for light in lights)
        integral = envmap.energy()
        err = float(np.max(np.abs(total - integral) / integral))
        sun, share = sun_reference(envmap)
        angle = math.degrees(math.acos(min(1.0, float(dom.direction @ sun))))
        lum_total = float(integral @ LUMA_WEIGHTS.astype(np.float64))
        h, w = envmap.shape
        print(f"{path.stem:24s} {w:>4d}x{h:<4d} {len(lights):>4d} {err:>10.1e} {share:>9.3f} "
              f"{angle:>13.2f} deg {dom.intensity / lum_total:>14.3f} {dt:>7.2f}")


if __name__ == "__main__":
    main()
