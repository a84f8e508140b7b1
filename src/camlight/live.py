"""The live loop: frames in, lighting out, every frame (docs/live.md).

    capture thread ──newest frame──> pipeline ─> hook ─> smoothing ─┬─> --jsonl line on stdout
    (decodes, keeps only                                            ├─> writer thread -> DIR
     the newest; drops counted)                                     └─> status line on stderr

- Capture runs on its own thread and hands over only the newest frame: a camera never builds a
  backlog, and a frame the pipeline had no time for is dropped and counted. A file source run
  as fast as possible hands over every frame instead (nothing is dropped; the decoder waits).
- The pipeline runs on every frame handed over, with whatever filter `Settings` names.
- An optional hook (any callable Estimate -> Estimate) is applied to each estimate, for
  example to combine it with stored maps. Its `angular` is None unless a preview shows it
  (`Pipeline.process(maps_only=True)`: the fast filter never builds the M x M map).
- Temporal smoothing is exponential on the frame clock t (media time for files, capture time
  for cameras): s <- s + w (x - s), w = 1 - 2^(-dt / h), h the half-life in seconds, dt the time
  since the previous processed frame. A frame's weight halves every h seconds whatever the
  frame rate; for a static scene with independent noise of variance v per frame the smoothed
  variance is v w / (2 - w).
- The latest maps go to DIR atomically (each file written beside its name, then renamed) by a
  writer thread that always writes the newest estimate, so slow disks cost no frames; with
  `every` = N every Nth frame goes to its own numbered folder instead, none skipped.

Exit codes (`LiveResult.exit_code`, the command's status): see `EXIT_CODES`.
"""

from __future__ import annotations

import json
import math
import os
import queue
import sys
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import IO

import numpy as np

from ._live_threads import _capture, _Handoff, _Status
from .envmap import EnvMap
from .errors import CamlightError, InputError, UsageError
from .extrapolation import EXTRAPOLATIONS, Extrapolation
from .io import clean_stale_temporaries, make_out_folder
from .lights import brightest_direction
from .outputs import write_estimate
from .pipeline import Estimate, Pipeline
from .projections import get_projection
from .radiance import radiance_map
from .smoothing import ExponentialSmoother
from .sources import Frame, Source, SourceLostError

__all__ = [
    "EXIT_CODES",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "EXIT_SOURCE_LOST",
    "EXIT_SOURCE_OPEN",
    "ExponentialSmoother",
    "FRAME_FILES",
    "LiveOptions",
    "LiveResult",
    "run_live",
    "write_maps",
]

EXIT_OK = 0            # --frames reached, a file or sequence ended, the preview window closed
EXIT_INPUT = 1         # bad input: unreadable video or image, bad config, unwritable DIR
EXIT_USAGE = 2         # bad usage: an impossible option
EXIT_SOURCE_OPEN = 3   # the camera (or stream) could not be opened
EXIT_SOURCE_LOST = 4   # the camera or stream stopped delivering mid-run (last outputs kept)
EXIT_INTERRUPTED = 130  # Ctrl-C (SIGINT); 143 for SIGTERM. Outputs intact.
EXIT_TERMINATED = 143

EXIT_CODES = {
    EXIT_OK: "done: the frame limit reached, the video or image sequence ended, or the preview "
             "closed",
    EXIT_INPUT: "bad input: an unreadable video or image, a bad config file, an unwritable DIR",
    EXIT_USAGE: "bad usage: an impossible option",
    EXIT_SOURCE_OPEN: "the camera or stream could not be opened",
    EXIT_SOURCE_LOST: "the camera or stream stopped delivering frames (the last outputs are kept)",
    EXIT_INTERRUPTED: "interrupted by Ctrl-C (outputs intact)",
    EXIT_TERMINATED: "terminated by SIGTERM (outputs intact)",
}

