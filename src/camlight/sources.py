"""Live frame sources: cameras, video files and streams, image sequences, a simulated webcam.

One `--source` argument names them all (`open_source`):

=====================  ==============================================================
``0``, ``1``, ...      a camera index, opened with OpenCV's VideoCapture and the platform's
                       backend (V4L2 on Linux, AVFoundation on macOS, Media Foundation on
                       Windows)
``rtsp://...``         a network stream (anything with ``://``), through FFmpeg
``clip.mp4``           a video file (anything OpenCV's FFmpeg decodes)
``shots/*.png``        an image glob (or a folder): the files in sorted order
``sim:PANORAMA``       a simulated webcam slowly turning around a lat-long panorama
                       (``sim:demo`` is the shipped one)
=====================  ==============================================================

Every source delivers `Frame` objects: linear float32 RGB (8-bit frames are decoded from sRGB
with a table), the time of the frame (media time for files, capture clock for cameras), the
moment it was read (for latency) and exposure statistics.

Faults are `CamlightError`s with an exit code of their own (docs/live.md): a camera that does
not open is `SourceOpenError` (exit 3, with how to list the devices); a camera or stream that
stops delivering is `SourceLostError` (exit 4). The end of a file or sequence is the normal end
(`Source.read` returns None).
"""

from __future__ import annotations

import glob as _glob
import math
import os
import sys
import time
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Literal

import cv2
import numpy as np

from .camera import CAMERA_MODELS, Camera, parse_fov
from .capture import WebcamSimulator
from .colour import SRGB_DECODE_LUT, SRGB_LINEAR_SLOPE, EncodedFrame, YUV420Frame, luminance
from .envmap import read_panorama
from .errors import CamlightError, InputError, UsageError
from .io import (DEMO_PANORAMA_FILE, HDR_EXTENSIONS, LDR_EXTENSIONS, data_file, decode_image,
                 read_frame)


__all__ = [
    "CONFIG_KEYS",
    "DEFAULT_FOV_DEG",
    "FPS_RANGE",
    "Frame",
    "Source",
    "SourceKind",
    "SourceLostError",
    "SourceOpenError",
    "SourceOptions",
    "camera_backend",
    "check_fps",
    "default_config_path",
    "list_devices_hint",
    "load_config",
    "open_source",
]

SourceKind = Literal["camera", "stream", "video", "images", "sim"]

#: a common webcam's field of view, used (with a note) when none is given
DEFAULT_FOV_DEG = (62.0, 48.0)
#: the demo panorama's file (``sim:demo``), found where the package data is (`io.data_file`)
DEMO_PANORAMA = Path(data_file(DEMO_PANORAMA_FILE))

_STATS_STEP = 4  # exposure statistics on every 4th pixel of every 4th row
_CAMERA_FIRST_FRAME_S = 5.0
_CAMERA_LOST_S = 3.0
#: the frame rates a source may be asked for or paced at (a frame a millisecond .. one in 1000 s)
FPS_RANGE = (1e-3, 1000.0)


class SourceOpenError(InputError):
    """A camera (or stream) that cannot be opened. Exit code 3."""

    exit_code = 3


class SourceLostError(CamlightError):
    """A camera or stream that stopped delivering frames mid-run. Exit code 4."""

    exit_code = 4


# -- frames --------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Frame:
    """One frame from a source.

    Attributes
    ----------
    index : 0, 1, ... in the source's order (a camera's frames that the live loop dropped
        still count).
    time_s : the frame's time in seconds: position in the video for files, the capture clock
        (seconds since the source opened) for cameras. Temporal smoothing runs on this clock.
    captured_at : `time.perf_counter()` when the frame was read (latency is measured from it).
    pixels : what the pipeline reads (`Pipeline.process(frame.pixels)`): linear RGB float32
        (H, W, 3) for HDR frames, or, for 8-bit ones, the `camlight.colour.EncodedFrame` as
        delivered, which the fast filter decodes only around its sample points.
    exposure : statistics of the frame as delivered: mean linear luminance, the fraction of
        pixels with a channel at full scale (clipped; None for HDR frames), the fraction of
        pixels with every channel at most 4/255 (crushed to black).
    given_codes : 8-bit RGB codes of a linear frame made from them (else None; see `codes`).
    exposure_ev : the exposure asked of the camera for this frame, EV stops relative to the
        level it had when bracketing started; None when nothing was asked.
    """

    index: int
    time_s: float
    captured_at: float
    pixels: "np.ndarray | EncodedFrame"
    exposure: dict
    given_codes: np.ndarray | None = None
    exposure_ev: float | None = None

    @property
    def linear(self) -> np.ndarray:
        """Linear RGB, float32 (H, W, 3); an 8-bit frame is decoded (by table) when first
        asked for."""
        p = self.pixels
        return p.linear if isinstance(p, EncodedFrame) else p

    @property
    def codes(self) -> np.ndarray | None:
        """The 8-bit RGB codes (H, W, 3) uint8 as delivered, before decoding; None for linear
        (HDR) frames. Exposure bracketing merges these (camlight.bracketing)."""
        if self.given_codes is not None:
            return self.given_codes
        p = self.pixels
        return p.rgb8 if isinstance(p, EncodedFrame) else None


