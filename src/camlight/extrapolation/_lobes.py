"""The lobe operators the directional fills share, cached per size: the angular map's
geometry, the elevation bins' and the SH basis' lobe integrals over the N x N output map.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

from ..filtering.kernels import lobe_kernel, output_directions
from ..projections import get_projection
from ..sh import sh_basis

def _on_maps(kind: str, values: np.ndarray, n: int, exponent: float, floor=0.0
             ) -> tuple[np.ndarray, np.ndarray]:
    """The diffuse and glossy lobe integrals of F (the operator `kind` applied to its values
    (K, 3)) as two (N, N, 3) float32 maps, at least `floor`; one product for both."""
    # (3, K) @ (K, 2 N N), the wide product (3x faster than the tall one), then one transpose
    # to two contiguous (N, N, 3) halves (the blend reads them at full speed)
    both = cv2.transpose(values.T.astype(np.float32) @ _full_grid(kind, n, exponent))
    np.maximum(both, np.asarray(floor, np.float32).reshape(1, -1), out=both)
    both = both.reshape(2, n, n, 3)
    return both[0], both[1]


@lru_cache(maxsize=16)
def _full_grid(kind: str, n: int, exponent: float) -> np.ndarray:
    """The operator `kind` ('sh' or 'elevation') of the diffuse lobe then of the glossy one of
    exponent s on every pixel of the N x N map, stored as (K, 2 N N), pixels outside the disk
    0: one product gives both maps, no scatter."""
    build = _sh_operator if kind == "sh" else _elevation_operator
    valid = _output_valid(n).ravel()
    parts = []
    for e in (None, exponent):
        op = build(n, e)
        full = np.zeros((n * n, op.shape[1]), np.float32)
        full[valid] = op
        parts.append(full)
    return np.ascontiguousarray(np.concatenate(parts).T)  # (K, 2 N N)


# ----------------------------------------------------------------------------------------------
# geometry shared by the directional modes (cached per size)

@lru_cache(maxsize=4)
def _angular_geometry(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Directions (M, M, 3) and solid angles (M, M) of an M x M angular map (0 outside)."""
    ang = get_projection("angular")
    dirs, valid = ang.pixel_directions(m, m)
    omega = ang.solid_angles(m, m) * valid
    return dirs.astype(np.float32), omega.astype(np.float32)


@lru_cache(maxsize=4)
def _output_valid(n: int) -> np.ndarray:
    return get_projection("angular").pixel_directions(n, n)[1]


def _lobe_weights(axes: np.ndarray, dirs: np.ndarray, omega: np.ndarray,
                  exponent: float | None) -> np.ndarray:
    """Rows normalized to 1: Omega_j max(0, a_i . w_j)^e (e = 1 for the cosine lobe)."""
    w = lobe_kernel(axes, dirs, omega, exponent, dtype=np.float64)
    return w / np.maximum(w.sum(axis=1, keepdims=True), 1e-30)


#: elevation bins of the ``elevation`` mode: 36 bins of 5 degrees from -90 to +90
ELEVATION_BINS = 36


@lru_cache(maxsize=8)
def _elevation_operator(n: int, exponent: float | None) -> np.ndarray:
    """(K, B): the lobe integral over each elevation bin, for the K valid output directions."""
    ll = get_projection("latlong")
    rows = ELEVATION_BINS * 4
    dirs, _ = ll.pixel_directions(rows, 2 * rows)
    omega = ll.solid_angles(rows, 2 * rows)
    bins = np.repeat(np.arange(ELEVATION_BINS)[::-1], 4)  # top row = +90 degrees = last bin
    onehot = np.zeros((rows, ELEVATION_BINS))
    onehot[np.arange(rows), bins] = 1.0
    onehot = np.repeat(onehot[:, None, :], 2 * rows, axis=1).reshape(-1, ELEVATION_BINS)
    axes = output_directions(n)[0][:-1]  # the valid output pixels, without +z
    w = _lobe_weights(axes, dirs.reshape(-1, 3), omega.ravel(), exponent)
    return (w @ onehot).astype(np.float32)


@lru_cache(maxsize=8)
def _sh_operator(n: int, exponent: float | None) -> np.ndarray:
    """(K, 9): lobe integrals of the 9 SH basis functions at the K valid output directions."""
    axes = output_directions(n)[0][:-1]  # the valid output pixels, without +z
    band = np.array([0, 1, 1, 1, 2, 2, 2, 2, 2])
    if exponent is None:
        factors = np.array([1.0, 2.0 / 3.0, 0.25])
    else:
        s = float(exponent)
        factors = np.array([1.0, (s + 1) / (s + 2), s / (s + 3)])
    return (sh_basis(axes) * factors[band]).astype(np.float32)
