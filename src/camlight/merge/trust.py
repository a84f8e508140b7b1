"""The trust w(z) of an 8-bit code and the clipping rule every merge shares (`CLIP_CODE`,
`DARK_CODE`, `trust_table`, `trust_weights`), and the checks and lookups of codes and gains
the merges run on."""

from __future__ import annotations

import cv2
import numpy as np

from ..errors import InputError, UsageError

__all__ = ["CLIP_CODE", "DARK_CODE", "trust_table", "trust_weights"]


#: codes at or above this are taken as clipped (weight 0); the trust ramps down over the 20
#: codes below it (a webcam's highlight roll-off and JPEG ringing reach that far)
CLIP_CODE = 250
#: codes at or below this are taken as black (weight 0); the trust ramps up over the 12 above it
DARK_CODE = 3
_RAMP_HIGH = 20
_RAMP_LOW = 12


def trust_table(low: int = DARK_CODE, high: int = CLIP_CODE) -> np.ndarray:
    """The trust w(z) of each 8-bit code, (256,) float32 in [0, 1]: 0 at z <= low and z >= high,
    1 in the middle, linear ramps of 12 codes above `low` and 20 codes below `high`.

    Parameters
    ----------
    low : the darkest code, and below, taken as black (default DARK_CODE, 3).
    high : the lowest code taken as clipped (default CLIP_CODE, 250).

    Returns
    -------
    (256,) float32 trust per code.

    Raises
    ------
    UsageError
        Unless 0 <= low < high <= 255.

    Examples
    --------
    >>> w = trust_table()
    >>> float(w[3]), float(w[9]), float(w[128]), float(w[240]), float(w[250])
    (0.0, 0.5, 1.0, 0.5, 0.0)
    """
    if not 0 <= low < high <= 255:
        raise UsageError(f"trust codes must satisfy 0 <= low < high <= 255, got {low}, {high}")
    z = np.arange(256, dtype=np.float32)
    up = np.clip((z - low) / _RAMP_LOW, 0.0, 1.0)
    down = np.clip((high - z) / _RAMP_HIGH, 0.0, 1.0)
    return np.minimum(up, down).astype(np.float32)


_TRUST = trust_table()


def trust_weights(codes: np.ndarray) -> np.ndarray:
    """The trust of every code, (..., 3) uint8 -> (..., 3) float32 in [0, 1].

    Parameters
    ----------
    codes : (..., 3) uint8 RGB codes.

    Returns
    -------
    (..., 3) float32 w(z) of the default `trust_table`.
    """
    return _lookup(_as_codes(codes), np.repeat(_TRUST[:, None], 3, axis=1))


def _as_codes(codes: np.ndarray, name: str = "frame") -> np.ndarray:
    arr = np.asarray(codes)
    if arr.dtype != np.uint8:
        raise InputError(f"{name}: expected 8-bit codes (uint8), got {arr.dtype}; a linear float "
                         "frame needs no merging")
    if arr.ndim < 2 or arr.shape[-1] != 3:
        raise InputError(f"{name}: expected (..., 3) RGB codes, got shape {arr.shape}")
    return arr


def _as_gains(gains, n: int) -> np.ndarray:
    k = np.asarray(gains, np.float64)
    if k.ndim == 1 and k.size == n:
        k = np.repeat(k[:, None], 3, axis=1)
    if k.shape != (n, 3):
        raise UsageError(f"expected {n} gains (one per frame, or (n, 3) per channel), got "
                         f"shape {np.shape(gains)}")
    if not np.all(np.isfinite(k)) or np.any(k <= 0):
        raise UsageError("gains must be finite and > 0")
    return k


def _lookup(codes: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Per-channel table lookup of uint8 codes (..., 3) in a (256, 3) table -> float32."""
    lut = np.ascontiguousarray(np.asarray(table, np.float32).reshape(1, 256, 3))
    flat = np.ascontiguousarray(codes.reshape(-1, 1, 3))
    return cv2.LUT(flat, lut).reshape(codes.shape)