#: what each output folder holds by default: the lighting only (outputs.write_estimate with
#: camera_images False); none of these is a picture of what the camera faced
MAP_FILES = ("known.png", "diffuse.exr", "diffuse.png", "glossy.exr", "glossy.png", "alpha.exr",
             "alpha.png", "radiance.exr", "radiance.png", "estimate.json")
#: added with --keep-frames (LiveOptions.keep_frames): the frame and the virtual mirror ball
FRAME_FILES = ("angular.exr", "angular.png", "frame.png")


@dataclass(frozen=True)
class LiveOptions:
    """How the live loop runs.

    Attributes
    ----------
    out_dir : where the maps go (None: nowhere).
    every : None for the latest maps in `out_dir`; N to write every Nth frame to its own folder
        `out_dir/frame_000120/` instead.
    jsonl : one JSON line per processed frame on `stdout`.
    smooth_half_life_s : the smoothing half-life in seconds on the frame clock; 0 = off.
    frames : stop after this many processed frames (None: until the source ends).
    realtime : True to pace the source at its own rate (frames the pipeline has no time for are
        dropped), False to go as fast as possible; None for the source's default (cameras and
        the simulation real time, files as fast as possible).
    quiet : no status line or notes on stderr (errors are still reported by the caller).
    write_hz : the latest maps are rewritten at most this often (a folder costs ~50 ms);
        0 = as often as the writer keeps up. Numbered folders (`every`) are never skipped.
    keep_frames : also write the camera's images (FRAME_FILES: the frame, the virtual mirror
        ball). Off by default: a webcam faces the user, and the lighting needs no picture.
    estimate_extra : more keys for every estimate.json written, over the summary's (as
        `outputs.write_estimate`'s `extra`; ``camlight live --room`` records there the
        --extrapolation mode the room replaces).

    Raises
    ------
    UsageError
        A negative or non-finite half-life or write rate, `every` below 1, or `every`
        without `out_dir`.
    """

    out_dir: Path | None = None
    every: int | None = None
    jsonl: bool = False
    smooth_half_life_s: float = 0.1
    frames: int | None = None
    realtime: bool | None = None
    quiet: bool = False
    write_hz: float = 10.0
    keep_frames: bool = False
    estimate_extra: Mapping[str, object] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.smooth_half_life_s) and self.smooth_half_life_s >= 0):
            raise UsageError(f"expected a half-life >= 0 seconds, got {self.smooth_half_life_s}",
                             param="smooth_half_life_s")
        if self.every is not None and self.every < 1:
            raise UsageError(f"expected a number >= 1, got {self.every}", param="every")
        if not (math.isfinite(self.write_hz) and self.write_hz >= 0):
            raise UsageError(f"expected a rate >= 0, got {self.write_hz}", param="write_hz")
        if self.every is not None and self.out_dir is None:
            raise UsageError("needs out_dir, the folder the numbered folders go in",
                             param="every")


@dataclass
class LiveResult:
    """What a live run did.

    Attributes
    ----------
    frames : the frames processed.
    dropped : the frames the source delivered that the loop had no time for.
    elapsed_s : the run's wall-clock time, seconds.
    latencies_ms : per processed frame, milliseconds from the frame's capture to its record.
    reason : why it ended: frames, end, lost, interrupted, terminated, closed, stdout-closed.
    message : that reason in one line, for stderr ("" when --frames was reached).
    exit_code : the command's status (`EXIT_CODES`).
    """

    frames: int = 0
    dropped: int = 0
    elapsed_s: float = 0.0
    latencies_ms: list[float] = field(default_factory=list)
    reason: str = "end"
    message: str = ""
    exit_code: int = EXIT_OK

    @property
    def fps(self) -> float:
        """Processed frames per second of wall-clock time (0 for an empty run)."""
        return self.frames / self.elapsed_s if self.elapsed_s > 0 else 0.0

    def latency_ms(self, q: float = 50.0) -> float:
        """A percentile of the frames' latencies.

        Parameters
        ----------
        q : the percentile, 0 to 100 (50: the median).

        Returns
        -------
        float : milliseconds; NaN when no frame was processed.
        """
        return float(np.percentile(self.latencies_ms, q)) if self.latencies_ms else float("nan")


