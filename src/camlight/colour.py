"""Transfer functions, exposure and tone mapping for previews (docs/conventions.md).

All arithmetic happens on linear radiance; 8-bit frames are sRGB-encoded (IEC 61966-2-1) and
decoded at the boundary.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = [
    "LUMA_WEIGHTS",
    "SRGB_DECODE_LUT",
    "SRGB_ENCODE_LUT_16",
    "EncodedFrame",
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

    Parameters
    ----------
    encoded : array_like of sRGB-encoded values, any shape (channels need not be last).

    Returns
    -------
    float32 linear values of the same shape.

    Notes
    -----
    L = E / 12.92 for E <= 0.04045, else ((E + 0.055) / 1.055) ** 2.4.

    Examples
    --------
    >>> float(srgb_to_linear(np.float32(1.0)))
    1.0
    """
    e = np.asarray(encoded, dtype=np.float32)
    return np.where(e <= 0.04045, e / 12.92, ((np.maximum(e, 0.04045) + 0.055) / 1.055) ** 2.4
                    ).astype(np.float32)


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """sRGB encoding: linear values (clipped to [0, 1]) -> encoded values in [0, 1].

    Parameters
    ----------
    linear : array_like of linear values, any shape; clipped to [0, 1] first.

    Returns
    -------
    float32 encoded values of the same shape, in [0, 1].

    Notes
    -----
    E = 12.92 L for L <= 0.0031308, else 1.055 L ** (1 / 2.4) - 0.055.

    Examples
    --------
    >>> round(float(linear_to_srgb(np.float32(0.18))), 4)
    0.4614
    """
    x = np.clip(np.asarray(linear, dtype=np.float32), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x,
                    1.055 * np.power(np.maximum(x, 0.0031308), 1 / 2.4) - 0.055).astype(np.float32)


def _srgb_lut() -> np.ndarray:
    return srgb_to_linear(np.arange(256, dtype=np.float32) / 255.0)


#: Linear value of each 8-bit sRGB code, for decoding frames by table lookup (float32).
SRGB_DECODE_LUT = _srgb_lut()
#: sRGB-encoded value of linear [0, 1] in 65536 steps, for encoding frames by table lookup
#: (index round(linear * 65535)); the step (1.5e-5) is far below 1/255
SRGB_ENCODE_LUT_16 = linear_to_srgb(np.linspace(0.0, 1.0, 65536, dtype=np.float32))


