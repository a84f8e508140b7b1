"""The paper's Monte Carlo filtering (section 4), as camlight's reference mode.

For each output direction, N directions are drawn from the lobe's own distribution (cosine about
the normal for diffuse, Phong about the reflected direction for glossy), fresh every frame, and
looked up in the angular map (nearest pixel) and its known mask. P is the mean radiance of the
known samples, alpha the fraction of unknown ones. This mode keeps the paper's noise and
flicker on purpose: the noise-free filters are measured against it.
"""

from __future__ import annotations

import numpy as np

from ..projections import get_projection
from ..sampling import sample_cosine, sample_phong
from ._base import FilterResult
from .kernels import output_directions

__all__ = ["MonteCarloFilter"]


class MonteCarloFilter:
    """Monte Carlo filtering of an angular map into N x N diffuse and glossy maps.

    Parameters
    ----------
    output_size : N, the side of the output angular maps (64 in the paper).
    samples : directions drawn per output pixel and lobe (50 in the paper).
    glossy_exponent : the Phong exponent s of the glossy lobe (32 by default).
    """

    name = "montecarlo"
    #: what it computes, in a phrase (the command line's --filter help reads it)
    summary = "the paper's Monte Carlo estimator, noisy"

    def __init__(self, output_size: int = 64, samples: int = 50, glossy_exponent: float = 32.0):
        self.output_size = int(output_size)
        self.samples = int(samples)
        self.glossy_exponent = float(glossy_exponent)
        self._angular = get_projection("angular")
        # the output pixels first, then the centre direction +z for the paper's L_avg
        self._axes, self._valid = output_directions(self.output_size)

    def _lookup(self, image: np.ndarray, known: np.ndarray, dirs: np.ndarray):
        """Nearest-pixel radiance and known flag of an angular image at directions (..., 3)."""
        n = image.shape[0]
        uv = self._angular.direction_to_uv(dirs) - 0.5
        # Directions near -z land on the rim, where a pixel's centre may lie outside the disk:
        # pull them in by 1.5 pixels so that every direction reads a valid pixel.
        r = np.hypot(uv[..., 0], uv[..., 1])
        limit = 0.5 - 0.75 / n
        uv = uv * np.minimum(1.0, limit / np.maximum(r, 1e-12))[..., None] + 0.5
        cols = np.clip((uv[..., 0] * n).astype(np.int64), 0, n - 1)
        rows = np.clip((uv[..., 1] * n).astype(np.int64), 0, n - 1)
        return image[rows, cols], known[rows, cols]

    def _lobe(self, image, known, sample_dirs):
        radiance, hit = self._lookup(image, known, sample_dirs)
        hits = hit.sum(axis=-1)
        total = np.einsum("ks,ksc->kc", hit.astype(np.float32), radiance)
        p = np.where(hits[:, None] > 0, total / np.maximum(hits, 1)[:, None], 0.0)
        alpha = 1.0 - hits / self.samples
        return p.astype(np.float32), alpha.astype(np.float32)

    def filter(self, angular_rgb: np.ndarray, known: np.ndarray,
               rng: np.random.Generator | None = None) -> FilterResult:
        """Filter an angular map (M, M, 3) with its known mask (M, M).

        Each output pixel's lobes draw `samples` directions each (the diffuse one also about
        +z, for L_avg), read at the nearest pixel: P is the mean of the known samples, alpha
        the fraction of unknown ones (a multiple of 1 / samples).

        Parameters
        ----------
        angular_rgb : (M, M, 3) linear RGB angular map, world frame.
        known : (M, M) bool, its known mask.
        rng : draws this frame's directions; a fresh unseeded generator when None.

        Returns
        -------
        FilterResult : (N, N, 3) P and (N, N) alpha of both lobes, float32, and L_avg.
        """
        rng = np.random.default_rng() if rng is None else rng
        diffuse_dirs = sample_cosine(self._axes, self.samples, rng)
        glossy_dirs = sample_phong(self._axes[:-1], self.glossy_exponent, self.samples, rng)
        p_d, a_d = self._lobe(angular_rgb, known, diffuse_dirs)
        p_g, a_g = self._lobe(angular_rgb, known, glossy_dirs)
        n = self.output_size

        def to_map(values, channels):
            out = np.zeros((n, n) + channels, dtype=np.float32)
            out[self._valid] = values
            return out

        return FilterResult(
            p_diffuse=to_map(p_d[:-1], (3,)), alpha_diffuse=to_map(a_d[:-1], ()),
            p_glossy=to_map(p_g, (3,)), alpha_glossy=to_map(a_g, ()),
            centre_p=p_d[-1], centre_alpha=float(a_d[-1]),
        )
