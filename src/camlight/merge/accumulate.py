"""Merging observations of the same directions over many frames (a room sweep):
`RadianceAccumulator`, and `relative_gain` between two frames' estimates."""

from __future__ import annotations

import math

import numpy as np

from ..errors import UsageError
from .curve import _SRGB, Response
from .trust import _TRUST, CLIP_CODE, _as_codes, _as_gains

__all__ = ["RadianceAccumulator", "relative_gain"]


def relative_gain(linear: np.ndarray, weight: np.ndarray, reference: np.ndarray,
                  reference_weight: np.ndarray, min_samples: int = 50) -> np.ndarray | None:
    """The per-channel gain k with linear ≈ k · reference over the samples both trust, (3,)
    float64, or None when fewer than `min_samples` samples overlap in some channel.

    Robust to motion, parallax and misregistration: k is the exponential of the weighted median
    of log(linear / reference). Used to find a frame's exposure and white balance from what is
    already accumulated (room capture) and what a camera really did with a requested exposure
    (live bracketing).

    Parameters
    ----------
    linear, weight : (..., 3) a frame's linear values (before any gain) and their trust.
    reference, reference_weight : (..., 3) the same samples as accumulated so far, and theirs.
    min_samples : the fewest samples trusted in both, per channel, for an answer.

    Returns
    -------
    (3,) float64 or None : k per channel (R, G, B).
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
            response: Response | None = None, floor: np.ndarray | None = None,
            weight: float = 1.0) -> None:
        """Add one frame's observations: `codes` (k, 3) uint8 at the flat sample indices
        `index` (k,), each index at most once, taken at the gain `gain` (scalar, (3,), or
        (k, 3) per observation: a frame's gain times its lens's vignetting there).

        `floor` (k, 3), optional: for clipped observations, the lower bound of the linear value
        (before the gain) when it is tighter than the clipped code's own value, e.g. the area
        mean of a reduced pixel only part of which clipped (camlight.room.accumulate); ignored
        where the code did not clip.

        Parameters
        ----------
        index : (k,) flat indices into the samples, distinct.
        codes : (k, 3) uint8 RGB codes observed there.
        gain : the frame's gain relative to the reference, scalar, (3,) per channel or (k, 3)
            per observation.
        response : the camera's response (default sRGB).
        floor : (k, 3) linear lower bounds for clipped codes, or None.
        weight : the frame's weight (> 0) beside the codes' trust (e.g. less for a blurred
            frame).

        Raises
        ------
        UsageError
            If `index` and `codes` differ in length, or the gain is not finite and > 0.
        InputError
            If `codes` are not uint8 RGB.
        """
        response = response or _SRGB
        idx = np.asarray(index, np.intp).ravel()
        c = _as_codes(np.asarray(codes).reshape(-1, 3)[None])[0]
        if c.shape[0] != idx.size:
            raise UsageError(f"{idx.size} indices for {c.shape[0]} observations")
        g = np.asarray(gain, np.float64)
        k = _as_gains(g, idx.size) if g.ndim == 2 else _as_gains(g[None], 1)[0]
        if not (math.isfinite(weight) and weight > 0):
            raise UsageError(f"expected a frame weight > 0, got {weight}", param="weight")
        lin = response.table[c, np.arange(3)].astype(np.float64) / k
        w = _TRUST[c].astype(np.float64) * float(weight)
        self._num[idx] += w * lin
        self._den[idx] += w
        hot = c >= CLIP_CODE
        bound = lin if floor is None else np.asarray(floor, np.float64).reshape(-1, 3) / k
        self._bound[idx] = np.where(hot, np.maximum(self._bound[idx], bound), self._bound[idx])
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
    def clipped_channels(self) -> np.ndarray:
        """(*shape, 3) bool: the channels that clipped every time they were seen (their value is
        a floor)."""
        return ((self._den <= 0) & (self._bound > 0)).reshape(*self.shape, 3)

    @property
    def clipped(self) -> np.ndarray:
        """(*shape) bool: seen, and some channel clipped every time (its value is a floor)."""
        return self.clipped_channels.any(axis=-1)

    def radiance_at(self, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(radiance (k, 3) float32, weight (k, 3) float32) at the flat sample indices `index`
        (k,): what `radiance` and `weight` hold there, without building the whole map (a room
        capture compares every frame with the few thousand samples it overlaps).

        Parameters
        ----------
        index : (k,) flat sample indices.

        Returns
        -------
        radiance, weight : (k, 3) float32 each.
        """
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


def _weighted_median(values: np.ndarray, weights: np.ndarray) -> float:
    order = np.argsort(values)
    cum = np.cumsum(weights[order])
    return float(values[order][np.searchsorted(cum, 0.5 * cum[-1])])
