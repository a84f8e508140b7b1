"""The merge that keeps the newest frame where the exposures disagree (`merge_with_motion`, for
live bracketing)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InputError, UsageError
from ._kernels import _compiled, _numba_kernel
from .curve import _SRGB, Response
from .exposures import MergedFrame, _merge_numba, _merge_opencv
from .trust import (_RAMP_HIGH, _RAMP_LOW, _TRUST, CLIP_CODE, DARK_CODE, _as_codes, _as_gains,
    trust_weights)

__all__ = ["merge_with_motion"]


def merge_with_motion(frames: Sequence[np.ndarray], gains: Sequence[float] | np.ndarray,
                      response: Response | None = None, *, newest: int = -1,
                      tolerance: float = 0.3) -> MergedFrame:
    """`merge_exposures`, but where an older frame disagrees with the newest one (something
    moved between the exposures) the newest frame alone is kept there.

    Parameters
    ----------
    frames, gains, response : as for `merge_exposures`.
    newest : index of the newest frame in `frames` (default the last).
    tolerance : relative disagreement that counts as motion: |L_i - L_new| > tolerance *
        max(L_i, L_new) where both observations are trusted, in any channel. Where the newest
        is clipped (or black), an older trusted value that predicts a code well below clipping
        (above black) in the newest exposure is a disagreement too.

    Returns
    -------
    MergedFrame with `motion` (H, W) bool set.
    """
    response = response or _SRGB
    n = len(frames)
    if n == 0:
        raise UsageError("merge_with_motion: no frames")
    codes = [_as_codes(f, f"frame {i + 1}") for i, f in enumerate(frames)]
    if any(c.shape != codes[0].shape for c in codes):
        sizes = ", ".join(f"{c.shape[1]}x{c.shape[0]}" for c in codes)
        raise InputError(f"the frames differ in size ({sizes}); a bracket is one view")
    k = _as_gains(gains, n)
    newest = int(newest) % n
    table = response.table
    # a value below clip_low (in the newest frame's own linear units) would not have clipped,
    # one above dark_high would not have been black
    clip_low = (np.float32(0.5) * table[CLIP_CODE - _RAMP_HIGH]).astype(np.float32)
    dark_high = (np.float32(2.0) * table[DARK_CODE + _RAMP_LOW]).astype(np.float32)
    k32 = k.astype(np.float32)
    detect, merge = _compiled("_motion_pass"), _numba_kernel()
    if detect is not None and merge is not None:
        flat = tuple(np.ascontiguousarray(c).reshape(-1, 3) for c in codes)
        lin32 = np.stack([table / ki for ki in k32]).astype(np.float32)
        motion = np.empty(flat[0].shape[0], np.bool_)
        detect(flat, lin32, _TRUST, newest, np.float32(tolerance), k32[newest], clip_low,
               dark_high, CLIP_CODE, motion)
        return _merge_numba(merge, codes, k, response, motion.reshape(codes[0].shape[:2]),
                            newest)
    motion = _motion_numpy(codes, k32, response, newest, tolerance, clip_low, dark_high)
    merged = _merge_opencv(codes, k, response)
    if not motion.any():
        return MergedFrame(merged.radiance, merged.weight, merged.clipped, motion)
    alone = _merge_opencv([codes[newest]], k[newest:newest + 1], response)
    m3 = motion[..., None]
    return MergedFrame(np.where(m3, alone.radiance, merged.radiance),
                       np.where(m3, alone.weight, merged.weight),
                       np.where(motion, alone.clipped, merged.clipped), motion)


def _motion_numpy(codes, k32, response, newest, tolerance, clip_low, dark_high) -> np.ndarray:
    """`_motion_pass` in numpy (without numba)."""
    z_new = codes[newest]
    lin_new = response.linearize(z_new) / k32[newest]
    w_new = trust_weights(z_new) > 0
    hot_new = z_new >= CLIP_CODE
    dark_new = (~w_new) & ~hot_new
    motion = np.zeros(z_new.shape[:2], bool)
    for i in range(len(codes)):
        if i == newest:
            continue
        lin_i = response.linearize(codes[i]) / k32[i]
        w_i = trust_weights(codes[i]) > 0
        big = np.maximum(lin_i, lin_new)
        differ = w_i & w_new & (np.abs(lin_i - lin_new) > np.float32(tolerance) * big)
        predicted = lin_i * k32[newest]  # what the newest frame should have seen
        differ |= w_i & hot_new & (predicted < clip_low)
        differ |= w_i & dark_new & (predicted > dark_high)
        motion |= differ.any(axis=-1)
    return motion
