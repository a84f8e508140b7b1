"""What a source is opened with: `SourceOptions` (field of view, lens, resolution, fps, loop,
exposure) and the live config file they may come from (`load_config`, `options_from_config`).
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..camera import CAMERA_MODELS, Camera, parse_fov
from ..errors import InputError, UsageError
from ..response import ResponseCurve

__all__ = [
    "CONFIG_KEYS",
    "DEFAULT_FOV_DEG",
    "FPS_RANGE",
    "SourceOptions",
    "check_fps",
    "default_config_path",
    "load_config",
]


#: a common webcam's field of view, used (with a note) when none is given
DEFAULT_FOV_DEG = (62.0, 48.0)
#: the frame rates a source may be asked for or paced at (a frame a millisecond .. one in 1000 s)
FPS_RANGE = (1e-3, 1000.0)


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
    response : the camera's response curve (CAMERA.json's ``response``,
        `camlight.response.camera_response`): its 8-bit frames are decoded by its table (and
        the simulated webcam encodes by it); None = sRGB.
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
    response: ResponseCurve | None = None

    @property
    def decode_table(self) -> np.ndarray | None:
        """The (256,) float32 table the source's 8-bit frames are decoded by, or None (sRGB's,
        `camlight.colour.SRGB_DECODE_LUT`: no curve, or an sRGB one)."""
        curve = self.response
        return None if curve is None or curve.is_srgb else curve.table()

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
