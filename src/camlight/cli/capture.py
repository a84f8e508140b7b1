"""`camlight capture --source SRC --out ROOM.exr`: sweep the webcam once, keep the whole room
(docs/room-capture.md)."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from ..camera import CAMERA_MODELS
from ..errors import UsageError
from . import finite_float, positive_int
from ._progress import ProgressLine
from ._common import (add_fov_arguments, camera_file_from_args, camera_response_from_args,
                      source_camera)

_EPILOG = """\
How to sweep: hold the webcam at the display (the first frame is the home pose, where it will
sit), then turn slowly left and right while nodding up to the ceiling and down, and come back
home; 10-30 s. Pivot about the lens, do not walk.

Without --fov the camera's focal lengths and lens distortion are found from the sweep itself
(--self-calibrate with --fov or --camera starts from the given values), and without --camera
its response curve too, from the same directions seen at different exposures (a --bracket
gives it known exposure ratios): docs/camera.md.

Writes ROOM.exr (lat-long, linear, the home pose's world frame, the home frame's exposure),
ROOM.json (camera, per-frame rotation and gain, frames used/skipped, coverage) and
ROOM.coverage.png (white: seen), all or nothing. Then: camlight live --room ROOM.exr.
"""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "capture", help="sweep the webcam around the room once: a full-sphere HDR room map",
        description="Register every frame of a sweep (rotation from the video alone), merge "
                    "the frames into an HDR lat-long room map despite the auto exposure, and "
                    "fill what was never seen with the learned prior.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--source", "-s", help="camera index, video, stream URL, image glob or "
                   "sim:PANORAMA (default: the config file's)")
    p.add_argument("--config", type=Path, help="camera config file (TOML), as for live")
    add_fov_arguments(p, "full field of view in degrees, HxV (default: found from the sweep "
                         "itself, docs/camera.md)")
    p.add_argument("--mirrored", action=argparse.BooleanOptionalAction, default=None,
                   help="the feed is mirrored (a selfie view)")
    p.add_argument("--projection", choices=CAMERA_MODELS, default=None,
                   help="camera model (default pinhole)")
    p.add_argument("--resolution", help="camera resolution to ask for, WxH")
    p.add_argument("--fps", type=finite_float, help="camera frame rate to ask for")
    p.add_argument("--seconds", type=finite_float, default=None, metavar="S",
                   help="stop after S seconds of the source's time (default: until it ends, "
                        "or 30 s for a camera)")
    p.add_argument("--frames", type=positive_int, default=None, metavar="N",
                   help="stop after N frames")
    p.add_argument("--rows", type=positive_int, default=128,
                   help="rows of the lat-long room map (default 128: 256x128, 1.4 deg a pixel)")
    p.add_argument("--clipped", choices=("raise", "profile", "floor"), default=None,
                   help="lights clipped in every frame: raise them from their floors by the "
                        "learned highlight model (default), by their own measured profile "
                        "(fitted to no room; the default with --bracket, whose residue the "
                        "model was not fitted on), or keep the floors (a lower bound)")
    p.add_argument("--bracket", default=None, metavar="auto|EV,EV,...",
                   help="a bracketed sweep: the camera's exposure alternates frame by frame "
                        "with darker stops, so lights that clip are measured where a darker "
                        "frame unclips them; auto chooses the stops from what clips, down to "
                        "the camera's shortest exposure. A recorded video or image sequence "
                        "takes the stops it was recorded with (0, then each darker stop in "
                        "turn between frames at 0)")
    p.add_argument("--preview", action="store_true",
                   help="show the frame and the room map filling in (needs camlight[gl])")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress line")
    p.add_argument("--out", "-o", required=True, metavar="ROOM.exr",
                   help="the room map; ROOM.json and ROOM.coverage.png go beside it")
    p.add_argument("--self-calibrate", action=argparse.BooleanOptionalAction, default=None,
                   help="find the focal lengths and the radial distortion k1 from the sweep "
                        "itself, starting from --fov/--fov-diagonal/--camera where given "
                        "(default: on without them, off with them; the sweep's frames are held "
                        "in memory until the end)")
    p.add_argument("--response", choices=("fit", "srgb"), default=None,
                   help="how the frames' codes are decoded: by the response curve fitted from "
                        "the sweep itself (fit, the default without --camera; sRGB, with a "
                        "note, where the exposure hardly changed) or as sRGB; with --camera "
                        "the file's curve is used as is (sRGB where it records none)")
    p.add_argument("--write-camera", metavar="CAMERA.json", default=None,
                   help="also write the camera the capture used (found from the sweep, or "
                        "the one given) as CAMERA.json, for live --camera")
    p.set_defaults(inputs=("camera",))
    p.set_defaults(outputs={"out": "file", "write_camera": "file"}, func=run, widen=None,
                   yaw=None, pitch=None,
                   exposure_lock=None, sim_turn=10.0, sim_noise=0.0, seed=None)


def _frames(source, limit_s: float | None, limit_n: int | None, codes_from_linear,
            bracket=None, control: bool = False, evs: list | None = None):
    """8-bit codes of the source's frames until it ends or a limit is reached. With a
    `bracket` (camlight.room.capture.SweepBracket) each frame's EV is appended to `evs`:
    asked of the source first where it takes exposure control (`control`), else the
    recording's pattern."""
    first = None
    n = 0
    while True:
        ev = bracket.next_ev() if bracket is not None else 0.0
        if control and not source.set_exposure_ev(ev):
            from ..sources import SourceLostError
            raise SourceLostError(f"{source.describe()} refused exposure {ev:g} EV in the "
                                  f"middle of the sweep; nothing written")
        frame = source.read()
        if frame is None:
            return
        if first is None:
            first = frame.time_s
        if limit_s is not None and frame.time_s - first > limit_s:
            return
        codes = codes_from_linear(frame.linear)
        if bracket is not None:
            got = frame.exposure_ev if control and frame.exposure_ev is not None else ev
            bracket.observe(codes, got)
            evs.append(got)
        yield codes
        n += 1
        if limit_n is not None and n >= limit_n:
            return


