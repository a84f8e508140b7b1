"""Frames a browser sends (getUserMedia, over `camlight serve`'s WebSocket): the network source
nearest to hand, fed by whoever holds it (`BrowserSource.push_jpeg`) rather than read from a
device or a file. Frames are never written anywhere: decoded, used and dropped.
"""

from __future__ import annotations

import threading
import time

import cv2
import numpy as np

from ..colour import luminance
from ..errors import InputError
from ..io import check_image_data, decode_8bit
from .base import Frame, Source

__all__ = ["BrowserSource"]


class BrowserSource(Source):
    """Frames a browser sends over the WebSocket (getUserMedia), decoded and resized to the
    camera's width x height. Only the newest frame is kept; `read` waits for it. Frames are
    never written anywhere: they are decoded, used, and dropped.

    Parameters
    ----------
    width, height : the camera's frame size in pixels; frames of another size are resized.
    table : the (256,) float32 table the frames' 8-bit codes are decoded by (the camera's
        response curve, `sources.SourceOptions.decode_table`); None: sRGB.
    """

    kind = "camera"
    finite = False  # it ends when closed, not on its own
    lossless = False  # the browser sends at its own pace; only the newest frame is kept
    recorded = False
    realtime_default = True
    nominal_fps = None

    def __init__(self, width: int, height: int, table: np.ndarray | None = None):
        self.width, self.height = int(width), int(height)
        self.table = table
        self.notes: list[str] = []
        self.index = 0
        self.received = 0
        self._cond = threading.Condition()
        self._frame: Frame | None = None
        self._closed = False
        self._start = time.perf_counter()

    def push_jpeg(self, data: bytes) -> None:
        """Decode one JPEG or PNG frame; raise InputError if it is not an image (or claims
        more pixels than camlight reads: a decompression bomb is refused from its header).

        The frame replaces any not yet read; its pixels are decoded to linear (from sRGB, or
        by `table`).

        Parameters
        ----------
        data : the encoded image.

        Raises
        ------
        InputError
            If OpenCV cannot decode it, or its header claims too many pixels.
        """
        check_image_data(data, "frame")
        bgr = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
        if bgr is None:
            raise InputError("frame: not a JPEG or PNG image")
        if bgr.shape[:2] != (self.height, self.width):
            bgr = cv2.resize(bgr, (self.width, self.height), interpolation=cv2.INTER_AREA)
        rgb = np.ascontiguousarray(bgr[..., ::-1])
        linear = decode_8bit(rgb) if self.table is None else self.table[rgb]
        now = time.perf_counter()
        lum = luminance(linear)
        exposure = {"mean_luminance": round(float(lum.mean()), 6),
                    "clipped_fraction": round(float((bgr >= 255).any(axis=-1).mean()), 6),
                    "dark_fraction": round(float((bgr <= 4).all(axis=-1).mean()), 6)}
        with self._cond:
            self._frame = Frame(self.index, now - self._start, now, linear, exposure)
            self.index += 1
            self.received += 1
            self._cond.notify_all()

    def read(self) -> Frame | None:
        """The newest frame pushed, waiting for one (linear RGB pixels, (H, W, 3) float32).

        Returns
        -------
        Frame or None : None once closed with no frame waiting.
        """
        with self._cond:
            while self._frame is None and not self._closed:
                self._cond.wait(0.1)
            frame, self._frame = self._frame, None
            return frame

    def close(self) -> None:
        """End `read`'s wait: it returns None from now on."""
        with self._cond:
            self._closed = True
            self._cond.notify_all()

    def describe(self) -> str:
        """One line: "browser camera WxH".

        Returns
        -------
        str
        """
        return f"browser camera {self.width}x{self.height}"
