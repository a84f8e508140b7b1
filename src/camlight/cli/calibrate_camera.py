"""`camlight calibrate-camera FRAMES... --board 9x6 --square 25mm -o CAMERA.json`: a webcam's
intrinsics and lens distortion from pictures of a checkerboard (docs/camera.md)."""

from __future__ import annotations

import argparse
import glob
import math
import sys
from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError, UsageError
from ..io import (HDR_EXTENSIONS, LDR_EXTENSIONS, atomic_write_all, camera_document,
                  decode_image, json_text, write_png)

_EPILOG = """\
Print a checkerboard (OpenCV's pattern.png, or any board of squares), count its INNER corners
(a board of 10 x 7 squares has 9 x 6), measure one square, and take 10-20 pictures with the
webcam at the resolution you will use: the whole board in view, tilted up to 45 degrees, in
every part of the frame (its corners too, where the distortion is largest).

Writes CAMERA.json (model, intrinsics, distortion, resolution, fields of view, RMS
reprojection error) and CAMERA.png (the corners found and the residuals), all or nothing.
Then: camlight live --camera CAMERA.json (and convert, capture, serve).
"""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "calibrate-camera", help="a webcam's field of view and lens distortion from pictures "
                                 "of a checkerboard",
        description="Find a checkerboard's inner corners in every picture (OpenCV) and fit the "
                    "camera's focal lengths, principal point and distortion to them "
                    "(cv2.calibrateCamera, or cv2.fisheye.calibrate with --model fisheye).",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("frames", nargs="+", metavar="FRAME",
                   help="pictures of the board (PNG, JPEG; a glob or folder is expanded), all "
                        "of one size, at least 3 in which the board is found")
    p.add_argument("--board", default="9x6", metavar="CxR|charuco:SxS",
                   help="inner corners across x down (default 9x6: a board of 10 x 7 squares), "
                        "or charuco:7x5 for a ChArUco board of 7 x 5 squares (its markers name "
                        "each corner: a view of part of the board counts)")
    p.add_argument("--marker", default=None, metavar="LENGTH",
                   help="ChArUco: the side of one marker (default 0.75 of --square)")
    p.add_argument("--dictionary", default="DICT_4X4_50", metavar="NAME",
                   help="ChArUco: the ArUco dictionary of its markers (default DICT_4X4_50, "
                        "OpenCV's board generator's)")
    p.add_argument("--square", default="25mm", metavar="LENGTH",
                   help="the side of one square, e.g. 25mm, 2.5cm, 1in (default 25mm; it scales "
                        "the poses, not the intrinsics)")
    p.add_argument("--model", choices=("pinhole", "fisheye"), default="pinhole",
                   help="pinhole with OpenCV's radial and tangential distortion (k1, k2, p1, "
                        "p2, k3; default), or OpenCV's fisheye model (k1..k4) for lenses over "
                        "about 120 degrees")
    p.add_argument("--mirrored", action="store_true",
                   help="the pictures are a mirrored (selfie) feed's, as the camera delivers "
                        "them to camlight")
    p.add_argument("-o", "--out", required=True, metavar="CAMERA.json",
                   help="the calibrated camera (JSON)")
    p.add_argument("--picture", metavar="PNG", default=None,
                   help="the corners and residuals (default: beside --out, CAMERA.png)")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary on stderr")
    p.set_defaults(inputs=("frames",), outputs={"out": "file", "picture": "file"}, func=run)


def _expand(items: list[str]) -> list[Path]:
    """The pictures named: files as given, folders' images and globs sorted."""
    out: list[Path] = []
    for item in items:
        path = Path(item)
        if path.is_dir():
            found = sorted(p for p in path.iterdir() if p.suffix.lower() in LDR_EXTENSIONS)
            if not found:
                raise InputError(f"{path}: no pictures (PNG, JPEG, ...) in this folder")
            out += found
        elif any(ch in item for ch in "*?[") and not path.exists():
            found = sorted(Path(p) for p in glob.glob(item))
            if not found:
                raise InputError(f"{item}: no file matches")
            out += found
        else:
            out.append(path)
    return out


def _read(path: Path) -> np.ndarray:
    """An 8-bit picture as RGB codes (H, W, 3) uint8."""
    if path.suffix.lower() in HDR_EXTENSIONS:
        raise InputError(f"{path}: a linear HDR image; calibrate from the camera's own 8-bit "
                         "pictures (PNG, JPEG)")
    img = decode_image(path, cv2.IMREAD_COLOR)
    if img.dtype != np.uint8:
        raise InputError(f"{path}: a {img.dtype} image; calibration takes 8-bit pictures")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def _squares(text: str) -> tuple[int, int]:
    """'7x5' -> (7, 5): a ChArUco board's squares across and down."""
    try:
        sx, sy = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"--board: expected charuco:SxS such as charuco:7x5, got "
                         f"'charuco:{text}'") from None
    return sx, sy


