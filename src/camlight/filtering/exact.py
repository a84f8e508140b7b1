"""The filter exact over pixel blocks (registered as ``exact``): the lobe integrals of an
angular map summed over b x b pixel blocks, noise-free.

The M x M angular map is first reduced by b x b pixels (solid-angle weighted sums of L * known,
known and Omega, at the blocks' mean directions), then every output lobe is summed over the
blocks with the weights of `kernels.lobe_kernel`:

    (1 - alpha) P = sum_b W_b S_b / sum_b W_b Omega_b,   alpha = 1 - sum_b W_b K_b / sum_b W_b Omega_b

with S_b = sum over the block of Omega L known and K_b = sum of Omega known. The weights are kept
per map size (built once), so a frame costs two matrix products. With blocks of 5 pixels of 600
its lobe integrals agree with a full-resolution sum to < 0.5%.

It is the evaluation's own filter (`camlight eval`'s default): independent of the fast
filter's precomputed operator and of the Monte Carlo filter it scores, and deterministic.
Registered as ``exact`` (`FILTERS`), so any pipeline may use it; the brute-force reference
(`reference`, `exact_filter`) is the per-pixel oracle, far slower.

How it relates to the reference: with blocks of one pixel its P is the reference's P of the
same angular map to float32 rounding, and its alpha differs by the quadrature's error in the
lobe's total (the reference divides by the analytic norm, 1/pi or (s + 1) / 2 pi; this one by
the blocks' own sum of the lobe, so that alpha is 0 where every block is known): 8e-5 for the
diffuse lobe and 1.2e-3 for the narrower glossy one at 120 x 120 pixels, a quarter of that at
each doubling of M (tests/test_exact_filter.py). It keeps its own sums rather than calling
the reference because they are not its bits, and the evaluation's tables are made with them.
"""

from __future__ import annotations

import numpy as np

from .._cache import KeyedCache
from ..errors import InputError, UsageError
from ..projections import get_projection
from ._base import FilterResult
from .kernels import lobe_kernel, output_directions

__all__ = ["ExactFilter"]