def _decode_bgr8_codes(bgr: np.ndarray) -> tuple[np.ndarray, dict, np.ndarray]:
    """An 8-bit BGR (or grey, or BGRA) frame decoded whole: linear RGB float32, its exposure
    statistics, and the RGB codes (H, W, 3) uint8 it decoded."""
    encoded, stats = _encoded_bgr8(bgr)
    return encoded.linear, stats, encoded.rgb8


def _encoded_bgr8(codes: np.ndarray, order: str = "bgr") -> tuple[EncodedFrame, dict]:
    """An 8-bit frame (BGR, grey or BGRA; or RGB) kept encoded, and its exposure statistics."""
    encoded = EncodedFrame(codes, order)
    return encoded, _encoded_stats(encoded)


def _encoded_stats(encoded: EncodedFrame) -> dict:
    """Exposure statistics of an 8-bit frame (an `EncodedFrame` or a `YUV420Frame`), computed
    on every 4th pixel of every 4th row: nothing of the whole frame is decoded."""
    sub8 = encoded.sample_rgb8(_STATS_STEP)
    # (numpy's max over a last axis of 3 is 20x slower than two elementwise maxima)
    sub_max = np.maximum(np.maximum(sub8[..., 0], sub8[..., 1]), sub8[..., 2])
    return {
        "mean_luminance": float(luminance(cv2.LUT(sub8, SRGB_DECODE_LUT)).mean()),
        "clipped_fraction": float(np.count_nonzero(sub_max == 255) / sub_max.size),
        "dark_fraction": float(np.count_nonzero(sub_max <= 4) / sub_max.size),
    }


def _linear_stats(linear: np.ndarray) -> dict:
    sub = linear[::_STATS_STEP, ::_STATS_STEP]
    return {
        "mean_luminance": float(luminance(sub).mean()),
        "clipped_fraction": None,
        "dark_fraction": float(np.count_nonzero(sub.max(axis=-1) <= 4 / 255 / SRGB_LINEAR_SLOPE)
                               / (sub.shape[0] * sub.shape[1])),
    }


# -- options and the config file -------------------------------------------------------------

@dataclass(frozen=True)
class SourceOptions:
    """What a user states about a source (command line over config file over defaults).

    Attributes
    ----------
    width, height : requested camera resolution (cameras, the simulated webcam).
    fps : requested camera frame rate; the pace of an image sequence and of the simulation.
    exposure_lock : ask the camera to stop auto exposure (where the backend supports it).
    fov_deg : (horizontal, vertical) full apertures in degrees; None = not stated.
    projection, mirrored, widen, yaw_deg, pitch_deg : the camera model and orientation, as in
        `camlight convert`: the model's name (``pinhole``, ``equidistant``), whether the feed
        is mirrored, the aperture widening factor, and the yaw and pitch in degrees
        (docs/conventions.md).
    calibrated : a calibrated camera (CAMERA.json, `io.read_camera`) standing for `fov_deg`
        and `projection`: its model, intrinsics and distortion; None = not given.
    calibrated_path : where it was read, for messages.
    sim_turn_deg_s, sim_noise : the simulated webcam's turning speed (degrees per second,
        about +y) and sensor noise (the standard deviation of a Gaussian on the sRGB-encoded
        value, full scale 1: 1/255 is one 8-bit code).
    seed : the simulated noise's seed.
    """

    width: int | None = None
    height: int | None = None
    fps: float | None = None
    exposure_lock: bool = False
    fov_deg: tuple[float, float] | None = None
    projection: str = "pinhole"
    mirrored: bool = False
    widen: float = 1.0
    yaw_deg: float = 0.0
    pitch_deg: float = 0.0
    sim_turn_deg_s: float = 10.0
    sim_noise: float = 0.0
    seed: int | None = None
    calibrated: Camera | None = None
    calibrated_path: str | None = None

    def camera(self, width: int, height: int) -> Camera:
        """The camera model of a `width` x `height` source.

        Parameters
        ----------
        width, height : the source's frame size in pixels.

        Returns
        -------
        Camera : with these options' model, mirroring, widening and orientation, and their
            apertures (`DEFAULT_FOV_DEG` when none is stated); or the `calibrated` camera's
            model, intrinsics and distortion (mirrored if it or these options say so).

        Raises
        ------
        UsageError : the calibrated camera is for frames of another size.
        """
        if self.calibrated is not None:
            cam = self.calibrated.check_frames(width, height, self.calibrated_path or
                                               "the calibrated camera")
            return replace(cam, mirrored=cam.mirrored or self.mirrored, widen=self.widen,
                           yaw_rad=math.radians(self.yaw_deg),
                           pitch_rad=math.radians(self.pitch_deg))
        fov = self.fov_deg or DEFAULT_FOV_DEG
        return Camera.from_degrees(width, height, fov[0], fov[1], model=self.projection,
                                   mirrored=self.mirrored, widen=self.widen,
                                   yaw_deg=self.yaw_deg, pitch_deg=self.pitch_deg)


