"""`camlight calibrate-response FRAME... --ev ... --out response.json`: a camera's response
curve (Debevec-Malik) from a bracketed capture of a static scene."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from ..colour import SRGB_DECODE_LUT
from ..errors import UsageError
from ..io import atomic_write_all, json_text, write_png
from ..merge import ANCHOR_CODE, calibrate_response, response_document
from ..render.figures import response_plot
from . import positive_int
from ._hdr import check_suffix, read_bracket


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "calibrate-response", help="recover the camera's response curve from a bracket",
        description="Recover the camera's response (the linear value of each 8-bit code, per "
                    "channel) from frames of one static view at known exposures, by Debevec and "
                    "Malik's method (OpenCV's CalibrateDebevec). Writes the curve as JSON, for "
                    "`merge-hdr --response`, `live --response` or the config file's `response` "
                    "key, and a plot. The curve is scaled so that code 128 has sRGB's linear "
                    "value (camlight help hdr).")
    p.add_argument("frames", nargs="+", metavar="FRAME", help="8-bit frames (PNG, JPEG), at "
                   "least 2, one per EV stop, in the order of --ev")
    p.add_argument("--ev", required=True, metavar="E1,E2,...",
                   help="EV stop of each frame, increasing (darkest first), e.g. -4,-3,-2,-1,0")
    p.add_argument("--samples", type=positive_int, default=256,
                   help="pixels sampled for the least squares (default 256, spread over the codes of every exposure)")
    p.add_argument("--out", required=True, metavar="response.json", help="the curve (JSON)")
    p.add_argument("--plot", metavar="PNG", help="the curve's plot (default: beside --out, "
                   "response.png for response.json)")
    p.set_defaults(outputs={"out": "file", "plot": "file"}, inputs=("frames",), func=run)


def run(args: argparse.Namespace) -> int:
    check_suffix(args.out, (".json",), "--out")
    plot = args.plot or str(Path(args.out).with_suffix(".png"))
    check_suffix(plot, (".png",), "--plot")
    if args.plot is None:  # the default path was not checked with the declared outputs
        from ..io import check_writable
        check_writable(plot, "file")
        if any(Path(f).resolve() == Path(plot).resolve() for f in args.frames):
            raise UsageError(f"--plot {plot} (beside --out): would overwrite the input "
                             f"{Path(plot).name}; give --plot somewhere else")
    frames, ev = read_bracket(args.frames, args.ev)
    name = Path(args.out).stem
    response = calibrate_response(frames, ev, samples=args.samples, name=name)
    picture = response_plot(response)
    text = json_text(response_document(response, {
        "method": "Debevec-Malik (OpenCV CalibrateDebevec)", "ev": ev.tolist(),
        "frames": [Path(f).name for f in args.frames], "samples": args.samples,
        "scale": f"code {ANCHOR_CODE} has the sRGB decoding's value "
                 f"{float(SRGB_DECODE_LUT[ANCHOR_CODE]):.6f} (mean over channels)"}), args.out)
    # the curve and its plot all or nothing (a full disk leaves neither)
    atomic_write_all([(args.out, lambda tmp: Path(tmp).write_text(text + "\n")),
                      (plot, lambda tmp: write_png(tmp, picture, atomic=False))])
    t = response.table
    ratio = t[[32, 128, 224]].mean(axis=1) / SRGB_DECODE_LUT[[32, 128, 224]]
    print(f"response from {len(frames)} frames (EV {','.join(f'{e:g}' for e in ev)}): relative "
          f"to sRGB x{ratio[0]:.3f} at code 32, x{ratio[1]:.3f} at 128, x{ratio[2]:.3f} at 224; "
          f"channel balance at 128 R:G:B = "
          f"{':'.join(f'{v:.3f}' for v in t[128] / np.mean(t[128]))}; wrote {args.out} and "
          f"{plot}", file=sys.stderr)
    return 0
