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
from ..io import HDR_EXTENSIONS, write_hdr_image, write_json, write_png
from ..projections import get_projection
from ..sh import sh_project_envmap
from . import positive_int, size_int
from ._maps import add_projection_argument
from ._progress import ProgressLine


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "export", help="write a map as engine formats: cube faces, cross, SH JSON, GGX mips",
        description="cube-faces: a folder with px nx py ny pz nz.{exr,hdr} in OpenGL order and "
                    "orientation; cross: a 4:3 horizontal cross; latlong, angular: one file; "
                    "sh-json: SH coefficients in the three.js/WebXR form and Filament's "
                    "pre-scaled form (also ARCore's); ggx-mips: a folder of GGX-prefiltered "
                    "cube faces m<level>_<face>.<ext>, roughness level/(levels-1) (or Filament's "
                    "quadratic), with a manifest.json. No KTX2: no libktx Python binding installs "
                    "here. --for ENGINE writes what that engine's plain loader expects (flips, "
                    "rolls, row order, SH form; docs/engines.md): "
                    + "; ".join(f"{e.name}: {', '.join(e.formats) or 'lights only'}"
                                for e in engines.ENGINES.values()) + ".")
    p.add_argument("map", metavar="MAP", help="environment map (.exr or .hdr)")
    add_projection_argument(p)
    p.add_argument("--format", required=True, choices=ex.EXPORT_FORMATS, help="what to write")
    p.add_argument("--for", dest="engine", choices=tuple(engines.ENGINES), default=None,
                   metavar="ENGINE",
                   help="write for this engine's plain loader: " + ", ".join(engines.ENGINES)
                        + " (default: camlight's own conventions, OpenGL cube faces)")
    p.add_argument("-o", "--out", required=True, metavar="PATH",
                   help="output file (cross, latlong, angular: .exr/.hdr; sh-json: .json) or "
                        "folder (cube-faces, ggx-mips)")
    p.add_argument("--size", type=size_int, default=None,
                   help="output height; the face size for cube formats (default: from the map; "
                        "ggx-mips: 128)")
    p.add_argument("--ext", choices=("exr", "hdr"), default=None,
                   help="file type of the faces in a folder (default exr; with --for, the "
                        "engine's: hdr for three, for its HDRCubeTextureLoader)")
    p.add_argument("--flip-x", action="store_true",
                   help="mirror the world's x axis, L'(x,y,z) = L(-x,y,z). Not needed for any "
                        "engine --for knows (three.js mirrors cube maps itself: use --for three)")
    p.add_argument("--levels", type=positive_int, default=None,
                   help="ggx-mips: number of levels (default log2(size) - 1)")
    p.add_argument("--roughness-mapping", choices=ex.ROUGHNESS_MAPPINGS, default="linear",
                   help="ggx-mips: perceptual roughness of level k: linear, r = k/(levels-1) "
                        "(default); filament, r(2-r) = k/(levels-1) as Filament's cmgen")
    p.add_argument("--samples", type=positive_int, default=256,
                   help="ggx-mips: GGX importance samples per texel where a level is not "
                        "integrated exactly (default 256)")
    p.add_argument("--preview", metavar="FILE", default=None, help="also write a PNG preview")
    p.set_defaults(inputs=("map",))
    p.set_defaults(outputs={"out": "either", "preview": "file"}, func=run)


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    folder = args.format in ("cube-faces", "ggx-mips")
    if args.format == "sh-json" and out.suffix.lower() != ".json":
        raise UsageError(f"--out {out}: sh-json writes a .json file")
    if args.format in ("cross", "latlong", "angular") and out.suffix.lower() not in HDR_EXTENSIONS:
        raise UsageError(f"--out {out}: {args.format} writes an .exr or .hdr file")
    if folder and out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: {args.format} writes a folder; a file is in the way")
    if folder:
        ex.check_export_folder(out)  # before any work: ggx-mips computes for seconds
    if args.preview and not args.preview.lower().endswith(".png"):
        raise UsageError(f"--preview {args.preview}: expected a .png file name")
    if args.format == "ggx-mips" and args.size is not None and args.size & (args.size - 1):
        raise UsageError(f"--size {args.size}: ggx-mips needs a power-of-two face size")
    engine = engines.get_engine(args.engine) if args.engine else None
    if engine is not None:
        if args.flip_x:
            raise UsageError(f"--flip-x with --for {engine.name}: the preset already sets the "
                             "orientation; drop --flip-x")
        engines.check_format(engine, args.format)
    ext = args.ext or (engine.face_ext if engine is not None else "exr")
    envmap = load_envmap(args.map, args.projection)
    if args.flip_x:
        envmap = ex.flip_x(envmap)
    preview = None
    if engine is not None and args.format in ("cube-faces", "latlong", "sh-json"):
        preview, what = _run_engine(args, engine, envmap, out, ext)
    elif args.format == "cube-faces":
        line = ProgressLine()  # a face larger than the map's pixels takes a while
        faces = ex.cube_faces(envmap, args.size or _face_size(envmap), progress=lambda k, total:
                              line.show(f"camlight export: resampling {k}/{total}",
                                        final=k == total))
        n = faces["px"].shape[0]
        ex.write_cube_folder(out, faces, ext, ex.describe_cube_export(n, args.flip_x))
        preview = ex.faces_to_cross(faces)
        what = f"6 faces {n}x{n} .{ext}"
    elif args.format == "cross":
        faces = ex.cube_faces(envmap, args.size or _face_size(envmap))
        preview = ex.faces_to_cross(faces)
        write_hdr_image(out, preview)
        what = f"horizontal cross {preview.shape[1]}x{preview.shape[0]}"
    elif args.format in ("latlong", "angular"):
        result = envmap if envmap.projection == args.format and args.size in (
            None, envmap.shape[0]) else envmap.convert(args.format, args.size or _height(envmap))
        write_hdr_image(out, result.data)
        preview = result.data
        what = f"{args.format} {result.shape[1]}x{result.shape[0]}"
    elif args.format == "sh-json":
        write_json(out, ex.sh_json(envmap))
        preview = ex.sh_diffuse_latlong(sh_project_envmap(envmap))
        what = "SH (9, 3): threejs, filament, arcore_raw"
    else:
        size = args.size or 128

        def progress(k: int, total: int) -> None:
            print(f"  ggx level {k}/{total}", file=sys.stderr, flush=True)
        mips = ex.ggx_prefilter(envmap, size, args.levels, args.samples, progress,
                                args.roughness_mapping)
        manifest = ex.describe_ggx_export(mips, args.roughness_mapping, args.flip_x,
                                          engine.to_dict() if engine is not None else None)
        ex.write_ggx_folder(out, mips, ext, manifest)
        preview = ex.mip_chain_cross(mips)
        what = f"{len(mips)} GGX levels, faces {size} .. {mips[-1].shape[1]}"
    print(f"wrote {out}: {what}", file=sys.stderr)
    if args.preview:
        write_png(args.preview, to_preview(preview, auto_exposure(preview)))
        print(f"wrote {args.preview}", file=sys.stderr)
    return 0