#: keys a config file may set, with their types (docs/live.md, "Config file")
CONFIG_KEYS = {
    "source": (str, int), "fov": (str, int, float), "resolution": (str,), "fps": (int, float),
    "mirrored": (bool,), "projection": (str,), "widen": (int, float), "exposure_lock": (bool,),
    "yaw": (int, float), "pitch": (int, float),
    "response": (str,), "bracket": (str,),
}


def default_config_path() -> Path:
    """$CAMLIGHT_CONFIG, else $XDG_CONFIG_HOME/camlight/camera.toml (~/.config by default).

    Returns
    -------
    Path : where the config file is looked for (it need not exist).
    """
    if os.environ.get("CAMLIGHT_CONFIG"):
        return Path(os.environ["CAMLIGHT_CONFIG"])
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return Path(base) / "camlight" / "camera.toml"


def load_config(path: str | os.PathLike | None = None) -> dict:
    """Read a camera config file (TOML). With no path the default one, if it exists.

    The file states a camera once::

        source = 0
        fov = "78x44"          # degrees, see docs/live.md for common webcams
        resolution = "1280x720"
        fps = 30
        mirrored = true
        exposure_lock = true

    Parameters
    ----------
    path : the TOML file; None: `default_config_path`, and no error where it is absent.

    Returns
    -------
    dict : the checked key -> value table (keys of `CONFIG_KEYS`), plus "_path", the file's
        path as text; {} when no path was given and the default file does not exist.

    Raises
    ------
    InputError
        Unknown keys and wrong types (exit 1, bad input), naming the file and the valid keys;
        a given file that is missing, unreadable, not UTF-8 or not TOML.
    UsageError
        A number that is not finite.
    """
    explicit = path is not None
    path = Path(path) if explicit else default_config_path()
    if not path.exists():
        if explicit:
            raise InputError(f"{path}: no such config file")
        return {}
    try:
        with open(path, "rb") as f:
            table = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML ({exc})") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not UTF-8 text (byte {exc.start}); TOML files are UTF-8"
                         ) from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read the config file ({exc.strerror})") from None
    for key, value in table.items():
        if key not in CONFIG_KEYS:
            raise InputError(f"{path}: unknown key {key!r}; valid keys: {', '.join(CONFIG_KEYS)}")
        types = CONFIG_KEYS[key]
        if not isinstance(value, types) or (isinstance(value, bool) and bool not in types):
            raise InputError(f"{path}: {key} should be {' or '.join(t.__name__ for t in types)}, "
                             f"got {value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            raise UsageError(f"{path}: {key} should be a finite number, got {value!r}")
    return {**table, "_path": str(path)}


def parse_resolution(text: str) -> tuple[int, int]:
    """'1280x720' -> (1280, 720)."""
    parts = str(text).lower().split("x")
    try:
        w, h = (int(p) for p in parts)
    except ValueError:
        raise UsageError(f"resolution: expected WIDTHxHEIGHT such as 1280x720, got {text!r}") \
            from None
    if w < 2 or h < 2:
        raise UsageError(f"resolution: expected at least 2x2, got {text!r}")
    if w * h > 8192 * 8192:
        raise UsageError(f"resolution: expected at most 8192x8192 pixels, got {text!r}")
    return w, h


def check_fps(fps: float, what: str = "fps") -> float:
    """`fps` if it is a frame rate a source can be paced at (`FPS_RANGE`), else `UsageError`.

    Parameters
    ----------
    fps : frames per second.
    what : the parameter the error names (`UsageError.param`; the command line
        maps it to its flag).

    Returns
    -------
    float : `fps` itself.

    Raises
    ------
    UsageError
        If it is not finite or outside `FPS_RANGE`.
    """
    low, high = FPS_RANGE
    if not (math.isfinite(fps) and low <= fps <= high):
        raise UsageError(f"expected a frame rate from {low:g} to {high:g} frames per "
                         f"second, got {fps:g}", param=what)
    return fps


def options_from_config(config: dict) -> dict:
    """Config-file values as `SourceOptions` fields."""
    out: dict = {}
    where = config.get("_path", "the config file")
    try:  # a bad value in the file is bad input (exit 1) that names the file, not a flag
        if "fov" in config:
            out["fov_deg"] = parse_fov(str(config["fov"]))
        if "resolution" in config:
            out["width"], out["height"] = parse_resolution(config["resolution"])
    except UsageError as exc:
        raise InputError(f"{where}: {exc}") from None
    if "fps" in config:
        out["fps"] = check_fps(float(config["fps"]), f"fps in {config.get('_path', 'the config')}")
    for key in ("mirrored", "exposure_lock"):
        if key in config:
            out[key] = bool(config[key])
    if "projection" in config:
        if config["projection"] not in CAMERA_MODELS:
            raise InputError(f"{config['_path']}: projection should be one of "
                             f"{', '.join(CAMERA_MODELS)}, got {config['projection']!r}")
        out["projection"] = config["projection"]
    for key in ("widen", "yaw", "pitch"):
        if key in config:
            out[key if key == "widen" else f"{key}_deg"] = float(config[key])
    return out


# -- sources -----------------------------------------------------------------------------------

class Source:
    """A source of frames. `read()` returns the next `Frame`, or None at the normal end (a
    file or sequence exhausted); a camera or stream that fails raises `SourceLostError`."""

    kind: SourceKind
    #: cameras and streams run at their own pace; files can go as fast as the pipeline
    realtime_default: bool = False
    #: the pace of a file in real-time mode (frames per second), None if unknown
    nominal_fps: float | None = None
    width: int
    height: int
    notes: list[str]

    def read(self) -> Frame | None:  # pragma: no cover - interface
        """The next frame (linear RGB or 8-bit encoded pixels, its time and statistics).

        Returns
        -------
        Frame or None : None at the normal end (a file or sequence exhausted).

        Raises
        ------
        SourceLostError
            If a camera or stream stops delivering.
        """
        raise NotImplementedError

    #: what `set_exposure_ev` changes, in the backend's own words (docs/hdr.md)
    exposure_control: str = "none"

    def set_exposure_ev(self, ev: float) -> bool:
        """Ask for an exposure `ev` stops from the level the source had at the first call (auto
        exposure is turned off then), for the frames read after it. Returns False where the
        source cannot (files, streams, a backend without the property); a camera may also
        accept the request and ignore it, which only its frames tell (camlight.bracketing
        probes them).

        Parameters
        ----------
        ev : the exposure in EV stops (a factor of 2^ev) relative to that first level.

        Returns
        -------
        bool : whether the request was made (this base: False).
        """
        return False

    def close(self) -> None:
        """Release the device or file (also on leaving a ``with`` block; this base: nothing)."""
        pass

    def describe(self) -> str:  # pragma: no cover - interface
        """What the source is, in a few words, for messages and the live status line.

        Returns
        -------
        str
        """
        raise NotImplementedError

    def __enter__(self) -> "Source":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def camera_backend() -> tuple[int, str]:
    """(OpenCV backend id, name) of the platform's camera API.

    Returns
    -------
    backend : the ``cv2.CAP_*`` id (V4L2, AVFoundation, Media Foundation, else CAP_ANY).
    name : its name, as messages give it.
    """
    if sys.platform.startswith("linux"):
        return cv2.CAP_V4L2, "V4L2"
    if sys.platform == "darwin":
        return cv2.CAP_AVFOUNDATION, "AVFoundation"
    if sys.platform.startswith("win"):
        return cv2.CAP_MSMF, "Media Foundation"
    return cv2.CAP_ANY, "any"


def list_devices_hint() -> str:
    """How to list the cameras on this platform.

    Returns
    -------
    str : one clause for an error message (on Linux, also which /dev/video* are present).
    """
    if sys.platform.startswith("linux"):
        found = sorted(_glob.glob("/dev/video*"))
        present = (f"present here: {', '.join(found)}" if found
                   else "no /dev/video* device is present here")
        return (f"list the cameras with `v4l2-ctl --list-devices` (package v4l-utils) or "
                f"`ls /dev/video*` ({present}); /dev/videoN is index N")
    if sys.platform == "darwin":
        return ("list the cameras with `system_profiler SPCameraDataType`; indices count from 0 "
                "in that order, and the terminal needs camera permission (System Settings > "
                "Privacy & Security > Camera)")
    if sys.platform.startswith("win"):
        return ("list the cameras in Device Manager > Cameras, or with "
                "`ffmpeg -list_devices true -f dshow -i dummy`; indices count from 0")
    return "list the cameras with your system's device tools; indices count from 0"


def _quiet_opencv():
    """OpenCV logs its own warnings for a device that does not open or a stream that times out
    ("[ WARN:0@30.0] ..."); camlight says what failed itself, in one line. Set OPENCV_LOG_LEVEL
    in the environment to see OpenCV's messages again."""
    if "OPENCV_LOG_LEVEL" in os.environ:
        return None
    try:
        return cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)
    except AttributeError:  # pragma: no cover - older builds
        return None


