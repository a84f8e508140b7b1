"""`camlight lights MAP`: median-cut lights, the dominant light and the ambient SH of a map."""

from __future__ import annotations

import argparse
import io
import math
import sys
from pathlib import Path

import numpy as np

from .. import engines
from ..colour import LUMA_WEIGHTS
from ..combine import load_envmap
from ..errors import UsageError
from ..export import LUX_PER_UNIT, gltf_document, write_gltf
from ..io import atomic_write_all, json_text, write_png
from ..lights import DEFAULT_CONE_RAD, extract_lights, to_latlong
from ..render.figures import lights_preview
from . import finite_float, positive_int
from ._maps import add_projection_argument


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "lights", help="extract point lights (median cut), the dominant light and ambient SH",
        description="Median cut (Debevec 2005) of an .exr/.hdr environment map into N lights "
                    "(direction toward the light, world frame; RGB power sum L*Omega; solid "
                    "angle), the dominant light (direction, colour, intensity) and the ambient "
                    "SH with the dominant light removed. Prints a summary; --json, --gltf "
                    "(KHR_lights_punctual directional lights) and --preview write files.")
    p.add_argument("map", metavar="MAP", help="environment map (.exr or .hdr), or an estimate "
                   "folder (what convert and live write: its filled radiance.exr)")
    add_projection_argument(p)
    p.add_argument("--count", type=positive_int, default=16,
                   help="number of median-cut lights (default 16)")
    p.add_argument("--cone", type=finite_float, default=math.degrees(DEFAULT_CONE_RAD),
                   metavar="DEG", help="half-angle of the dominant light's cone in degrees "
                   f"(default {math.degrees(DEFAULT_CONE_RAD):g})")
    p.add_argument("-o", "--out", "--json", dest="json", metavar="FILE", default=None,
                   help="write the lights as JSON ('-': to stdout, the summary then goes to "
                        "stderr)")
    p.add_argument("--gltf", metavar="FILE", default=None,
                   help="write a glTF 2.0 scene (.gltf or .glb) with one directional light per "
                        "median-cut light")
    p.add_argument("--for", dest="engine", choices=tuple(engines.ENGINES), default=None,
                   metavar="ENGINE",
                   help="write for this engine: " + ", ".join(
                       f"{e.name} ({e.lux_per_unit:g} lux per unit)"
                       for e in engines.ENGINES.values())
                        + "; --json directions and SH then also in the engine's axes "
                          "(docs/engines.md)")
    p.add_argument("--lux-per-unit", type=finite_float, default=None, metavar="K",
                   help=f"glTF intensity (lux) per map irradiance unit (default {LUX_PER_UNIT:g}:"
                        " map radiance read as W/m^2/sr; 1 keeps the map's units, which three.js "
                        "wants; --for sets the engine's)")
    p.add_argument("--preview", metavar="FILE", default=None,
                   help="write a PNG of the lat-long map with the lights and their regions")
    p.set_defaults(inputs=("map",))
    p.set_defaults(outputs={"json": "file", "gltf": "file", "preview": "file"},
                   stdout_outputs=("json",), func=run)


def run(args: argparse.Namespace) -> int:
    engine = _checked_args(args)
    envmap = load_envmap(args.map, args.projection)
    design = extract_lights(envmap, args.count, math.radians(args.cone))
    dom = design.dominant
    # the summary is a message (-q: none); data goes to stdout only with --json -
    summary = io.StringIO() if args.quiet else sys.stderr if args.json == "-" else sys.stdout
    if len(design.lights) < args.count:
        print(f"camlight lights: note: {len(design.lights)} lights, not {args.count}: a region "
              "of one pixel cannot be split further", file=sys.stderr)
    _print_summary(design, summary)
    record = design.to_dict()
    if engine is not None:
        record["engine"] = _engine_record(design, engine, args.lux_per_unit)
    seen = _seen_fraction(args.map, dom)
    if seen is not None:  # an estimate folder: how much of the dominant light the camera saw
        record["dominant"]["seen_fraction"] = seen
        print(f"dominant light: {100 * seen:.0f}% of its cone seen by the camera"
              f"{'' if seen >= 0.5 else '; the rest is the fill of unseen directions'}",
              file=summary)
    files = _output_files(args, record, design, envmap)
    if args.json == "-":
        print(json_text(record))
    atomic_write_all(files)
    for path, _ in files:
        print(f"wrote {path}", file=sys.stderr)
    return 0


