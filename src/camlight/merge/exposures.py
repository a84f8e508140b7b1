"""The bracket merge: 8-bit frames of one view at known gains -> linear radiance
(`merge_exposures`, `MergedFrame`), compiled where numba is installed, else OpenCV's lookups
(the same floats)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from ..errors import InputError, UsageError
from ._kernels import _numba_kernel
from .curve import _SRGB, Response
from .trust import _TRUST, CLIP_CODE, _as_codes, _as_gains, _lookup

__all__ = ["MergedFrame", "merge_exposures"]


@dataclass(frozen=True, eq=False)
class MergedFrame:
    """Exposures of one view merged into linear radiance.

    Attributes
    ----------
    radiance : (H, W, 3) float32, in the units of the reference exposure (gain 1).
    weight : (H, W, 3) float32, the summed trust of the observations (0: a bound, not measured).
    clipped : (H, W) bool, True where some channel clipped in every exposure: the value there is
        a lower bound (the darkest exposure's).
    motion : (H, W) bool where the exposures disagreed (motion) and the newest frame alone was
        kept; None when the merge did not look for motion (`merge_exposures`).
    """

    radiance: np.ndarray
    weight: np.ndarray
    clipped: np.ndarray
    #: (H, W) bool where the exposures disagreed (motion) and the newest frame alone was kept;
    #: None when the merge did not look for motion (`merge_exposures`)
    motion: np.ndarray | None = None

    @property
    def measured(self) -> np.ndarray:
        """(H, W) bool: every channel has a trusted observation (the seen window)."""
        return self.weight.min(axis=-1) > 0


def merge_exposures(frames: Sequence[np.ndarray], gains: Sequence[float] | np.ndarray,
                    response: Response | None = None, *, compiled: bool | None = None
                    ) -> MergedFrame:
    """Merge 8-bit frames of one view taken at the relative gains `gains` (2^EV; per channel
    with shape (n, 3)) into linear radiance in the units of gain 1 (module docstring).

    Parameters
    ----------
    frames : n frames (H, W, 3) uint8 RGB codes of one view, any order.
    gains : (n,) or (n, 3) relative gains k_i > 0 (2^EV_i for EV stops).
    response : the camera's response (default sRGB).
    compiled : False for the OpenCV path; otherwise the compiled pass where numba is
        installed (the same floats either way). Loading numba costs about 0.7 s of CPU once
        per process: a one-off merge is quicker without it.

    Returns
    -------
    MergedFrame with radiance (H, W, 3) float32 in the units of gain 1.

    Notes
    -----
    Every frame contributes w(z) f⁻¹(z) / k to the numerator and w(z) to the denominator, each
    one lookup in a 256-entry table per channel. With numba installed (``camlight[fast]``) the
    lookups, sums, division and the clipped-floor rule run as one pass over the pixels (three
    800 x 600 frames in a few milliseconds, benchmarks/bench_merge.py); without it the same
    arithmetic runs as OpenCV table lookups and additions, in the same order, so both give the
    same floats.
    """
    response = response or _SRGB
    if len(frames) == 0:
        raise UsageError("merge_exposures: no frames")
    codes = [_as_codes(f, f"frame {i + 1}") for i, f in enumerate(frames)]
    if any(c.shape != codes[0].shape for c in codes):
        sizes = ", ".join(f"{c.shape[1]}x{c.shape[0]}" for c in codes)
        raise InputError(f"the frames differ in size ({sizes}); a bracket is one view")
    k = _as_gains(gains, len(codes))
    kernel = _numba_kernel() if compiled is None or compiled else None
    if kernel is not None:
        return _merge_numba(kernel, codes, k, response)
    return _merge_opencv(codes, k, response)


def _merge_tables(k: np.ndarray, response: Response):
    """The per-frame tables of the merge: w f⁻¹ / k (float32, as the sums use it), and f⁻¹ / k
    (float64, for the clipped floor)."""
    trust = np.repeat(_TRUST[:, None], 3, axis=1)
    num = np.stack([(trust * response.table / ki).astype(np.float32) for ki in k])
    lin = np.stack([response.table / ki for ki in k])
    return num, lin


def _merge_opencv(codes: list[np.ndarray], k: np.ndarray, response: Response) -> MergedFrame:
    """The merge as OpenCV table lookups and additions (the reference the kernel matches)."""
    num_tables, lin_tables = _merge_tables(k, response)
    trust = np.repeat(_TRUST[:, None], 3, axis=1)
    num = _lookup(codes[0], num_tables[0])
    den = _lookup(codes[0], trust)
    for c, table in zip(codes[1:], num_tables[1:]):
        cv2.add(num, _lookup(c, table), dst=num)
        cv2.add(den, _lookup(c, trust), dst=den)
    radiance = np.zeros_like(num)
    np.divide(num, den, out=radiance, where=den > 0)
    unknown = den <= 0
    clipped = np.zeros(codes[0].shape[:2], bool)
    if unknown.any():
        at = np.nonzero(unknown.any(axis=-1))
        obs = np.stack([c[at] for c in codes])                        # (n, m, 3)
        lin = lin_tables[np.arange(len(codes))[:, None, None], obs, np.arange(3)]
        hot = obs >= CLIP_CODE
        bound = np.where(hot, lin, 0.0).max(axis=0)
        brightest = lin[int(np.argmax(k.mean(axis=1)))]
        fill = np.where(hot.any(axis=0), bound, brightest)
        sub = radiance[at]
        radiance[at] = np.where(unknown[at], fill, sub)
        clipped[at] = (unknown[at] & hot.any(axis=0)).any(axis=-1)
    return MergedFrame(radiance, den, clipped)


_NO_MASK = np.zeros(0, np.bool_)


def _merge_numba(kernel, codes: list[np.ndarray], k: np.ndarray, response: Response,
                 alone: np.ndarray | None = None, newest: int = -1) -> MergedFrame:
    """The compiled merge; where `alone` (H, W) is True only frame `newest` counts."""
    num_tables, lin_tables = _merge_tables(k, response)
    # (n, 256, 3, 2): w f⁻¹ / k and w side by side, one load for both
    tables = np.ascontiguousarray(np.stack(
        [num_tables, np.broadcast_to(_TRUST[None, :, None], num_tables.shape)], axis=-1),
        dtype=np.float32)
    shape = codes[0].shape
    flat = tuple(np.ascontiguousarray(c).reshape(-1, 3) for c in codes)
    radiance = np.empty(flat[0].shape, np.float32)
    weight = np.empty_like(radiance)
    clipped = np.empty(flat[0].shape[0], np.bool_)
    pending = np.empty(radiance.size, np.int64)
    mask = _NO_MASK if alone is None else np.ascontiguousarray(alone, np.bool_).ravel()
    kernel(flat, tables, lin_tables, int(np.argmax(k.mean(axis=1))), CLIP_CODE, mask,
           int(newest) % len(codes), radiance, weight, clipped, pending)
    return MergedFrame(radiance.reshape(shape), weight.reshape(shape), clipped.reshape(shape[:2]),
                       None if alone is None else np.asarray(alone, bool).reshape(shape[:2]))
