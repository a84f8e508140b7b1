"""`camlight merge-hdr FRAME... --ev E1,E2,... --out FRAME.exr`: a bracket to one linear frame."""

from __future__ import annotations

import argparse
import sys

from ..errors import InputError
from ..io import write_hdr_image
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
                    "calibrated curve (camlight calibrate-response). See docs/hdr.md.")
    p.add_argument("frames", nargs="+", metavar="FRAME", help="8-bit frames (PNG, JPEG), one "
                   "per EV stop, in the order of --ev")
    p.add_argument("--ev", required=True, metavar="E1,E2,...",
                   help="EV stop of each frame, increasing (darkest first), e.g. -4,-2,0")
    p.add_argument("--response", metavar="FILE", help="response curve JSON "
                   "(camlight calibrate-response; default: the sRGB decoding)")
    p.add_argument("--out", required=True, metavar="FRAME.exr",
                   help="the merged linear frame (.exr or .hdr)")
    p.set_defaults(outputs={"out": "file"}, func=run)


def run(args: argparse.Namespace) -> int:
    check_suffix(args.out, (".exr", ".hdr"), "--out")
    frames, ev = read_bracket(args.frames, args.ev)
    response = read_response(args.response) if args.response else None
    merged = merge_exposures(frames, gains_from_ev(ev), response)
    measured = merged.measured
    if not measured.any():
        raise InputError("no pixel has a usable exposure: every frame is clipped or black "
                         "everywhere (check the exposures and --ev)")
    write_hdr_image(args.out, merged.radiance)
    print(f"merged {len(frames)} frames (EV {','.join(f'{e:g}' for e in ev)}, response "
          f"{(response.name if response else 'srgb')}): {100 * measured.mean():.1f}% of pixels "
          f"measured, {100 * merged.clipped.mean():.2f}% clipped in every exposure (kept as "
          f"lower bounds); peak {float(merged.radiance.max()):.4g} in EV 0 units; wrote "
          f"{args.out}", file=sys.stderr)
    return 0