def _checked_args(args: argparse.Namespace):
    """The output names, --cone and --lux-per-unit checked (--lux-per-unit set from --for
    where not given); the engine preset of --for, or None."""
    for name in ("json", "gltf", "preview"):
        path = getattr(args, name)
        want = {"json": (".json",), "gltf": (".gltf", ".glb"), "preview": (".png",)}[name]
        if path is not None and path != "-" * (name == "json") and not path.lower().endswith(want):
            flag = "-o/--out/--json" if name == "json" else f"--{name}"  # one option, 3 names
            raise UsageError(f"{flag} {path}: expected a {' or '.join(want)} file name")
    if not 0 < args.cone < 45:
        raise UsageError(f"--cone: expected a half-angle in (0, 45) degrees, got {args.cone:g}")
    engine = engines.get_engine(args.engine) if args.engine else None
    if args.lux_per_unit is None:
        args.lux_per_unit = engine.lux_per_unit if engine is not None else LUX_PER_UNIT
    if args.lux_per_unit <= 0:
        raise UsageError(f"--lux-per-unit: expected a positive number, got {args.lux_per_unit:g}")
    return engine


def _print_summary(design, summary) -> None:
    """The lights' total power against the map's integral, and the dominant light."""
    total = sum(light.rgb for light in design.lights)
    integral = design.integral
    dom = design.dominant
    elevation = math.degrees(math.asin(max(-1.0, min(1.0, dom.direction[1]))))
    azimuth = math.degrees(math.atan2(dom.direction[0], dom.direction[2]))
    lum = float(integral @ LUMA_WEIGHTS.astype(np.float64))
    print(f"{len(design.lights)} lights; total power {_fmt(total)} vs the map's integral "
          f"{_fmt(integral)} ({_rel(total, integral)})", file=summary)
    print(f"dominant light: direction {_fmt(dom.direction)} (elevation {elevation:.1f} deg, "
          f"azimuth {azimuth:.1f} deg from +z toward +x), rgb {_fmt(dom.rgb)}, intensity "
          f"{dom.intensity:.4g} ({100 * dom.intensity / lum if lum > 0 else 0:.1f}% of the map's "
          "luminance integral)", file=summary)


def _output_files(args: argparse.Namespace, record: dict, design, envmap) -> list:
    """Every file's bytes first, as (path, writer) pairs, then all written together: a
    failure leaves none behind."""
    files = []
    if args.json and args.json != "-":
        text = json_text(record, args.json) + "\n"
        files.append((args.json, lambda tmp, t=text: Path(tmp).write_text(t)))
    if args.gltf:
        dom = design.dominant
        doc = gltf_document(design.lights, args.lux_per_unit, extras={
            "camlight": {"dominant": dom.to_dict(), "ambient_sh": design.ambient_sh.tolist(),
                         "lux_per_unit": args.lux_per_unit}})
        json_text(doc, args.gltf)  # no NaN or Infinity (an overflowing --lux-per-unit)
        files.append((args.gltf, lambda tmp, d=doc: write_gltf(tmp, d, atomic=False)))
    if args.preview:
        picture = lights_preview(to_latlong(envmap), design)
        files.append((args.preview, lambda tmp, a=picture: write_png(tmp, a, atomic=False)))
    return files


def _seen_fraction(path, dominant) -> float | None:
    """For an estimate folder, the share of the dominant light's cone its camera saw."""
    from ..coverage import cone_seen_fraction
    from ..outputs import read_estimate_camera

    camera = read_estimate_camera(path)
    if camera is None:
        return None
    return round(cone_seen_fraction(camera, dominant.direction, dominant.cone_rad), 4)


def _engine_record(design, engine, lux_per_unit: float) -> dict:
    """The lights in the engine's axes and units (camlight.engines)."""
    out = {**engine.to_dict(), "lux_per_unit": lux_per_unit,
           "dominant_direction": engines.engine_directions(design.dominant.direction,
                                                           engine).tolist(),
           "lights": [{"direction": engines.engine_directions(light.direction, engine).tolist(),
                       "lux": (lux_per_unit * np.asarray(light.rgb, dtype=np.float64)).tolist()}
                      for light in design.lights]}
    if engine.sh_form is not None:
        out["ambient_sh"] = engines.engine_sh(design.ambient_sh, engine)["coefficients"].tolist()
    return out


def _fmt(v) -> str:
    return "(" + ", ".join(f"{float(x):.4g}" for x in v) + ")"


def _rel(a, b) -> str:
    b = np.asarray(b, dtype=np.float64)
    err = np.abs(np.asarray(a) - b) / np.maximum(np.abs(b), 1e-300)
    return f"max relative difference {float(err.max()):.2e}"
