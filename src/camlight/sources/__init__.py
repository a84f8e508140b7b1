"""Live frame sources: cameras, video files and streams, image sequences, a simulated webcam.

One `--source` argument names them all (`open_source`):

=====================  ==============================================================
``0``, ``1``, ...      a camera index, opened with OpenCV's VideoCapture and the platform's
                       backend (V4L2 on Linux, AVFoundation on macOS, Media Foundation on
                       Windows)
``rtsp://...``         a network stream (a scheme of `STREAM_SCHEMES`: rtsp, http, udp, ...),
                       through FFmpeg
``clip.mp4``           a video file (anything OpenCV's FFmpeg decodes)
``shots/*.png``        an image glob (or a folder): the files in sorted order
``sim:PANORAMA``       a simulated webcam slowly turning around a lat-long panorama
                       (``sim:demo`` is the shipped one)
=====================  ==============================================================

An address that starts with a registered prefix (`SOURCE_SCHEMES`; ``sim:`` is one) goes to
that prefix's opener first: a new source claims its own (``webrtc://``) with
`register_source_scheme`, in its own module imported below.

Every source delivers `Frame` objects: linear float32 RGB (8-bit frames are decoded from sRGB
with a table), the time of the frame (media time for files, capture clock for cameras), the
moment it was read (for latency) and exposure statistics.

Faults are `CamlightError`s with an exit code of their own (docs/live.md): a camera that does
not open is `SourceOpenError` (exit 3, with how to list the devices); a camera or stream that
stops delivering is `SourceLostError` (exit 4). The end of a file or sequence is the normal end
(`Source.read` returns None).

One concern a module, each name re-exported here: `base` (`Source`, `Frame`, the faults),
`options` (`SourceOptions`, the config file), `cameras` (with their exposure controls), `streams`,
`video`, `files` (image globs and folders), `simulated` (``sim:PANORAMA``), `opening`
(`open_source`), `browser` (`BrowserSource`: the frames a browser sends `camlight serve`);
`_capture` is the OpenCV capture under cameras, streams and videos. What a source is (`finite`,
`lossless`, `recorded`) it declares on itself (`Source`); the live loop and the commands decide
on that, never on its `kind`.
"""

from __future__ import annotations

from .base import Frame, Source, SourceKind, SourceLostError, SourceOpenError, _decode_bgr8_codes
from .options import (CONFIG_KEYS, DEFAULT_FOV_DEG, FPS_RANGE, SourceOptions, check_fps,
    default_config_path, load_config, options_from_config, parse_resolution)
from .cameras import CameraSource, camera_backend, list_devices_hint
from .streams import STREAM_SCHEMES, StreamSource
from .video import VideoSource, _PyAVDecoder
from .files import ImageSequenceSource
from .simulated import DEMO_PANORAMA, SimulatedSource
from .opening import SOURCE_SCHEMES, SourceOpener, open_source, register_source_scheme
from .browser import BrowserSource

__all__ = [
    "BrowserSource",
    "CONFIG_KEYS",
    "DEFAULT_FOV_DEG",
    "FPS_RANGE",
    "Frame",
    "SOURCE_SCHEMES",
    "STREAM_SCHEMES",
    "Source",
    "SourceKind",
    "SourceLostError",
    "SourceOpenError",
    "SourceOpener",
    "SourceOptions",
    "camera_backend",
    "check_fps",
    "default_config_path",
    "list_devices_hint",
    "load_config",
    "open_source",
    "register_source_scheme",
]