def _quiet_ffmpeg() -> None:
    """FFmpeg's own decoder chatter ("[h264 @ 0x...] A non-intra slice ...") would break the
    one-line stderr promise; camlight reports what fails itself. OpenCV reads the level when
    it first opens a capture, so it is set then (not on import); set OPENCV_FFMPEG_LOGLEVEL in
    the environment to see FFmpeg's messages again (e.g. 24 for warnings)."""
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")


def _restore_opencv(level) -> None:
    if level is not None:
        cv2.utils.logging.setLogLevel(level)


class _CaptureSource(Source):
    """Shared by cameras, streams and video files: an OpenCV VideoCapture."""

    def __init__(self):
        self.cap: cv2.VideoCapture | None = None
        self.index = 0
        self.notes = []
        self._pending: np.ndarray | None = None
        self._t0 = time.perf_counter()

    def _open_capture(self, target, backend: int, params: list[int] | None = None) -> None:
        """cv2.VideoCapture(target, backend[, params]), without OpenCV's own warning lines for
        a target that does not open: camlight says what failed, in one line."""
        _quiet_ffmpeg()
        level = _quiet_opencv()
        try:
            self.cap = (cv2.VideoCapture(target, backend, params) if params
                        else cv2.VideoCapture(target, backend))
        finally:
            _restore_opencv(level)

    def _read_bgr(self) -> np.ndarray | None:
        """One cap.read(), quietly (see `_quiet_opencv`); None if it delivered nothing."""
        level = _quiet_opencv()
        try:
            ok, bgr = self.cap.read()
        except cv2.error:
            ok, bgr = False, None
        finally:
            _restore_opencv(level)
        return bgr if ok and bgr is not None and bgr.size else None

    def _first(self, timeout_s: float) -> np.ndarray | None:
        deadline = time.perf_counter() + timeout_s
        while True:
            bgr = self._read_bgr()
            if bgr is not None:
                return bgr
            if time.perf_counter() >= deadline:
                return None
            time.sleep(0.05)

    def _open_first(self, timeout_s: float, error: CamlightError) -> None:
        """Keep the first frame (a capture that opens but never delivers is not a source) and
        take the size from it; close and raise `error` if none comes within `timeout_s`."""
        first = self._first(timeout_s) if self.cap is not None and self.cap.isOpened() else None
        if first is None:
            self.close()
            raise error
        self._pending = first
        self.height, self.width = first.shape[:2]

    def _next_bgr(self) -> np.ndarray | None:
        """The frame kept from opening, else the next one decoded; None when there is none."""
        if self._pending is not None:
            bgr, self._pending = self._pending, None
            return bgr
        return self._read_bgr() if self.cap is not None else None

    def _frame(self, bgr: np.ndarray, time_s: float) -> Frame:
        return self._encoded_frame(EncodedFrame(bgr, "bgr"), time_s)

    def _encoded_frame(self, encoded: EncodedFrame, time_s: float) -> Frame:
        captured_at = time.perf_counter()
        h, w = encoded.shape[:2]
        if (h, w) != (self.height, self.width):
            raise SourceLostError(f"{self.describe()} changed its frame size from "
                                  f"{self.width}x{self.height} to {w}x{h}")
        frame = Frame(self.index, time_s, captured_at, encoded, _encoded_stats(encoded), None,
                      getattr(self, "_exposure_ev", None))
        self.index += 1
        return frame

    def close(self) -> None:
        if self.cap is not None:
            self.cap.release()
            self.cap = None


