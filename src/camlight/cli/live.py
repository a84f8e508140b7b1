"""`camlight live`: lighting from every frame of a camera, video, image sequence or simulation."""

from __future__ import annotations

import argparse
import math
import signal
import time
from pathlib import Path

from ..camera import CAMERA_MODELS
from ..errors import CamlightError, UsageError
from . import error_stream, finite_float, output_path, positive_int
from ._common import add_fov_arguments, add_pipeline_arguments, add_room_arguments, \
    camera_response_from_args, replaced_extrapolation, room_camera, room_from_args, \
    settings_from_args, source_camera

_EPILOG = """\
sources: 0, 1, ... (camera index), rtsp://... (stream), clip.mp4 (video), 'shots/*.png'
(image glob or folder), sim:PANORAMA.exr or sim:demo (simulated webcam turning around a
panorama).

exit codes: 0 done (--frames reached, video ended, preview closed); 1 bad input (unreadable
video, bad config, unwritable DIR); 2 bad usage; 3 camera could not be opened; 4 camera or
stream stopped delivering (last outputs kept); 130 Ctrl-C, 143 SIGTERM (outputs intact).

The camera can be stated once in a config file (TOML; --config, $CAMLIGHT_CONFIG or
~/.config/camlight/camera.toml): source, fov, resolution, fps, mirrored, projection, widen,
exposure_lock, response, bracket. Options on the command line win. More: camlight help live.
"""


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "live", help="lighting from every frame of a camera, video or image sequence",
        description="Estimate the lighting from every frame of a live source: the latest maps "
                    "in DIR (atomically), or one JSON line per frame on stdout.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    src = p.add_argument_group("source")
    src.add_argument("--source", "-s", help="camera index, video, stream URL, image glob or "
                     "sim:PANORAMA (default: the config file's)")
    src.add_argument("--config", type=Path, help="camera config file (TOML)")
    add_fov_arguments(src, "full field of view in degrees, HxV (default 62x48, a common "
                           "webcam; camlight help live lists others)")
    src.add_argument("--mirrored", action=argparse.BooleanOptionalAction, default=None,
                     help="the feed is mirrored (a selfie view)")
    src.add_argument("--projection", choices=CAMERA_MODELS, default=None,
                     help="camera model (default pinhole)")
    src.add_argument("--widen", type=finite_float, default=None,
                     help="widen the field of view by this factor (paper section 6.4)")
    src.add_argument("--yaw", type=finite_float, default=None, metavar="DEG",
                     help="camera yaw in degrees, positive turns toward +x (default 0)")
    src.add_argument("--pitch", type=finite_float, default=None, metavar="DEG",
                     help="camera pitch in degrees, positive looks up (default 0)")
    src.add_argument("--resolution", help="camera resolution to ask for, WxH (the simulated "
                     "webcam's size; default 640x480)")
    src.add_argument("--fps", type=finite_float, help="camera frame rate to ask for; the pace "
                     "of an image sequence or the simulation (default 30)")
    src.add_argument("--exposure-lock", action=argparse.BooleanOptionalAction, default=None,
                     help="turn the camera's auto exposure off (where the backend can)")
    src.add_argument("--loop", action="store_true", help="loop a video file")
    src.add_argument("--bracket", metavar="E1,E2,...", default=None,
                     help="HDR by exposure bracketing: cycle the camera's exposure through these "
                          "EV stops frame by frame (auto exposure off) and merge each cycle into "
                          "one linear frame in EV 0 units, e.g. -4,-2,0 (camlight help hdr)")
    src.add_argument("--response", metavar="FILE", default=None,
                     help="the camera's response curve for --bracket (camlight "
                          "calibrate-response; default sRGB, or the config file's)")
    src.add_argument("--sim-turn", type=finite_float, default=10.0, metavar="DEG_PER_S",
                     help="simulated webcam: turning speed (default 10 deg/s)")
    src.add_argument("--sim-noise", type=finite_float, default=0.0, metavar="STD",
                     help="simulated webcam: Gaussian sensor noise in encoded units (0..1)")

    out = p.add_argument_group("output")
    out.add_argument("-o", "--out", type=output_path, metavar="DIR",
                     help="write the latest maps here")
    out.add_argument("--keep-frames", action="store_true",
                     help="also write the camera's images into DIR (frame.png, angular.exr/.png:"
                          " the frame and the virtual mirror ball). Off by default: a webcam "
                          "faces you, and DIR then holds the lighting only")
    out.add_argument("--every", type=positive_int, metavar="N",
                     help="write every Nth frame to DIR/frame_NNNNNN/ instead of the latest")
    out.add_argument("--jsonl", action="store_true",
                     help="one JSON line per processed frame on stdout (nothing else there)")
    out.add_argument("--smooth", type=finite_float, default=0.1, metavar="HALF_LIFE_S",
                     help="temporal smoothing half-life in seconds (default 0.1; 0 = off)")
    out.add_argument("--write-hz", type=finite_float, default=10.0, metavar="HZ",
                     help="rewrite the latest maps at most HZ times a second (default 10; "
                          "0 = as often as the disk keeps up)")
    out.add_argument("--frames", type=positive_int, metavar="N", help="stop after N frames")
    pace = out.add_mutually_exclusive_group()
    pace.add_argument("--realtime", dest="realtime", action="store_const", const=True,
                      default=None, help="pace files at their frame rate (cameras' default)")
    pace.add_argument("--as-fast-as-possible", dest="realtime", action="store_const",
                      const=False, help="process frames as fast as possible (files' default)")
    out.add_argument("-q", "--quiet", action="store_true",
                     help="no status line or other messages on stderr but errors")
    out.add_argument("--preview", action="store_true",
                     help="show the frame and maps in a window (needs camlight[gl])")
    add = p.add_argument_group("lighting design: fixed maps added to every frame")
    add.add_argument("--add-map", action="append", default=[], metavar="MAP",
                     help="an environment map (.exr/.hdr, any projection) added to the live "
                          "lighting, e.g. a key light; repeatable")
    add.add_argument("--add-weights", metavar="W,W,...",
                     help="one weight per --add-map, in the live estimate's units (default 1)")
    add.add_argument("--add-yaws", metavar="DEG,DEG,...",
                     help="turn each --add-map about +y first (default 0)")

    add_pipeline_arguments(p)
    add_room_arguments(p)
    p.set_defaults(inputs=("source", "add_map"))
    p.set_defaults(outputs={"out": "folder"}, func=run)


