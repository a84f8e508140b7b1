"""Transfer functions, exposure and tone mapping for previews (docs/conventions.md).

All arithmetic happens on linear radiance; 8-bit frames are sRGB-encoded (IEC 61966-2-1) and
decoded at the boundary.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "LUMA_WEIGHTS",
    "auto_exposure",
    "linear_to_srgb",
    "luminance",
    "srgb_to_linear",
    "to_preview",
]

#: Rec. 709 / sRGB luminance weights for linear R, G, B.
LUMA_WEIGHTS = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)


def srgb_to_linear(encoded: np.ndarray) -> np.ndarray:
    """sRGB decoding: encoded values in [0, 1] -> linear values in [0, 1].

    Notes: L = E / 12.92 for E <= 0.04045, else ((E + 0.055) / 1.055) ** 2.4.

    >>> float(srgb_to_linear(np.float32(1.0)))
    1.0
    """
    e = np.asarray(encoded, dtype=np.float32)
    return np.where(e <= 0.04045, e / 12.92, ((np.maximum(e, 0.04045) + 0.055) / 1.055) ** 2.4
                    ).astype(np.float32)


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """sRGB encoding: linear values (clipped to [0, 1]) -> encoded values in [0, 1].

    >>> round(float(linear_to_srgb(np.float32(0.18))), 4)
    0.4614
    """
    x = np.clip(np.asarray(linear, dtype=np.float32), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x,
                    1.055 * np.power(np.maximum(x, 0.0031308), 1 / 2.4) - 0.055).astype(np.float32)


def _srgb_lut() -> np.ndarray:
    return srgb_to_linear(np.arange(256, dtype=np.float32) / 255.0)


#: Linear value of each 8-bit sRGB code, for decoding frames by table lookup.
SRGB_DECODE_LUT = _srgb_lut()


def luminance(rgb: np.ndarray) -> np.ndarray:
    """Linear luminance Y of linear RGB (..., 3) -> (...)."""
    return np.asarray(rgb, dtype=np.float32) @ LUMA_WEIGHTS


def auto_exposure(rgb: np.ndarray, key: float = 0.18, weights: np.ndarray | None = None) -> float:
    """The scale that brings the (weighted) mean luminance of `rgb` to `key`; 1 for a black map."""
    y = luminance(rgb)
    mean = float(np.average(y, weights=weights)) if weights is not None else float(y.mean())
    return key / mean if mean > 0 else 1.0


def to_preview(rgb: np.ndarray, exposure: float = 1.0) -> np.ndarray:
    """Linear radiance -> 8-bit sRGB (H, W, 3) uint8, RGB order, after scaling by `exposure`."""
    return np.round(linear_to_srgb(np.asarray(rgb, dtype=np.float32) * exposure) * 255.0
                    ).astype(np.uint8)