def _highlights(clipped: str):
    """capture_room's ``highlights`` for --clipped."""
    if clipped == "profile":
        from ..room.highlights import ProfileEstimate
        return ProfileEstimate()
    return clipped == "raise"


def _bracket(source, stops, say):
    """(SweepBracket or None, whether the source takes exposure control) for --bracket."""
    from ..bracketing import no_exposure_control, white_balance_kept
    from ..room.capture import SweepBracket

    if source.recorded:
        if stops == "auto":
            raise UsageError(f"--bracket auto chooses the stops as the camera turns; "
                             f"{source.describe()} is a recording: give the stops it was "
                             "recorded with, e.g. --bracket 0,-3,-6")
        say(f"bracketed recording: frames alternate EV 0 with "
            f"{', '.join(f'{e:g}' for e in stops[1:])} EV in turn")
        return SweepBracket(stops), False
    if not source.set_exposure_ev(0.0):
        say(no_exposure_control(source, "the sweep goes on in LDR, without bracketing"))
        return None, False
    which = "auto" if stops == "auto" else ",".join(f"{e:g}" for e in stops)
    say(f"bracketed sweep ({which}): {source.exposure_control}")
    if source.hold_white_balance() is False:
        say(white_balance_kept(source))
    return SweepBracket(stops), True