def _run_engine(args, engine, envmap, out: Path, ext: str):
    """cube-faces, latlong and sh-json for an engine preset: (preview image, summary)."""
    if args.format == "cube-faces":
        n = args.size or _face_size(envmap)
        faces = engines.engine_cube_faces(envmap, engine, n, ext)
        ex.write_cube_folder(out, faces, ext, engines.engine_cube_manifest(engine, n, ext))
        shown = {k: (v[::-1] if ext == "exr" and engine.exr_faces_bottom_first else v)
                 for k, v in faces.items()}
        return ex.faces_to_cross(shown), f"6 faces {n}x{n} .{ext} for {engine.title}"
    if args.format == "latlong":
        image = engines.engine_latlong(envmap, engine, args.size or _height(envmap))
        write_hdr_image(out, image)
        return image, f"latlong {image.shape[1]}x{image.shape[0]} for {engine.title}"
    write_json(out, engines.engine_sh_json(envmap, engine))
    preview = ex.sh_diffuse_latlong(sh_project_envmap(envmap))
    return preview, f"SH (9, 3) in {engine.sh_form} form for {engine.title}"


def _face_size(envmap) -> int:
    """The cube face size a map stands for (a cube's own; half another map's height)."""
    return get_projection("cube").size_for_height(_height(envmap))


def _height(envmap) -> int:
    """The height a map stands for (a cube of faces N: 2 N rows)."""
    return envmap.proj.nominal_height(*envmap.shape)
