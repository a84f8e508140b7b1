"""The fast filter, noise-free and precomputed: the brute-force reference's quadrature as one
low-rank linear operator (docs/filtering.md).

The key fact: for a fixed camera (and fixed settings) every step from a frame's linear
radiance f to Q = (1 - alpha) P, and alpha itself, is linear and constant. The angular map is a
bilinear lookup of the frame, so over its known pixels i (direction w_i, solid angle Omega_i)

    Q(d) = sum_i W(d, w_i) Omega_i v_i,     v_i = the frame read (bilinearly) where pixel i looks,

with W the normalized lobe (diffuse, or Phong of exponent s). The frame is read only at those
points: the very values the paper's angular map holds, so this is the reference's quadrature,
not an approximation of the frame. Making it cheap per frame:

1. Cells. The points are averaged into cells of about 2 degrees of the frame, each weighted by
   its share of the cell's solid angle, and the operator G is summed per cell. Exact where W is
   constant over a cell (the glossy lobe of s = 32 is ~10 degrees wide).
2. Mean removed. Q = G (f - mu) + (G 1) mu, mu the frame's weighted mean colour and G 1 =
   1 - alpha precomputed in float64: a constant frame gives its constant (white furnace), and
   the truncation below touches only what differs from the mean.
3. Low rank. Each lobe's mean-free operator, on the rows whose lobe sees the frame at all, is
   factored by a randomized SVD to the smallest rank within `tolerance` (relative Frobenius
   residual), or kept dense where that is cheaper; both factors carry the row normalization,
   so they give P, the lobe-weighted mean over the known directions, directly.
4. Compact maps. alpha is constant per camera (shared, read-only maps); P and the final maps
   are computed on the compact rows and spread onto the N x N map with one take each.

The border mode (a prefill) adds the frame's perimeter pixels as points: each unseen angular
pixel reads the border pixel nearest in image space, i.e. bilinear taps on the perimeter.

A frame then costs one small remap (the points) and a few small matrix products; the result is
deterministic (identical frames give bit-identical outputs) and noise-free. It is not called
exact: the cells and the truncation leave it within 0.06 % RMS of the reference at worst
(docs/filtering.md, "Measured"); the registry's ``exact`` is the block filter
(`camlight.filtering.exact`).

The same machinery filters a given angular map with its mask (`FastFilter`, the registry's
interface): the map itself is the source, cells are blocks of its pixels.

Split by concern, each name re-exported here: `quadrature` (the sums over a source's
points), `linear_operator` (the low-rank operator and its arrays); this module the camera's
cached operator (`camera_operator`) and the registry's `FastFilter`.
"""

from __future__ import annotations

import numpy as np

from .._cache import KeyedCache
from .._diskcache import persistent
from ..projections import angular as _angular_projection
from ..errors import InputError
from ._base import FilterResult
# every name fast.py had, __all__'s and those tests read (_CAMERA_OPERATORS), so no caller
# changes
from .quadrature import (POINT_GRID, Quadrature, _angular_geometry, angular_quadrature,
                         camera_quadrature, default_cells, on_subpixel_grid)
from .linear_operator import (DEFAULT_TOLERANCE, LinearFilterOperator, build_operator,
                              operator_arrays, operator_from_arrays)

__all__ = [
    "DEFAULT_TOLERANCE",
    "FastFilter",
    "LinearFilterOperator",
    "POINT_GRID",
    "Quadrature",
    "angular_quadrature",
    "build_operator",
    "camera_operator",
    "camera_quadrature",
    "default_cells",
    "on_subpixel_grid",
    "operator_arrays",
    "operator_from_arrays",
]


#: camera operators by (camera, angular size, output size, exponent, prefill): building one
#: takes a second or two, and live sessions or tests rebuild pipelines for the same camera
_CAMERA_OPERATORS: KeyedCache[LinearFilterOperator] = KeyedCache(maxsize=4)


def camera_operator(camera, angular_size: int, output_size: int = 64,
                    glossy_exponent: float = 32.0, prefill: bool = False,
                    tolerance: float = DEFAULT_TOLERANCE) -> LinearFilterOperator:
    """The operator from a camera's frames to P and alpha of an M x M angular map's lobes
    (`camera_quadrature`, `build_operator`); the last few are cached.

    Parameters
    ----------
    camera : the camera (`camlight.Camera`).
    angular_size : M, the side of the angular map whose quadrature it computes.
    output_size : N, the side of the output angular maps.
    glossy_exponent : s, the Phong exponent of the glossy lobe.
    prefill : the border mode: unknown directions read the frame's border pixel, alpha 0.
    tolerance : the relative Frobenius residual allowed in the truncated SVDs.

    Returns
    -------
    LinearFilterOperator : reads the frame at its points (frame pixel coordinates).
    """
    key = (camera, int(angular_size), int(output_size), float(glossy_exponent), bool(prefill),
           float(tolerance))

    def build() -> LinearFilterOperator:
        quad, _, mean_points = camera_quadrature(camera, angular_size, prefill)
        return build_operator(quad, output_size, glossy_exponent, tolerance,
                              mean_points=mean_points, complete=prefill)
    # kept on disk too (camlight._diskcache): a later run for this camera starts at once
    return _CAMERA_OPERATORS.get(key, lambda: persistent(
        "fast-operator", repr(key), build, operator_arrays, operator_from_arrays))


