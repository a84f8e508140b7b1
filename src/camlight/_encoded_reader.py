"""The fast path's reader of 8-bit frames: only the pixels around the fast operator's sample
points decoded (the pipeline's; re-exported by pipeline.py)."""

from __future__ import annotations

import math

import cv2
import numpy as np

from .colour import EncodedFrame


class _EncodedReader:
    """Reads an 8-bit frame (`EncodedFrame`, or `YUV420Frame`, whose gather converts the
    gathered pixels from YUV) at the fast operator's sample points, decoding only the 2 x 2
    pixels around each: those are gathered into a small image of 2 x 2 blocks (one
    nearest-pixel remap of the codes), decoded there, and read by the same bilinear remap
    at the same fractions. The points are multiples of 1/4096 pixel (`filtering.fast`), so
    their block coordinates are exact and the values are bit-identical to remapping the whole
    decoded frame (a test holds it); for a 1280 x 720 frame, 2% of its pixels are decoded."""

    def __init__(self, cols: np.ndarray, rows: np.ndarray, width: int, height: int):
        x = cols.astype(np.float64).ravel()
        y = rows.astype(np.float64).ravel()
        ax, ay = np.floor(x), np.floor(y)
        # a block is the pixels (clamp(ax), clamp(ax + 1)) x (clamp(ay), clamp(ay + 1)):
        # anchors beyond -1 or the last pixel read the same (BORDER_REPLICATE) pixels
        kx = np.clip(ax, -1, width - 1).astype(np.int64)
        ky = np.clip(ay, -1, height - 1).astype(np.int64)
        keys, inverse = np.unique((ky + 1) * (width + 1) + (kx + 1), return_inverse=True)
        n = keys.size
        g = max(1, math.isqrt(max(n - 1, 0)) + 1)  # g x g blocks, and one spare row/column
        gh = (n + g - 1) // g
        bx, by = 2 * (np.arange(n) % g), 2 * (np.arange(n) // g)
        src_x = np.zeros((2 * gh + 2, 2 * g + 2), np.float32)
        src_y = np.zeros_like(src_x)
        key_x, key_y = keys % (width + 1) - 1, keys // (width + 1) - 1
        for dy in (0, 1):
            for dx in (0, 1):
                src_x[by + dy, bx + dx] = np.clip(key_x + dx, 0, width - 1)
                src_y[by + dy, bx + dx] = np.clip(key_y + dy, 0, height - 1)
        # the gather's integer coordinates as OpenCV's fixed-point pairs: half the memory
        self.gather_map, _ = cv2.convertMaps(src_x, src_y, cv2.CV_16SC2, nninterpolation=True)
        # the same pixels' chroma samples in a 4:2:0 frame (camlight.colour.YUV420Frame)
        self.chroma_map = self.gather_map // 2
        inverse = inverse.ravel()
        self.cols = (bx[inverse] + (x - ax)).astype(np.float32).reshape(cols.shape)
        self.rows = (by[inverse] + (y - ay)).astype(np.float32).reshape(rows.shape)
        # exact only where the fraction survived the move (points on the 1/4096 grid)
        self.exact = bool(np.array_equal(self.cols.astype(np.float64).ravel() - bx[inverse],
                                         x - ax) and
                          np.array_equal(self.rows.astype(np.float64).ravel() - by[inverse],
                                         y - ay))

    def read(self, frame: EncodedFrame) -> np.ndarray:
        """(points..., 3) float32 linear RGB at the points, as remapping `frame.linear`."""
        linear = frame.gather(self.gather_map, self.chroma_map)
        return cv2.remap(linear, self.cols, self.rows, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)
