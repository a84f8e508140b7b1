"""The lobe core every filter shares: the kernels, the output directions and the blend.

For an axis a (the normal n of the diffuse lobe, the reflected direction r of the glossy one)
and a source direction w with solid angle Omega, the unnormalized lobe weight is

    K(a, w) = Omega max(0, a . w)^e,    e = 1 (clamped cosine) or s (Phong),

whose normalized integrals over the sphere are D(n) = (1/pi) int L max(0, n.w) dw and
G(r) = ((s + 1) / 2 pi) int L max(0, r.w)^s dw (docs/conventions.md).

Every extrapolation gives the final map of a lobe from the filter's P and alpha and a fill X
(paper section 5) with :func:`blend`, written here once:

    final(d) = (1 - alpha(d)) P(d) + alpha(d) X(d),  computed as X + (1 - alpha) (P - X)

so that P = X gives X exactly (white furnace).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..projections import get_projection

__all__ = ["blend", "lobe_kernel", "lobe_norm", "lobe_power", "output_directions"]


def lobe_power(cosines: np.ndarray, exponent: float) -> np.ndarray:
    """max(0, c)^s in place; repeated squaring for whole exponents (exact and ~5x faster).

    Parameters
    ----------
    cosines : array of a . w, any shape, float; overwritten.
    exponent : s > 0; 1 gives the clamped cosine.

    Returns
    -------
    The lobe values, the same shape (``cosines`` itself, or a new array).
    """
    np.maximum(cosines, 0.0, out=cosines)
    if exponent == 1.0:
        return cosines
    if float(exponent).is_integer() and exponent <= 1024:
        n = int(exponent)
        result = None
        base = cosines
        while n:
            if n & 1:
                result = base.copy() if result is None else np.multiply(result, base, out=result)
            n >>= 1
            if n:
                base = base * base if base is cosines else np.multiply(base, base, out=base)
        return result
    return np.power(cosines, exponent, out=cosines)


def lobe_kernel(axes: np.ndarray, dirs: np.ndarray, omega: np.ndarray,
                glossy_exponent: float | None, dtype=np.float32) -> np.ndarray:
    """Unnormalized lobe weights (K, S): Omega_j max(0, a_i . w_j)^e.

    Parameters
    ----------
    axes : (K, 3) unit lobe axes, world frame.
    dirs : (S, 3) unit source directions, world frame.
    omega : (S,) solid angles of the sources, steradians.
    glossy_exponent : None for the clamped cosine (e = 1), else the Phong exponent s.
    dtype : the arithmetic's dtype (float32 by default).

    Returns
    -------
    numpy.ndarray : (K, S) of `dtype`, >= 0.

    Notes
    -----
    Dividing a row by its sum gives the discrete D(n) or G(r); normalizing by the sum rather
    than by the analytic constant makes a constant map come out exactly constant.
    """
    w = axes.astype(dtype) @ dirs.astype(dtype).T
    w = lobe_power(w, 1.0 if glossy_exponent is None else float(glossy_exponent))
    w *= omega.astype(dtype)[None, :]
    return w


def lobe_norm(glossy_exponent: float | None) -> float:
    """The constant that makes a lobe integrate to 1 over the sphere: 1/pi (cosine) or
    (s + 1) / (2 pi) (Phong of exponent s).

    Parameters
    ----------
    glossy_exponent : None for the clamped cosine, else the Phong exponent s.

    Returns
    -------
    float : per steradian.

    Examples
    --------
    >>> import math
    >>> from camlight.filtering.kernels import lobe_norm
    >>> lobe_norm(None) == 1 / math.pi, lobe_norm(32.0) == 33 / (2 * math.pi)
    (True, True)
    """
    if glossy_exponent is None:
        return 1.0 / math.pi
    return (float(glossy_exponent) + 1.0) / (2.0 * math.pi)


@lru_cache(maxsize=8)
def output_directions(output_size: int) -> tuple[np.ndarray, np.ndarray]:
    """The lobe axes of an N x N angular output map, and its valid mask; read-only (cached).

    Parameters
    ----------
    output_size : N, the side of the output angular map.

    Returns
    -------
    axes : (K + 1, 3) world unit directions: the K valid pixels' (row-major), then +z, the
        axis of the paper's L_avg.
    valid : (N, N) bool, the pixels inside the angular disk.
    """
    dirs, valid = get_projection("angular").pixel_directions(output_size, output_size)
    axes = np.concatenate([dirs[valid], [[0.0, 0.0, 1.0]]])
    axes.setflags(write=False)
    valid.setflags(write=False)
    return axes, valid


def blend(p: np.ndarray, alpha: np.ndarray, x: np.ndarray,
          valid: np.ndarray | None = None) -> np.ndarray:
    """The final map of a lobe: X + (1 - alpha) (P - X), float32, invalid pixels 0.

    Parameters
    ----------
    p : (N, N, 3) P, the lobe-weighted mean radiance of the seen directions.
    alpha : (N, N) the unseen fraction of each lobe.
    x : the fill X, (3,) for one colour or (N, N, 3) per direction.
    valid : (N, N) bool, the pixels inside the angular disk; outside them the result is 0.

    Returns
    -------
    numpy.ndarray : (N, N, 3) float32 linear RGB, a new array.

    Examples
    --------
    Where P equals X the fill changes nothing, whatever alpha is (the white furnace):

    >>> import numpy as np
    >>> from camlight.filtering.kernels import blend
    >>> p = np.full((2, 2, 3), 0.5, np.float32)
    >>> alpha = np.array([[0.0, 0.25], [0.75, 1.0]], np.float32)
    >>> bool(np.all(blend(p, alpha, np.float32([0.5, 0.5, 0.5])) == 0.5))
    True
    >>> blend(p, alpha, np.zeros(3, np.float32))[..., 0]
    array([[0.5  , 0.375],
           [0.125, 0.   ]], dtype=float32)
    """
    out = np.subtract(p, x, dtype=np.float32)
    out *= (1.0 - alpha)[..., None]
    out += x
    if valid is not None:
        out[~valid] = 0.0
    return out