def write_maps(folder: Path, record: dict, estimate: Estimate, frame_linear: np.ndarray,
               keep_frames: bool = False, radiance: EnvMap | None = None) -> None:
    """Write one (smoothed) estimate to `folder` as `camlight convert` does
    (`outputs.write_estimate`, without the sheet, and without the camera's images unless
    `keep_frames`): every file moved into place whole, the frame's record (frame index, time,
    dominant light, exposure) added to estimate.json.

    Parameters
    ----------
    folder : the output folder, made if needed; each file moves into place whole
        (`camlight.io.write_folder`).
    record : the frame's JSON record (as `--jsonl` prints it), merged into estimate.json.
    estimate : the estimate to write (its maps smoothed, as the live loop hands it over).
    frame_linear : (H, W, 3) float32 linear RGB camera frame: it sets the PNG previews'
        exposure, and is written only with `keep_frames`.
    keep_frames : also write the camera's images (`FRAME_FILES`).
    radiance : the filled lat-long radiance map (`camlight.radiance.radiance_map`), written
        as radiance.exr and radiance.png; None: none is written.
    """
    write_estimate(estimate, frame_linear, folder, extra=record, sheet=False,
                   camera_images=keep_frames, radiance=radiance)


# -- threads -------------------------------------------------------------------------------

class _Writer:
    """Writes estimates on its own thread: the newest one (latest mode), or every one handed
    over (numbered mode, a short queue that makes the loop wait when the disk is slow).

    It is handed no pipeline: an estimate carries its frame's seen samples and fill (its
    radiance map needs nothing more), and for the camera's images a frame's mirror ball is
    made by the callable handed with it (`Pipeline.mirror_ball`)."""

    def __init__(self, out_dir: Path, numbered: bool, max_hz: float = 0.0,
                 keep_frames: bool = False, added_radiance: EnvMap | None = None):
        self.out_dir = out_dir
        self.keep_frames = keep_frames
        #: the lat-long radiance of maps added to every estimate (combine.live_addition)
        self.added_radiance = added_radiance
        self.numbered = numbered
        self.min_period_s = 1.0 / max_hz if max_hz > 0 and not numbered else 0.0
        self.error: BaseException | None = None
        self.written = 0
        self._cond = threading.Condition()
        self._pending = None
        self._queue: queue.Queue = queue.Queue(maxsize=4)
        self._stop = False
        self._thread = threading.Thread(target=self._run, name="camlight-writer", daemon=True)
        self._thread.start()

    def submit(self, record: dict, estimate: Estimate, frame_linear: np.ndarray,
               mirror_ball: Callable[[np.ndarray], EnvMap]) -> None:
        self.check()
        item = (record, estimate, frame_linear, mirror_ball)
        if self.numbered:
            while True:
                try:
                    self._queue.put(item, timeout=0.1)
                    return
                except queue.Full:
                    self.check()
        with self._cond:
            self._pending = item
            self._cond.notify_all()

    def _next(self):
        if self.numbered:
            while True:
                try:
                    return self._queue.get(timeout=0.1)
                except queue.Empty:
                    if self._stop:
                        return None
        with self._cond:
            while self._pending is None and not self._stop:
                self._cond.wait(0.1)
            item, self._pending = self._pending, None
            return item

    def _run(self) -> None:
        try:
            last = -math.inf
            while True:
                wait = last + self.min_period_s - time.perf_counter()
                if wait > 0 and not self._stop:  # at most max_hz writes of the latest
                    time.sleep(min(wait, 0.1))
                    continue
                item = self._next()
                if item is None:
                    return
                last = time.perf_counter()
                record, estimate, pixels, mirror_ball = item
                # an 8-bit frame is decoded here, on this thread, for the frames written only
                frame_linear = getattr(pixels, "linear", pixels)
                if estimate.angular is None and self.keep_frames:  # the mirror ball, now
                    estimate = replace(estimate, angular=mirror_ball(frame_linear))
                folder = (self.out_dir / f"frame_{record['frame']:06d}" if self.numbered
                          else self.out_dir)
                # the written frame's filled radiance (not smoothed: it is made here, for the
                # frames written, at most write_hz a second), plus any added maps
                radiance = radiance_map(estimate)
                if self.added_radiance is not None:
                    added = self.added_radiance.convert("latlong", radiance.shape[0])
                    radiance = EnvMap(radiance.data + added.data, "latlong")
                write_maps(folder, record, estimate, frame_linear, self.keep_frames, radiance)
                self.written += 1
        except BaseException as exc:
            self.error = exc

    def check(self) -> None:
        if self.error is not None:
            exc = self.error
            if isinstance(exc, CamlightError):
                raise exc
            raise InputError(f"{self.out_dir}: cannot write the outputs ({exc})") from None

    def close(self) -> None:
        """Write what is pending, then stop."""
        with self._cond:
            self._stop = True
            self._cond.notify_all()
        self._thread.join()
        self.check()