class CameraSource(_CaptureSource):
    """A camera by index, through the platform's backend (`camera_backend`)."""

    kind = "camera"
    realtime_default = True

    def __init__(self, index: int, options: SourceOptions):
        super().__init__()
        self.device = int(index)
        backend, self.backend_name = camera_backend()
        if sys.platform.startswith("linux") and not os.path.exists(f"/dev/video{index}"):
            raise SourceOpenError(f"camera {index} does not exist (no /dev/video{index}); "
                                  f"{list_devices_hint()}")
        self._open_capture(self.device, backend)
        if not self.cap.isOpened():
            raise SourceOpenError(f"camera {index} could not be opened through "
                                  f"{self.backend_name} (absent, or in use by another "
                                  f"program?); {list_devices_hint()}")
        self._configure(options)
        self._open_first(_CAMERA_FIRST_FRAME_S, SourceOpenError(
            f"camera {index} opened but delivered no frame within {_CAMERA_FIRST_FRAME_S:g} s "
            f"(in use by another program, or an unsupported resolution?); "
            f"{list_devices_hint()}"))
        if options.width and (options.width, options.height) != (self.width, self.height):
            self.notes.append(f"asked camera {index} for {options.width}x{options.height}, it "
                              f"delivers {self.width}x{self.height}")
        fps = self.cap.get(cv2.CAP_PROP_FPS)
        self.nominal_fps = fps if fps and fps > 0 else None
        self._t0 = time.perf_counter()

    def _configure(self, options: SourceOptions) -> None:
        cap = self.cap
        cap.set(cv2.CAP_PROP_BUFFERSIZE, 1)  # the newest frame, not a backlog (where supported)
        if options.width:
            cap.set(cv2.CAP_PROP_FRAME_WIDTH, options.width)
            cap.set(cv2.CAP_PROP_FRAME_HEIGHT, options.height)
        if options.fps:
            if not cap.set(cv2.CAP_PROP_FPS, options.fps):
                self.notes.append(f"{self.backend_name} did not accept {options.fps:g} fps")
        if options.exposure_lock:
            # V4L2: 1 = manual, 3 = aperture priority (auto); DirectShow/MSMF: 0.25 = manual
            manual = 1 if self.backend_name == "V4L2" else 0.25
            exposure = cap.get(cv2.CAP_PROP_EXPOSURE)
            if cap.set(cv2.CAP_PROP_AUTO_EXPOSURE, manual):
                if exposure:
                    cap.set(cv2.CAP_PROP_EXPOSURE, exposure)  # keep the level auto had found
            else:
                self.notes.append(f"exposure lock is not supported by {self.backend_name} for "
                                  f"camera {self.device}; auto exposure stays on")

    @property
    def exposure_control(self) -> str:
        if self.backend_name == "V4L2":
            return "V4L2 exposure_time_absolute, in 100 us steps (ev: base x 2^ev)"
        if self.backend_name in ("Media Foundation", "DirectShow"):
            return f"{self.backend_name} exposure, in log2 seconds (ev: base + ev)"
        return f"{self.backend_name} CAP_PROP_EXPOSURE (units unknown; treated as log2 s)"

    def set_exposure_ev(self, ev: float) -> bool:
        """CAP_PROP_AUTO_EXPOSURE to manual, then CAP_PROP_EXPOSURE relative to the level auto
        exposure had found: V4L2 counts exposure time in 100 us steps (multiply by 2^ev),
        DirectShow and Media Foundation in log2 seconds (add ev)."""
        cap = self.cap
        if cap is None:
            return False
        if getattr(self, "_exposure_base", None) is None:
            base = cap.get(cv2.CAP_PROP_EXPOSURE)
            manual = 1 if self.backend_name == "V4L2" else 0.25
            if not cap.set(cv2.CAP_PROP_AUTO_EXPOSURE, manual) or not math.isfinite(base):
                return False
            if self.backend_name == "V4L2" and base <= 0:
                base = 156.0  # 15.6 ms, a common default, where the driver reports none
            self._exposure_base = float(base)
        base = self._exposure_base
        value = base * 2.0 ** ev if self.backend_name == "V4L2" else base + ev
        if self.backend_name == "V4L2":
            value = max(1.0, round(value))
        ok = bool(cap.set(cv2.CAP_PROP_EXPOSURE, value))
        if ok:  # V4L2's steps round (and stop at 1, 100 us): the frames carry the EV applied
            self._exposure_ev = math.log2(value / base) if self.backend_name == "V4L2" \
                else float(ev)
        return ok

    def read(self) -> Frame | None:
        deadline = time.perf_counter() + _CAMERA_LOST_S
        while True:
            bgr = self._next_bgr()
            if bgr is not None:
                return self._frame(bgr, time.perf_counter() - self._t0)
            if self.cap is None or time.perf_counter() >= deadline:
                break
            time.sleep(0.02)
        raise SourceLostError(f"camera {self.device} stopped delivering frames after "
                              f"{self.index} (unplugged?); the last outputs are kept")

    def describe(self) -> str:
        return f"camera {self.device} ({self.backend_name})"


