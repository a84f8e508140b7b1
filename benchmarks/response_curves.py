"""The response curve the sweep finds against the one it was simulated with (docs/camera.md,
"The response curve"): the RMS and largest error of the fitted inverse response over [0, 1],
per panorama and sweep, and the picture of the true, the sRGB and the fitted curves.

    python benchmarks/response_curves.py [--envmaps DIR] [--json FILE] [--picture FILE.png]
    python benchmarks/response_curves.py --eval-json BRACKET.json LDR.json [--picture ...]

Each panorama's sweep (`camlight.room.sweep.simulate_sweep`, `SweepPath()`, the evaluation's
320 x 240 webcam of 62 x 48 degrees, its noise seeded by the panorama's name as `camlight eval
--sweep` seeds it) is rendered with the ``response`` camera effect (camlight.response.
WEBCAM_RESPONSE) twice: bracketed (``--bracket auto``: the darker frames' stops are known) and
by the auto exposure alone (ratios unknown: the curve's exponent is then taken from sRGB's),
and `camlight.room.selfcal.response_from_sweep` fits the curve from the frames alone, with
the sweep camera's true lens (self-calibration of the lens is scored by selfcal_sweeps.py).
With --eval-json the fitted curves are read instead from `camlight eval --sweep
--camera-effects response --sweep-response fit --json` outputs (the first bracketed, the
second not), which record each panorama's fitted curve and its errors.

Nothing here is tuned on the panoramas: the fit's weights and thresholds are stated in
camlight/room/selfcal.py (MIN_EXPOSURE_SPREAD only decides whether to fit at all).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import zlib
from pathlib import Path

import numpy as np

from camlight.errors import InputError
from camlight.evaluation import PanoramaTruth
from camlight.io import write_json, write_png
from camlight.render.figures import response_curves_figure
from camlight.response import WEBCAM_RESPONSE, ResponseCurve, curve_errors
from camlight.room.capture import SweepBracket
from camlight.room.evaluation import default_sweep_camera
from camlight.room.selfcal import response_from_sweep
from camlight.capture import CameraEffects
from camlight.room.sweep import SweepPath, simulate_sweep

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_ENVMAPS = ROOT / "tests" / "data" / "envmaps"
SWEEPS = ("bracketed", "auto exposure")


def fit_panorama(path: Path) -> dict:
    """Both sweeps of one panorama: {sweep: {"curve", "errors", "anchored", ...} or
    {"kept_srgb": why}}."""
    pano = PanoramaTruth.load(path, 64)
    camera = default_sweep_camera()
    out = {}
    for sweep in SWEEPS:
        bracket = SweepBracket("auto") if sweep == "bracketed" else None
        frames = simulate_sweep(pano.full, camera, SweepPath(),
                                rng=np.random.default_rng(zlib.crc32(pano.name.encode())),
                                exposure=bracket,
                                effects=CameraEffects(response=WEBCAM_RESPONSE))
        try:
            fit = response_from_sweep(list(frames.codes), camera, exposure_ev=None
                                      if bracket is None else frames.exposure_ev)
        except InputError as exc:
            out[sweep] = {"kept_srgb": str(exc)}
            continue
        out[sweep] = {**fit.to_dict(), "errors": curve_errors(fit.curve, WEBCAM_RESPONSE)}
    return out


def from_eval(files: list[Path]) -> dict:
    """{panorama: {sweep: record}} from eval --sweep --json outputs (bracketed first)."""
    out: dict = {}
    for sweep, file in zip(SWEEPS, files):
        for s in json.loads(file.read_text())["sweeps"]:
            out.setdefault(s["panorama"], {})[sweep] = s["response"]
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--envmaps", type=Path, default=DEFAULT_ENVMAPS)
    p.add_argument("--eval-json", type=Path, nargs=2, default=None,
                   metavar=("BRACKETED.json", "LDR.json"))
    p.add_argument("--json", type=Path, default=None)
    p.add_argument("--picture", type=Path, default=None)
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    if args.eval_json:
        results = from_eval(args.eval_json)
    else:
        results = {}
        for f in sorted(args.envmaps.glob("*.exr")):
            results[f.stem] = fit_panorama(f)
            print(f"{f.stem}: " + "; ".join(
                f"{k} rms {v['errors']['rms']:.4f} max {v['errors']['max']:.4f}"
                if "errors" in v and "curve" in v else f"{k}: sRGB kept"
                for k, v in results[f.stem].items()), file=sys.stderr)
    srgb = curve_errors(ResponseCurve(), WEBCAM_RESPONSE)
    print(f"{len(results)} panoramas; true curve {WEBCAM_RESPONSE.describe()}; decoding as sRGB: "
          f"rms {srgb['rms']:.4f}, max {srgb['max']:.4f}")
    summary = {"srgb": srgb}
    for sweep in SWEEPS:
        recs = [r[sweep] for r in results.values() if sweep in r]
        fitted = [r for r in recs if "curve" in r]
        rms = np.array([r["errors"]["rms"] for r in fitted])
        mx = np.array([r["errors"]["max"] for r in fitted])
        summary[sweep] = {"fitted": len(fitted), "kept_srgb": len(recs) - len(fitted),
                          "rms_median": float(np.median(rms)) if rms.size else None,
                          "rms_max": float(rms.max()) if rms.size else None,
                          "max_median": float(np.median(mx)) if mx.size else None,
                          "max_max": float(mx.max()) if mx.size else None}
        if rms.size:
            print(f"{sweep}: fitted {len(fitted)} of {len(recs)}; rms median {np.median(rms):.4f}"
                  f" (worst {rms.max():.4f}), max error median {np.median(mx):.4f} (worst "
                  f"{mx.max():.4f})")
        else:
            print(f"{sweep}: no curve fitted ({len(recs)} sweeps kept sRGB)")
    print(f"{time.perf_counter() - t0:.0f} s")
    if args.json:
        write_json(args.json, {"summary": summary, "panoramas": results})
    if args.picture:
        colours = {"bracketed": (30, 140, 220), "auto exposure": (230, 140, 30)}
        curves = []
        for sweep in SWEEPS:
            first = True
            for r in results.values():
                if "curve" in r.get(sweep, {}):
                    table = ResponseCurve.from_dict(r[sweep]["curve"]).table()
                    curves.append((f"fitted, {sweep}" if first else "", table,
                                   colours[sweep], 1))
                    first = False
        curves.append(("sRGB (assumed today)", ResponseCurve().table(), (150, 150, 150), 2))
        curves.append(("true (simulated webcam)", WEBCAM_RESPONSE.table(), (0, 0, 0), 2))
        write_png(args.picture, response_curves_figure(curves))
        print(f"wrote {args.picture}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
