"""What an unknown lens distortion does to the lighting: the evaluation's single webcam frame
(800 x 600, 62 x 48 degrees, 8-bit) filmed through a barrel lens, the pipeline told the lens
or taking the frame for a plain pinhole, scored against the exact truth (docs/camera.md).

    python benchmarks/lens_effect.py [--envmaps DIR] [--k1 -0.06,-0.15] [--json FILE]

Per panorama and k1: the diffuse and glossy scale-invariant RMSE (camlight.evaluation.metrics,
the visible hemisphere) and the dominant light's angle for the perfect pinhole camera, for the
distorting lens known to the pipeline (`--camera`'s case), and for it unknown (`--fov` alone).
The simulated webcam reads every pixel's ray through `Camera.pixel_to_direction`, so the
distortion is the exact model's. Nothing is fitted.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from camlight.camera import Camera
from camlight.capture import simulate_webcam
from camlight.evaluation import PanoramaTruth, exact_lobe_maps, metrics
from camlight.pipeline import Pipeline, Settings

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_ENVMAPS = ROOT / "tests" / "data" / "envmaps"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envmaps", type=Path, default=DEFAULT_ENVMAPS)
    ap.add_argument("--k1", default="-0.06,-0.15")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    files = sorted(p for p in args.envmaps.iterdir() if p.suffix.lower() in (".exr", ".hdr"))
    pinhole = Camera.from_degrees(800, 600, 62.0, 48.0)
    settings = Settings()
    pipes = {"pinhole": Pipeline(pinhole, settings)}
    lenses = {}
    for k1 in (float(v) for v in args.k1.split(",")):
        lenses[k1] = Camera.from_degrees(800, 600, 62.0, 48.0, model="opencv",
                                         distortion=(k1, 0.0, 0.0, 0.0, 0.0))
        pipes[k1] = Pipeline(lenses[k1], settings)
    rows = []
    for f in files:
        pano = PanoramaTruth.load(f)
        true_d, true_g = exact_lobe_maps(pano.small)
        frame = simulate_webcam(pano.full, pinhole)
        est = pipes["pinhole"].process(frame.linear)
        k = frame.exposure
        row = {"panorama": pano.name,
               "perfect": metrics(est.diffuse, est.glossy, true_d * k, true_g * k)}
        for k1, cam in lenses.items():
            frame = simulate_webcam(pano.full, cam)
            k = frame.exposure
            known = pipes[k1].process(frame.linear)
            unknown = pipes["pinhole"].process(frame.linear)
            row[f"k1 {k1:g} known"] = metrics(known.diffuse, known.glossy, true_d * k,
                                              true_g * k)
            row[f"k1 {k1:g} unknown"] = metrics(unknown.diffuse, unknown.glossy, true_d * k,
                                                true_g * k)
        rows.append(row)
        print(pano.name, " ".join(f"{c}: {m['si_rmse_diffuse']:.4f}/{m['si_rmse_glossy']:.4f}/"
                                  f"{m['light_angle_deg']:.1f}"
                                  for c, m in row.items() if c != "panorama"), flush=True)
    cases = [c for c in rows[0] if c != "panorama"]
    print("case: mean diffuse si-RMSE, mean glossy si-RMSE, mean light angle (deg)")
    for c in cases:
        d = np.mean([r[c]["si_rmse_diffuse"] for r in rows])
        g = np.mean([r[c]["si_rmse_glossy"] for r in rows])
        a = np.mean([r[c]["light_angle_deg"] for r in rows])
        print(f"  {c}: {d:.4f}, {g:.4f}, {a:.2f}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