class FastFilter:
    """The fast, noise-free filter behind the registry's interface, for a given angular map.

    The operator is built once per (map size, known mask) and cached; cells are `block` x `block`
    pixels of the angular map. `samples` is ignored. For frames, `camlight.pipeline.Pipeline`
    builds the operator from the camera instead and never needs the angular map.

    Parameters
    ----------
    output_size : N, the side of the output angular maps.
    samples : accepted for the registry's interface, ignored.
    glossy_exponent : s, the Phong exponent of the glossy lobe.
    block : the cells' side in pixels of the angular map.
    tolerance : the relative Frobenius residual allowed in the truncated SVDs.
    """

    name = "fast"
    #: what it computes, in a phrase (the command line's --filter help reads it)
    summary = "noise-free, precomputed per camera"

    def __init__(self, output_size: int = 64, samples: int = 50, glossy_exponent: float = 32.0,
                 block: int = 4, tolerance: float = DEFAULT_TOLERANCE):
        self.output_size = int(output_size)
        self.samples = int(samples)
        self.glossy_exponent = float(glossy_exponent)
        self.block = int(block)
        self.tolerance = float(tolerance)
        self._operators: KeyedCache[LinearFilterOperator] = KeyedCache(maxsize=1)

    def for_camera(self, camera, angular_size: int, prefill: bool = False
                   ) -> LinearFilterOperator:
        """The operator of this filter for a camera's frames: what `Pipeline` runs, reading the
        frame only at the angular map's sample points (`camera_operator`).

        Parameters
        ----------
        camera : the camera (`camlight.Camera`).
        angular_size : M, the side of the angular map.
        prefill : the border mode (unknown directions read the frame's border pixel).

        Returns
        -------
        LinearFilterOperator
        """
        return camera_operator(camera, angular_size, self.output_size, self.glossy_exponent,
                               prefill, self.tolerance)

    def operator(self, known: np.ndarray) -> LinearFilterOperator:
        """The operator for angular maps with this known mask (the last one is cached).

        Parameters
        ----------
        known : (M, M) bool, the known mask.

        Returns
        -------
        LinearFilterOperator : reads the angular map at its pixels; alpha exactly 0 where
            every valid pixel is known.
        """
        key = np.packbits(known).tobytes() + bytes(str(known.shape), "ascii")

        def build() -> LinearFilterOperator:
            _, valid, _ = _angular_geometry(known.shape[0])
            return build_operator(angular_quadrature(known, self.block), self.output_size,
                                  self.glossy_exponent, self.tolerance,
                                  complete=bool(np.all(known[valid])))
        return self._operators.get(key, build)

    def filter(self, angular_rgb: np.ndarray, known: np.ndarray,
               rng: np.random.Generator | None = None) -> FilterResult:
        """Filter an angular map with its known mask.

        Parameters
        ----------
        angular_rgb : (M, M, 3) linear RGB angular map, world frame.
        known : (M, M) bool, its known mask.
        rng : unused (the filter is deterministic).

        Returns
        -------
        FilterResult : (N, N, 3) P and (N, N) alpha of both lobes, float32, and L_avg.

        Raises
        ------
        InputError
            If the map is not square or the mask is not of its shape.
        """
        known = np.asarray(known, dtype=bool)
        if angular_rgb.shape[:2] != known.shape or known.shape[0] != known.shape[1]:
            raise InputError(f"expected a square angular map and a mask of its shape, got "
                             f"{angular_rgb.shape} and {known.shape}")
        op = self.operator(known)
        values = np.asarray(angular_rgb, np.float32)[op.point_rows.astype(np.int64),
                                                     op.point_cols.astype(np.int64)]
        return op.result(*op.compact(op.cell_means(values)))


def _stored_solid_angles(height: int, width: int, build):
    """A large mirror ball's solid angles through the disk cache (the projection, which does no
    file I/O, asks through `projections.angular.solid_angle_store`)."""
    def unpack(arrays: dict) -> np.ndarray:
        if arrays["omega"].shape != (height, width):
            raise ValueError("a stored map of another size")
        return arrays["omega"]
    return persistent("angular-solid-angles", f"{height}x{width}", build,
                      lambda omega: {"omega": omega}, unpack)


# the pipeline's 600 x 600 mirror ball takes a few tenths of a second to integrate: kept between
# runs once the fast filter is loaded
_angular_projection.solid_angle_store = _stored_solid_angles
