"""Image sequences: a glob (``shots/*.png``) or a folder, its files read in sorted order.
"""

from __future__ import annotations

import glob as _glob
import time
from pathlib import Path

import cv2
import numpy as np

from ..colour import EncodedFrame
from ..errors import InputError
from ..io import HDR_EXTENSIONS, LDR_EXTENSIONS, decode_image, read_frame
from .base import Frame, Source, _encoded_bgr8, _linear_stats
from .options import SourceOptions, check_fps

__all__ = [
    "ImageSequenceSource",
]


class ImageSequenceSource(Source):
    """Image files in sorted order (PNG, JPEG, ... are sRGB; EXR and HDR are linear).

    Parameters
    ----------
    paths : the image files, in the order they are read.
    options : the source's options (its camera, fps and loop).
    what : the ``--source`` text they came from, for messages.
    """

    kind = "images"
    finite = True
    lossless = True
    recorded = True

    def __init__(self, paths: list[Path], options: SourceOptions, what: str):
        self.paths = paths
        self.what = what
        self.notes = []
        self.index = 0
        self.nominal_fps = check_fps(options.fps) if options.fps else 30.0
        self.response, self.table = options.response, options.decode_table  # None: sRGB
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
            # 16-bit and float images: the general reader
            linear = read_frame(path, response=self.response)
            return linear, _linear_stats(linear)
        return _encoded_bgr8(bgr, "bgr", self.table)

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


def _image_paths(spec: str) -> list[Path]:
    path = Path(spec)
    if path.is_dir():
        exts = LDR_EXTENSIONS + HDR_EXTENSIONS
        return sorted(p for p in path.iterdir() if p.suffix.lower() in exts)
    return [Path(p) for p in sorted(_glob.glob(spec)) if Path(p).is_file()]