def _source_options(args, config: dict):
    from ..camera import parse_fov
    from ..sources import SourceOptions, check_fps, options_from_config, parse_resolution

    fields = options_from_config(config)
    if args.fov is not None:
        fields["fov_deg"] = parse_fov(args.fov)
    if args.resolution is not None:
        fields["width"], fields["height"] = parse_resolution(args.resolution)
    for name in ("mirrored", "projection", "widen", "fps", "exposure_lock"):
        value = getattr(args, name)
        if value is not None:
            fields[name] = value
    for name in ("yaw", "pitch"):
        if getattr(args, name) is not None:
            fields[f"{name}_deg"] = getattr(args, name)
    fps = fields.get("fps")
    if fps is not None:
        check_fps(fps, "--fps" if args.fps is not None
                  else f"fps in {config.get('_path', 'the config')}")
    if args.sim_noise < 0:
        raise UsageError(f"--sim-noise: expected a standard deviation >= 0, got {args.sim_noise}")
    # --camera's response curve decodes the 8-bit frames (None: sRGB)
    return SourceOptions(**fields, sim_turn_deg_s=args.sim_turn, sim_noise=args.sim_noise,
                         seed=args.seed, response=camera_response_from_args(args))


def _bracket_options(args, config: dict):
    """(EV stops or None, Response or None) from --bracket/--response or the config file."""
    from ..merge import parse_ev, read_response

    text = args.bracket if args.bracket is not None else config.get("bracket")
    path = args.response if args.response is not None else config.get("response")
    if text is None:
        if args.response is not None:
            raise UsageError("--response needs --bracket (the curve linearizes the bracket's "
                             "frames)")
        return None, None
    ev = parse_ev(str(text), option="--bracket")
    if ev.size < 2:
        raise UsageError(f"--bracket: expected at least 2 EV stops such as -4,-2,0, got {text!r}")
    return ev, read_response(path) if path else None