def run(args: argparse.Namespace) -> int:
    from ..calibration import calibrate_camera, parse_square
    from ..render.figures import calibration_figure

    out, picture = _output_paths(args)
    square_m = parse_square(args.square)
    board, shape = _board(args, square_m)
    paths = _expand(args.frames)
    images = _pictures(paths)
    model = "opencv" if args.model == "pinhole" else "fisheye"
    cal = calibrate_camera(images, board, square_m, model=model, mirrored=args.mirrored,
                           names=[p.name for p in paths])
    cam = cal.camera
    doc = camera_document(cam, rms_px=cal.rms_px, source="calibrate-camera",
                          board=shape,
                          views_used=[paths[i].name for i in cal.views],
                          views_skipped={paths[i].name: why for i, why in cal.skipped.items()},
                          view_rms_px=[round(v, 4) for v in cal.view_rms_px])
    title = (f"{cam.width}x{cam.height} {args.model}: fx {cam.fx:.1f} fy {cam.fy:.1f} cx "
             f"{cam.cx:.1f} cy {cam.cy:.1f}; RMS {cal.rms_px:.3f} px over {len(cal.views)} views")
    figure = calibration_figure([images[i] for i in cal.views], cal.detected, cal.projected,
                                [f"{paths[i].name}: {r:.3f} px" for i, r in
                                 zip(cal.views, cal.view_rms_px)], title)
    text = json_text(doc, out)
    atomic_write_all([(out, lambda tmp: Path(tmp).write_text(text + "\n")),
                      (picture, lambda tmp: write_png(tmp, figure, atomic=False))])
    if not args.quiet:
        _say_done(cal, doc, len(paths), out, picture)
    return 0


def _output_paths(args: argparse.Namespace) -> tuple[Path, Path]:
    """--out (a .json) and --picture (a .png, default beside --out), checked."""
    out = Path(args.out)
    if out.suffix.lower() != ".json":
        raise UsageError(f"--out {out}: expected a .json file name")
    picture = Path(args.picture) if args.picture else out.with_suffix(".png")
    if picture.suffix.lower() != ".png":
        raise UsageError(f"--picture {picture}: expected a .png file name")
    if args.picture is None:  # the default path was not checked with the declared outputs
        from ..io import check_writable
        check_writable(picture, "file")
    return out, picture


def _board(args: argparse.Namespace, square_m: float):
    """The board of --board (a checkerboard's inner corners or a ChArUco board) and its
    description for CAMERA.json."""
    from ..calibration import parse_board, parse_square

    if args.board.lower().startswith("charuco:"):
        from ..calibration import Charuco
        squares = _squares(args.board.split(":", 1)[1])
        marker_m = parse_square(args.marker) if args.marker else 0.75 * square_m
        board = Charuco(squares, square_m, marker_m, args.dictionary)
        return board, {"charuco_squares": list(squares), "square_m": square_m,
                       "marker_m": marker_m, "dictionary": args.dictionary}
    if args.marker is not None:
        raise UsageError("--marker: only a ChArUco board has markers (--board charuco:7x5)")
    board = parse_board(args.board)
    return board, {"inner_corners": list(board), "square_m": square_m}


def _pictures(paths: list[Path]) -> list:
    """The pictures read, all of one size (InputError listing the sizes otherwise)."""
    images = [_read(p) for p in paths]
    sizes = {img.shape[:2] for img in images}
    if len(sizes) > 1:
        listed = ", ".join(f"{p.name} {img.shape[1]}x{img.shape[0]}"
                           for p, img in list(zip(paths, images))[:6])
        more = ", ..." if len(paths) > 6 else ""
        raise InputError(f"the pictures differ in size ({listed}{more}): calibrate one "
                         "resolution at a time")
    return images


def _say_done(cal, doc: dict, n_pictures: int, out: Path, picture: Path) -> None:
    cam = cal.camera
    seen = doc["fov_seen_deg"]
    k = ", ".join(f"{n} {v:.4g}" for n, v in zip(cam.lens.coeff_names,
                                                  cam.distortion_coefficients))
    skipped = f" ({len(cal.skipped)} without the board)" if cal.skipped else ""
    print(f"camlight calibrate-camera: {len(cal.views)} of {n_pictures} pictures used"
          f"{skipped}; RMS reprojection error {cal.rms_px:.3f} px; fx {cam.fx:.2f} fy "
          f"{cam.fy:.2f} cx {cam.cx:.2f} cy {cam.cy:.2f}; {k}; field of view "
          f"{seen['x']:.2f} x {seen['y']:.2f} deg ({seen['diagonal']:.2f} diagonal; "
          f"--fov {math.degrees(cam.fov_x_rad):.2f}x{math.degrees(cam.fov_y_rad):.2f} for "
          f"the undistorted model); wrote {out} and {picture}", file=sys.stderr)

