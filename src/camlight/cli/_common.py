"""Arguments shared by the commands that run the pipeline (convert, demo, live)."""

from __future__ import annotations

import argparse
import math

from ..camera import CAMERA_MODELS, Camera, apertures_from_diagonal, parse_fov
from ..errors import UsageError
from ..extrapolation import EXTRAPOLATIONS, FILLS, Extrapolation, parse_extrapolation
from ..filtering import FILTERS
from ..pipeline import Settings
from . import finite_float, positive_int, seed_int, size_int

__all__ = ["add_camera_arguments", "add_fov_arguments", "add_fov_diagonal_argument",
           "add_pipeline_arguments", "add_room_arguments", "camera_file_from_args",
           "camera_response_from_args",
           "camera_from_args", "extrapolation_choices", "extrapolation_from_args",
           "room_camera", "source_camera", "fov_deg_from_diagonal", "fov_given", "fov_notes",
           "replaced_extrapolation", "room_from_args", "settings_from_args"]


#: the field of view assumed, with a note, when none is given
DEFAULT_FOV = "62x48"


def add_camera_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("camera")
    add_fov_arguments(g, "full horizontal x vertical field of view in degrees "
                         f"(default {DEFAULT_FOV}, a common webcam, with a note)")
    g.add_argument("--mirrored", action="store_true",
                   help="the feed is mirrored (selfie preview): image right is the user's right")
    g.add_argument("--projection", choices=CAMERA_MODELS, default="pinhole",
                   help="camera model (default pinhole; equidistant for widening)")
    g.add_argument("--widen", type=finite_float, default=1.0, metavar="W",
                   help="widen the aperture artificially by W (paper section 6.4; default 1)")
    g.add_argument("--yaw", type=finite_float, default=0.0, metavar="DEG",
                   help="camera yaw in degrees, positive turns toward +x (default 0)")
    g.add_argument("--pitch", type=finite_float, default=0.0, metavar="DEG",
                   help="camera pitch in degrees, positive looks up (default 0)")


def add_fov_arguments(group, fov_help: str) -> None:
    """The three ways to state a camera's field of view, one at most (every command that
    takes --fov): --fov HxV, --fov-diagonal D, --camera CAMERA.json (docs/camera.md)."""
    fov = group.add_mutually_exclusive_group()
    fov.add_argument("--fov", default=None, metavar="HxV", help=fov_help)
    add_fov_diagonal_argument(fov)
    fov.add_argument("--camera", default=None, metavar="CAMERA.json",
                     help="instead of --fov: a calibrated camera (camlight calibrate-camera, "
                          "or capture --write-camera): its lens model, intrinsics and "
                          "distortion, for frames of its resolution")


def camera_file_from_args(args: argparse.Namespace) -> Camera | None:
    """The --camera CAMERA.json's camera (read once per run), or None."""
    path = getattr(args, "camera", None)
    if path is None:
        return None
    cam = getattr(args, "_camera_file", None)
    if cam is None:
        from ..io import read_camera
        from ..response import camera_response
        cam = read_camera(path)
        # its response curve is checked with it, whichever command reads the file
        args._camera_response = camera_response(path)
        args._camera_file = cam
    return cam


def camera_response_from_args(args: argparse.Namespace):
    """The --camera CAMERA.json's response curve (camlight.response.ResponseCurve), or None
    without --camera or where the file records none (written before curves were: sRGB)."""
    if camera_file_from_args(args) is None:
        return None
    return args._camera_response


def room_camera(args: argparse.Namespace, width: int, height: int) -> Camera | None:
    """The camera a --room was captured with (its lens: a self-calibrated one included), for
    a command given no field of view, when its frames have the room camera's size; else None.
    """
    if getattr(args, "room", None) is None or fov_given(args):
        return None
    cam = room_from_args(args).camera
    return cam if (cam.width, cam.height) == (int(width), int(height)) else None


def source_camera(args: argparse.Namespace, options, width: int, height: int) -> Camera:
    """The camera of a live source (live, capture, serve): `options` (a
    `sources.SourceOptions`) with --fov-diagonal split by the frame's aspect, or --camera's
    calibration, applied; with none of them nor a field of view in the config, the --room's
    own camera where the frames fit it."""
    from dataclasses import replace
    calibrated = camera_file_from_args(args)
    if calibrated is not None:
        options = replace(options, calibrated=calibrated, calibrated_path=str(args.camera))
    elif getattr(args, "fov_diagonal", None) is not None:
        options = replace(options, fov_deg=fov_deg_from_diagonal(
            args.fov_diagonal, width, height, options.projection))
    elif options.fov_deg is None:
        room = room_camera(args, width, height)
        if room is not None:
            options = replace(options, calibrated=room,
                              calibrated_path=f"the camera of {args.room}")
    return options.camera(width, height)


