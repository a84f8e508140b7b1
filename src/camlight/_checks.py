"""Shape and value checks at the public boundary, with messages that name the likely mistake."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from .errors import InputError, UsageError

__all__ = ["as_directions", "as_image", "choose"]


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