class StreamSource(_CaptureSource):
    """A network stream (URL), through FFmpeg; its end is a lost stream."""

    kind = "stream"
    realtime_default = True

    def __init__(self, url: str, options: SourceOptions):
        super().__init__()
        self.url = url
        started = time.perf_counter()
        # FFmpeg's own timeouts (its default waits 30 s for a server that never answers and
        # blocks a read of a stalled stream for longer): the ones docs/live.md states
        self._open_capture(url, cv2.CAP_FFMPEG, [
            cv2.CAP_PROP_OPEN_TIMEOUT_MSEC, int(_CAMERA_FIRST_FRAME_S * 1000),
            cv2.CAP_PROP_READ_TIMEOUT_MSEC, int(_CAMERA_LOST_S * 1000)])
        left = max(0.0, _CAMERA_FIRST_FRAME_S - (time.perf_counter() - started))
        self._open_first(left, SourceOpenError(
            f"{url}: the stream could not be opened or sent no frame within "
            f"{_CAMERA_FIRST_FRAME_S:g} s"))
        self._t0 = time.perf_counter()

    def read(self) -> Frame | None:
        started = time.perf_counter()
        bgr = self._next_bgr()
        if bgr is None:
            waited = time.perf_counter() - started
            if waited >= 0.8 * _CAMERA_LOST_S:
                raise SourceLostError(f"{self.url}: the stream stopped delivering frames (none "
                                      f"for {_CAMERA_LOST_S:g} s) after {self.index} frames; "
                                      f"the last outputs are kept")
            raise SourceLostError(f"{self.url}: the stream ended after {self.index} frames; "
                                  f"the last outputs are kept")
        return self._frame(bgr, time.perf_counter() - self._t0)

    def describe(self) -> str:
        return self.url


class _PyAVDecoder:
    """A video file decoded by PyAV (FFmpeg's libraries), one thread, frames as decoded: 4:2:0
    video-level frames stay planar (`YUV420Frame`, converted to RGB only where read), any
    other pixel format is converted to RGB by FFmpeg. Where PyAV is not installed or cannot
    read the file, `open` gives None and OpenCV decodes instead."""

    def __init__(self, container, stream, error: type[Exception]):
        self.container, self.stream = container, stream
        self._error = error  # av.error.FFmpegError: a read that fails ends the file
        self._frames = container.decode(stream)

    @classmethod
    def open(cls, path: Path) -> "_PyAVDecoder | None":
        try:
            import av
        except ImportError:
            return None
        try:
            container = av.open(str(path))
        except (av.error.FFmpegError, OSError, ValueError):
            return None
        if not container.streams.video:
            container.close()
            return None
        stream = container.streams.video[0]
        # frame threads cost CPU time to hand frames around, and a live source decodes at
        # the clip's pace anyway; one thread decodes a 1280 x 720 frame in about 1.3 ms
        stream.thread_type = "SLICE"
        stream.thread_count = 1
        return cls(container, stream, av.error.FFmpegError)

    @property
    def fps(self) -> float:
        rate = self.stream.average_rate or self.stream.guessed_rate
        return float(rate) if rate else 0.0

    def read(self) -> EncodedFrame | None:
        try:
            frame = next(self._frames)
        except (StopIteration, self._error):
            return None
        # video levels (colour range 1, or 0: unspecified) with BT.601's matrix, as OpenCV's
        # own conversion assumes; full range (2, JPEG) and other formats go through FFmpeg
        if frame.format.name == "yuv420p" and int(frame.color_range or 0) != 2:
            y, u, v = (np.frombuffer(p, np.uint8).reshape(p.height, p.line_size)[:, :p.width]
                       for p in frame.planes)
            return YUV420Frame(y, u, v)
        return EncodedFrame(frame.to_ndarray(format="rgb24"), "rgb")

    def rewind(self) -> None:
        self.container.seek(0)
        self._frames = self.container.decode(self.stream)

    def close(self) -> None:
        self.container.close()


