"""Ultra HDR exports (`camlight export --format ultrahdr`): their size against the other HDR
lat-long files, the time to encode them, and how well each reader's formula gives the map back,
on the test panoramas.

    python benchmarks/bench_ultrahdr.py [--rows 256] [--repeats 5]

For each panorama (tests/data/envmaps and the package's demo), resampled to `--rows` rows:
the bytes of the .hdr (RGBE), the .exr (camlight's writer) and the ktx2-latlong (RGBA16F)
against the Ultra HDR .jpg (standard, and --for three), as ratios; the median encoding time of
`--repeats` runs (with the load average, the machine being shared); and the largest relative
error of the diffuse irradiance over 400 normals, each file decoded by its reader's formula
(tests/ultrahdr_read.py; three.js and gainmap-js in Chromium return the same to half-float
precision, tests/test_export_ultrahdr.py) and by the other reader's (what the wrong file
gives).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "tests"))

import numpy as np  # noqa: E402

import ultrahdr_read  # noqa: E402
from camlight.colour import luminance  # noqa: E402
from camlight.envmap import EnvMap  # noqa: E402
from camlight.export.files import ktx2_bytes  # noqa: E402
from camlight.export.ultrahdr import encode_gain_map, ultrahdr_bytes  # noqa: E402
from camlight.io import read_hdr_image, write_hdr_image  # noqa: E402
from camlight.projections import get_projection  # noqa: E402

PANORAMAS = sorted([*(ROOT / "tests" / "data" / "envmaps").glob("*.exr"),
                    ROOT / "src" / "camlight" / "data" / "pmndrs_apartment.exr"])


def irradiance_error(decoded: np.ndarray, image: np.ndarray) -> float:
    """The largest relative error of E(n)/pi (luminance) over 400 normals."""
    normals = np.random.default_rng(7).normal(size=(400, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    proj = get_projection("latlong")
    h, w = image.shape[:2]
    dirs, _ = proj.pixel_directions(h, w)
    weights = np.maximum(normals @ dirs.reshape(-1, 3).T, 0) * proj.solid_angles(h, w).ravel()
    e_dec = weights @ luminance(decoded).reshape(-1)
    e_ref = weights @ luminance(image).reshape(-1)
    return float(np.abs(e_dec / e_ref - 1).max())


def median_ms(fn, repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times) * 1e3)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", type=int, default=256)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(f"rows {args.rows}, load average {os.getloadavg()[0]:.1f}")
    print(f"{'panorama':20} {'hdr B':>8} {'exr B':>8} {'ktx2 B':>8} {'jpg B':>7} {'jpg/hdr':>7} "
          f"{'ms':>6} {'E std':>6} {'E three':>7} {'E wrong':>7}")
    with tempfile.TemporaryDirectory() as tmp:
        for path in PANORAMAS:
            image = EnvMap(read_hdr_image(path), "latlong").convert("latlong", args.rows).data
            sizes = {}
            for ext in ("hdr", "exr"):
                write_hdr_image(Path(tmp) / f"m.{ext}", image)
                sizes[ext] = (Path(tmp) / f"m.{ext}").stat().st_size
            sizes["ktx2"] = len(ktx2_bytes([image], cube=False))
            files = {t: ultrahdr_bytes(encode_gain_map(image, target=t))
                     for t in ("standard", "three")}
            ms = median_ms(lambda: ultrahdr_bytes(encode_gain_map(image)), args.repeats)
            right = {t: irradiance_error(ultrahdr_read.decode(d, t), image)
                     for t, d in files.items()}
            wrong = max(irradiance_error(ultrahdr_read.decode(files["standard"], "three"), image),
                        irradiance_error(ultrahdr_read.decode(files["three"], "standard"), image))
            jpg = len(files["standard"])
            print(f"{path.stem:20} {sizes['hdr']:8d} {sizes['exr']:8d} {sizes['ktx2']:8d} "
                  f"{jpg:7d} {jpg / sizes['hdr']:7.2f} {ms:6.1f} {100 * right['standard']:5.2f}% "
                  f"{100 * right['three']:6.2f}% {100 * wrong:6.1f}%")
    print("E: the largest relative irradiance error over 400 normals (std: the standard file by "
          "the standard formula; three: the --for three file by three.js r187's; wrong: the "
          "worse of each file by the other's formula)")


if __name__ == "__main__":
    main()