def _addition(args, settings):
    """The hook that adds --add-map maps to every estimate (combine.live_addition), or None."""
    if not args.add_map:
        if args.add_weights or args.add_yaws:
            raise UsageError("--add-weights/--add-yaws need --add-map")
        return None
    from ..combine import live_addition
    from ._maps import weighted_maps

    maps, weights, yaws_rad = weighted_maps(args.add_map, args.add_weights, args.add_yaws,
                                            what="--add-weights/--add-yaws")
    return live_addition(maps, weights, yaws_rad, settings.output_size, settings.glossy_exponent)


def _preview_window():
    """The GL preview window (camlight.render.window), imported only for --preview."""
    try:
        from ..render.window import PreviewWindow
    except ImportError as exc:
        raise UsageError(f"--preview needs the GL preview window (camlight.render.window with "
                         f"moderngl and glfw: pip install 'camlight[gl]'): {exc}") from None
    try:
        return PreviewWindow()
    except CamlightError:
        raise
    except Exception as exc:  # noqa: BLE001 - the window library's own failure, said plainly
        raise UsageError(f"--preview: could not open a window ({exc}); run without --preview "
                         f"or with a display (DISPLAY / xvfb-run)") from None


class _Notes:
    """`camlight live: ...` notes on stderr (none under --quiet), held until the pipeline is
    built: a run refused before it (a frame too small for a camera, a room of another camera)
    prints its one error line and nothing else."""

    def __init__(self, quiet: bool, err):
        self.quiet, self.err = quiet, err
        self.held: list[str] | None = []

    def say(self, text: str) -> None:
        if self.quiet:
            return
        if self.held is None:
            print(f"camlight live: {text}", file=self.err)
        else:
            self.held.append(f"camlight live: {text}")

    def release(self) -> None:
        """Print the held notes; from now on each note is printed as it comes."""
        for line in self.held or ():
            print(line, file=self.err)
        self.held = None


def run(args) -> int:
    from ..live import LiveOptions
    from ..sources import load_config, open_source

    config = load_config(args.config)
    spec = args.source if args.source is not None else config.get("source")
    if spec is None:
        raise UsageError("--source is required (a camera index, a video, an image glob or "
                         "sim:PANORAMA), or set `source` in the config file")
    if args.every is not None and args.out is None:
        raise UsageError("--every needs --out DIR")
    options = LiveOptions(out_dir=args.out, every=args.every, jsonl=args.jsonl,
                          smooth_half_life_s=args.smooth, frames=args.frames,
                          realtime=args.realtime, quiet=args.quiet, write_hz=args.write_hz,
                          keep_frames=args.keep_frames,
                          estimate_extra=replaced_extrapolation(args))
    source_options = _source_options(args, config)
    settings = settings_from_args(args)
    hook = _addition(args, settings)
    bracket, response = _bracket_options(args, config)
    err = error_stream()  # errors and warnings: stderr even under --quiet
    notes = _Notes(args.quiet, err)
    source = open_source(spec, source_options, loop=args.loop)
    if bracket is not None:
        source = _bracketed(source, bracket, response, err)
    try:  # run_live closes the source; before it, an error must close it here
        camera = _live_camera(args, config, source_options, source, notes.say)
        result, terminated, previous = _run_loop(args, options, settings, hook, source, camera,
                                                 notes)
    except BaseException:
        source.close()
        raise
    try:  # a signal now, until the summary is out, is noted too (it would cut the line off)
        return _finish(result, terminated, notes.say, err,
                       source if bracket is not None else None)
    finally:
        _restore(previous)


def _bracketed(source, bracket, response, err):
    """The source cycling its exposure (--bracket); the source closed if that fails."""
    from ..bracketing import BracketedSource
    try:
        return BracketedSource(source, bracket, response,
                               warn=lambda text: print(f"camlight live: warning: {text}",
                                                       file=err))
    except BaseException:
        source.close()
        raise