def add_fov_diagonal_argument(group) -> None:
    """--fov-diagonal D: the one figure printed on webcam boxes."""
    group.add_argument("--fov-diagonal", type=finite_float, default=None, metavar="D",
                       help="instead of --fov: the full diagonal field of view in degrees, the "
                            "figure on webcam boxes; the frame's aspect gives the two apertures")


def fov_deg_from_diagonal(diagonal_deg: float, width: int, height: int,
                          model: str = "pinhole") -> tuple[float, float]:
    """(horizontal, vertical) full apertures in degrees from --fov-diagonal and the frame."""
    lens = CAMERA_MODELS[model]
    if not (math.isfinite(diagonal_deg) and 0 < math.radians(diagonal_deg) < lens.max_aperture):
        raise UsageError(f"--fov-diagonal: expected degrees in (0, "
                         f"{round(math.degrees(lens.max_aperture))}) for a {model} camera, got "
                         f"{diagonal_deg:g}")
    fov_x, fov_y = apertures_from_diagonal(math.radians(diagonal_deg), width, height, model)
    return math.degrees(fov_x), math.degrees(fov_y)


def add_pipeline_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("pipeline")
    default = Settings()
    g.add_argument("--filter", choices=sorted(FILTERS), default=default.filter,
                   help=f"filtering method (default {default.filter}): " + "; ".join(
                       f"{name}: {FILTERS[name].summary}" for name in sorted(FILTERS)))
    g.add_argument("--extrapolation", default=str(default.extrapolation),
                   metavar="MODE", help="how to fill unseen directions: "
                   f"{extrapolation_choices()} (default {default.extrapolation})")
    g.add_argument("--samples", type=positive_int, default=default.samples,
                   help=f"Monte Carlo samples per pixel and lobe (default {default.samples})")
    g.add_argument("--size", type=size_int, default=default.output_size,
                   help=f"side of the filtered angular maps (default {default.output_size})")
    g.add_argument("--angular-size", type=size_int, default=default.angular_size,
                   help=f"side of the virtual mirror ball map (default {default.angular_size})")
    g.add_argument("--exponent", type=finite_float, default=default.glossy_exponent,
                   help=f"Phong exponent of the glossy lobe (default {default.glossy_exponent:g})")
    g.add_argument("--seed", type=seed_int, default=None,
                   help="seed of the Monte Carlo directions (default: fresh every run)")
    g.add_argument("--no-cache", action="store_true",
                   help="build the fast filter for this camera afresh, reading and writing no "
                        "disk cache (default: kept in the user cache folder, or "
                        "$CAMLIGHT_CACHE_DIR; docs/layout.md)")


def add_room_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("room (docs/room-capture.md)")
    g.add_argument("--room", metavar="ROOM.exr", default=None,
                   help="a room made by 'camlight capture': the camera's window plus the room "
                        "map light the scene (instead of --extrapolation)")
    g.add_argument("--register", action="store_true",
                   help="with --room: find the camera's rotation against the room map from the "
                        "first frame (default: the home pose the sweep started from)")


def room_from_args(args: argparse.Namespace):
    """The --room map (loaded once per run), or None; --register without it is refused."""
    if getattr(args, "room", None) is None:
        if getattr(args, "register", False):
            raise UsageError("--register needs --room ROOM.exr")
        return None
    room = getattr(args, "_room_map", None)
    if room is None:
        from ..room.roommap import RoomMap
        room = RoomMap.load(args.room)
        args._room_map = room
    return room


def extrapolation_choices() -> str:
    """Every extrapolation mode as --help lists it: 'average, border, constant:R,G,B, ...'."""
    return ", ".join(f"{m}:{FILLS[m].parameter}" if FILLS[m].parameter else m
                     for m in EXTRAPOLATIONS)


