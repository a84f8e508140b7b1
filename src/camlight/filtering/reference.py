"""The brute-force reference: the exact lobe integrals, a quadrature over every pixel of a map.

For every output direction d of an N x N angular map, and each lobe

    diffuse  W_d(n, w) = max(0, n . w) / pi                       (normal n = d)
    glossy   W_g(r, w) = (s + 1) / (2 pi) max(0, r . w)^s         (reflected direction r = d)

both normalized so that the integral of W over the sphere is 1, the quadrature over the source
pixels j (direction w_j, solid angle Omega_j from the projection, known flag k_j) gives

    (1 - alpha(d)) = sum_j W(d, w_j) k_j Omega_j,
    P(d)           = sum_j W(d, w_j) k_j Omega_j L_j / sum_j W(d, w_j) k_j Omega_j,

the lobe-weighted mean radiance over the known directions, and the lobe-weighted unknown
fraction, exactly as the paper's pipeline defines them (docs/filtering.md). alpha is clipped
to [0, 1] (the quadrature of the whole lobe differs from 1 by the discretization error, < 1e-4
at 600 x 600) and is exactly 0 where every source pixel is known; P is 0 where alpha = 1. With
everything known, P is the filtered map itself, D(n) or G(r) of docs/conventions.md, normalized by the
quadrature sum so that a constant map gives back its constant exactly (white furnace).

Cost: (N^2 + 1) x (known source pixels) lobe evaluations at most, one cosine matrix shared by
both lobes, over chunks of `_CHUNK_PIXELS` source pixels taken in 16 x 16 tiles (compact on the
sphere): a chunk skips the axes its cone cannot reach (exact zeros of max(0, a.w); for the glossy
lobe also terms below 1e-12 of its peak). float32 within a chunk (relative error ~1e-6, far
below any tolerance it serves), float64 across chunks. Only known pixels are visited.
Directions and solid angles are cached per (projection, shape), output directions per N. A
256 x 128 lat-long map takes 1-2 s here; downsample larger panoramas first for speed (the
glossy lobe of s = 32 is ~10 degrees wide: 1.4-degree pixels integrate it to ~0.1 %).

`exact_filter` owns this quadrature; `exact_maps` (every pixel known) and `ReferenceFilter`
(the registry's ``reference``) only call it. `camlight.evaluation.exact_lobe_maps` computes the
same D and G of a lat-long map its own way (one dense float32 matrix per map shape, for many
maps at once) and agrees with `exact_maps` to float32 rounding, not bit for bit; the
registry's ``exact`` (`ExactFilter`) is exact over pixel blocks, not per pixel (the package
docstring's table).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..envmap import EnvMap
from ..errors import InputError
from ..projections import get_projection
from ._base import FilterResult
from .kernels import lobe_norm, lobe_power, output_directions

__all__ = ["ReferenceFilter", "exact_filter", "exact_maps", "source_geometry"]

#: the largest temporary (output directions x source chunk, float32) built at once
_CHUNK_BYTES = 64 * 2**20
#: source pixels per chunk: the float32 sums of one chunk carry ~1e-6 relative error at most;
#: chunks are accumulated in float64
_CHUNK_PIXELS = 512
#: glossy terms below this fraction of the lobe's peak, max(0, a.w)^s < 1e-12, are skipped
#: where a whole chunk lies beyond them (their sum is far below float32 rounding)
_GLOSSY_CUTOFF = 1e-12


@lru_cache(maxsize=8)
def source_geometry(projection: str, height: int, width: int):
    """Flattened directions (P, 3) and solid angles (P,) of a map's pixels, read-only (cached).

    Parameters
    ----------
    projection : the map's projection name (``angular``, ``latlong``, ...).
    height, width : its size in pixels.

    Returns
    -------
    dirs : (H W, 3) world unit directions of the pixels, row-major.
    omega : (H W,) solid angles in steradians, 0 for pixels outside the projection.
    """
    proj = get_projection(projection)
    dirs, valid = proj.pixel_directions(height, width)
    omega = proj.solid_angles(height, width) * valid
    dirs = dirs.reshape(-1, 3)
    omega = omega.reshape(-1)
    dirs.setflags(write=False)
    omega.setflags(write=False)
    return dirs, omega


def _lobe_sums(axes: np.ndarray, dirs: np.ndarray, columns: np.ndarray, exponent: float):
    """Diffuse and glossy sums over the source pixels, for every axis:

        sum_j max(0, a . w_j) c_j   and   sum_j max(0, a . w_j)^s c_j,

    axes (A, 3), dirs (P, 3), columns (P, C) -> two (A, C) arrays. `dirs` should come in
    spatially compact runs (see `_compact_order`): per chunk, the axes whose lobe cannot reach
    the chunk's bounding cone (centre c, radius rho) are skipped. For the diffuse lobe that
    skips exact zeros (angle(a, c) >= 90 deg + rho); for the glossy lobe it also skips terms
    below `_GLOSSY_CUTOFF` of the lobe's peak. One cosine matrix per chunk serves both lobes."""
    diffuse = np.zeros((axes.shape[0], columns.shape[1]))
    glossy = np.zeros_like(diffuse)
    chunk = max(1, min(_CHUNK_PIXELS, _CHUNK_BYTES // (4 * axes.shape[0])))
    axes32 = axes.astype(np.float32)
    reach_g = math.acos(min(1.0, _GLOSSY_CUTOFF ** (1.0 / exponent)))
    for start in range(0, dirs.shape[0], chunk):
        d = dirs[start:start + chunk]
        cols = columns[start:start + chunk].astype(np.float32)
        centre = d.sum(axis=0)
        norm = np.linalg.norm(centre)
        cos_rho = float((d @ (centre / norm)).min()) if norm > 0 else -1.0
        if cos_rho > 0:
            rho = math.acos(min(cos_rho, 1.0)) + 1e-6
            a_c = axes @ (centre / norm)
            rows_d = np.flatnonzero(a_c > math.cos(min(math.pi, math.pi / 2 + rho)))
            keep_g = a_c[rows_d] > math.cos(min(math.pi, reach_g + rho))
        else:
            rows_d = np.arange(axes.shape[0])
            keep_g = np.ones(axes.shape[0], bool)
        if rows_d.size == 0:
            continue
        cosines = lobe_power(axes32[rows_d] @ d.T.astype(np.float32), 1.0)
        diffuse[rows_d] += cosines @ cols
        if keep_g.all():
            glossy[rows_d] += lobe_power(cosines, exponent) @ cols
        elif keep_g.any():
            glossy[rows_d[keep_g]] += lobe_power(cosines[keep_g], exponent) @ cols
    return diffuse, glossy


def _compact_order(shape: tuple[int, int], index: np.ndarray, tile: int = 16) -> np.ndarray:
    """An order of flat pixel indices of an (H, W) image by tile x tile blocks, so that the
    chunks of `_lobe_sums` are compact on the sphere."""
    rows, cols = np.divmod(index, shape[1])
    key = (rows // tile) * (shape[1] // tile + 1) + cols // tile
    return np.argsort(key, kind="stable")


def _lobes(axes, dirs, omega, radiance, glossy_exponent):
    """{lobe: (P (A, 3), alpha (A,))} from the known source pixels (directions, solid angles,
    radiance)."""
    columns = np.concatenate([radiance * omega[:, None], omega[:, None]], axis=1)
    s = float(glossy_exponent)
    sums = dict(zip(("diffuse", "glossy"), _lobe_sums(axes, dirs, columns, s)))
    norms = {"diffuse": lobe_norm(None), "glossy": lobe_norm(s)}
    out = {}
    for lobe, total in sums.items():
        weight = total[:, 3]
        safe = np.where(weight > 0, weight, 1.0)
        p = np.where(weight[:, None] > 0, total[:, :3] / safe[:, None], 0.0)
        alpha = np.clip(1.0 - norms[lobe] * weight, 0.0, 1.0)
        out[lobe] = (p, alpha)
    return out


def _to_map(values: np.ndarray, valid: np.ndarray, channels: tuple) -> np.ndarray:
    out = np.zeros(valid.shape + channels, dtype=np.float32)
    out[valid] = values
    return out


def exact_filter(envmap: EnvMap, output_size: int = 64, glossy_exponent: float = 32.0,
                 known: np.ndarray | None = None) -> FilterResult:
    """P and alpha of the diffuse and glossy lobes of `envmap`: the brute-force reference, a
    quadrature over every known pixel (the module docstring).

    Parameters
    ----------
    envmap : any projection; each pixel counts with its own solid angle.
    output_size : N, the side of the output angular maps.
    glossy_exponent : s of the normalized Phong lobe.
    known : (H, W) bool mask of observed pixels; None uses `envmap.known`, and None there means
        every pixel is known.

    Returns
    -------
    FilterResult, float32, invalid output pixels 0; `centre_p`, `centre_alpha` are those of the
    diffuse lobe about +z (the paper's L_avg).
    """
    if int(output_size) < 1:
        raise InputError(f"output_size must be at least 1, got {output_size}")
    if not glossy_exponent > 0:
        raise InputError(f"the glossy exponent must be > 0, got {glossy_exponent}")
    h, w = envmap.shape
    mask = known if known is not None else envmap.known
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (h, w):
            raise InputError(f"known mask: expected shape {(h, w)}, got {mask.shape}")
    dirs, omega = source_geometry(envmap.projection, h, w)
    keep = omega > 0
    if mask is not None:
        keep = keep & mask.reshape(-1)
    all_known = mask is None or bool(np.all(mask.reshape(-1)[omega > 0]))
    idx = np.nonzero(keep)[0]
    idx = idx[_compact_order((h, w), idx)]
    radiance = envmap.data.reshape(-1, 3)[idx].astype(np.float64)
    axes, valid = output_directions(int(output_size))
    lobes = _lobes(axes, dirs[idx], omega[idx], radiance, glossy_exponent)
    (p_d, a_d), (p_g, a_g) = lobes["diffuse"], lobes["glossy"]
    if all_known:
        a_d = np.zeros_like(a_d)
        a_g = np.zeros_like(a_g)
    return FilterResult(
        p_diffuse=_to_map(p_d[:-1], valid, (3,)), alpha_diffuse=_to_map(a_d[:-1], valid, ()),
        p_glossy=_to_map(p_g[:-1], valid, (3,)), alpha_glossy=_to_map(a_g[:-1], valid, ()),
        centre_p=p_d[-1].astype(np.float32), centre_alpha=float(a_d[-1]),
    )


def exact_maps(envmap: EnvMap, output_size: int = 64, glossy_exponent: float = 32.0
               ) -> tuple[np.ndarray, np.ndarray]:
    """The exact diffuse D(n) and glossy G(r) angular maps (N, N, 3) of a fully known map.

    `exact_filter` with every pixel known, its P maps (the same bits): the brute-force
    reference. The known mask of `envmap`, if any, is ignored: every pixel counts. For many
    lat-long maps of one size, `camlight.evaluation.exact_lobe_maps` gives the same maps to
    float32 rounding, faster.

    Parameters
    ----------
    envmap : any projection (`camlight.EnvMap`); each pixel counts with its own solid angle.
    output_size : N, the side of the output angular maps.
    glossy_exponent : s of the normalized Phong lobe.

    Returns
    -------
    diffuse, glossy : (N, N, 3) float32 linear RGB angular maps, world frame, 0 outside the
        disk: D indexed by the normal, G by the reflected direction.

    Raises
    ------
    InputError
        If `output_size` < 1 or the exponent is not > 0.
    """
    result = exact_filter(envmap, output_size, glossy_exponent,
                          known=np.ones(envmap.shape, dtype=bool))
    return result.p_diffuse, result.p_glossy


class ReferenceFilter:
    """The brute-force reference (`exact_filter`) behind the registry's interface, as
    ``reference`` (slow: the oracle for the others).

    Parameters
    ----------
    output_size : N, the side of the output angular maps.
    samples : accepted for the registry's interface, ignored.
    glossy_exponent : s, the Phong exponent of the glossy lobe.
    """

    name = "reference"
    #: what it computes, in a phrase (the command line's --filter help reads it)
    summary = "the brute-force reference over every pixel, slow"

    def __init__(self, output_size: int = 64, samples: int = 50, glossy_exponent: float = 32.0):
        self.output_size = int(output_size)
        self.samples = int(samples)
        self.glossy_exponent = float(glossy_exponent)

    def filter(self, angular_rgb: np.ndarray, known: np.ndarray,
               rng: np.random.Generator | None = None) -> FilterResult:
        """Filter an angular map by the brute-force reference (`exact_filter`).

        Parameters
        ----------
        angular_rgb : (M, M, 3) linear RGB angular map, world frame.
        known : (M, M) bool, its known mask.
        rng : unused (the filter is deterministic).

        Returns
        -------
        FilterResult : (N, N, 3) P and (N, N) alpha of both lobes, float32, and L_avg.
        """
        return exact_filter(EnvMap(angular_rgb, "angular"), self.output_size,
                            self.glossy_exponent, known=known)