def _live_camera(args, config, source_options, source, say):
    """The camera of the opened source (registered against the room with --register), with
    the notes on how it was chosen."""
    from ..sources import DEFAULT_FOV_DEG

    # notes once the source is open: an error opening it is the one line on stderr
    if source_options.fov_deg is None and args.fov_diagonal is None and \
            args.camera is None and room_camera(args, source.width, source.height) is None:
        say(f"no --fov given (nor in {config.get('_path', 'a config file')}): assuming "
            f"{DEFAULT_FOV_DEG[0]:g}x{DEFAULT_FOV_DEG[1]:g} deg, a common webcam's; see "
            f"'camlight help live' for yours")
    for note in source.notes:
        say(note)
    camera = source_camera(args, source_options, source.width, source.height)
    if args.register:  # the first frame finds the camera's rotation in the room
        from ..room.register import register_camera
        first = source.read()
        if first is None:
            raise UsageError("--register: the source delivered no frame")
        camera = register_camera(room_from_args(args), camera, first.linear)
        say(f"registered against the room: yaw {math.degrees(camera.yaw_rad):.1f}, pitch "
            f"{math.degrees(camera.pitch_rad):.1f}, roll {math.degrees(camera.roll_rad):.1f}"
            " deg")
    return camera


def _run_loop(args, options, settings, hook, source, camera, notes: _Notes):
    """Build the pipeline and run the live loop under the stop signals' handler.

    Returns (the LiveResult, the signals received, the previous handlers: restored by the
    caller once the summary is out, or here if the loop raised)."""
    from ..live import run_live
    from ..pipeline import Pipeline
    from ..threads import one_thread_per_call

    preview = _preview_window() if args.preview else None  # fails fast without a display
    started = time.perf_counter()
    try:
        pipeline = Pipeline(camera, settings)  # the per-camera precomputation
    except BaseException:
        if preview is not None:
            preview.close()
        raise
    notes.release()
    say = notes.say
    if time.perf_counter() - started > 1.0:
        say(f"prepared the {settings.filter} filter for this camera in "
            f"{time.perf_counter() - started:.1f} s")
    fov = (math.degrees(camera.fov_x_rad), math.degrees(camera.fov_y_rad))
    say(f"{source.describe()}: {source.width}x{source.height}, {fov[0]:.4g}x{fov[1]:.4g} deg "
        f"{camera.model}{', mirrored' if camera.mirrored else ''}; filter "
        f"{settings.filter}; smoothing half-life {options.smooth_half_life_s:g} s"
        f"{'; writing ' + str(args.out) if args.out else ''}")
    terminated: list = []
    previous = {sig: signal.signal(sig, _stopper(terminated))
                for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        with one_thread_per_call():  # small calls at 30 fps: pools cost more than they save
            result = run_live(source, pipeline, options, hook=hook, preview=preview)
    except BaseException:
        _restore(previous)
        raise
    finally:
        if preview is not None:
            preview.close()
    return result, terminated, previous


def _stopper(terminated: list):
    def on_stop(signum, frame):
        """The first SIGTERM or Ctrl-C stops the loop (the pending outputs are written);
        one during that shutdown is noted, not raised: it would abort the writing."""
        first = not terminated
        terminated.append(signum)
        if first:
            raise KeyboardInterrupt
    return on_stop


def _restore(handlers: dict) -> None:
    for sig, handler in handlers.items():
        signal.signal(sig, handler)


def _finish(result, terminated: list, say, err, bracketed=None) -> int:
    """The run's summary line and exit code (143 when SIGTERM stopped it); `bracketed`: the
    BracketedSource of a --bracket run, for its figures."""
    from ..live import EXIT_TERMINATED
    if terminated and terminated[0] == signal.SIGTERM and result.reason == "interrupted":
        result.reason, result.exit_code = "terminated", EXIT_TERMINATED
        result.message = "terminated; the outputs are intact"
    summary = (f"{result.frames} frames in {result.elapsed_s:.2f} s ({result.fps:.1f} fps), "
               f"latency median {result.latency_ms(50):.1f} ms, p95 {result.latency_ms(95):.1f} "
               f"ms, dropped {result.dropped}")
    source = bracketed
    if source is not None and not getattr(source, "ldr", True) and source.cycle_s:
        n = len(source.ev)
        gains = ", ".join(f"{g:.4g}" for g in source.gains.mean(axis=1))
        summary += (f"; bracketing: {n} frames per HDR frame ({n * result.fps:.1f} camera "
                    f"frames/s), gains {gains}, cycle median {source.cycle_ms:.0f} ms")
    if result.exit_code:
        print(f"camlight live: error: {result.message}; {summary}", file=err)
    else:
        say(f"{result.message + '; ' if result.message else ''}{summary}")
    return result.exit_code
