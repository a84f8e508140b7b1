"""`camlight combine A B ... --out OUT`: weighted sum of environment maps, each turned."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..colour import auto_exposure
from ..combine import combine_maps, filtered_maps
from ..errors import UsageError
from ..io import HDR_EXTENSIONS, write_hdr_image, write_png
from ..projections import PROJECTIONS
from ..render.figures import spheres_picture
from . import size_int
from ._maps import add_projection_argument, weighted_maps


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "combine", help="weighted sum of environment maps (several captures, a key light)",
        description="Add environment maps of any projections and sizes, each weighted and "
                    "turned about +y, resampled area-correctly to one projection and size. "
                    "The result is an ordinary map (it filters like a capture).")
    p.add_argument("maps", metavar="MAP", nargs="+", help="environment maps (.exr or .hdr)")
    p.add_argument("-o", "--out", required=True, metavar="OUT", help="output map (.exr or .hdr)")
    p.add_argument("--weights", metavar="W,W,...", default=None,
                   help="one weight per map (default 1 each: the lights add up); a negative "
                        "weight subtracts, the sum is clamped at 0")
    p.add_argument("--yaws", metavar="DEG,DEG,...", default=None,
                   help="one yaw per map in degrees, positive turns +z toward +x (default 0)")
    add_projection_argument(p)
    p.add_argument("--to", choices=sorted(PROJECTIONS), default=None,
                   help="output projection (default: the first map's)")
    p.add_argument("--size", type=size_int, default=None,
                   help="output height (face size for a cube; default: the first map's)")
    p.add_argument("--preview", metavar="FILE", default=None, help="also write a PNG preview")
    p.add_argument("--spheres", metavar="FILE", default=None,
                   help="also write a PNG of a diffuse and a glossy sphere lit by the result, "
                        "filtered as the pipeline filters a capture")
    p.set_defaults(inputs=("maps",))
    p.set_defaults(outputs={"out": "file", "preview": "file", "spheres": "file"}, func=run)


def run(args: argparse.Namespace) -> int:
    if Path(args.out).suffix.lower() not in HDR_EXTENSIONS:
        raise UsageError(f"--out {args.out}: expected an .exr or .hdr file name")
    for name in ("preview", "spheres"):
        path = getattr(args, name)
        if path and not path.lower().endswith(".png"):
            raise UsageError(f"--{name} {path}: expected a .png file name")
    count = len(args.maps)
    maps, weights, yaws_rad = weighted_maps(args.maps, args.weights, args.yaws, args.projection)
    result = combine_maps(maps, weights, yaws_rad, args.to, args.size, progress=lambda i, n: print(
        f"  added map {i}/{n}", file=sys.stderr, flush=True))
    write_hdr_image(args.out, result.data)
    h, w = result.shape
    print(f"wrote {args.out}: {result.projection} {w}x{h}, {count} maps", file=sys.stderr)
    if args.preview:
        write_png(args.preview, result.data, auto_exposure(result.data))
        print(f"wrote {args.preview}", file=sys.stderr)
    if args.spheres:
        write_png(args.spheres, spheres_picture(*filtered_maps(result)))
        print(f"wrote {args.spheres}", file=sys.stderr)
    return 0
