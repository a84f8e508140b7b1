"""Registration of simulated sweeps under hard conditions: frames registered and skipped, and
the rotation error of the registered ones against the truth (docs/room-capture.md,
"Registration without a cliff").

    python benchmarks/bench_sweep_registration.py --envmaps DIR [--conditions a,b] [--json F]

Conditions (each the evaluation's 10 s sweep at 30 frames/s of a 320 x 240, 62 x 48 degree
webcam, camlight.room.sweep, unless it says otherwise):

- default: the evaluation's sweep (sensor noise 1 code);
- noise4: sensor noise 4/255;
- fast: a 5 s sweep (twice the angular speed, 150 frames);
- small: a 70 x 40 camera;
- blur: a 1/60 s exposure (`--camera-effects blur`);
- realistic: `--camera-effects realistic` (blur, 30% vignetting, k1 = -0.06, JPEG 80, AWB).

Each frame goes through `RotationTracker` exactly as `capture_room` runs it; the refined
rotations (`rotations()`) are scored. Prints one line per panorama and condition and a
summary per condition (pooled median and p95 of the error, the worst panorama's lost share).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import zlib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import numpy as np  # noqa: E402

CONDITIONS = ("default", "noise4", "fast", "small", "blur", "realistic")


def condition(name: str):
    """(SweepPath, camera, CameraEffects) of a condition."""
    from camlight.camera import Camera
    from camlight.capture import CameraEffects
    from camlight.room.sweep import SweepPath

    cam = Camera.from_degrees(320, 240, 62.0, 48.0)
    path, effects = SweepPath(), CameraEffects()
    if name == "noise4":
        path = SweepPath(noise_std=4 / 255)
    elif name == "fast":
        path = SweepPath(seconds=5.0)
    elif name == "small":
        cam = Camera.from_degrees(70, 40, 62.0, 48.0)
    elif name in ("blur", "realistic"):
        effects = CameraEffects.parse(name)
    elif name != "default":
        raise SystemExit(f"unknown condition {name!r}; expected some of {', '.join(CONDITIONS)}")
    return path, cam, effects


def run(panorama: Path, name: str) -> dict:
    from camlight.evaluation import load_panorama
    from camlight.room.registration import RotationTracker, angle_between_rad
    from camlight.room.sweep import simulate_sweep

    path, cam, effects = condition(name)
    pano = load_panorama(panorama)
    sweep = simulate_sweep(pano, cam, path, effects=effects,
                           rng=np.random.default_rng(zlib.crc32(panorama.stem.encode())))
    tracker = RotationTracker(sweep.camera)
    t = time.perf_counter()
    for codes in sweep.codes:
        tracker.add(codes)
    rotations = tracker.rotations()
    seconds = time.perf_counter() - t
    errs = [math.degrees(angle_between_rad(r, q))
            for r, q in zip(rotations, sweep.world_from_camera) if r is not None]
    n = len(rotations)
    return {"panorama": panorama.stem, "condition": name, "frames": n,
            "registered": len(errs), "skipped": n - len(errs),
            "photometric": tracker.photometric, "vignetting": round(tracker.vignetting, 4),
            "median_deg": float(np.median(errs)) if errs else None,
            "p95_deg": float(np.percentile(errs, 95)) if errs else None,
            "max_deg": float(np.max(errs)) if errs else None,
            "errors_deg": [round(e, 4) for e in errs], "fps": n / seconds}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envmaps", required=True, type=Path)
    ap.add_argument("--conditions", default=",".join(CONDITIONS))
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    files = sorted(p for p in args.envmaps.iterdir() if p.suffix.lower() in (".exr", ".hdr"))
    rows = []
    for name in args.conditions.split(","):
        for f in files:
            r = run(f, name)
            rows.append(r)
            print(f"{name:9s} {r['panorama']:20s} registered {r['registered']:3d}/{r['frames']}"
                  f" skipped {r['skipped']:3d} median {r['median_deg'] or 0:.3f} p95 "
                  f"{r['p95_deg'] or 0:.3f} max {r['max_deg'] or 0:.2f} deg "
                  f"({r['photometric']} photometric, c {r['vignetting']:.2f}) "
                  f"{r['fps']:.0f} fps", flush=True)
        if args.json:
            args.json.write_text(json.dumps(rows))
    print("\n| condition | frames skipped (all) | worst panorama lost | rotation median | p95 |")
    print("|---|---|---|---|---|")
    for name in args.conditions.split(","):
        rs = [r for r in rows if r["condition"] == name]
        errs = np.concatenate([r["errors_deg"] for r in rs if r["errors_deg"]] or [[np.nan]])
        worst = max(r["skipped"] / r["frames"] for r in rs)
        print(f"| {name} | {sum(r['skipped'] for r in rs)} of {sum(r['frames'] for r in rs)} "
              f"| {100 * worst:.1f}% | {np.nanmedian(errs):.3f} deg "
              f"| {np.nanpercentile(errs, 95):.3f} deg |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
