"""The ``elevation`` fill: F depends on elevation only, the seen directions' solid-angle
weighted mean RGB in 5 degree bins, the highest and lowest seen bin repeated beyond them.
"""

from __future__ import annotations

import math

import numpy as np

from .base import Fill, register_fill
from ._lobes import ELEVATION_BINS, _on_maps
from .seen import Seen, SeenGeometry, _geometry_of

__all__ = [
    "ElevationFill",
    "elevation_profile",
    "sample_elevation_profile",
]


@register_fill
class ElevationFill(Fill):
    """camlight's: F depends on elevation only (the seen mean per 5-degree elevation bin, the
    highest and lowest repeated beyond the frame); X(d) is F's lobe integral."""

    name = "elevation"

    def values(self, seen, filtered):
        """X(d), the lobe integrals of the elevation profile F (`sample_elevation_profile`).

        Parameters
        ----------
        seen, filtered : as in `Fill.values` (`filtered` unused).

        Returns
        -------
        x_diffuse, x_glossy : (N, N, 3) float32 linear RGB angular maps, >= 0, 0 outside the
            disk.
        """
        geo = seen.geometry
        n = geo.output_size
        profile = sample_elevation_profile(seen)
        return _on_maps("elevation", profile, n, geo.glossy_exponent)

    def radiance(self, seen, filtered, dirs):
        """F at `dirs`: the elevation profile's bin of each direction's elevation.

        Parameters
        ----------
        seen, filtered, dirs : as in `Fill.radiance` (`filtered` unused).

        Returns
        -------
        (K, 3) float32 linear RGB.
        """
        profile = np.asarray(sample_elevation_profile(seen), np.float32)
        bins = profile.shape[0]
        elev = np.arcsin(np.clip(dirs[:, 1], -1, 1))
        return profile[np.clip(((elev + math.pi / 2) / math.pi * bins).astype(int), 0,
                               bins - 1)]


def sample_elevation_profile(seen: Seen) -> np.ndarray:
    """(B, 3): solid-angle weighted mean seen RGB per elevation bin; an unseen bin repeats the
    nearest seen one (below the lowest the lowest, above the highest the highest).

    Parameters
    ----------
    seen : the frame's seen samples.

    Returns
    -------
    numpy.ndarray : (ELEVATION_BINS, 3) float32 linear RGB, bin 0 from -90 to -85 degrees of
        elevation (asin of the world y) up to the last, 85 to 90; zeros when nothing is seen.
    """
    geo = seen.geometry.memo("elevation_bins", lambda: _elevation_bins(seen.geometry))
    if geo is None:
        return np.zeros((ELEVATION_BINS, 3), dtype=np.float32)
    b, w, weights, idx = geo
    rgb = seen.radiance
    sums = np.stack([np.bincount(b, w * rgb[:, c], minlength=ELEVATION_BINS)
                     for c in range(3)], axis=-1)
    profile = sums / np.maximum(weights, 1e-300)[:, None]
    return profile[idx].astype(np.float32)


def elevation_profile(angular_rgb: np.ndarray, known: np.ndarray) -> np.ndarray:
    """:func:`sample_elevation_profile` of the seen pixels of an angular map (M, M, 3).

    Parameters
    ----------
    angular_rgb : (M, M, 3) linear RGB angular map.
    known : (M, M) bool, its known mask.

    Returns
    -------
    numpy.ndarray : (ELEVATION_BINS, 3) float32 linear RGB, lowest elevation first.
    """
    return sample_elevation_profile(Seen.from_map(_geometry_of(known), angular_rgb))


def _elevation_bins(geo: SeenGeometry):
    """The seen samples' elevation bins and solid angles, each bin's total, and for every bin
    the seen bin it takes its value from; None when nothing is seen."""
    if not geo.size:
        return None
    e = np.arcsin(np.clip(geo.directions[:, 1], -1.0, 1.0))
    b = np.clip(((e + np.pi / 2) / np.pi * ELEVATION_BINS).astype(np.int64), 0,
                ELEVATION_BINS - 1)
    w = geo.solid_angles.astype(np.float64)
    weights = np.bincount(b, w, minlength=ELEVATION_BINS)
    seen = np.nonzero(weights > 0)[0]
    idx = seen[np.clip(np.searchsorted(seen, np.arange(ELEVATION_BINS)), 0, seen.size - 1)]
    return b, w, weights, idx