class ExactFilter:
    """A noise-free filter for the pipeline, exact over pixel blocks: the lobe integrals of its
    angular map over b x b pixel blocks (see the module docstring).

    Parameters
    ----------
    output_size : N, the side of the angular output maps (pixels).
    glossy_exponent : s, the glossy lobe's Phong exponent.
    angular_size : M, the side of the angular maps it filters (pixels), a multiple of `block`;
        None: the size of each map it is given (the block weights are built for a size on its
        first map, then kept; a size `block` does not divide is refused then).
    block : b, the side of the pixel blocks the M x M map is reduced by.
    samples : unused: an exact filter draws no samples (the other filters take it).

    Raises
    ------
    UsageError
        If `block` < 1, or `angular_size` is given and is below 1 or not a multiple of `block`.
    """

    name = "exact"
    #: what it computes, in a phrase (the command line's --filter help reads it)
    summary = "exact over 5 x 5-pixel blocks, the evaluation's own"

    def __init__(self, output_size: int = 64, glossy_exponent: float = 32.0,
                 angular_size: int | None = None, block: int = 5, samples: int = 0):
        if int(block) < 1:
            raise UsageError(f"expected a block of at least 1 pixel, got {block}", param="block")
        if angular_size is not None:
            self.check_angular_size(int(angular_size), int(block))
        self.output_size, self.block = int(output_size), int(block)
        self.glossy_exponent = float(glossy_exponent)
        self.m = None if angular_size is None else int(angular_size)
        self._axes, self._valid = output_directions(self.output_size)
        self._grids: KeyedCache[tuple] = KeyedCache(maxsize=2)
        if self.m is not None:
            self._grid(self.m)

    @staticmethod
    def check_angular_size(m: int, block: int = 5) -> None:
        """Refuse an angular map size the block does not divide (`Settings` asks every
        registered filter that has this check, so that a pipeline fails before any work).

        Parameters
        ----------
        m : M, the side of the angular map, pixels.
        block : b, the side of the pixel blocks (the default filter's 5).

        Raises
        ------
        UsageError
            If `m` < 1 or `block` does not divide it.
        """
        if m < 1 or m % block:
            raise UsageError(f"the exact filter reduces the angular map by {block} x {block} "
                             f"pixel blocks: expected a size that is a multiple of {block}, got "
                             f"{m}", param="angular_size")

    def _grid(self, m: int) -> tuple:
        """(block, solid angles (M, M), kept blocks, {lobe: (weights, weights @ Omega)}) of the
        M x M angular map."""
        def build() -> tuple:
            block = self.block
            self.check_angular_size(m, block)
            ang = get_projection("angular")
            dirs, _ = ang.pixel_directions(m, m)
            omega_px = ang.solid_angles(m, m).astype(np.float32)
            g = m // block
            om = omega_px.reshape(g, block, g, block)
            omega_b = om.sum(axis=(1, 3))
            mean_dir = np.einsum("abcdk,abcd->ack", dirs.reshape(g, block, g, block, 3), om)
            keep = omega_b.ravel() > 0
            bd = mean_dir.reshape(-1, 3)[keep]
            bd /= np.linalg.norm(bd, axis=1, keepdims=True)
            ob = omega_b.ravel()[keep]
            weights = {}
            for key, exponent in (("d", None), ("g", self.glossy_exponent)):
                w = lobe_kernel(self._axes, bd, np.ones_like(ob), exponent)
                weights[key] = (w, w @ ob)
            return block, omega_px, keep, weights

        return self._grids.get(m, build)

    def filter(self, angular_rgb: np.ndarray, known: np.ndarray,
               rng: np.random.Generator | None = None) -> FilterResult:
        """The lobe integrals of one angular map over its known part (the pipeline's filter).

        Parameters
        ----------
        angular_rgb : (M, M, 3) the pipeline's angular map of the frame, linear RGB, world
            frame (docs/conventions.md).
        known : (M, M) where the camera saw: bool, or weights in [0, 1].
        rng : ignored (the filter is deterministic; the pipeline passes one to every filter).

        Returns
        -------
        FilterResult : (N, N, 3) P and (N, N) alpha (the unseen fraction of each lobe) for the
            diffuse and glossy lobes, float32, 0 outside the disk; `centre_p` and
            `centre_alpha` those of the diffuse lobe about +z (the paper's L_avg).

        Raises
        ------
        InputError : the map is not square, or not M x M for a filter built for M.
        UsageError : a size `block` does not divide (a filter built lazily).
        """
        m = angular_rgb.shape[0]
        if angular_rgb.shape[:2] != (m, m) or (self.m is not None and m != self.m):
            raise InputError(f"angular map is {angular_rgb.shape[:2]}, expected "
                             f"{self.m if self.m is not None else 'a square one'}")
        block, omega_px, keep, weights = self._grid(m)
        wk = (omega_px * known)[..., None]
        stacked = np.concatenate([angular_rgb * wk, wk], axis=-1).astype(np.float32)
        g = m // block
        blocks = stacked.reshape(g, block, g, block, -1).sum(axis=(1, 3)).reshape(g * g, -1)[keep]
        n = self.output_size
        out = {}
        for key in ("d", "g"):
            w, total = weights[key]
            s = w @ blocks
            seen = s[:, 3]
            p = np.where(seen[:, None] > 0, s[:, :3] / np.maximum(seen, 1e-30)[:, None], 0.0)
            alpha = np.clip(1.0 - seen / np.maximum(total, 1e-30), 0.0, 1.0)
            out[key] = (p.astype(np.float32), alpha.astype(np.float32))

        def to_map(values, channels):
            image = np.zeros((n, n) + channels, dtype=np.float32)
            image[self._valid] = values
            return image

        (p_d, a_d), (p_g, a_g) = out["d"], out["g"]
        return FilterResult(p_diffuse=to_map(p_d[:-1], (3,)), alpha_diffuse=to_map(a_d[:-1], ()),
                            p_glossy=to_map(p_g[:-1], (3,)), alpha_glossy=to_map(a_g[:-1], ()),
                            centre_p=p_d[-1], centre_alpha=float(a_d[-1]))
