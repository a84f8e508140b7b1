"""What the distorting lens models (opencv, fisheye) share: their coefficients padded to
length, the Newton steps of the undistortion and the radius up to which a radial distortion is
one to one."""

from __future__ import annotations

import functools
import math

import numpy as np


#: Newton steps of the undistortion (each converges quadratically; 30 is never reached inside
#: the one-to-one radius, where |x_k+1 - x_k| falls below 1e-15 in about 5)
_UNDISTORT_STEPS = 30


def _coeffs(coeffs, n: int) -> tuple[float, ...]:
    c = tuple(float(v) for v in coeffs)
    return c + (0.0,) * (n - len(c)) if len(c) < n else c[:n]


@functools.lru_cache(maxsize=64)
def _monotone_radius(kind: str, coeffs: tuple[float, ...]) -> float:
    """The radius (tangent-plane units for "opencv", radians for "fisheye") up to which the
    radial distortion r -> r_d is increasing (one to one), at most 1e3 / pi."""
    top = 1e3 if kind == "opencv" else math.pi
    r = np.linspace(0.0, top, 200001) if kind == "opencv" else np.linspace(0.0, top, 20001)
    if kind == "opencv":
        k1, k2, _, _, k3 = coeffs
        r2 = r * r
        slope = 1 + 3 * k1 * r2 + 5 * k2 * r2 * r2 + 7 * k3 * r2 * r2 * r2
    else:
        k1, k2, k3, k4 = coeffs
        t2 = r * r
        slope = 1 + 3 * k1 * t2 + 5 * k2 * t2 ** 2 + 7 * k3 * t2 ** 3 + 9 * k4 * t2 ** 4
    bad = np.flatnonzero(slope <= 0)
    return float(r[bad[0]]) if bad.size else top