class VideoSource(_CaptureSource):
    """A video file, decoded by PyAV where it is installed (one thread; 4:2:0 frames converted
    to RGB only where they are read), else by OpenCV's FFmpeg backend. Frame times are
    index / fps."""

    kind = "video"

    def __init__(self, path: str | os.PathLike, options: SourceOptions, loop: bool = False):
        super().__init__()
        self.path = Path(path)
        self.loop = loop
        if not self.path.exists():
            raise InputError(f"{self.path}: no such file")
        if not self.path.is_file():
            raise InputError(f"{self.path}: not a file")
        if not os.access(self.path, os.R_OK):
            raise InputError(f"{self.path}: permission denied")
        self._decoder = _PyAVDecoder.open(self.path)
        first = self._decoder.read() if self._decoder is not None else None
        if first is not None:
            self.backend_name = "PyAV"
            self._pending_encoded = first
            self.height, self.width = first.shape[:2]
            fps = self._decoder.fps
        else:
            if self._decoder is not None:  # PyAV opened it but decodes nothing: OpenCV tries
                self._decoder.close()
                self._decoder = None
            self.backend_name = "OpenCV FFmpeg"
            self._open_capture(str(self.path), cv2.CAP_FFMPEG, [cv2.CAP_PROP_N_THREADS, 1])
            self._open_first(0.0, InputError(
                f"{self.path}: not a video OpenCV can decode (corrupt, empty, or a codec this "
                f"OpenCV build lacks; try `ffprobe {self.path}`)"))
            fps = self.cap.get(cv2.CAP_PROP_FPS)
        self.nominal_fps = fps if fps and math.isfinite(fps) and 0 < fps < 1000 else 30.0
        if not (fps and 0 < fps < 1000):
            self.notes.append(f"{self.path.name}: no frame rate in the file, assuming 30 fps")
        self._offset_s = 0.0

    def _next_encoded(self) -> EncodedFrame | None:
        if self._decoder is None:
            bgr = self._next_bgr()
            return None if bgr is None else EncodedFrame(bgr, "bgr")
        if self._pending_encoded is not None:
            frame, self._pending_encoded = self._pending_encoded, None
            return frame
        return self._decoder.read()

    def read(self) -> Frame | None:
        encoded = self._next_encoded()
        if encoded is None:
            if not (self.loop and self.index > 0 and (self.cap is not None
                                                      or self._decoder is not None)):
                return None
            if self._decoder is not None:
                self._decoder.rewind()
            else:
                self.cap.set(cv2.CAP_PROP_POS_FRAMES, 0)
            encoded = self._next_encoded()
            if encoded is None:
                return None
        return self._encoded_frame(encoded, self.index / self.nominal_fps)

    def close(self) -> None:
        if getattr(self, "_decoder", None) is not None:
            self._decoder.close()
            self._decoder = None
        super().close()

    def describe(self) -> str:
        return str(self.path)


class ImageSequenceSource(Source):
    """Image files in sorted order (PNG, JPEG, ... are sRGB; EXR and HDR are linear)."""

    kind = "images"

    def __init__(self, paths: list[Path], options: SourceOptions, what: str):
        self.paths = paths
        self.what = what
        self.notes = []
        self.index = 0
        self.nominal_fps = check_fps(options.fps) if options.fps else 30.0
        first = self._load(paths[0])
        self.height, self.width = first[0].shape[:2]
        self._pending = first

    def _load(self, path: Path) -> tuple[np.ndarray | EncodedFrame, dict]:
        if path.suffix.lower() in HDR_EXTENSIONS:
            linear = read_frame(path)
            return linear, _linear_stats(linear)
        try:
            bgr = decode_image(path, cv2.IMREAD_ANYDEPTH | cv2.IMREAD_ANYCOLOR)
        except InputError as exc:
            raise InputError(f"{exc} (frame {self.index} of {self.what})") from None
        if bgr.dtype != np.uint8:
            linear = read_frame(path)  # 16-bit and float images: the general reader
            return linear, _linear_stats(linear)
        return _encoded_bgr8(bgr)

    def read(self) -> Frame | None:
        if self._pending is not None:
            (pixels, stats), self._pending = self._pending, None
        elif self.index >= len(self.paths):
            return None
        else:
            pixels, stats = self._load(self.paths[self.index])
            if pixels.shape[:2] != (self.height, self.width):
                raise InputError(f"{self.paths[self.index]}: {pixels.shape[1]}x"
                                 f"{pixels.shape[0]}, but {self.what} started at "
                                 f"{self.width}x{self.height}")
        frame = Frame(self.index, self.index / self.nominal_fps, time.perf_counter(), pixels,
                      stats)
        self.index += 1
        return frame

    def describe(self) -> str:
        return f"{self.what} ({len(self.paths)} images)"


