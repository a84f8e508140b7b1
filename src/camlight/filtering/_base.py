"""What a filter computes (docs/filtering.md: the filter's P and alpha, before the fill).

For every output direction d of an N x N angular map and each lobe (diffuse: the cosine lobe
about the normal d; glossy: the Phong lobe of exponent s about the reflected direction d):

    alpha(d) = the lobe-weighted fraction of directions the camera did not see,
    P(d)     = the lobe-weighted mean radiance over the directions it did see,

so that (1 - alpha) P is the lobe integral over the known directions alone. P is 0 where
alpha = 1. `centre_p` and `centre_alpha` are the same for the diffuse lobe about +z, the paper's
L_avg (section 5).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FilterResult"]


@dataclass(frozen=True, eq=False)
class FilterResult:
    """P and alpha of both lobes on the output angular map, float32; invalid pixels are 0.

    The maps are N x N angular maps in the world frame (docs/conventions.md).

    Attributes
    ----------
    p_diffuse : (N, N, 3) linear RGB, P of the cosine lobe about each normal.
    alpha_diffuse : (N, N) the unseen fraction of the cosine lobe, in [0, 1].
    p_glossy : (N, N, 3) linear RGB, P of the Phong lobe about each reflected direction.
    alpha_glossy : (N, N) the unseen fraction of the Phong lobe, in [0, 1].
    centre_p : (3,) linear RGB, P of the cosine lobe about +z (the paper's L_avg).
    centre_alpha : alpha of that lobe.
    """

    p_diffuse: np.ndarray      # (N, N, 3)
    alpha_diffuse: np.ndarray  # (N, N)
    p_glossy: np.ndarray       # (N, N, 3)
    alpha_glossy: np.ndarray   # (N, N)
    centre_p: np.ndarray       # (3,)
    centre_alpha: float
