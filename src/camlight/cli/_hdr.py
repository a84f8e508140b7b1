"""What `merge-hdr` and `calibrate-response` share: reading 8-bit frames as codes, the frames'
and --ev checks (the response curve's plot is camlight.render.figures.response_plot)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ..errors import InputError, UsageError
from ..io import HDR_EXTENSIONS, decode_image
from ..merge import parse_ev

__all__ = ["read_bracket", "read_codes"]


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


def check_suffix(path: str, allowed: tuple[str, ...], option: str) -> None:
    if Path(path).suffix.lower() not in allowed:
        raise UsageError(f"{option} {path}: expected a {' or '.join(allowed)} file name")