def _self_calibrated(frames: list, evs, camera, stated: bool, say):
    """(camera, SelfCalibration or None, the reference frames' matches) after calibrating
    from the sweep's frames (`evs` their EVs, None for an LDR sweep) by their
    `calibration_matches`; the vignetting is measured on the reference (EV 0) frames' own.
    A sweep too poor to calibrate keeps `camera`, with a note."""
    from dataclasses import replace

    from ..errors import InputError
    from ..room.selfcal import (calibration_matches, estimate_vignetting, self_calibrate,
                                track_matches)

    home = frames if evs is None else [c for c, ev in zip(frames, evs) if ev == 0]
    say(f"calibrating the camera from the sweep's {len(frames)} frames")
    home_matches = track_matches(home)
    try:
        found = self_calibrate(None, camera, fov_given=stated,
                               matches=calibration_matches(frames, evs, home_matches))
    except InputError as exc:
        say(f"self-calibration: {exc}; keeping {math.degrees(camera.fov_x_rad):.1f}x"
            f"{math.degrees(camera.fov_y_rad):.1f} deg")
        return camera, None, home_matches
    cam = replace(found.camera, mirrored=camera.mirrored)
    try:  # measured and recorded (ROOM.json), not divided out of the frames
        vignetting = estimate_vignetting(home, home_matches, cam)
        found.extra["vignetting"] = {"w1": round(vignetting.w1, 5), "w2": round(vignetting.w2, 5),
                                     "corner_falloff": round(vignetting.corner_falloff, 4),
                                     "points": vignetting.points}
    except InputError:
        pass
    k = ", ".join(f"{n} {v:+.4f}" for n, v in zip(cam.lens.coeff_names,
                                                    cam.distortion_coefficients) if v)
    seen = [math.degrees(a) for a in cam.apertures_seen()]
    say(f"self-calibration: fx {cam.fx:.1f} fy {cam.fy:.1f} px ({math.degrees(cam.fov_x_rad):.2f}"
        f"x{math.degrees(cam.fov_y_rad):.2f} deg undistorted, {seen[0]:.2f}x{seen[1]:.2f} seen)"
        f"{'; ' + k if k else ''}; reprojection {found.rms_px:.2f} px RMS (from "
        f"{found.rms_start_px:.2f}), {found.median_px:.2f} median, over {found.points} points in "
        f"{found.pairs} frame pairs")
    return cam, found, home_matches


def _fitted_response(frames, camera, evs, matches, say):
    """(ResponseCurve or None (sRGB), ResponseFit or None) from the sweep's frames, with a
    line saying what was found or why sRGB is kept."""
    from ..errors import InputError
    from ..response import ResponseCurve
    from ..room.selfcal import response_from_sweep

    try:
        fit = response_from_sweep(frames, camera, exposure_ev=evs, matches=matches)
    except InputError as exc:
        say(f"response curve: {exc}")
        return None, None
    mid = float(fit.curve.table()[128])
    srgb = float(ResponseCurve().table()[128])
    how = f"{fit.known_pairs} at known stops" if fit.known_pairs else \
        "at unknown exposure ratios: its exponent taken from sRGB's"
    say(f"response curve: {fit.curve.describe()} fitted over {fit.pairs + fit.known_pairs} "
        f"frame pairs ({how}); code 128 decodes to {mid:.3f} of white (sRGB: {srgb:.3f})")
    return fit.curve, fit


def run(args: argparse.Namespace) -> int:
    from ..room.capture import parse_bracket
    from ..sources import DEFAULT_FOV_DEG, open_source

    out = Path(args.out)
    spec, options = _checked_source(args, out)
    given_curve = camera_response_from_args(args)
    fit_response = args.response == "fit" or (args.response is None and args.camera is None)
    stated = options.fov_deg is not None or args.fov_diagonal is not None or \
        args.camera is not None
    if args.self_calibrate is None:  # a stated camera is kept unless asked to refine it
        args.self_calibrate = not stated
    notes = _Notes(args.quiet, sys.stderr)
    fov = f"{DEFAULT_FOV_DEG[0]:g}x{DEFAULT_FOV_DEG[1]:g} deg"
    if not stated:
        notes.say(f"no --fov given: finding the camera from the sweep itself (from {fov}, a "
                  "common webcam's)" if args.self_calibrate else
                  f"no --fov given: assuming {fov}, a common webcam's")
    stops = parse_bracket(args.bracket) if args.bracket is not None else None
    source = open_source(spec, options)
    capture = _CaptureRun(args, notes)
    try:
        room = capture.sweep(source, stops, options, given_curve, fit_response, stated)
    finally:
        capture.close(source)
    paths = _write_room(args, out, room, capture.selfcal, capture.response_fit)
    _report(notes, room.info, capture.clipped, capture.started, paths)
    return 0


