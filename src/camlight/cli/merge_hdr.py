"""`camlight merge-hdr FRAME... --ev E1,E2,... --out FRAME.exr`: a bracket to one linear frame."""

from __future__ import annotations

import argparse
import sys

from ..errors import InputError
import numpy as np

from ..io import atomic_write_all, write_hdr_image, write_png
from ..merge import gains_from_ev, merge_exposures, read_response
from ._hdr import check_suffix, read_bracket


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "merge-hdr", help="merge 8-bit frames of one view at known exposures into HDR",
        description="Merge LDR frames of one view taken at known relative exposures (EV stops, "
                    "e.g. --ev -4,-2,0: the first at 1/16 of the last's exposure) into one "
                    "linear frame in the units of the EV 0 frame. Each pixel is the trust-"
                    "weighted mean of the exposures' linear values (clipped and near-black "
                    "codes drop out); where every exposure clipped, the darkest one's value is "
                    "kept as a lower bound. Linearized with sRGB unless --response names a "
                    "calibrated curve (camlight calibrate-response). More: camlight help hdr.")
    p.add_argument("frames", nargs="+", metavar="FRAME", help="8-bit frames (PNG, JPEG), one "
                   "per EV stop, in the order of --ev")
    p.add_argument("--ev", required=True, metavar="E1,E2,...",
                   help="EV stop of each frame, increasing (darkest first), e.g. -4,-2,0")
    p.add_argument("--response", metavar="FILE", help="response curve JSON "
                   "(camlight calibrate-response; default: the sRGB decoding)")
    p.add_argument("--out", required=True, metavar="FRAME.exr",
                   help="the merged linear frame (.exr or .hdr)")
    p.add_argument("--preview", metavar="PNG", help="also write a false-colour picture: the "
                   "EV 0 (or nearest) frame as 8 bits give it, and the merged frame, log "
                   "luminance, clipped lower bounds hatched")
    p.set_defaults(outputs={"out": "file", "preview": "file"}, inputs=("frames", "response"),
                   func=run)


def run(args: argparse.Namespace) -> int:
    check_suffix(args.out, (".exr", ".hdr"), "--out")
    if args.preview:
        check_suffix(args.preview, (".png",), "--preview")
    frames, ev = read_bracket(args.frames, args.ev)
    response = read_response(args.response) if args.response else None
    # one merge: the OpenCV path, same floats, without loading numba (merge.merge_exposures)
    merged = merge_exposures(frames, gains_from_ev(ev), response, compiled=False)
    measured = merged.measured
    if not measured.any():
        raise InputError("no pixel has a usable exposure: every frame is clipped or black "
                         "everywhere (check the exposures and --ev)")
    picture = None
    if args.preview:
        from ..render.figures import false_colour
        ref = int(np.argmin(np.abs(ev)))
        ldr = merge_exposures([frames[ref]], gains_from_ev(ev[ref:ref + 1]), response,
                              compiled=False)
        picture = false_colour([(f"8-bit frame at EV {ev[ref]:g}", ldr.radiance, ldr.clipped),
                                (f"merged, EV {','.join(f'{e:g}' for e in ev)}",
                                 merged.radiance, merged.clipped)])
    # the frame and its picture all or nothing (a full disk leaves neither)
    atomic_write_all([(args.out, lambda tmp: write_hdr_image(tmp, merged.radiance)),
                      *([(args.preview, lambda tmp: write_png(tmp, picture, atomic=False))]
                        if picture is not None else [])])
    print(f"merged {len(frames)} frames (EV {','.join(f'{e:g}' for e in ev)}, response "
          f"{(response.name if response else 'srgb')}): {100 * measured.mean():.1f}% of pixels "
          f"measured, {100 * merged.clipped.mean():.2f}% clipped in every exposure (kept as "
          f"lower bounds); peak {float(merged.radiance.max()):.4g} in EV 0 units; wrote "
          f"{args.out}{' and ' + args.preview if args.preview else ''}", file=sys.stderr)
    return 0
