"""Network streams (``rtsp://...``, ``http://...``: the schemes of `STREAM_SCHEMES`), through
OpenCV's FFmpeg.
"""

from __future__ import annotations

import time

import cv2

from ._capture import _CAMERA_FIRST_FRAME_S, _CAMERA_LOST_S, _CaptureSource
from .base import Frame, SourceLostError, SourceOpenError
from .options import SourceOptions

__all__ = [
    "STREAM_SCHEMES",
    "StreamSource",
]


#: the URL schemes read as a network stream: FFmpeg's protocols that carry a live stream (srt
#: only where FFmpeg was built with libsrt); `open_source` refuses another ``scheme://`` that
#: no registered source claims (`opening.SOURCE_SCHEMES`), naming these
STREAM_SCHEMES = ("rtsp", "rtsps", "rtmp", "rtmps", "http", "https", "udp", "tcp", "rtp", "srt")


class StreamSource(_CaptureSource):
    """A network stream (URL), through FFmpeg; its end is a lost stream.

    Parameters
    ----------
    url : the stream's address (``scheme://...``, a scheme of `STREAM_SCHEMES`).
    options : the source's options (its camera, resolution, fps).
    """

    kind = "stream"
    finite = False  # its end is a fault (SourceLostError), not the normal end
    lossless = False
    recorded = False
    realtime_default = True

    def __init__(self, url: str, options: SourceOptions):
        super().__init__(options.decode_table)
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
