"""`camlight convert FRAME --out DIR`: one frame to environment maps."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..io import read_frame
from ..outputs import write_estimate
from ..pipeline import Pipeline
from ..radiance import radiance_map
from ._common import DEFAULT_FOV, add_camera_arguments, add_pipeline_arguments, \
    add_room_arguments, camera_from_args, camera_response_from_args, fov_given, fov_notes, \
    replaced_extrapolation, room_camera, room_from_args, settings_from_args


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "convert", help="one frame (PNG, JPEG, EXR, HDR) to environment maps",
        description="Map a webcam frame onto the virtual mirror ball, filter it into diffuse "
                    "and glossy maps, extrapolate the unseen directions, and write the maps "
                    "(EXR), previews (PNG), estimate.json and sheet.png into DIR.")
    p.add_argument("frame", metavar="FRAME", help="the frame: PNG/JPEG (sRGB) or EXR/HDR (linear)")
    p.set_defaults(inputs=("frame",))
    add_camera_arguments(p)
    add_pipeline_arguments(p)
    add_room_arguments(p)
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output folder")
    p.set_defaults(outputs={"out": "folder"}, func=run)


def convert_frame(frame_linear, args: argparse.Namespace, out: Path, extra: dict,
                  notes: bool = False) -> list[Path]:
    """The shared body of `convert` and `demo`: camera and settings from args, then write.
    `notes`: say on stderr when the field of view is assumed or does not fit the frame."""
    camera = camera_from_args(args, frame_linear.shape[1], frame_linear.shape[0], DEFAULT_FOV)
    settings = settings_from_args(args)
    if getattr(args, "register", False):
        from ..room.register import register_camera
        camera = register_camera(room_from_args(args), camera, frame_linear)
    pipeline = Pipeline(camera, settings)
    estimate = pipeline.process(frame_linear)
    if notes:  # once nothing can refuse the input: a refusal is its error line alone
        stated = fov_given(args) or room_camera(args, camera.width, camera.height) is not None
        for note in fov_notes(camera, stated):
            print(f"camlight {args.command}: note: {note}", file=sys.stderr)
    radiance = radiance_map(estimate)
    return write_estimate(estimate, frame_linear, out, {**extra, **replaced_extrapolation(args)},
                          radiance=radiance)


def run(args: argparse.Namespace) -> int:
    settings_from_args(args)  # check every argument before reading anything
    frame = read_frame(args.frame, response=camera_response_from_args(args))  # None: sRGB
    out = Path(args.out)
    paths = convert_frame(frame, args, out, {"source": str(args.frame)}, notes=True)
    print(f"wrote {len(paths)} files to {out}/ (see sheet.png)", file=sys.stderr)
    return 0
