"""Video files: decoded by PyAV where installed (planar 4:2:0 frames kept as `YUV420Frame`,
converted where read), else by OpenCV's FFmpeg; paced by media time, looped on request.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import cv2
import numpy as np

from ..colour import EncodedFrame, YUV420Frame
from ..errors import InputError
from ._capture import _CaptureSource
from .base import Frame
from .options import SourceOptions

__all__ = [
    "VideoSource",
]


class _PyAVDecoder:
    """A video file decoded by PyAV (FFmpeg's libraries), one thread, frames as decoded: 4:2:0
    video-level frames stay planar (`YUV420Frame`, converted to RGB only where read), any
    other pixel format is converted to RGB by FFmpeg. Where PyAV is not installed or cannot
    read the file, `open` gives None and OpenCV decodes instead."""

    def __init__(self, container, stream, error: type[Exception]):
        self.container, self.stream = container, stream
        #: the frames' decode table (the source's `SourceOptions.decode_table`; None: sRGB)
        self.table: np.ndarray | None = None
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
            return YUV420Frame(y, u, v, self.table)
        return EncodedFrame(frame.to_ndarray(format="rgb24"), "rgb", self.table)

    def rewind(self) -> None:
        self.container.seek(0)
        self._frames = self.container.decode(self.stream)

    def close(self) -> None:
        self.container.close()


class VideoSource(_CaptureSource):
    """A video file, decoded by PyAV where it is installed (one thread; 4:2:0 frames converted
    to RGB only where they are read), else by OpenCV's FFmpeg backend. Frame times are
    index / fps.

    Parameters
    ----------
    path : the video file.
    options : the source's options (its camera, fps).
    loop : start again at the end instead of ending.
    """

    kind = "video"
    finite = True  # unless looped (then False, set when opened)
    lossless = True
    recorded = True

    def __init__(self, path: str | os.PathLike, options: SourceOptions, loop: bool = False):
        super().__init__(options.decode_table)
        self.path = Path(path)
        self.loop = loop
        self.finite = not loop
        if not self.path.exists():
            raise InputError(f"{self.path}: no such file")
        if not self.path.is_file():
            raise InputError(f"{self.path}: not a file")
        if not os.access(self.path, os.R_OK):
            raise InputError(f"{self.path}: permission denied")
        self._decoder = _PyAVDecoder.open(self.path)
        if self._decoder is not None:
            self._decoder.table = self.table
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
            return None if bgr is None else EncodedFrame(bgr, "bgr", self.table)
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
