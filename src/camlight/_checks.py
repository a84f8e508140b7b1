"""Shape and value checks at the public boundary, with messages that name the likely mistake."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from .errors import InputError, UsageError

__all__ = ["MAX_RADIANCE", "NEGATIVE_NOISE", "as_directions", "as_image", "check_frame_dtype",
           "check_non_negative", "choose", "expect_type", "radiance_clamped"]

#: the largest radiance (or weight) camlight takes: its maps are float32 (max 3.4e38), and a
#: value near that overflows to infinity in the first sum or SH projection
MAX_RADIANCE = 1e30


#: how much negative "radiance" a map read from a file may hold and still be radiance (its
#: negatives clamped to 0): the ringing that resampling, filtering and lossy compression
#: leave in real HDR panoramas; of the 19 evaluation panoramas the worst hold 1.7% of their
#: pixels negative (pmndrs_workshop) and negatives of 8.9% of their positive sum
#: (pmndrs_park). A map past either bound (a quarter) is refused, not clamped.
NEGATIVE_NOISE = 0.25


def radiance_clamped(rgb: np.ndarray, name: str = "map") -> np.ndarray:
    """A map read from a file as radiance, its ringing negatives clamped to 0: finite values
    (checked by `as_image`) up to MAX_RADIANCE; an `InputError` for a map of negative
    radiance (more than NEGATIVE_NOISE of its values negative, or negatives summing to more
    than NEGATIVE_NOISE of its positive sum) or values so large that the pipeline's sums
    overflow."""
    arr = np.asarray(rgb, np.float32)
    if not arr.size:
        return arr
    lo, hi = float(arr.min()), float(arr.max())
    if hi > MAX_RADIANCE or lo < -MAX_RADIANCE:
        raise InputError(f"{name}: values up to {max(hi, -lo):.3g}, more than camlight takes "
                         f"(radiance up to {MAX_RADIANCE:g}: larger overflows float32 sums)")
    if lo < 0:
        negative = arr < 0
        share = float(np.count_nonzero(negative)) / arr.size
        below = -float(arr[negative].sum(dtype=np.float64))
        above = float(arr[arr > 0].sum(dtype=np.float64))
        if share > NEGATIVE_NOISE or below > NEGATIVE_NOISE * above:
            raise InputError(f"{name}: negative radiance ({100 * share:.0f}% of the values "
                             f"below 0, min {lo:.3g}); expected radiance >= 0")
    return np.maximum(arr, 0.0)


def as_directions(dirs: np.ndarray, name: str = "dirs") -> np.ndarray:
    """Return `dirs` as a float64 array of shape (..., 3), raising `ValueError` otherwise."""
    arr = np.asarray(dirs, dtype=np.float64)
    if arr.ndim < 1 or arr.shape[-1] != 3:
        raise UsageError(f"{name}: expected an array of shape (..., 3), got shape {arr.shape}")
    return arr


def as_image(image: np.ndarray, name: str = "image", min_size: int = 2) -> np.ndarray:
    """Return an (H, W, 3) image as float32, checking shape and finiteness.

    A 2-D (grey) image is broadcast to three channels; a fourth (alpha) channel is dropped.
    """
    arr = np.asarray(image)
    if arr.ndim == 2:
        arr = np.repeat(arr[..., None], 3, axis=-1)
    if arr.ndim != 3 or arr.shape[-1] not in (3, 4):
        raise InputError(f"{name}: expected an (H, W, 3) RGB image, got shape {arr.shape}")
    arr = arr[..., :3]
    if arr.shape[0] < min_size or arr.shape[1] < min_size:
        raise InputError(
            f"{name}: {arr.shape[1]}x{arr.shape[0]} pixels is too small "
            f"(at least {min_size}x{min_size} expected)"
        )
    out = arr.astype(np.float32, copy=False)
    if not np.all(np.isfinite(out)):
        bad = int(np.count_nonzero(~np.isfinite(out)))
        raise InputError(f"{name}: {bad} values are NaN or infinite; expected finite radiance")
    return out


def choose(value: str, valid: Iterable[str], what: str) -> str:
    """Return `value` if it is one of `valid`, else raise an error that lists the valid names."""
    names = list(valid)
    if value not in names:
        raise UsageError(f"unknown {what} {value!r}; expected one of: {', '.join(names)}")
    return value


def check_frame_dtype(frame: np.ndarray, name: str = "frame") -> None:
    """Refuse integer and boolean frames: a frame is linear float radiance. An 8-bit frame
    taken as radiance would be 0..255 and, from OpenCV, in BGR order."""
    dtype = np.asarray(frame).dtype
    if dtype.kind in "biu":
        raise InputError(f"{name}: a {dtype} array; expected linear float radiance (H, W, 3) "
                         "in RGB order: read a file with camlight.io.read_frame, or decode an "
                         "8-bit sRGB frame with camlight.io.decode_8bit (after converting "
                         "OpenCV's BGR to RGB)")
    if dtype.kind not in "f":
        raise InputError(f"{name}: a {dtype} array; expected linear float radiance")


def check_non_negative(values: np.ndarray, name: str = "frame") -> None:
    """Refuse negative radiance (values are checked finite elsewhere)."""
    if values.size and float(np.min(values)) < 0:
        raise InputError(f"{name}: negative values (min {float(np.min(values)):.3g}); expected "
                         "radiance >= 0")


def expect_type(value, kind: type, name: str, hint: str = ""):
    """`value` if it is a `kind`, else a `UsageError` naming what was given (instead of an
    AttributeError deep inside)."""
    if not isinstance(value, kind):
        raise UsageError(f"{name}: expected a {kind.__module__.split('.')[0]}.{kind.__name__}, "
                         f"got {type(value).__name__}{'; ' + hint if hint else ''}")
    return value
