"""What a fill reads: `Seen`, the frame's radiance at the seen sample directions, and their
`SeenGeometry` (directions, solid angles, per-camera memo).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .._cache import KeyedCache
from ._lobes import _angular_geometry

__all__ = [
    "Seen",
    "SeenGeometry",
]


class SeenGeometry:
    """The seen sample directions of one camera configuration, constant from frame to frame.

    The samples are the seen pixels of the pipeline's M x M angular map (known and of solid
    angle > 0), in row-major order: the directions the fast filter's operator reads the frame
    at, and the pixels the map filters read. Fills keep what they precompute per camera in
    :meth:`memo`, so that a frame costs only its own arithmetic.

    Parameters
    ----------
    known : (M, M) bool, the known mask of the angular map.
    output_size : N, the side of the output angular maps.
    glossy_exponent : s, the Phong exponent of the glossy lobe.
    order : another layout of the same samples (a filter's own, e.g. the fast operator's
        points): for each position, the index of its sample among the row-major seen pixels,
        or -1 for padding (solid angle 0); None keeps the row-major order.

    Attributes
    ----------
    index : (n,) flat indices of the samples' pixels in the M x M map.
    directions : (n, 3) float32 world unit directions of the samples.
    solid_angles : (n,) float32 solid angles of the samples, steradians (0: padding).
    """

    def __init__(self, known: np.ndarray, output_size: int = 64, glossy_exponent: float = 32.0,
                 order: np.ndarray | None = None):
        self.known = np.asarray(known, dtype=bool)
        self.output_size = int(output_size)
        self.glossy_exponent = float(glossy_exponent)
        dirs, w, index = _seen_pixels(self.known.shape[0], self.known)
        self._size = int(index.size)
        if order is not None and index.size:
            # another layout of the same samples (a filter's own), -1 for padding of weight 0
            order = np.asarray(order, dtype=np.int64)
            real = order >= 0
            index = index[np.where(real, order, 0)]
            w_seen = np.where(real, w[index], 0.0).astype(np.float32)
        else:
            w_seen = w[index]
        #: (n,) flat indices of the samples' pixels in the M x M map
        self.index = index
        #: (n, 3) float32 world unit directions of the samples
        self.directions = dirs.reshape(-1, 3)[index]
        #: (n,) float32 solid angles of the samples, steradians (0: padding)
        self.solid_angles = w_seen
        self._memo: dict = {}

    @property
    def size(self) -> int:
        """The number of seen directions (padding not counted)."""
        return self._size

    def memo(self, key, build: Callable[[], object]):
        """The value cached under `key` for this geometry, built once by `build()`.

        Parameters
        ----------
        key : any hashable name of the value (a fill's own, e.g. ``"features"``).
        build : called with no arguments the first time `key` is asked for.

        Returns
        -------
        object : what `build()` returned, the same object every later call.
        """
        if key not in self._memo:
            self._memo[key] = build()
        return self._memo[key]


class Seen:
    """What one frame shows of the seen directions: their radiance, and the paper's fallback.

    Parameters
    ----------
    geometry : the samples' SeenGeometry.
    radiance : (n, 3) float32 linear RGB at the samples (the angular map's values there).
    mean : a callable giving (3,) float32, the plain mean radiance the filter saw (the paper's
        fallback X where the centre lobe sees nothing); computed at most once, when asked.
    """

    def __init__(self, geometry: SeenGeometry, radiance: np.ndarray,
                 mean: Callable[[], np.ndarray]):
        self.geometry = geometry
        self.radiance = radiance
        self._mean_fn = mean
        self._mean: np.ndarray | None = None

    @property
    def mean(self) -> np.ndarray:
        """(3,) float32 linear RGB: the plain mean radiance the filter saw (computed once)."""
        if self._mean is None:
            self._mean = np.asarray(self._mean_fn(), dtype=np.float32)
        return self._mean

    @classmethod
    def from_map(cls, geometry: SeenGeometry, angular_rgb: np.ndarray,
                 mask: np.ndarray | None = None) -> "Seen":
        """The seen samples of an angular map (M, M, 3); the fallback mean is over `mask`
        (default the geometry's known mask), as the filter saw it.

        Parameters
        ----------
        geometry : the samples' SeenGeometry (its known mask is the map's).
        angular_rgb : (M, M, 3) linear RGB angular map.
        mask : (M, M) bool, the pixels the fallback mean is taken over, or None.

        Returns
        -------
        Seen : the map's values at the geometry's samples, (n, 3).
        """
        mask = geometry.known if mask is None else mask
        radiance = angular_rgb.reshape(-1, 3)[geometry.index]

        def mean():
            return angular_rgb[mask].mean(axis=0) if np.any(mask) else np.zeros(3)
        return cls(geometry, radiance, mean)


def _mask_key(known: np.ndarray) -> tuple:
    """A cache key for a known mask."""
    return known.shape, hash(np.packbits(known).tobytes())


#: SeenGeometry by known mask, for the map-level helpers (a camera's mask is constant)
_GEOMETRIES: KeyedCache[SeenGeometry] = KeyedCache(maxsize=8)


def _geometry_of(known: np.ndarray) -> SeenGeometry:
    known = np.asarray(known, dtype=bool)
    return _GEOMETRIES.get(_mask_key(known), lambda: SeenGeometry(known))


def _seen_pixels(m: int, known: np.ndarray):
    """(directions, solid angles masked by `known` (flat), flat indices of the seen pixels)."""
    dirs, omega = _angular_geometry(m)
    w = (omega * known).ravel()
    return dirs, w, np.nonzero(w > 0)[0]