def _checked_source(args: argparse.Namespace, out: Path):
    """(the source's spec, its SourceOptions) once the arguments are checked (UsageError for
    a wrong one), in the order their mistakes are reported."""
    from ..sources import load_config
    from .live import _source_options

    if out.suffix.lower() != ".exr":
        raise UsageError(f"--out: a room map is written as .exr, got {out}")
    if args.seconds is not None and not args.seconds > 0:
        raise UsageError(f"--seconds: expected a duration > 0, got {args.seconds:g}")
    config = load_config(args.config)
    spec = args.source if args.source is not None else config.get("source")
    if spec is None:
        raise UsageError("--source is required (a camera index, a video, an image glob or "
                         "sim:PANORAMA), or set `source` in the config file")
    if args.write_camera is not None and Path(args.write_camera).suffix.lower() != ".json":
        raise UsageError(f"--write-camera {args.write_camera}: expected a .json file name")
    options = _source_options(args, config)
    camera_file_from_args(args)  # an unusable CAMERA.json: one line before the source opens
    if args.response is not None and args.camera is not None:
        raise UsageError("--response: --camera's CAMERA.json gives the response curve (sRGB "
                         "where it records none); give one of them")
    return spec, options


class _Notes:
    """The capture's notes on stderr. They wait for the first frame (`begin`): a run refused
    before it (a bad file, no camera, an impossible option) prints its one error line and
    nothing else."""

    def __init__(self, quiet: bool, err):
        self.quiet = quiet
        self.err = err
        self.held: list[str] = []
        self.begun = False

    def say(self, text: str) -> None:
        """One note, printed now or held until `begin` (none with --quiet)."""
        if not self.quiet:
            line = f"camlight capture: {text}"
            if self.begun:
                print(line, file=self.err)
            else:
                self.held.append(line)

    def begin(self) -> None:
        """The first frame came: the notes held so far are printed, and the next ones as
        they come."""
        if not self.begun:
            self.begun = True
            for line in self.held:
                print(line, file=self.err)


