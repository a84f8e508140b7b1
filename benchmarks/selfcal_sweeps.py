"""Self-calibration on the evaluation's simulated sweeps: how close the field of view and the
radial distortion found from the sweep alone come to the simulated camera's (docs/camera.md).

    python benchmarks/selfcal_sweeps.py [--envmaps DIR] [--k1 -0.06,0] [--vignetting V]
                                        [--json FILE]
    python benchmarks/selfcal_sweeps.py --bracket auto [--camera-effects realistic]
                                        [--envmaps DIR] [--json FILE]

Each panorama's default sweep (`camlight.room.sweep.simulate_sweep`, `SweepPath()`, the
evaluation's 320 x 240 webcam of 62 x 48 degrees, its noise seeded by the panorama's name as
`camlight eval --sweep` seeds it) is rendered through an "opencv" lens with the given k1 (the
simulator reads every pixel's ray through `Camera.pixel_to_direction`, so the distortion is
the exact model's), and `camlight.room.selfcal.self_calibrate` starts from no field of view
(`fov_given=False`) and a distortion-free pinhole, as `camlight capture` without --fov does.
Nothing here is fitted to the panoramas: the method has no learned part, its thresholds are
stated in pixels in the module. With --vignetting V the frames are also darkened toward the
corners, V(rho) = exp(w1 rho^2 + w2 rho^4) with V(1) = V (w1 = 0.8 log V, w2 = 0.2 log V), on
their linear values before the 8-bit encoding, and `estimate_vignetting` measures it.

With --bracket the sweep is the evaluation's bracketed one (`camlight eval --sweep --bracket
B --camera-effects E --self-calibrate`: the pinhole sweep camera, the effects' lens, k1 -0.06
in ``realistic``, and its other defects), and the calibration starts from the stated
62 x 48 degrees as the evaluation's does; each panorama is calibrated twice, from its EV 0
frames' matches alone and from `calibration_matches` (tracked through every stop).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import zlib
from pathlib import Path

import numpy as np

from camlight.camera import Camera
from camlight.evaluation import PanoramaTruth
from camlight.colour import SRGB_DECODE_LUT, linear_to_srgb
from camlight.room.selfcal import (Vignetting, calibration_matches, estimate_vignetting,
                                   self_calibrate, track_matches)
from camlight.room.sweep import SweepPath, simulate_sweep

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_ENVMAPS = ROOT / "tests" / "data" / "envmaps"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envmaps", type=Path, default=DEFAULT_ENVMAPS)
    ap.add_argument("--k1", default="-0.06,0", help="simulated k1 values, comma-separated")
    ap.add_argument("--vignetting", type=float, default=None,
                    help="corner falloff V(1) to put on the frames (e.g. 0.7)")
    ap.add_argument("--json", type=Path, default=None, help="write the rows here")
    ap.add_argument("--bracket", default=None, help="a bracketed sweep (auto or EV,EV,...)")
    ap.add_argument("--camera-effects", default="realistic",
                    help="with --bracket: the simulated camera's defects (default realistic)")
    args = ap.parse_args(argv)
    if not args.envmaps.is_dir():
        ap.error(f"--envmaps {args.envmaps}: no such folder")
    files = sorted(p for p in args.envmaps.iterdir() if p.suffix.lower() in (".exr", ".hdr"))
    if args.bracket is not None:
        from camlight.capture import CameraEffects
        from camlight.errors import UsageError
        from camlight.room.capture import SweepBracket

        try:  # checked here; each sweep gets a fresh bracket (``auto`` learns from its frames)
            SweepBracket(args.bracket)
            effects = CameraEffects.parse(args.camera_effects)
        except UsageError as exc:
            ap.error(str(exc))
        return _bracketed(args, files, effects)
    rows = []
    for k1 in (float(v) for v in args.k1.split(",")):
        truth = Camera.from_degrees(320, 240, 62.0, 48.0, model="opencv",
                                    distortion=(k1, 0.0, 0.0, 0.0, 0.0))
        start = Camera.from_degrees(320, 240, 62.0, 48.0)
        for f in files:
            pano = PanoramaTruth.load(f)
            t0 = time.perf_counter()
            sweep = simulate_sweep(pano.full, truth, SweepPath(),
                                   rng=np.random.default_rng(zlib.crc32(pano.name.encode())))
            frames = list(sweep.codes)
            if args.vignetting is not None:
                lv = math.log(args.vignetting)
                law = Vignetting(0.8 * lv, 0.2 * lv, 0)
                rr, cc = np.meshgrid(np.arange(truth.height), np.arange(truth.width),
                                     indexing="ij")
                v = law.factor(truth, rr, cc)[..., None].astype(np.float32)
                frames = [np.clip(np.round(linear_to_srgb(np.clip(SRGB_DECODE_LUT[c] * v, 0, 1))
                                           * 255), 0, 255).astype(np.uint8) for c in frames]
            t1 = time.perf_counter()
            matches = track_matches(frames)
            try:
                cal = self_calibrate(None, start, fov_given=False, matches=matches)
            except ValueError as exc:
                print(f"{pano.name} k1 {k1:g}: {exc}", flush=True)
                rows.append({"panorama": pano.name, "k1_true": k1, "error": str(exc)})
                continue
            t2 = time.perf_counter()
            cam = cal.camera
            seen_true = math.degrees(truth.apertures_seen()[0])
            seen = math.degrees(cam.apertures_seen()[0])
            row = {"panorama": pano.name, "k1_true": k1, "k1": cam.distortion_coefficients[0],
                   "fov_x_deg": math.degrees(cam.fov_x_rad),
                   "fov_y_deg": math.degrees(cam.fov_y_rad),
                   "fov_x_err_deg": math.degrees(cam.fov_x_rad) - 62.0,
                   "fov_seen_x_err_deg": seen - seen_true,
                   "k1_err": cam.distortion_coefficients[0] - k1, "rms_px": cal.rms_px,
                   "pairs": cal.pairs, "points": cal.points, "simulate_s": t1 - t0,
                   "selfcal_s": t2 - t1}
            vig = ""
            if args.vignetting is not None:
                found = estimate_vignetting(frames, matches, cam)
                row["vignetting_true"] = args.vignetting
                row["vignetting"] = found.corner_falloff
                row["vignetting_err"] = found.corner_falloff - args.vignetting
                vig = f", corners {found.corner_falloff:.3f} (err {row['vignetting_err']:+.3f})"
            rows.append(row)
            print(f"{pano.name:20s} k1 {k1:+.3f}: fov {row['fov_x_deg']:.2f}x"
                  f"{row['fov_y_deg']:.2f} (err {row['fov_x_err_deg']:+.2f} deg, seen "
                  f"{row['fov_seen_x_err_deg']:+.2f}), k1 {row['k1']:+.4f} (err "
                  f"{row['k1_err']:+.4f}){vig}, rms {cal.rms_px:.2f} px, {cal.pairs} pairs, "
                  f"{cal.points} points, {t2 - t1:.1f} s", flush=True)
            if args.json:
                args.json.write_text(json.dumps(rows, indent=1) + "\n")
    ok = [r for r in rows if "error" not in r]
    for k1 in sorted({r["k1_true"] for r in ok}):
        sel = [r for r in ok if r["k1_true"] == k1]
        fe = np.array([abs(r["fov_x_err_deg"]) for r in sel])
        ke = np.array([abs(r["k1_err"]) for r in sel])
        print(f"k1 {k1:+.3f}: {len(sel)} panoramas; |fov_x error| median {np.median(fe):.2f}, "
              f"max {fe.max():.2f} deg ({np.count_nonzero(fe <= 1.0)} within 1 deg); |k1 error| "
              f"median {np.median(ke):.4f}, max {ke.max():.4f} ({np.count_nonzero(ke <= 0.02)} "
              "within 0.02)")
        if args.vignetting is not None:
            ve = np.array([abs(r["vignetting_err"]) for r in sel])
            print(f"  |corner falloff error| median {np.median(ve):.3f}, max {ve.max():.3f} "
                  f"({np.count_nonzero(ve <= 0.05)} within 0.05)")
    return 0


def _bracketed(args, files, effects) -> int:
    """--bracket: each panorama's bracketed sweep through `effects` (a CameraEffects)
    calibrated from its EV 0 frames' matches and from `calibration_matches` (module
    docstring)."""
    from camlight.room.capture import SweepBracket

    k1 = effects.distortion[0] if effects.distortion else 0.0
    start = Camera.from_degrees(320, 240, 62.0, 48.0)
    rows = []
    for f in files:
        pano = PanoramaTruth.load(f)
        sweep = simulate_sweep(pano.full, start, SweepPath(),
                               rng=np.random.default_rng(zlib.crc32(pano.name.encode())),
                               exposure=SweepBracket(args.bracket), effects=effects)
        evs = [float(e) for e in sweep.exposure_ev]
        reference = track_matches([c for c, e in zip(sweep.codes, evs) if e == 0])
        row = {"panorama": pano.name, "k1_true": k1}
        for how, matches in (("reference", reference),
                             ("every_stop", calibration_matches(sweep.codes, evs, reference))):
            row[how] = {"pairs": len(matches)}
            try:
                cal = self_calibrate(None, start, matches=matches)
            except ValueError as exc:
                row[how]["error"] = str(exc)
                continue
            cam = cal.camera
            row[how].update(rms_px=cal.rms_px, median_px=cal.median_px,
                            fov_x_deg=math.degrees(cam.fov_x_rad),
                            fov_y_deg=math.degrees(cam.fov_y_rad),
                            fov_x_err_deg=math.degrees(cam.fov_x_rad - start.fov_x_rad),
                            k1_err=cam.distortion_coefficients[0] - k1)
        rows.append(row)
        print(f"{pano.name:20s} " + " | ".join(
            f"{how}: {r['pairs']} pairs, " + (
                "refused" if "error" in r else
                f"fov {r['fov_x_deg']:.2f}x{r['fov_y_deg']:.2f} (err {r['fov_x_err_deg']:+.2f}"
                f" deg), k1 err {r['k1_err']:+.4f}, median {r['median_px']:.2f} px")
            for how, r in ((h, row[h]) for h in ("reference", "every_stop"))), flush=True)
        if args.json:
            args.json.write_text(json.dumps(rows, indent=1) + "\n")
    for how in ("reference", "every_stop"):
        ok = [abs(r[how]["fov_x_err_deg"]) for r in rows if "error" not in r[how]]
        pairs = [r[how]["pairs"] for r in rows]
        print(f"{how}: {len(ok)} of {len(rows)} calibrated; pairs median {np.median(pairs):.0f}"
              + (f"; |fov_x error| median {np.median(ok):.2f}, max {max(ok):.2f} deg"
                 if ok else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
