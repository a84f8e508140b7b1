"""The one radiance-merge module: 8-bit codes to linear radiance with a trust weight, and the
weighted merge of several observations of the same pixel or direction taken at different
exposures. HDR bracketing merges the frames of one view at known exposures
(`merge_exposures`); the room capture accumulates many frames per direction at gains it
estimates (`RadianceAccumulator`, `relative_gain`). Both use the same response, weights and
clipping rule, so a lamp is recovered the same way whichever path saw it.

Model (docs/hdr.md). A camera records, per channel, the code z = f(k · L) of the radiance L,
where k is the frame's gain relative to the reference (the EV 0 frame of a bracket, the home
frame of a room capture: k = 2^EV, times a white-balance factor per channel) and f the response
(sRGB unless calibrated). Each observation estimates L by f⁻¹(z) / k, with the trust w(z): 1 for
well-exposed codes, ramping to 0 at the clipped top (z ≥ ``high``) and the near-black bottom
(z ≤ ``low``), where clipping and quantization destroy the information. The merge is the
weighted mean

    L = Σᵢ w(zᵢ) f⁻¹(zᵢ) / kᵢ  /  Σᵢ w(zᵢ)

(Debevec and Malik 1997, "Recovering High Dynamic Range Radiance Maps from Photographs", eq. 6,
taken in linear units). Where no observation is trusted the value is a bound, not a
measurement: if any observation clipped, L is at least the largest f⁻¹(zᵢ)/kᵢ among the clipped
ones (the darkest exposure's value), kept and marked ``clipped``; otherwise (all near black) the
most exposed observation's value is kept.

Shapes: codes (..., 3) uint8, RGB; linear values float32 (..., 3); weights (..., 3); gains are
scalars or (3,) per channel.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from .colour import SRGB_DECODE_LUT
from .errors import InputError, UsageError

__all__ = [
    "CLIP_CODE",
    "DARK_CODE",
    "MergedFrame",
    "RadianceAccumulator",
    "Response",
    "merge_exposures",
    "relative_gain",
    "trust_table",
    "trust_weights",
]

#: codes at or above this are taken as clipped (weight 0); the trust ramps down over the 20
#: codes below it (a webcam's highlight roll-off and JPEG ringing reach that far)
CLIP_CODE = 250
#: codes at or below this are taken as black (weight 0); the trust ramps up over the 12 above it
DARK_CODE = 3
_RAMP_HIGH = 20
_RAMP_LOW = 12


@dataclass(frozen=True, eq=False)
class Response:
    """A camera's response curve: the relative linear value f⁻¹(z) of each 8-bit code z.

    table : (256, 3) float32, per channel, non-decreasing, finite, with table[255] > table[0];
        a (256,) table is used for every channel. The units are the frame's (sRGB: code 255 is
        1.0); a calibrated curve may have any positive scale.
    name : what it is, for messages and JSON (``"srgb"`` for the default).
    """

    table: np.ndarray
    name: str = "custom"

    def __post_init__(self) -> None:
        table = np.asarray(self.table, dtype=np.float64)
        if table.ndim == 1:
            table = np.repeat(table[:, None], 3, axis=1)
        if table.shape != (256, 3):
            raise InputError(f"response {self.name!r}: expected 256 values per channel, got "
                             f"an array of shape {np.shape(self.table)}")
        if not np.all(np.isfinite(table)) or np.any(table < 0):
            raise InputError(f"response {self.name!r}: values must be finite and >= 0")
        if np.any(np.diff(table, axis=0) < 0) or np.any(table[-1] <= table[0]):
            raise InputError(f"response {self.name!r} is not monotonic: the linear value must "
                             "not fall as the code rises")
        table = table.astype(np.float32)
        table.flags.writeable = False
        object.__setattr__(self, "table", table)

    @classmethod
    def srgb(cls) -> Response:
        """The sRGB transfer function (IEC 61966-2-1), the default for webcams."""
        return _SRGB

    def linearize(self, codes: np.ndarray) -> np.ndarray:
        """8-bit codes (..., 3) uint8 -> relative linear values (..., 3) float32.

        >>> float(Response.srgb().linearize(np.full((1, 1, 3), 255, np.uint8))[0, 0, 0])
        1.0
        """
        return _lookup(_as_codes(codes), self.table)

    def to_dict(self) -> dict:
        return {"name": self.name, "table": self.table.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> Response:
        try:
            return cls(np.asarray(data["table"], dtype=np.float64), str(data.get("name", "custom")))
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, InputError):
                raise
            raise InputError(f"not a camlight response curve: {exc}") from None


_SRGB = Response(np.repeat(SRGB_DECODE_LUT[:, None], 3, axis=1), "srgb")


def trust_table(low: int = DARK_CODE, high: int = CLIP_CODE) -> np.ndarray:
    """The trust w(z) of each 8-bit code, (256,) float32 in [0, 1]: 0 at z <= low and z >= high,
    1 in the middle, linear ramps of 12 codes above `low` and 20 codes below `high`."""
    if not 0 <= low < high <= 255:
        raise UsageError(f"trust codes must satisfy 0 <= low < high <= 255, got {low}, {high}")
    z = np.arange(256, dtype=np.float32)
    up = np.clip((z - low) / _RAMP_LOW, 0.0, 1.0)
    down = np.clip((high - z) / _RAMP_HIGH, 0.0, 1.0)
    return np.minimum(up, down).astype(np.float32)


_TRUST = trust_table()


def trust_weights(codes: np.ndarray) -> np.ndarray:
    """The trust of every code, (..., 3) uint8 -> (..., 3) float32 in [0, 1]."""
    return _lookup(_as_codes(codes), np.repeat(_TRUST[:, None], 3, axis=1))


@dataclass(frozen=True, eq=False)
class MergedFrame:
    """Exposures of one view merged into linear radiance.

    radiance : (H, W, 3) float32, in the units of the reference exposure (gain 1).
    weight : (H, W, 3) float32, the summed trust of the observations (0: a bound, not measured).
    clipped : (H, W) bool, True where some channel clipped in every exposure: the value there is
        a lower bound (the darkest exposure's).
    """

    radiance: np.ndarray
    weight: np.ndarray
    clipped: np.ndarray


def merge_exposures(frames: Sequence[np.ndarray], gains: Sequence[float] | np.ndarray,
                    response: Response | None = None) -> MergedFrame:
    """Merge 8-bit frames of one view taken at the relative gains `gains` (2^EV; per channel
    with shape (n, 3)) into linear radiance in the units of gain 1 (module docstring).

    Each frame is one table lookup of w(z) f⁻¹(z) / k and one of w(z), so three 800 x 600 frames
    merge in a few milliseconds.
    """
    response = response or _SRGB
    if len(frames) == 0:
        raise UsageError("merge_exposures: no frames")
    codes = [_as_codes(f, f"frame {i + 1}") for i, f in enumerate(frames)]
    if any(c.shape != codes[0].shape for c in codes):
        sizes = ", ".join(f"{c.shape[1]}x{c.shape[0]}" for c in codes)
        raise InputError(f"the frames differ in size ({sizes}); a bracket is one view")
    k = _as_gains(gains, len(codes))
    trust = np.repeat(_TRUST[:, None], 3, axis=1)
    num = np.zeros(codes[0].shape, np.float32)
    den = np.zeros(codes[0].shape, np.float32)
    for c, ki in zip(codes, k):
        cv2.add(num, _lookup(c, trust * response.table / ki), dst=num)
        cv2.add(den, _lookup(c, trust), dst=den)
    radiance = np.zeros_like(num)
    np.divide(num, den, out=radiance, where=den > 0)
    unknown = den <= 0
    clipped = np.zeros(codes[0].shape[:2], bool)
    if unknown.any():
        at = np.nonzero(unknown.any(axis=-1))
        obs = np.stack([c[at] for c in codes])                        # (n, m, 3)
        lin = response.table[obs, np.arange(3)] / k[:, None, :]
        hot = obs >= CLIP_CODE
        bound = np.where(hot, lin, 0.0).max(axis=0)
        brightest = lin[int(np.argmax(k.mean(axis=1)))]
        fill = np.where(hot.any(axis=0), bound, brightest)
        sub = radiance[at]
        radiance[at] = np.where(unknown[at], fill, sub)
        clipped[at] = (unknown[at] & hot.any(axis=0)).any(axis=-1)
    return MergedFrame(radiance, den, clipped)


def relative_gain(linear: np.ndarray, weight: np.ndarray, reference: np.ndarray,
                  reference_weight: np.ndarray, min_samples: int = 50) -> np.ndarray | None:
    """The per-channel gain k with linear ≈ k · reference over the samples both trust, (3,)
    float64, or None when fewer than `min_samples` samples overlap in some channel.

    Robust to motion, parallax and misregistration: k is the exponential of the weighted median
    of log(linear / reference). Used to find a frame's exposure and white balance from what is
    already accumulated (room capture) and what a camera really did with a requested exposure
    (live bracketing).
    """
    lin = np.asarray(linear, np.float64).reshape(-1, 3)
    ref = np.asarray(reference, np.float64).reshape(-1, 3)
    w = np.asarray(weight, np.float64).reshape(-1, 3) * np.asarray(reference_weight,
                                                                    np.float64).reshape(-1, 3)
    gains = np.empty(3)
    for ch in range(3):
        ok = (w[:, ch] > 0) & (lin[:, ch] > 0) & (ref[:, ch] > 0)
        if np.count_nonzero(ok) < min_samples:
            return None
        gains[ch] = np.exp(_weighted_median(np.log(lin[ok, ch] / ref[ok, ch]), w[ok, ch]))
    return gains


class RadianceAccumulator:
    """Weighted running merge of linear radiance over a fixed set of samples (the pixels of a
    lat-long room map, say), one observation of a sample per `add` (module docstring).

    Parameters
    ----------
    shape : the samples' shape, e.g. (H, W) of a map; values are (*shape, 3).
    """

    def __init__(self, shape: tuple[int, ...]) -> None:
        self.shape = tuple(int(s) for s in shape)
        n = int(np.prod(self.shape))
        self._num = np.zeros((n, 3), np.float64)
        self._den = np.zeros((n, 3), np.float64)
        self._bound = np.zeros((n, 3), np.float64)    # largest clipped value seen (a floor)
        self._dark = np.zeros((n, 3), np.float64)     # value at the largest gain among black ones
        self._dark_gain = np.zeros((n, 3), np.float64)
        self._seen = np.zeros(n, bool)

    def add(self, index: np.ndarray, codes: np.ndarray, gain: float | np.ndarray,
            response: Response | None = None) -> None:
        """Add one frame's observations: `codes` (k, 3) uint8 at the flat sample indices
        `index` (k,), each index at most once, taken at the gain `gain` (scalar or (3,))."""
        response = response or _SRGB
        idx = np.asarray(index, np.intp).ravel()
        c = _as_codes(np.asarray(codes).reshape(-1, 3)[None])[0]
        if c.shape[0] != idx.size:
            raise UsageError(f"{idx.size} indices for {c.shape[0]} observations")
        k = _as_gains(np.asarray(gain, np.float64)[None], 1)[0]
        lin = response.table[c, np.arange(3)].astype(np.float64) / k
        w = _TRUST[c].astype(np.float64)
        self._num[idx] += w * lin
        self._den[idx] += w
        hot = c >= CLIP_CODE
        self._bound[idx] = np.where(hot, np.maximum(self._bound[idx], lin), self._bound[idx])
        black = (w == 0) & ~hot
        better = black & (k > self._dark_gain[idx])
        self._dark[idx] = np.where(better, lin, self._dark[idx])
        self._dark_gain[idx] = np.where(better, k, self._dark_gain[idx])
        self._seen[idx] = True

    @property
    def seen(self) -> np.ndarray:
        """(*shape) bool: observed at least once."""
        return self._seen.reshape(self.shape)

    @property
    def weight(self) -> np.ndarray:
        """(*shape, 3) float32: the summed trust per sample and channel."""
        return self._den.reshape(*self.shape, 3).astype(np.float32)

    @property
    def clipped(self) -> np.ndarray:
        """(*shape) bool: seen, and some channel clipped every time (its value is a floor)."""
        return ((self._den <= 0) & (self._bound > 0)).any(axis=-1).reshape(self.shape)

    def radiance_at(self, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(radiance (k, 3) float32, weight (k, 3) float32) at the flat sample indices `index`
        (k,): what `radiance` and `weight` hold there, without building the whole map (a room
        capture compares every frame with the few thousand samples it overlaps)."""
        idx = np.asarray(index, np.intp).ravel()
        num, den = self._num[idx], self._den[idx]
        out = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
        none = (den <= 0) & self._seen[idx, None]
        out = np.where(none, np.where(self._bound[idx] > 0, self._bound[idx], self._dark[idx]),
                       out)
        return out.astype(np.float32), den.astype(np.float32)

    @property
    def radiance(self) -> np.ndarray:
        """(*shape, 3) float32 merged radiance in the reference's units; 0 where never seen."""
        out = np.divide(self._num, self._den, out=np.zeros_like(self._num),
                        where=self._den > 0)
        none = (self._den <= 0) & self._seen[:, None]
        out = np.where(none, np.where(self._bound > 0, self._bound, self._dark), out)
        return out.reshape(*self.shape, 3).astype(np.float32)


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


def _weighted_median(values: np.ndarray, weights: np.ndarray) -> float:
    order = np.argsort(values)
    cum = np.cumsum(weights[order])
    return float(values[order][np.searchsorted(cum, 0.5 * cum[-1])])
