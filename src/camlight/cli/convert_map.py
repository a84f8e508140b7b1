"""`camlight convert-map IN OUT --to PROJECTION`: resample an environment map file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..colour import auto_exposure
from ..combine import load_envmap
from ..errors import UsageError
from ..io import HDR_EXTENSIONS, write_hdr_image, write_png
from ..projections import PROJECTIONS
from . import size_int


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "convert-map", help="resample an environment map into another projection",
        description="Resample an .exr/.hdr environment map (area-correct: energy is kept) into "
                    "lat-long, angular, cube (six faces stacked vertically, +X -X +Y -Y +Z -Z, "
                    "OpenGL orientation) or mirror ball. OUT may be .exr, .hdr or .png (preview).")
    p.add_argument("input", metavar="IN", help="input map (.exr or .hdr)")
    p.add_argument("output", metavar="OUT", nargs="?", default=None,
                   help="output file (.exr, .hdr or .png); or give it as -o/--out")
    p.add_argument("-o", "--out", default=None, metavar="OUT", help="the output file, as OUT")
    p.add_argument("--to", required=True, choices=sorted(PROJECTIONS), help="output projection")
    p.add_argument("--from", dest="source", choices=sorted(PROJECTIONS), default=None,
                   help="input projection (default: from the aspect: 2:1 lat-long, 1:6 cube "
                        "strip, 4:3 horizontal cross, 1:1 angular)")
    p.add_argument("--size", type=size_int, default=None,
                   help="output height in pixels (face size for a cube; default: like the input)")
    p.set_defaults(inputs=("input",))
    p.set_defaults(outputs={"output": "file", "out": "file"}, func=run)


def run(args: argparse.Namespace) -> int:
    if (args.output is None) == (args.out is None):
        raise UsageError("give the output file once: as OUT or as -o/--out")
    args.output = args.output or args.out
    ext = Path(args.output).suffix.lower()
    if ext not in HDR_EXTENSIONS + (".png",):
        raise UsageError(f"{args.output}: expected an .exr, .hdr or .png output, got {ext!r}")
    envmap = load_envmap(args.input, args.source)
    out = envmap.convert(args.to, args.size)
    if ext == ".png":
        write_png(args.output, out.data, auto_exposure(out.data))
    else:
        write_hdr_image(args.output, out.data)
    h, w = out.shape
    print(f"wrote {args.output}: {args.to} {w}x{h}", file=sys.stderr)
    return 0
