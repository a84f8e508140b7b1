"""What `merge-hdr` and `calibrate-response` share: reading 8-bit frames as codes, the frames'
and --ev checks, and the response curve's plot."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError, UsageError
from ..io import HDR_EXTENSIONS, decode_image
from ..merge import Response, parse_ev

__all__ = ["read_bracket", "read_codes", "response_plot"]


def read_codes(path: str | Path) -> np.ndarray:
    """An 8-bit image file as RGB codes (H, W, 3) uint8: what the camera recorded, before any
    decoding. A linear (.exr/.hdr) or 16-bit file is refused: it needs no merging."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such file")
    if not path.is_file():
        raise InputError(f"{path}: not a file")
    if path.suffix.lower() in HDR_EXTENSIONS:
        raise InputError(f"{path}: a linear HDR frame; bracket merging takes the camera's 8-bit "
                         f"frames (PNG, JPEG)")
    # io's decoder: bombs refused from the header, the codecs' chatter kept off stderr, EXIF
    # orientation applied (ANYCOLOR drops an alpha channel)
    img = decode_image(path, cv2.IMREAD_ANYDEPTH | cv2.IMREAD_ANYCOLOR)
    if img.dtype != np.uint8:
        raise InputError(f"{path}: a {img.dtype} image; bracket merging takes 8-bit frames")
    if img.ndim == 2:
        return cv2.cvtColor(img, cv2.COLOR_GRAY2RGB)
    if img.shape[2] == 4:
        return cv2.cvtColor(img, cv2.COLOR_BGRA2RGB)
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def read_bracket(paths: list[str], ev_text: str) -> tuple[list[np.ndarray], np.ndarray]:
    """The frames of a bracket and their EV stops, checked: one EV per frame, increasing,
    finite, frames of one size."""
    ev = parse_ev(ev_text, len(paths), option="--ev")
    frames = [read_codes(p) for p in paths]
    sizes = {f.shape[:2] for f in frames}
    if len(sizes) > 1:
        listed = ", ".join(f"{Path(p).name} {f.shape[1]}x{f.shape[0]}" for p, f in zip(paths, frames))
        raise InputError(f"the frames differ in size ({listed}); a bracket is one view")
    return frames, ev


def response_plot(response: Response, width: int = 640, height: int = 420) -> np.ndarray:
    """The response curve as a picture (H, W, 3) uint8 RGB: log10 of the linear value f⁻¹(z)
    against the code z, one line per channel, sRGB's decoding in grey for comparison."""
    from ..colour import SRGB_DECODE_LUT

    img = np.full((height, width, 3), 255, np.uint8)
    left, right, top, bottom = 70, 20, 30, 50
    table = response.table.astype(np.float64)
    z = np.arange(1, 256)
    curves = [(np.log10(np.maximum(SRGB_DECODE_LUT[1:], 1e-6)), (170, 170, 170))]
    colours = ((220, 40, 40), (30, 160, 30), (40, 70, 220))
    curves += [(np.log10(np.maximum(table[1:, c], 1e-6)), colours[c]) for c in range(3)]
    lo = min(float(c.min()) for c, _ in curves)
    hi = max(float(c.max()) for c, _ in curves)
    lo, hi = np.floor(lo), np.ceil(hi)

    def xy(code, value):
        x = left + (code - 1) / 254 * (width - left - right)
        y = top + (hi - value) / max(hi - lo, 1e-9) * (height - top - bottom)
        return np.stack([x, y], axis=-1)

    font = cv2.FONT_HERSHEY_SIMPLEX
    for decade in np.arange(lo, hi + 1):
        (x0, y0), (x1, _) = xy(np.array([1, 255]), np.array([decade, decade]))
        cv2.line(img, (int(x0), int(y0)), (int(x1), int(y0)), (230, 230, 230), 1)
        cv2.putText(img, f"1e{int(decade)}", (8, int(y0) + 5), font, 0.45, (0, 0, 0), 1,
                    cv2.LINE_AA)
    for code in (1, 64, 128, 192, 255):
        x, y = xy(np.array([code]), np.array([lo]))[0]
        cv2.putText(img, str(code), (int(x) - 10, int(y) + 20), font, 0.45, (0, 0, 0), 1,
                    cv2.LINE_AA)
    for values, colour in curves:
        pts = xy(z, values).round().astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(img, [pts], False, colour, 2, cv2.LINE_AA)
    cv2.putText(img, f"response {response.name!r}: linear value (log) vs 8-bit code",
                (left, 20), font, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, "R G B measured; grey: sRGB", (left, height - 10), font, 0.45,
                (90, 90, 90), 1, cv2.LINE_AA)
    return img


def check_suffix(path: str, allowed: tuple[str, ...], option: str) -> None:
    if Path(path).suffix.lower() not in allowed:
        raise UsageError(f"{option} {path}: expected a {' or '.join(allowed)} file name")