class EncodedFrame:
    """An 8-bit sRGB frame as a camera delivers it, decoded to linear only where it is read.

    Decoding a whole 1280 x 720 frame (channel swap and table lookup) costs about twice what
    the video decoder does; the fast filter reads a few thousand points of it
    (`camlight.pipeline.Pipeline.project` takes an EncodedFrame and decodes only the pixels
    around its sample points, bit-identical to reading `linear`). Everything else is computed
    on first use and kept.

    Parameters
    ----------
    codes : (H, W, 3) uint8 sRGB codes (grey (H, W) and 4-channel frames are made 3-channel).
    order : ``"bgr"`` (OpenCV's, the default) or ``"rgb"``: the channel order of `codes`.

    Examples
    --------
    >>> frame = EncodedFrame(np.full((2, 3, 3), 255, np.uint8))
    >>> frame.shape, float(frame.linear.max()), frame.rgb8.dtype.name
    ((2, 3, 3), 1.0, 'uint8')
    """

    __slots__ = ("codes", "order", "_rgb8", "_linear")

    def __init__(self, codes: np.ndarray, order: str = "bgr"):
        codes = np.asarray(codes)
        if codes.dtype != np.uint8:
            raise TypeError(f"EncodedFrame: expected uint8 codes, got {codes.dtype}")
        if order not in ("bgr", "rgb"):
            raise ValueError(f"EncodedFrame: order must be 'bgr' or 'rgb', got {order!r}")
        if codes.ndim == 2:
            codes, order = cv2.cvtColor(codes, cv2.COLOR_GRAY2BGR), "bgr"
        elif codes.ndim == 3 and codes.shape[2] == 4:
            codes = cv2.cvtColor(codes, cv2.COLOR_BGRA2BGR if order == "bgr"
                                 else cv2.COLOR_RGBA2RGB)
        if codes.ndim != 3 or codes.shape[2] != 3:
            raise ValueError(f"EncodedFrame: expected (H, W, 3) codes, got {codes.shape}")
        self.codes = np.ascontiguousarray(codes)
        self.order = order
        self._rgb8: np.ndarray | None = None
        self._linear: np.ndarray | None = None

    @property
    def shape(self) -> tuple[int, int, int]:
        """(H, W, 3), the frame's shape (as `linear` has it)."""
        return self.codes.shape

    @property
    def rgb8(self) -> np.ndarray:
        """(H, W, 3) uint8 codes in RGB order."""
        if self._rgb8 is None:
            self._rgb8 = self.codes if self.order == "rgb" else \
                cv2.cvtColor(self.codes, cv2.COLOR_BGR2RGB)
        return self._rgb8

    @property
    def linear(self) -> np.ndarray:
        """(H, W, 3) float32 linear RGB, decoded by table (`SRGB_DECODE_LUT`)."""
        if self._linear is None:
            self._linear = cv2.LUT(self.rgb8, SRGB_DECODE_LUT)  # OpenCV releases the GIL here
        return self._linear

    def decode(self, codes: np.ndarray) -> np.ndarray:
        """Linear RGB float32 of some of this frame's codes (..., 3) in its channel order:
        the same table lookup as `linear`, on fewer pixels.

        Parameters
        ----------
        codes : (..., 3) uint8 codes taken from `codes` (so in this frame's `order`).

        Returns
        -------
        (..., 3) float32 linear RGB (always R, G, B order).

        Raises
        ------
        ValueError
            If `codes` is empty or its last axis is not 3.
        """
        codes = np.asarray(codes, dtype=np.uint8)
        if not codes.size or codes.shape[-1] != 3:
            raise ValueError(f"EncodedFrame.decode: expected (..., 3) codes, got {codes.shape}")
        image = np.ascontiguousarray(codes.reshape(-1, 1, 3) if codes.ndim != 3 else codes)
        if self.order == "bgr":
            image = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
        return cv2.LUT(image, SRGB_DECODE_LUT).reshape(codes.shape)

    def __repr__(self) -> str:
        h, w = self.codes.shape[:2]
        return f"EncodedFrame({w}x{h}, {self.order})"


def luminance(rgb: np.ndarray) -> np.ndarray:
    """Linear luminance Y of linear RGB (..., 3) -> (...).

    Parameters
    ----------
    rgb : (..., 3) linear RGB.

    Returns
    -------
    (...) float32 Y = 0.2126 R + 0.7152 G + 0.0722 B (`LUMA_WEIGHTS`, Rec. 709).

    Examples
    --------
    >>> float(luminance(np.ones(3, np.float32)))
    1.0
    """
    return np.asarray(rgb, dtype=np.float32) @ LUMA_WEIGHTS


def auto_exposure(rgb: np.ndarray, key: float = 0.18, weights: np.ndarray | None = None) -> float:
    """The scale that brings the (weighted) mean luminance of `rgb` to `key`; 1 for a black map.

    Parameters
    ----------
    rgb : (..., 3) linear RGB.
    key : the target mean luminance (0.18: middle grey).
    weights : (...) optional weights of the mean (e.g. solid angles, 0 outside a disk).

    Returns
    -------
    float : key / mean luminance, or 1.0 when the mean is not positive.
    """
    y = luminance(rgb)
    mean = float(np.average(y, weights=weights)) if weights is not None else float(y.mean())
    return key / mean if mean > 0 else 1.0


def to_preview(rgb: np.ndarray, exposure: float = 1.0) -> np.ndarray:
    """Linear radiance -> 8-bit sRGB (H, W, 3) uint8, RGB order, after scaling by `exposure`.

    Parameters
    ----------
    rgb : (..., 3) linear RGB (usually an (H, W, 3) image).
    exposure : the scale applied before encoding; values above 1 after it clip to white.

    Returns
    -------
    uint8 sRGB codes of the same shape, RGB order (not OpenCV's BGR).
    """
    return np.round(linear_to_srgb(np.asarray(rgb, dtype=np.float32) * exposure) * 255.0
                    ).astype(np.uint8)