# -- the loop ----------------------------------------------------------------------------------

def _rounded(a: np.ndarray) -> list:
    return np.round(np.asarray(a, dtype=np.float64), 7).tolist()


def run_live(source: Source, pipeline: Pipeline, options: LiveOptions, *,
             hook: Callable[[Estimate], Estimate] | None = None, preview=None,
             stdout: IO[str] | None = None, stderr: IO[str] | None = None,
             on_record: Callable[[dict], None] | None = None) -> LiveResult:
    """Run the live loop until --frames, the end of the source, a fault or Ctrl-C.

    A source that is lost mid-run, Ctrl-C and SIGTERM (raised as KeyboardInterrupt by the
    caller's handler) end the run with their exit code rather than an exception, after the
    pending outputs are written. The source is closed at the end.

    Parameters
    ----------
    source : the opened frame source (`camlight.sources.open_source`).
    pipeline : the pipeline of the source's camera.
    options : how the loop runs (outputs, smoothing, pacing, frame count).
    hook : applied to every estimate before smoothing (e.g. combining it with stored maps;
        a ``radiance`` attribute, a lat-long EnvMap, is added to the written radiance map).
    preview : a window with ``update(frame_linear, angular, diffuse, glossy)`` and ``poll()``
        (the set of events, "quit" and "next_extrapolation", or None once closed); None: no
        window, and the M x M angular map is not built.
    stdout : where the --jsonl lines go (default sys.stdout).
    stderr : where the status line and notes go (default sys.stderr; none when quiet).
    on_record : called with each frame's JSON record (a dict; the estimate's SH smoothed).

    Returns
    -------
    LiveResult : the frame count, drops, latencies, and why the run ended with its exit code.

    Raises
    ------
    CamlightError
        Errors in the outputs (an unwritable folder: InputError) or the pipeline.

    Notes
    -----
    Run it inside `camlight.threads.one_thread_per_call()`, as `camlight live` does, to spend
    the least CPU time per frame (a quarter less on a 1280 x 720 video at 30 fps).
    """
    return LiveRun(source, pipeline, options, hook=hook, preview=preview, stdout=stdout,
                   stderr=stderr, on_record=on_record).run()


