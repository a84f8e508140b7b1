"""What every picture's own text is drawn with: OpenCV's font, black text on a
picture's white cells."""

from __future__ import annotations

import cv2
import numpy as np


_FONT = cv2.FONT_HERSHEY_SIMPLEX


def _text(img: np.ndarray, text: str, origin_px: tuple[int, int], scale: float,
          colour: tuple[int, int, int] = (0, 0, 0)) -> None:
    """One line of anti-aliased text into `img` in place, its baseline's left end at
    `origin_px` (x, y)."""
    cv2.putText(img, text, origin_px, _FONT, scale, colour, 1, cv2.LINE_AA)


def _text_cell(text: str, width: int, height: int, origin_px: tuple[int, int], line_px: int,
               scale: float) -> np.ndarray:
    """A white (height, width, 3) cell with `text` in black, its lines (split at newlines)
    `line_px` apart, the first's baseline at `origin_px`."""
    img = np.full((height, width, 3), 255, np.uint8)
    x, y = origin_px
    for i, line in enumerate(text.split("\n")):
        _text(img, line, (x, y + line_px * i), scale)
    return img
