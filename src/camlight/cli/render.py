"""`camlight render`: a picture of a mesh lit by a folder of maps, headless on the GPU (EGL).

    camlight render --mesh builtin:knot --maps out/ --size 1024x768 --yaw 30 --out knot.png

DIR (`--maps`) is what `convert` and `live` write: DIR/diffuse.exr and DIR/glossy.exr, angular
maps of linear float RGB (64 x 64 by default). Shading and conventions: docs/rendering.md.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

from ..errors import InputError, UsageError
from . import finite_float

__all__ = ["add_parser", "load_maps", "parse_size", "run"]


def parse_size(text: str) -> tuple[int, int]:
    """argparse type: 'WxH' -> (width, height), each 1..16384."""
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 1024x768, got {text!r}")
    width, height = int(match.group(1)), int(match.group(2))
    if not (1 <= width <= 16384 and 1 <= height <= 16384):
        raise argparse.ArgumentTypeError(f"each side must be 1..16384 pixels, got {text!r}")
    return width, height


def _rgb(text: str) -> tuple[float, float, float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) == 1:
        values *= 3
    if len(values) != 3 or not all(math.isfinite(v) and v >= 0 for v in values):
        raise argparse.ArgumentTypeError(f"expected R,G,B (or one value), each >= 0, got {text!r}")
    return tuple(values)


def load_maps(folder: str | Path):
    """(diffuse, glossy) float32 arrays from DIR/diffuse.exr and DIR/glossy.exr (angular)."""
    from ..outputs import read_estimate_maps
    return read_estimate_maps(folder)


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "render", help="render a mesh lit by diffuse/glossy maps (headless, OpenGL via EGL)",
        description="Render a mesh lit by a folder of camlight maps (DIR/diffuse.exr, "
                    "DIR/glossy.exr) into a PNG, headless through EGL (Mesa's llvmpipe where "
                    "there is no GPU). Shading: albedo*D(n) + specular*F*G(r), Schlick Fresnel.")
    p.add_argument("--mesh", required=True, metavar="PATH|builtin:NAME",
                   help="an OBJ, PLY, STL, glTF or GLB file, or builtin:sphere, builtin:torus, "
                        "builtin:knot (40,960 triangles)")
    p.add_argument("--maps", required=True, metavar="DIR",
                   help="folder with diffuse.exr and glossy.exr (what convert/live write)")
    p.add_argument("-o", "--out", required=True, metavar="IMG.png|IMG.exr",
                   help="the picture to write: .png (exposed, tone mapped, sRGB) or .exr "
                        "(linear radiance, the background included as given)")
    p.add_argument("--size", type=parse_size, default=(1024, 768), metavar="WxH",
                   help="picture size in pixels (default 1024x768)")
    p.add_argument("--yaw", type=finite_float, default=0.0, metavar="DEG",
                   help="orbit the camera about +y, degrees; positive moves it toward +x "
                        "(default 0: the camera at +z, where the webcam is)")
    p.add_argument("--pitch", type=finite_float, default=10.0, metavar="DEG",
                   help="camera elevation, degrees (default 10)")
    p.add_argument("--fov", type=finite_float, default=30.0, metavar="DEG",
                   help="vertical field of view, degrees (default 30)")
    p.add_argument("--exposure", default="auto", metavar="K|auto",
                   help="scale before tone mapping; auto brings a white diffuse surface facing "
                        "the camera to 0.4 (default)")
    p.add_argument("--tonemap", choices=("clip", "reinhard", "aces"), default="aces",
                   help="tone mapping before the sRGB encoding (default aces)")
    p.add_argument("--albedo", type=_rgb, default=(0.8, 0.8, 0.8), metavar="R,G,B",
                   help="linear diffuse albedo (default 0.8)")
    p.add_argument("--specular", type=_rgb, default=(1.0, 1.0, 1.0), metavar="R,G,B",
                   help="specular weight (default 1)")
    p.add_argument("--f0", type=finite_float, default=0.04,
                   help="Schlick reflectance at normal incidence, 0..1 (default 0.04; 1 = no "
                        "Fresnel)")
    p.add_argument("--projection", choices=("angular", "cube"), default="angular",
                   help="upload the maps as angular textures (default) or converted to cube "
                        "textures")
    p.add_argument("--background", type=_rgb, default=(0.02, 0.02, 0.02), metavar="R,G,B",
                   help="linear display colour behind the object, not exposed (default 0.02)")
    p.add_argument("--samples", type=int, choices=(0, 2, 4, 8), default=4,
                   help="MSAA samples (default 4; 0 = off)")
    p.set_defaults(outputs={"out": "file"}, func=run)


def _exposure(text: str, diffuse) -> float:
    if text == "auto":
        from ..colour import luminance
        from ..envmap import EnvMap
        # The radiance of a white Lambertian surface facing the camera (+z) is D(+z), the map's
        # centre; bring it to 0.4 (a little over mid grey after tone mapping).
        centre = EnvMap(diffuse, "angular").sample([0.0, 0.0, 1.0])
        y = float(luminance(centre))
        return 0.4 / y if y > 0 else 1.0
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (math.isfinite(value) and value > 0):
        raise UsageError(f"--exposure: expected a number > 0 or 'auto', got {text!r}")
    return value


def run(args) -> int:
    from ..io import write_hdr_image, write_png
    from ..render.gl import GL_INSTALL_HINT, GLUnavailableError, Material, Renderer
    from ..render.meshes import load_mesh

    out = Path(args.out)
    if out.suffix.lower() not in (".png", ".exr"):
        raise UsageError(f"--out: expected a .png (picture) or .exr (linear radiance) file "
                         f"name, got {out.name!r}")
    if not (0.0 <= args.f0 <= 1.0):
        raise UsageError(f"--f0: expected a number in [0, 1], got {args.f0}")
    if not (0.0 < args.fov < 180.0):
        raise UsageError(f"--fov: expected degrees in (0, 180), got {args.fov}")
    try:  # the `gl` extra: said in one line before any work, not as a traceback at the end
        import moderngl
    except ImportError:
        raise GLUnavailableError(f"rendering needs moderngl: {GL_INSTALL_HINT}") from None
    diffuse, glossy = load_maps(args.maps)
    exposure = _exposure(args.exposure, diffuse)
    mesh = load_mesh(args.mesh)
    if args.projection == "cube":
        from ..envmap import EnvMap
        from ..projections import get_projection
        face = get_projection("cube").size_for_height(diffuse.shape[0])
        diffuse = EnvMap(diffuse, "angular").convert("cube", face).data
        glossy = EnvMap(glossy, "angular").convert("cube", face).data
    width, height = args.size
    try:
        with Renderer(width, height, samples=args.samples) as renderer:
            renderer.set_mesh(mesh)
            renderer.set_maps(diffuse, glossy, args.projection)
            view = dict(material=Material(args.albedo, args.specular, args.f0),
                        fov_y_rad=math.radians(args.fov), background=args.background)
            if out.suffix.lower() == ".exr":
                image, _ = renderer.render_linear(math.radians(args.yaw),
                                                  math.radians(args.pitch), **view)
            else:
                image = renderer.render(math.radians(args.yaw), math.radians(args.pitch),
                                        exposure=exposure, tonemap=args.tonemap, **view)
    except moderngl.Error as exc:  # the driver's refusal (out of memory, a limit)
        text = " ".join(str(exc).split())[:160]
        raise InputError(f"the GL driver could not render {width}x{height} with "
                         f"{args.samples} MSAA samples ({text}); try a smaller --size or "
                         f"--samples") from None
    if out.suffix.lower() == ".exr":
        write_hdr_image(out, image)
        how = "linear radiance, no exposure or tone mapping"
    else:
        write_png(out, image)
        how = f"exposure {exposure:.3g}, {args.tonemap}"
    if not args.quiet:
        print(f"wrote {out} ({width}x{height}, {mesh.name}: {mesh.triangle_count} triangles, "
              f"{how})", file=sys.stderr)
    return 0