class _CaptureRun:
    """One `camlight capture` once its source is open: the sweep read, the camera and its
    response found where asked, the frames merged into the room map with a progress line
    (and the --preview window)."""

    def __init__(self, args: argparse.Namespace, notes: _Notes):
        self.args = args
        self.notes = notes
        self.line = ProgressLine(notes.err)
        self.preview = None
        self.selfcal = None
        self.response_fit = None
        self.clipped = None
        self.started = None

    def sweep(self, source, stops, options, given_curve, fit_response: bool, stated: bool):
        """The RoomMap of the source's sweep."""
        from ..room.capture import capture_room, codes_from_linear
        from .live import _preview_window

        args, say = self.args, self.notes.say
        bracket, control = None, False
        if stops is not None:
            bracket, control = _bracket(source, stops, say)
        self.clipped = args.clipped or ("profile" if bracket is not None else "raise")
        camera = source_camera(args, options, source.width, source.height)
        limit_s = args.seconds
        if limit_s is None and args.frames is None and not source.finite:
            limit_s = 30.0
        self.preview = _preview_window() if args.preview else None
        say(f"{source.describe()}: {source.width}x{source.height}; sweep slowly left and right "
            "while nodding up and down, then come back home")
        self.started = time.perf_counter()
        evs: list[float] = []
        frames = _frames(source, limit_s, args.frames, codes_from_linear, bracket, control,
                         evs)
        if args.self_calibrate or fit_response:
            frames = list(frames)  # the bracket's EVs are known once every frame is read
            camera, curve = self._calibrated(frames, evs if bracket is not None else None,
                                             camera, stated, given_curve, fit_response)
        else:
            curve = given_curve
        room = capture_room(frames, camera, rows=args.rows, progress=self.progress,
                            highlights=_highlights(self.clipped),
                            exposure_ev=evs if bracket is not None else None, response=curve)
        self.notes.begin()
        return room

    def _calibrated(self, frames: list, evs, camera, stated: bool, given_curve,
                    fit_response: bool):
        """(camera, response curve) of the sweep's frames (`evs` their EVs, None for an LDR
        sweep): found from the frames themselves where asked (--self-calibrate, --response
        fit), else those given."""
        say = self.notes.say
        home_matches = None
        if self.args.self_calibrate:
            camera, self.selfcal, home_matches = _self_calibrated(frames, evs, camera, stated,
                                                                  say)
        curve = given_curve
        if fit_response:
            curve, self.response_fit = _fitted_response(frames, camera, evs, home_matches, say)
        return camera, curve

    def progress(self, p, acc) -> None:
        """capture_room's progress: the preview updated, the progress line redrawn."""
        self.notes.begin()
        if self.preview is not None:
            from ..colour import auto_exposure, to_preview
            rad = acc.merge.radiance
            self.preview.update(None, angular_map=to_preview(rad, auto_exposure(rad, 0.3)))
            self.preview.set_status(f"{100 * p.coverage_sphere:.0f}% of the sphere")
            if self.preview.poll() is None:
                raise KeyboardInterrupt
        if not self.args.quiet:  # redrawn on a terminal, whole lines in a log (_progress)
            self.line.show(f"camlight capture: frame {p.frame}, registered {p.registered}, "
                           f"skipped {p.skipped}; seen {100 * p.coverage_sphere:4.1f}% of the "
                           f"sphere, {100 * p.coverage_view_diffuse:4.1f}% of the view's "
                           "diffuse weight", force=p.status == "skipped" and self.line.tty)

    def close(self, source) -> None:
        """The progress line ended, the source and the preview closed."""
        if not self.args.quiet and self.notes.begun:
            self.line.end()
        source.close()
        if self.preview is not None:
            self.preview.close()


def _write_room(args: argparse.Namespace, out: Path, room, selfcal, response_fit) -> list:
    """The room map and its files written (and --write-camera's CAMERA.json), all or
    nothing; the paths written."""
    if selfcal is not None:
        room.info["self_calibration"] = selfcal.to_dict()
    if response_fit is not None:
        room.info["response_fit"] = response_fit.to_dict()
    if args.write_camera is not None:
        from ..io import camera_document, json_text, write_json
        doc = camera_document(room.camera, rms_px=None if selfcal is None else selfcal.rms_px,
                              source="self-calibration" if selfcal is not None else "given",
                              response=room.info["response"])
        json_text(doc, args.write_camera)  # a value JSON cannot hold: refused before writing
    paths = room.save(out)
    if args.write_camera is not None:
        paths = [*paths, write_json(args.write_camera, doc)]
    return paths


def _report(notes: _Notes, info: dict, clipped: str, started: float, paths: list) -> None:
    """The closing notes: the lights raised, the frames registered, the coverage, the files."""
    lights = info.get("clipped_lights", [])
    if lights:
        lo, hi = min(r["gain"] for r in lights), max(r["gain"] for r in lights)
        gains = f"{lo:.3g}x" if f"{lo:.3g}" == f"{hi:.3g}" else f"{lo:.3g}-{hi:.3g}x"
        how = " (their measured profiles)" if clipped == "profile" else ""
        notes.say(f"{len(lights)} light{'s' if len(lights) != 1 else ''} clipped in every "
                  f"frame, raised from {'their floors' if len(lights) != 1 else 'its floor'} "
                  f"by {gains}{how} (--clipped floor keeps the floors)")
    notes.say(f"{info['frames_used']} of {info['frames']} frames registered "
              f"({info['frames_skipped']} skipped, {info['loop_closures']} loop closures) in "
              f"{time.perf_counter() - started:.1f} s; seen {100 * info['coverage_sphere']:.1f}% "
              f"of the sphere, {100 * info['coverage_view_diffuse']:.1f}% of the view's diffuse "
              f"weight; wrote {', '.join(str(p) for p in paths)}")