def camera_from_args(args: argparse.Namespace, width: int, height: int,
                     default_fov: str | None = None) -> Camera:
    """The camera of `args`: --camera's calibration, --fov-diagonal split by the frame's
    aspect, else --fov, else `default_fov` if given (the caller says so with `fov_notes`)."""
    calibrated = camera_file_from_args(args)
    what = str(args.camera)
    if calibrated is None and default_fov is not None:
        calibrated = room_camera(args, width, height)
        what = f"the camera of {getattr(args, 'room', None)}"
    if calibrated is not None:
        from dataclasses import replace
        cam = calibrated.check_frames(width, height, what)
        return replace(cam, mirrored=cam.mirrored or args.mirrored, widen=args.widen,
                       yaw_rad=math.radians(args.yaw), pitch_rad=math.radians(args.pitch))
    if getattr(args, "fov_diagonal", None) is not None:
        fov_x, fov_y = fov_deg_from_diagonal(args.fov_diagonal, width, height, args.projection)
        return Camera.from_degrees(width, height, fov_x, fov_y, model=args.projection,
                                   mirrored=args.mirrored, widen=args.widen, yaw_deg=args.yaw,
                                   pitch_deg=args.pitch)
    text = args.fov if args.fov is not None else default_fov
    if text is None:
        raise UsageError("--fov is required for this source (e.g. --fov 62x48)")
    fov_x, fov_y = parse_fov(text)
    if not (math.isfinite(fov_x) and math.isfinite(fov_y)):
        raise UsageError(f"--fov: expected finite degrees, got {text!r}")
    return Camera.from_degrees(width, height, fov_x, fov_y, model=args.projection,
                               mirrored=args.mirrored, widen=args.widen, yaw_deg=args.yaw,
                               pitch_deg=args.pitch)


def fov_given(args: argparse.Namespace) -> bool:
    """Whether the user gave the field of view (--fov, --fov-diagonal or --camera)."""
    return args.fov is not None or getattr(args, "fov_diagonal", None) is not None or \
        getattr(args, "camera", None) is not None


def fov_notes(camera: Camera, fov_given: bool, where: str = "") -> list[str]:
    """Notes on a field of view that is likely wrong for the frame: assumed (no --fov), or of
    another shape than the frame (a 16:9 frame taken with a 4:3 webcam's apertures, a 2:1
    panorama taken for a webcam frame). Square pixels: a pinhole camera's frame has the aspect
    tan(fov_x / 2) / tan(fov_y / 2); an equidistant one fov_x / fov_y."""
    notes = []
    fx, fy = camera.fov_x_rad, camera.fov_y_rad
    fov = f"{math.degrees(fx):g}x{math.degrees(fy):g}"
    if not fov_given:
        notes.append(f"no --fov given{where}: assuming {fov} deg, a common webcam's; see "
                     "docs/live.md for yours")
    aspect = camera.width / camera.height
    fov_aspect = camera.lens.scale(fx) / camera.lens.scale(fy)
    if abs(aspect - 2.0) < 0.02 and camera.width >= 256:
        notes.append(f"the frame is {camera.width}x{camera.height}, 2:1 like a lat-long "
                     "panorama; convert takes a webcam frame (for a panorama: camlight "
                     "convert-map, or live --source sim:PANORAMA)")
    elif abs(math.log(aspect / fov_aspect)) > math.log(1.1):
        notes.append(f"the frame is {camera.width}x{camera.height} ({aspect:.2f}:1) but the "
                     f"field of view {fov} deg is {fov_aspect:.2f}:1; give the apertures of "
                     "this camera and mode with --fov HxV")
    return notes


def extrapolation_from_args(args: argparse.Namespace) -> Extrapolation:
    """The fill of the unseen: --room's (the room fill with the map as its option: the one
    way a room is chosen), else --extrapolation's mode (checked either way)."""
    mode = parse_extrapolation(args.extrapolation)
    room = room_from_args(args)
    return mode if room is None else Extrapolation("room", {"room": room})


def replaced_extrapolation(args: argparse.Namespace) -> dict:
    """estimate.json's top-level ``extrapolation`` under --room: the --extrapolation mode the
    room replaces, as convert and live have always recorded it there (its ``settings`` say
    ``room``); {} without --room."""
    if getattr(args, "room", None) is None:
        return {}
    return {"extrapolation": str(parse_extrapolation(args.extrapolation))}


def settings_from_args(args: argparse.Namespace) -> Settings:
    return Settings(angular_size=args.angular_size, output_size=args.size, filter=args.filter,
                    samples=args.samples, glossy_exponent=args.exponent,
                    extrapolation=extrapolation_from_args(args), seed=args.seed)
