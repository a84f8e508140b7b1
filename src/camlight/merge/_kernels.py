"""The compiled passes of the merges (numba where installed, else None: the callers fall back to
OpenCV and numpy): the bracket merge (`_merge_pass`) and the motion test (`_motion_pass`)."""

from __future__ import annotations

import numpy as np

from .._numba import compile_pass


_KERNELS: dict = {}
#: passes whose pixels are independent: compiled with numba's parallel loops
_PARALLEL = ("_merge_pass",)

#: range() in plain Python; numba's parallel range once numba is loaded (`_compiled`)
prange = range


def _compiled(name: str):
    """A compiled pass (numba) by name, or None without numba or with CAMLIGHT_NO_NUMBA=1.
    Compiled on first use and cached on disk by numba."""
    if name in _KERNELS:
        return _KERNELS[name]
    # the parallel loops of the _PARALLEL passes
    kernel = compile_pass(globals()[name], parallel=name in _PARALLEL, prange_name="prange")
    _KERNELS[name] = kernel
    return kernel


def _numba_kernel():
    """The compiled merge pass, or None (see `_compiled`)."""
    return _compiled("_merge_pass")


def _merge_pass(codes, tables, lin_tables, brightest, clip_code, alone, newest, radiance,
                weight, clipped, pending):  # pragma: no cover - numba; tested against OpenCV
    """The merge over P pixels. codes: a tuple of n (P, 3) uint8 arrays (a tuple, so that numba
    compiles one loop per n with the frames unrolled: 2-3x faster than a loop over a stacked
    array); tables (n, 256, 3, 2) float32, w f⁻¹/k and w; lin_tables (n, 256, 3) float64 f⁻¹/k;
    alone (P,) or (0,) bool, where True only frame `newest` counts; writes radiance and weight
    (P, 3) float32 and clipped (P,) bool; `pending` is unused (kept for the signature). Sums in
    frame order in float32, as _merge_opencv does, so the floats are the same. Every pixel is
    independent of the others, so the loop runs on every core (numba's prange)."""
    n = len(codes)
    moved = alone.size > 0
    for p in prange(codes[0].shape[0]):
        solo = moved and alone[p]
        first, last, best = 0, n, brightest
        if solo:  # a pixel that moved: the newest frame alone
            first, last, best = newest, newest + 1, newest
        clipped[p] = False
        for ch in range(3):
            num = np.float32(0.0)
            den = np.float32(0.0)
            for i in range(n):
                if i >= first and i < last:
                    z = codes[i][p, ch]
                    num += tables[i, z, ch, 0]
                    den += tables[i, z, ch, 1]
            weight[p, ch] = den
            if den > 0:
                radiance[p, ch] = num / den
                continue
            # no trusted observation: the clipped floor, else the most exposed frame's value
            hot = False
            bound = 0.0
            for i in range(first, last):
                z = codes[i][p, ch]
                if z >= clip_code:
                    bound = max(bound, lin_tables[i, z, ch])
                    hot = True
            if hot:
                radiance[p, ch] = bound
                clipped[p] = True
            else:
                radiance[p, ch] = lin_tables[best, codes[best][p, ch], ch]


def _motion_pass(codes, lin32, trust, newest, tolerance, k_newest, clip_low, dark_high,
                 clip_code, motion):  # pragma: no cover - numba; tested against numpy
    """Where an exposure disagrees with the newest one (merge_with_motion): codes a tuple of n
    (P, 3) uint8 arrays, lin32 (n, 256, 3) float32 f⁻¹/k, k_newest, clip_low, dark_high (3,)
    float32; writes motion (P,) bool."""
    n = len(codes)
    for p in range(codes[0].shape[0]):
        moved = False
        for ch in range(3):
            zn = codes[newest][p, ch]
            ln = lin32[newest, zn, ch]
            wn = trust[zn] > 0
            hot = zn >= clip_code
            dark = (not wn) and (not hot)
            for i in range(n):
                if i == newest:
                    continue
                zi = codes[i][p, ch]
                if not trust[zi] > 0:
                    continue
                li = lin32[i, zi, ch]
                if wn and abs(li - ln) > tolerance * max(li, ln):
                    moved = True
                predicted = li * k_newest[ch]
                if hot and predicted < clip_low[ch]:
                    moved = True
                if dark and predicted > dark_high[ch]:
                    moved = True
        motion[p] = moved
