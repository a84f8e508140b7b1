"""`camlight demo`: the main job on a built-in input, no webcam needed."""

from __future__ import annotations

import argparse
import math
import sys
from importlib import resources
from pathlib import Path

from ..capture import default_webcam, simulate_webcam
from ..envmap import EnvMap
from ..envmap import read_panorama
from ..io import DEMO_PANORAMA_FILE, data_file
from . import finite_float
from ._common import add_pipeline_arguments
from .convert import convert_frame


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "demo", help="run the pipeline on a built-in simulated webcam frame",
        description="Simulate an 800x600 webcam (62x48 degrees) looking into the built-in CC0 "
                    "panorama of a sunlit living room, then run exactly what `convert` runs.")
    p.add_argument("-o", "--out", default="camlight-demo", metavar="DIR",
                   help="output folder (default ./camlight-demo)")
    p.add_argument("--view-yaw", type=finite_float, default=0.0, metavar="DEG",
                   help="turn the room by DEG degrees before filming it (default 0)")
    add_pipeline_arguments(p)
    p.set_defaults(outputs={"out": "folder"}, func=run)


def demo_panorama() -> EnvMap:
    """The built-in panorama (CC0, see camlight/data/README.md)."""
    with resources.as_file(data_file(DEMO_PANORAMA_FILE)) as path:
        return read_panorama(path)


def run(args: argparse.Namespace) -> int:
    camera = default_webcam()
    sim = simulate_webcam(demo_panorama(), camera, yaw_rad=math.radians(args.view_yaw))
    args.fov, args.mirrored, args.projection, args.widen, args.yaw, args.pitch = (
        "62x48", False, "pinhole", 1.0, 0.0, 0.0)
    args.fov_diagonal = args.camera = None
    out = Path(args.out)
    paths = convert_frame(sim.linear, args, out, {
        "source": f"simulated webcam in built-in panorama {DEMO_PANORAMA_FILE}",
        "simulated_exposure": sim.exposure,
    })
    print(f"camlight demo: wrote {len(paths)} files to {out}/", file=sys.stderr)
    print(f"  the paper's Figure 1 as one picture: {out / 'sheet.png'}", file=sys.stderr)
    print(f"  filtered maps: {out / 'diffuse.exr'}, {out / 'glossy.exr'}", file=sys.stderr)
    print(str(out / "sheet.png"))
    return 0
