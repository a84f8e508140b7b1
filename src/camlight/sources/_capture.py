"""OpenCV's VideoCapture under the camera, stream and video sources: opening it quietly
(OpenCV's and FFmpeg's own log lines kept off the terminal), the first frame awaited, frames
read as 8-bit BGR and delivered encoded.
"""

from __future__ import annotations

import os
import time

import cv2
import numpy as np

from ..colour import EncodedFrame
from ..errors import CamlightError
from .base import Frame, Source, SourceLostError, _encoded_stats

_CAMERA_FIRST_FRAME_S = 5.0
_CAMERA_LOST_S = 3.0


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

    def __init__(self, table: np.ndarray | None = None):
        self.cap: cv2.VideoCapture | None = None
        #: the 8-bit frames' decode table (`SourceOptions.decode_table`; None: sRGB)
        self.table = table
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
        return self._encoded_frame(EncodedFrame(bgr, "bgr", self.table), time_s)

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
