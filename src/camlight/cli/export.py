"""`camlight export MAP --format F --out PATH [--for ENGINE]`: a map in the formats engines
read, in the engine's own conventions with --for (camlight.engines, docs/engines.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import engines
from .. import export as ex
from ..colour import auto_exposure, to_preview
from ..combine import load_envmap
from ..errors import UsageError
from ..export.formats import EXPORT_FORMATS, VK_FORMATS, ExportRequest, get_format
from ..io import write_png
from . import positive_int, size_int
from ._maps import add_projection_argument
from ._progress import ProgressLine


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "export", help="write a map as engine formats: cube faces, cross, SH JSON, GGX mips",
        description="; ".join(f"{f.name}: {f.summary}" for f in EXPORT_FORMATS.values())
                    + ". --for ENGINE writes what that engine's plain loader expects (flips, "
                    "rolls, row order, SH form; docs/engines.md): "
                    + "; ".join(f"{e.name}: {', '.join(e.formats) or 'lights only'}"
                                for e in engines.ENGINES.values()) + ".")
    p.add_argument("map", metavar="MAP", help="environment map (.exr or .hdr)")
    add_projection_argument(p)
    p.add_argument("--format", required=True, choices=tuple(EXPORT_FORMATS), help="what to write")
    p.add_argument("--for", dest="engine", choices=tuple(engines.ENGINES), default=None,
                   metavar="ENGINE",
                   help="write for this engine's plain loader: " + ", ".join(engines.ENGINES)
                        + " (default: camlight's own conventions, OpenGL cube faces)")
    p.add_argument("-o", "--out", required=True, metavar="PATH",
                   help="output file or folder: " + "; ".join(
                       f"{f.name}: {'a folder' if f.folder else '/'.join(f.extensions)}"
                       for f in EXPORT_FORMATS.values()))
    p.add_argument("--size", type=size_int, default=None,
                   help="output height; the face size for cube formats (default: from the map; "
                        "ggx-mips, ktx2: 128)")
    p.add_argument("--ext", choices=("exr", "hdr"), default=None,
                   help="file type of the faces in a folder (default exr; with --for, the "
                        "engine's: hdr for three, for its HDRCubeTextureLoader)")
    p.add_argument("--flip-x", action="store_true",
                   help="mirror the world's x axis, L'(x,y,z) = L(-x,y,z). Not needed for any "
                        "engine --for knows (three.js mirrors cube maps itself: use --for three)")
    p.add_argument("--levels", type=positive_int, default=None,
                   help="ggx-mips, ktx2: number of levels (default log2(size) - 1)")
    p.add_argument("--roughness-mapping", choices=ex.ROUGHNESS_MAPPINGS, default="linear",
                   help="ggx-mips, ktx2: perceptual roughness of level k: linear, r = k/(levels-1) "
                        "(default); filament, r(2-r) = k/(levels-1) as Filament's cmgen")
    p.add_argument("--samples", type=positive_int, default=256,
                   help="ggx-mips, ktx2: GGX importance samples per texel where a level is not "
                        "integrated exactly (default 256)")
    p.add_argument("--vk-format", choices=VK_FORMATS, default="rgba16f",
                   help="ktx2, ktx2-latlong: the texels' format, rgba16f (half floats, the "
                        "default) or rgba32f")
    p.add_argument("--jpeg-quality", type=_quality, default=95,
                   help="ultrahdr: the JPEG quality of the SDR image, 1..100 (default 95; the "
                        "gain map, which carries the HDR, is kept at 98)")
    p.add_argument("--preview", metavar="FILE", default=None, help="also write a PNG preview")
    p.set_defaults(inputs=("map",))
    p.set_defaults(outputs={"out": "either", "preview": "file"}, func=run)


def run(args: argparse.Namespace) -> int:
    fmt = get_format(args.format)
    out = Path(args.out)
    fmt.check_out(out)
    if args.preview and not args.preview.lower().endswith(".png"):
        raise UsageError(f"--preview {args.preview}: expected a .png file name")
    fmt.check_request(args.size)
    engine = _engine(args)
    envmap = load_envmap(args.map, args.projection)
    if args.flip_x:
        envmap = ex.flip_x(envmap)
    preview, what = fmt.write(ExportRequest(
        envmap, out, engine, args.size,
        args.ext or (engine.face_ext if engine is not None else "exr"), args.flip_x,
        args.levels, args.roughness_mapping, args.samples, _Progress(fmt.name), args.vk_format,
        args.jpeg_quality))
    print(f"wrote {out}: {what}", file=sys.stderr)
    if args.preview:
        write_png(args.preview, to_preview(preview, auto_exposure(preview)))
        print(f"wrote {args.preview}", file=sys.stderr)
    return 0


def _quality(text: str) -> int:
    """argparse type: a JPEG quality, 1..100."""
    value = positive_int(text)
    if value > 100:
        raise argparse.ArgumentTypeError(f"expected a JPEG quality 1..100, got {value}")
    return value


def _engine(args: argparse.Namespace):
    """The --for preset (None without --for), checked against --flip-x and --format."""
    if not args.engine:
        return None
    engine = engines.get_engine(args.engine)
    if args.flip_x:
        raise UsageError(f"--flip-x with --for {engine.name}: the preset already sets the "
                         "orientation; drop --flip-x")
    engines.check_format(engine, args.format)
    return engine


class _Progress:
    """``progress(k, total)`` for a format's long steps (the GGX levels, a large face's
    resampling), as whole lines into a log (`ProgressLine`)."""

    def __init__(self, fmt_name: str):
        self.name, self.line = fmt_name, ProgressLine()

    def __call__(self, k: int, total: int) -> None:
        step = "ggx level" if self.name in ("ggx-mips", "ktx2") else "resampling"
        self.line.show(f"camlight export: {step} {k}/{total}", final=k == total)
