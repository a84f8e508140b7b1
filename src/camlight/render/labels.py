"""Text labels on pictures: white text on a dark box, one way for every picture camlight draws.

A label drawn as black text under white text (an "outline") leaves a second, offset copy of the
last letters where the thick black glyphs run wider than the thin white ones ("framee"); a box
behind the text reads on any background without that ghost.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["draw_label", "label_image"]

_FONT = cv2.FONT_HERSHEY_SIMPLEX


def label_image(text: str, scale: float = 0.5, pad_px: int = 4) -> np.ndarray:
    """A label on its own: (h, w, 3) uint8 RGB, white text on a dark grey box.

    Parameters
    ----------
    text : one line.
    scale : OpenCV font scale (0.5 is about 12 pixels of capital height).
    pad_px : margin around the text, pixels.

    Returns
    -------
    (h, w, 3) uint8 RGB: the box is grey 24, the glyphs white (anti-aliased).
    """
    (w, h), base = cv2.getTextSize(text, _FONT, scale, 1)
    img = np.full((h + base + 2 * pad_px, w + 2 * pad_px, 3), 24, np.uint8)
    cv2.putText(img, text, (pad_px, pad_px + h), _FONT, scale, (255, 255, 255), 1, cv2.LINE_AA)
    return img


def draw_label(image_rgb8: np.ndarray, text: str, origin_px: tuple[int, int] = (4, 4),
               scale: float = 0.5, opacity: float = 0.7) -> np.ndarray:
    """Draw `text` into `image_rgb8` (H, W, 3) uint8 in place, its box's top-left corner at
    `origin_px` (x, y from the image's top-left), the box blended at `opacity`; returns the
    image. The label is cut where it runs past the image's edge.

    Parameters
    ----------
    image_rgb8 : (H, W, 3) uint8 RGB, changed in place.
    text : one line.
    origin_px : (x, y) of the box's top-left corner, pixels.
    scale : OpenCV font scale.
    opacity : the box's opacity over the picture in [0, 1]; the glyphs are opaque.

    Returns
    -------
    (H, W, 3) uint8 : `image_rgb8` itself.
    """
    label = label_image(text, scale)
    x, y = origin_px
    h = max(0, min(label.shape[0], image_rgb8.shape[0] - y))
    w = max(0, min(label.shape[1], image_rgb8.shape[1] - x))
    if h and w:
        region = image_rgb8[y:y + h, x:x + w].astype(np.float32)
        text_px = label[:h, :w].astype(np.float32)
        # the box at `opacity` over the picture, the glyphs (brighter than the box) opaque
        glyph = (text_px.max(axis=-1, keepdims=True) - 24) / (255 - 24)
        alpha = opacity + (1 - opacity) * np.clip(glyph, 0, 1)
        image_rgb8[y:y + h, x:x + w] = np.round(region * (1 - alpha) + text_px * alpha
                                                ).astype(np.uint8)
    return image_rgb8