class SimulatedSource(Source):
    """A webcam looking around a lat-long panorama, turning about +y at `sim_turn_deg_s`.

    Frame n shows the panorama turned by yaw = turn * n / fps, as `capture.WebcamSimulator`
    renders it with its `fast` lookup (one sample per pixel, one `cv2.remap` a frame). The
    exposure k is fixed at the first frame's (mean luminance 0.18, as a camera with its exposure
    locked); frames are clipped, sRGB-encoded, given optional Gaussian noise and quantized to 8
    bits by the simulator, then decoded like a real camera's.
    """

    kind = "sim"
    realtime_default = True

    def __init__(self, panorama: str | os.PathLike, options: SourceOptions):
        self.path = DEMO_PANORAMA if str(panorama) in ("", "demo") else Path(panorama)
        self.notes = []
        panorama = read_panorama(self.path, exact_ratio=True)  # the turning assumes 2:1
        self.width, self.height = options.width or 640, options.height or 480
        self.camera = options.camera(self.width, self.height)
        self.nominal_fps = check_fps(options.fps) if options.fps else 30.0
        self.turn_rad_s = math.radians(options.sim_turn_deg_s)
        self.noise = float(options.sim_noise)
        self.rng = np.random.default_rng(options.seed)
        self.index = 0
        self.simulator = WebcamSimulator(panorama, self.camera, supersample=1,
                                         noise_std=self.noise, fast=True)
        self.exposure = self.simulator.exposure_for(self.simulator.radiance(0.0))
        #: the EV asked with set_exposure_ev (the simulated webcam honours it exactly)
        self.exposure_ev: float | None = None

    exposure_control = "simulated: the frame's exposure k times 2^ev, exactly"

    def set_exposure_ev(self, ev: float) -> bool:
        self.exposure_ev = float(ev)
        return True

    def _radiance(self, yaw_rad: float) -> np.ndarray:
        return self.simulator.radiance(yaw_rad) * np.float32(self.exposure)

    def frame_yaw(self, index: int) -> float:
        return self.turn_rad_s * index / self.nominal_fps

    def encoded(self, index: int) -> np.ndarray:
        """The 8-bit RGB frame `index` as the simulated camera delivers it."""
        linear = self._radiance(self.frame_yaw(index))
        if self.exposure_ev:
            linear *= np.float32(2.0 ** self.exposure_ev)
        return self.simulator.codes(linear, self.rng)

    def read(self) -> Frame | None:
        rgb8 = self.encoded(self.index)
        captured_at = time.perf_counter()
        encoded, stats = _encoded_bgr8(rgb8, "rgb")
        frame = Frame(self.index, self.index / self.nominal_fps, captured_at, encoded, stats,
                      None, self.exposure_ev)
        self.index += 1
        return frame

    def describe(self) -> str:
        return f"simulated webcam around {self.path.name}"


def _image_paths(spec: str) -> list[Path]:
    path = Path(spec)
    if path.is_dir():
        exts = LDR_EXTENSIONS + HDR_EXTENSIONS
        return sorted(p for p in path.iterdir() if p.suffix.lower() in exts)
    return [Path(p) for p in sorted(_glob.glob(spec)) if Path(p).is_file()]


def open_source(spec: str | int, options: SourceOptions | None = None, *,
                loop: bool = False) -> Source:
    """Open the source that `spec` names (see the module docstring).

    Parameters
    ----------
    spec : a camera index (``0``), a URL (``rtsp://...``), a video file, an image glob or a
        folder, an image file, or ``sim:PANORAMA`` (``sim:demo``).
    options : what the user states about the source (size, frame rate, camera model); None:
        the defaults.
    loop : a video file starts over at its end instead of ending.

    Returns
    -------
    Source : opened, its `width` and `height` known (a camera, stream, video or image
        sequence has read its first frame to learn them).

    Raises
    ------
    UsageError
        If `spec` is empty.
    InputError
        A file or glob that is missing or cannot be decoded.
    SourceOpenError
        A camera or stream that does not open or sends no first frame.
    """
    options = options or SourceOptions()
    spec = str(spec).strip()
    if not spec:
        raise UsageError("empty; expected a camera index, a video, an image glob or "
                         "sim:PANORAMA", param="spec")
    if spec.isdigit():
        return CameraSource(int(spec), options)
    if spec.startswith("sim:"):
        return SimulatedSource(spec[4:], options)
    if "://" in spec:
        return StreamSource(spec, options)
    if any(c in spec for c in "*?[") or Path(spec).is_dir():
        paths = _image_paths(spec)
        if not paths:
            raise InputError(f"{spec}: no image files match")
        return ImageSequenceSource(paths, options, spec)
    if Path(spec).suffix.lower() in LDR_EXTENSIONS + HDR_EXTENSIONS:
        if not Path(spec).exists():
            raise InputError(f"{spec}: no such file")
        return ImageSequenceSource([Path(spec)], options, spec)
    return VideoSource(spec, options, loop=loop)