class LiveRun:
    """One run of the live loop (`run_live`'s parameters, which it documents): what is set
    up before the capture thread starts (the outputs' writer, the smoother, the status line,
    the output map's directions), one method a step of a frame (estimate, record, JSON line,
    files, window), and the end (the pending outputs written, the source closed)."""

    def __init__(self, source: Source, pipeline: Pipeline, options: LiveOptions, *,
                 hook=None, preview=None, stdout=None, stderr=None, on_record=None):
        self.source, self.pipeline, self.options = source, pipeline, options
        self.hook, self.preview, self.on_record = hook, preview, on_record
        self.stdout = stdout if stdout is not None else sys.stdout
        notes = None if options.quiet else (stderr if stderr is not None else sys.stderr)
        self.realtime = source.realtime_default if options.realtime is None else options.realtime
        self.handoff = _Handoff(not self.realtime and source.lossless)
        self.writer = self._make_writer()
        n_out = pipeline.settings.output_size
        self.out_dirs, self.out_valid = get_projection("angular").pixel_directions(n_out, n_out)
        self.smoother = ExponentialSmoother(options.smooth_half_life_s)
        self.status = _Status(notes)
        self.result = LiveResult()
        self.context = _context(source, pipeline, options)

    def _make_writer(self) -> _Writer | None:
        options = self.options
        if options.out_dir is None:
            return None
        out = make_out_folder(options.out_dir, "out_dir")
        if not os.access(out, os.W_OK):
            raise InputError("permission denied", param="out_dir", value=out)
        clean_stale_temporaries(out)  # what a run killed mid-write (SIGKILL) left here
        return _Writer(out, numbered=options.every is not None, max_hz=options.write_hz,
                       keep_frames=options.keep_frames,
                       added_radiance=getattr(self.hook, "radiance", None))

    def run(self) -> LiveResult:
        """Run until --frames, the end of the source, a fault or Ctrl-C (`run_live`)."""
        options, result = self.options, self.result
        capture = threading.Thread(target=_capture, name="camlight-capture", daemon=True,
                                   args=(self.source, self.handoff, self.realtime,
                                         self.source.nominal_fps))
        start = time.perf_counter()
        capture.start()
        try:
            while options.frames is None or result.frames < options.frames:
                frame = self._next_frame()
                if frame is None or not self._step(frame):
                    break
            else:
                result.reason = "frames"
        except KeyboardInterrupt:
            result.reason, result.exit_code = "interrupted", EXIT_INTERRUPTED
            result.message = "interrupted; the outputs are intact"
        finally:
            result.elapsed_s = time.perf_counter() - start
            result.dropped = self.handoff.dropped
            self.handoff.close()
            capture.join(timeout=2.0)
            self.status.end()
            if self.writer is not None:
                self.writer.close()  # writes the pending estimate; raises if writing failed
            if not capture.is_alive():
                self.source.close()
        return result

    def _next_frame(self) -> Frame | None:
        """The next captured frame, or None at the end of the source (the reason set); a
        fault of the capture thread other than a lost source is raised here."""
        frame = self.handoff.get()
        if frame is not None:
            return frame
        result, error = self.result, self.handoff.error
        if error is not None:
            if not isinstance(error, SourceLostError):
                raise error
            result.reason, result.exit_code = "lost", EXIT_SOURCE_LOST
            result.message = str(error)
        else:
            result.reason = "end"
            result.message = (f"{self.source.describe()} ended after "
                              f"{source_frames(self.source)} frames")
        return None

    def _step(self, frame: Frame) -> bool:
        """One frame: estimate, smooth, record, outputs, window; False ends the run."""
        # the M x M angular map only where it is shown; the writer builds it for the frames
        # it writes (at most write_hz a second), so the fast filter skips it on the others
        # an 8-bit frame stays encoded: the fast filter decodes only its sample points
        estimate = self.pipeline.process(frame.pixels, maps_only=self.preview is None)
        if self.hook is not None:
            estimate = self.hook(estimate)
        smooth = self.smoother.update(frame.time_s, {"sh": estimate.sh_radiance,
                                                     "diffuse": estimate.diffuse,
                                                     "glossy": estimate.glossy})
        now = time.perf_counter()
        latency_ms = (now - frame.captured_at) * 1e3
        record = self._record(frame, smooth, latency_ms)
        if self.options.jsonl and not self._print(record):
            return False
        if self.on_record is not None:
            self.on_record(record)
        self._write(frame, estimate, smooth, record)
        self.result.frames += 1
        self.result.latencies_ms.append(latency_ms)
        self.status.update(now, frame.index, latency_ms, self.handoff.dropped)
        return self.preview is None or self._show(frame, estimate, smooth)

    def _record(self, frame: Frame, smooth: dict, latency_ms: float) -> dict:
        """The frame's JSON record (--jsonl's line): the smoothed SH and dominant light."""
        return {
            "timestamp": time.time(),
            "frame": frame.index,
            "time_s": round(frame.time_s, 6),
            "sh_radiance": _rounded(smooth["sh"]),
            "dominant_light": brightest_direction(smooth["glossy"], self.out_dirs,
                                                  self.out_valid),
            "exposure": frame.exposure,
            "latency_ms": round(latency_ms, 3),
            "dropped": self.handoff.dropped,
        }

    def _print(self, record: dict) -> bool:
        """The record as a JSON line on stdout; False (the run ends) once stdout is closed."""
        try:
            self.stdout.write(json.dumps(record, separators=(",", ":")) + "\n")
            self.stdout.flush()
        except BrokenPipeError:
            _silence_stdout(self.stdout)
            self.result.reason, self.result.message = "stdout-closed", "stdout was closed"
            return False
        return True

    def _write(self, frame: Frame, estimate: Estimate, smooth: dict, record: dict) -> None:
        """The smoothed estimate handed to the writer thread (every --every'th frame)."""
        every = self.options.every
        if self.writer is None or (every is not None and frame.index % every != 0):
            return
        smoothed = replace(estimate, sh_radiance=smooth["sh"], sh_irradiance=None,
                           diffuse=smooth["diffuse"], glossy=smooth["glossy"])
        self.writer.submit({**record, **self.context}, smoothed, frame.pixels,
                           self.pipeline.mirror_ball)

    def _show(self, frame: Frame, estimate: Estimate, smooth: dict) -> bool:
        """The frame in the preview window and its events; False once the window closes."""
        self.preview.update(frame.linear, estimate.angular.data, smooth["diffuse"],
                            smooth["glossy"])
        events = self.preview.poll()
        if events is None or "quit" in events:
            self.result.reason = "closed"
            self.result.message = "the preview window was closed"
            return False
        if "next_extrapolation" in events:  # E / Tab in the window
            self.pipeline = _next_extrapolation(self.pipeline)
        return True


def _next_extrapolation(pipeline: Pipeline) -> Pipeline:
    """The same pipeline with the next extrapolation mode (average -> constant -> border); a
    fill outside that cycle (the room's, a user's) is kept."""
    s = pipeline.settings
    if s.extrapolation.mode not in EXTRAPOLATIONS:
        return pipeline
    mode = EXTRAPOLATIONS[(EXTRAPOLATIONS.index(s.extrapolation.mode) + 1) % len(EXTRAPOLATIONS)]
    return Pipeline(pipeline.camera, replace(s, extrapolation=Extrapolation(mode)))


def source_frames(source: Source) -> int:
    return int(getattr(source, "index", 0))


def _context(source: Source, pipeline: Pipeline, options: LiveOptions) -> dict:
    return {
        "source": source.describe(),
        "smoothing_half_life_s": options.smooth_half_life_s,
        "smoothed": ("sh_radiance, sh_irradiance, diffuse and glossy are smoothed; angular, "
                     "alpha and frame are this frame's"),
        **options.estimate_extra,
    }


def _silence_stdout(stdout: IO[str]) -> None:
    """After a closed pipe, point stdout at /dev/null so that the interpreter's final flush
    does not report a BrokenPipeError."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass
