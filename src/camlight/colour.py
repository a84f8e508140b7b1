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
    "SRGB_DECODE_THRESHOLD",
    "SRGB_ENCODE_LUT_16",
    "SRGB_ENCODE_THRESHOLD",
    "SRGB_EXPONENT",
    "SRGB_LINEAR_SLOPE",
    "SRGB_OFFSET",
    "SRGB_SCALE",
    "EncodedFrame",
    "YUV420Frame",
    "bt601_rgb8",
    "auto_exposure",
    "linear_to_srgb",
    "luminance",
    "srgb_to_linear",
    "to_preview",
]

#: Rec. 709 / sRGB luminance weights for linear R, G, B.
LUMA_WEIGHTS = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)

#: The sRGB transfer function's constants (IEC 61966-2-1): the one place they are written.
#: The GL renderer's shader (render/_gl_shaders.py) is generated from them; the studio page's two
#: JavaScript copies are held to them by tests/test_colour_io.py, which reads the page.
#: encoded values at or below this are linear: L = E / SRGB_LINEAR_SLOPE
SRGB_DECODE_THRESHOLD = 0.04045
#: linear values at or below this are encoded linearly: E = SRGB_LINEAR_SLOPE L
SRGB_ENCODE_THRESHOLD = 0.0031308
#: the slope of the linear segment
SRGB_LINEAR_SLOPE = 12.92
#: above the thresholds E = SRGB_SCALE L ** (1 / SRGB_EXPONENT) - SRGB_OFFSET
SRGB_SCALE = 1.055
SRGB_OFFSET = 0.055
SRGB_EXPONENT = 2.4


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
    t = SRGB_DECODE_THRESHOLD
    return np.where(e <= t, e / SRGB_LINEAR_SLOPE,
                    ((np.maximum(e, t) + SRGB_OFFSET) / SRGB_SCALE) ** SRGB_EXPONENT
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
    t = SRGB_ENCODE_THRESHOLD
    return np.where(x <= t, SRGB_LINEAR_SLOPE * x,
                    SRGB_SCALE * np.power(np.maximum(x, t), 1 / SRGB_EXPONENT) - SRGB_OFFSET
                    ).astype(np.float32)


def _srgb_lut() -> np.ndarray:
    return srgb_to_linear(np.arange(256, dtype=np.float32) / 255.0)


#: Linear value of each 8-bit sRGB code, for decoding frames by table lookup (float32).
SRGB_DECODE_LUT = _srgb_lut()
#: sRGB-encoded value of linear [0, 1] in 65536 steps, for encoding frames by table lookup
#: (index round(linear * 65535)); the step (1.5e-5) is far below 1/255
SRGB_ENCODE_LUT_16 = linear_to_srgb(np.linspace(0.0, 1.0, 65536, dtype=np.float32))


def _decode_table(table: np.ndarray | None, what: str) -> np.ndarray:
    """A frame's decode table, checked: (256,) float32 (`SRGB_DECODE_LUT` itself for None)."""
    if table is None:
        return SRGB_DECODE_LUT
    table = np.ascontiguousarray(table, dtype=np.float32)
    if table.shape != (256,) or not np.all(np.isfinite(table)):
        raise ValueError(f"{what}: expected a finite (256,) decode table, got {table.shape}")
    return table


class EncodedFrame:
    """An 8-bit frame as a camera delivers it, decoded to linear only where it is read, by its
    decode table (sRGB's, `SRGB_DECODE_LUT`, unless the camera's response curve is known:
    `camlight.response.ResponseCurve.table`, docs/camera.md).

    Decoding a whole 1280 x 720 frame (channel swap and table lookup) costs about twice what
    the video decoder does; the fast filter reads a few thousand points of it
    (`camlight.pipeline.Pipeline.project` takes an EncodedFrame and decodes only the pixels
    around its sample points, bit-identical to reading `linear`). Everything else is computed
    on first use and kept.

    Parameters
    ----------
    codes : (H, W, 3) uint8 codes (grey (H, W) and 4-channel frames are made 3-channel).
    order : ``"bgr"`` (OpenCV's, the default) or ``"rgb"``: the channel order of `codes`.
    table : (256,) float32, the linear value of each code, one curve for the three channels;
        None: `SRGB_DECODE_LUT`.

    Examples
    --------
    >>> frame = EncodedFrame(np.full((2, 3, 3), 255, np.uint8))
    >>> frame.shape, float(frame.linear.max()), frame.rgb8.dtype.name
    ((2, 3, 3), 1.0, 'uint8')
    """

    __slots__ = ("codes", "order", "table", "_rgb8", "_linear")

    def __init__(self, codes: np.ndarray, order: str = "bgr", table: np.ndarray | None = None):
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
        self.table = _decode_table(table, "EncodedFrame")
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
        """(H, W, 3) float32 linear RGB, decoded by the frame's `table`."""
        if self._linear is None:
            self._linear = cv2.LUT(self.rgb8, self.table)  # OpenCV releases the GIL here
        return self._linear

    def gather(self, gather_map: np.ndarray, chroma_map: np.ndarray | None = None
               ) -> np.ndarray:
        """Linear RGB float32 (h, w, 3) of the pixels a nearest-pixel remap map picks.

        Parameters
        ----------
        gather_map : (h, w, 2) int16 pixel coordinates (x, y) of this frame (OpenCV's fixed
            point map pairs, `cv2.convertMaps(..., nninterpolation=True)`).
        chroma_map : ignored (the same coordinates halved, for `YUV420Frame`).

        Returns
        -------
        (h, w, 3) float32 linear RGB: `linear` at those pixels, bit for bit.
        """
        return self.decode(cv2.remap(self.codes, gather_map, None, cv2.INTER_NEAREST))

    def sample_rgb8(self, step: int) -> np.ndarray:
        """(ceil(H / step), ceil(W / step), 3) uint8 RGB codes of every `step`-th pixel of
        every `step`-th row (the exposure statistics' pixels).

        Parameters
        ----------
        step : the stride in pixels, >= 1, along rows and columns.

        Returns
        -------
        (ceil(H / step), ceil(W / step), 3) uint8 RGB codes (pixels (step i, step j)).
        """
        h, w = self.codes.shape[:2]
        if h % step == 0 and w % step == 0:  # the same pixels, 5x faster than numpy's slicing
            sub = cv2.resize(self.codes, (w // step, h // step), interpolation=cv2.INTER_NEAREST)
        else:
            sub = np.ascontiguousarray(self.codes[::step, ::step])
        return sub if self.order == "rgb" else cv2.cvtColor(sub, cv2.COLOR_BGR2RGB)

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
        return cv2.LUT(image, self.table).reshape(codes.shape)

    def __repr__(self) -> str:
        h, w = self.codes.shape[:2]
        return f"EncodedFrame({w}x{h}, {self.order})"


# BT.601 limited range ("video levels") to RGB in OpenCV's fixed point (20 fractional bits):
# the arithmetic of cv2.cvtColor(..., COLOR_YUV2RGB_I420), held bit for bit by a test over
# every (Y, U, V); tables per code, so that a conversion is lookups, adds and a shift
_BT601_SHIFT = 20
_BT601_Y = (np.maximum(np.arange(256) - 16, 0) * 1220542 + (1 << 19)).astype(np.int32)[None]
_BT601_RV = ((np.arange(256) - 128) * 1673527).astype(np.int32)[None]
_BT601_GV = ((np.arange(256) - 128) * -852492).astype(np.int32)[None]
_BT601_GU = ((np.arange(256) - 128) * -409993).astype(np.int32)[None]
_BT601_BU = ((np.arange(256) - 128) * 2116026).astype(np.int32)[None]


def bt601_rgb8(y: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """8-bit RGB codes (..., 3) of 8-bit BT.601 limited-range Y, U (Cb), V (Cr) codes, each
    (...) of one shape, as OpenCV's I420 conversion computes them (bit for bit).

    Parameters
    ----------
    y, u, v : (...) uint8 luma, Cb and Cr codes, one per pixel (chroma already upsampled).

    Returns
    -------
    (..., 3) uint8 RGB codes (sRGB-encoded, as the video holds them).

    Examples
    --------
    >>> bt601_rgb8(np.array([16, 235]), np.array([128, 128]), np.array([128, 128])).tolist()
    [[0, 0, 0], [255, 255, 255]]
    """
    shape = np.shape(y)
    y, u, v = (np.ascontiguousarray(p, dtype=np.uint8).reshape(-1, 1) if np.ndim(p) != 2
               else np.ascontiguousarray(p, dtype=np.uint8) for p in (y, u, v))
    yt = cv2.LUT(y, _BT601_Y)  # OpenCV's tables and adds: 4x faster than numpy's indexing
    rgb = cv2.merge([cv2.add(yt, cv2.LUT(v, _BT601_RV)),
                     cv2.add(cv2.add(yt, cv2.LUT(v, _BT601_GV)), cv2.LUT(u, _BT601_GU)),
                     cv2.add(yt, cv2.LUT(u, _BT601_BU))])
    np.right_shift(rgb, _BT601_SHIFT, out=rgb)
    np.clip(rgb, 0, 255, out=rgb)
    return rgb.astype(np.uint8).reshape(shape + (3,))


class YUV420Frame(EncodedFrame):
    """An 8-bit frame as most video files hold it: planar YUV 4:2:0 (I420), BT.601 limited
    range, converted to RGB only where it is read (the video decoder's own conversion of the
    whole frame costs a third of decoding it).

    An `EncodedFrame` (`shape`, `rgb8`, `linear`, `gather`, `sample_rgb8`; `codes` is the
    whole frame's RGB codes, converted when first asked for, in the order ``"rgb"``). A
    pixel (x, y) takes the chroma sample (x // 2, y // 2) (no chroma interpolation, as OpenCV's
    conversion), so that any pixel converts alone exactly as it does in the whole frame.

    Parameters
    ----------
    y : (H, W) uint8 luma.
    u, v : (ceil(H / 2), ceil(W / 2)) uint8 chroma (Cb, Cr). Row-strided views (a decoder's
        padded planes) are fine.
    table : (256,) float32 decode table of the RGB codes (`EncodedFrame`); None: sRGB's.
    """

    __slots__ = ("y", "u", "v")
    order = "rgb"

    def __init__(self, y: np.ndarray, u: np.ndarray, v: np.ndarray,
                 table: np.ndarray | None = None):
        h, w = y.shape
        half = ((h + 1) // 2, (w + 1) // 2)
        if y.dtype != np.uint8 or u.dtype != np.uint8 or v.dtype != np.uint8:
            raise TypeError("YUV420Frame: expected uint8 planes")
        if u.shape != half or v.shape != half:
            raise ValueError(f"YUV420Frame: chroma planes of a {w}x{h} frame must be "
                             f"{half[1]}x{half[0]}, got {u.shape[::-1]} and {v.shape[::-1]}")
        self.y, self.u, self.v = y, u, v
        self.table = _decode_table(table, "YUV420Frame")
        self._rgb8: np.ndarray | None = None
        self._linear: np.ndarray | None = None

    @property
    def shape(self) -> tuple[int, int, int]:
        """(H, W, 3), the frame's shape (the luma plane's size)."""
        return self.y.shape + (3,)

    def __reduce__(self):  # the planes travel (a decoder's padded views are copied)
        return YUV420Frame, (np.ascontiguousarray(self.y), np.ascontiguousarray(self.u),
                             np.ascontiguousarray(self.v), self.table)

    @property
    def codes(self) -> np.ndarray:  # type: ignore[override]
        """(H, W, 3) uint8 RGB codes of the whole frame (`rgb8`)."""
        return self.rgb8

    @property
    def rgb8(self) -> np.ndarray:
        """(H, W, 3) uint8 RGB codes of the whole frame (converted on first use)."""
        if self._rgb8 is None:
            h, w = self.y.shape
            if h % 2 == 0 and w % 2 == 0:  # OpenCV's vectorized conversion (even sizes only)
                i420 = np.concatenate([self.y.ravel(), self.u.ravel(), self.v.ravel()])
                self._rgb8 = cv2.cvtColor(i420.reshape(h * 3 // 2, w), cv2.COLOR_YUV2RGB_I420)
            else:
                rows, cols = np.arange(h) // 2, np.arange(w) // 2
                self._rgb8 = bt601_rgb8(self.y, self.u[rows][:, cols], self.v[rows][:, cols])
        return self._rgb8

    def gather(self, gather_map: np.ndarray, chroma_map: np.ndarray | None = None
               ) -> np.ndarray:
        """Linear RGB float32 (h, w, 3) of the pixels a nearest-pixel remap map picks (see
        `EncodedFrame.gather`); `chroma_map` holds the same pixels' chroma coordinates
        (x // 2, y // 2) in the same form, and is required.

        Parameters
        ----------
        gather_map : (h, w, 2) int16 pixel coordinates (x, y) of the luma plane.
        chroma_map : (h, w, 2) int16 coordinates of the same pixels in the chroma planes.

        Returns
        -------
        (h, w, 3) float32 linear RGB: `linear` at those pixels, bit for bit.

        Raises
        ------
        ValueError
            If `chroma_map` is None.
        """
        if chroma_map is None:
            raise ValueError("YUV420Frame.gather needs the chroma map")
        y = cv2.remap(self.y, gather_map, None, cv2.INTER_NEAREST)
        u = cv2.remap(self.u, chroma_map, None, cv2.INTER_NEAREST)
        v = cv2.remap(self.v, chroma_map, None, cv2.INTER_NEAREST)
        return cv2.LUT(bt601_rgb8(y, u, v), self.table)

    def sample_rgb8(self, step: int) -> np.ndarray:
        """(ceil(H / step), ceil(W / step), 3) uint8 RGB codes of every `step`-th pixel of
        every `step`-th row; `step` even, so that the chroma of pixel (x, y) is that of the
        whole frame's.

        Parameters
        ----------
        step : the stride in pixels; an odd one converts the whole frame first.

        Returns
        -------
        (ceil(H / step), ceil(W / step), 3) uint8 RGB codes.
        """
        if step % 2:
            return np.ascontiguousarray(self.rgb8[::step, ::step])
        h, w = self.y.shape
        half = step // 2
        if h % step == 0 and w % step == 0:
            # pixel (step i, step j) and its chroma sample (half i, half j), each pixel made a
            # 2 x 2 luma block with its own chroma: a small 4:2:0 frame that OpenCV converts
            # exactly (3x faster than the tables); its pixels (2i, 2j) are the ones asked for
            n, m = h // step, w // step
            y, u, v = (cv2.resize(p, (m, n), interpolation=cv2.INTER_NEAREST)
                       for p in (self.y, self.u, self.v))
            luma = cv2.resize(y, (2 * m, 2 * n), interpolation=cv2.INTER_NEAREST)
            i420 = np.concatenate([luma.ravel(), u.ravel(), v.ravel()]).reshape(3 * n, 2 * m)
            rgb = cv2.cvtColor(i420, cv2.COLOR_YUV2RGB_I420)
            return cv2.resize(rgb, (m, n), interpolation=cv2.INTER_NEAREST)
        return bt601_rgb8(self.y[::step, ::step], self.u[::half, ::half],
                          self.v[::half, ::half])

    def __repr__(self) -> str:
        h, w = self.y.shape
        return f"YUV420Frame({w}x{h})"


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
