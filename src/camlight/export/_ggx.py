"""GGX prefiltered radiance: the levels' roughness, the prefiltered mip chain of cube faces
(brute force where small, importance-sampled from source mips otherwise) and the chain as
one cross picture. See `camlight.export.forms`."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from .._checks import choose
from ..envmap import EnvMap, sample_image
from ..errors import UsageError
from ..projections import faces_to_cross, strip_to_faces
from ..sampling import orthonormal_frame
from ._faces import _CUBE

__all__ = ["ROUGHNESS_MAPPINGS", "ggx_d", "ggx_prefilter", "ggx_roughness", "mip_chain_cross"]


#: how a level's perceptual roughness follows from t = level / (levels - 1)
ROUGHNESS_MAPPINGS = ("linear", "filament")


def ggx_roughness(levels: int, mapping: str = "linear") -> list[tuple[float, float]]:
    """(perceptual roughness r_k, GGX alpha_k = r_k^2) of each level, t = k / (L - 1).

    "linear": r = t (a shader samples lod = r (L - 1)). "filament": t = r (2 - r), i.e.
    r = 1 - sqrt(1 - t), the quadratic fit Filament's cmgen and its shaders use today
    (`lodToPerceptualRoughness`; lod = (L - 1) r (2 - r)).

    Parameters
    ----------
    levels : int, L >= 1, the levels of the mip chain.
    mapping : str, "linear" or "filament" (`ROUGHNESS_MAPPINGS`).

    Returns
    -------
    list of tuple of float : L pairs (r_k, alpha_k), level 0 first; [(0, 0)] for one level.

    Raises
    ------
    UsageError
        For an unknown mapping or fewer than 1 level.
    """
    choose(mapping, ROUGHNESS_MAPPINGS, "roughness mapping")
    if levels < 1:
        raise UsageError(f"a mip chain needs at least 1 level, got {levels}")
    if levels == 1:
        return [(0.0, 0.0)]
    out = []
    for k in range(levels):
        t = k / (levels - 1)
        r = t if mapping == "linear" else 1.0 - math.sqrt(max(0.0, 1.0 - t))
        out.append((r, r * r))
    return out


def _box_down(strip: np.ndarray, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One cube mip down: each texel the solid-angle-weighted mean of its 2 x 2 children."""
    n = strip.shape[1]
    m = n // 2
    w = omega.reshape(6, m, 2, m, 2)
    v = (strip * omega[..., None]).reshape(6, m, 2, m, 2, 3)
    ws = w.sum(axis=(2, 4))
    out = v.sum(axis=(2, 4)) / np.maximum(ws, 1e-300)[..., None]
    return out.reshape(6 * m, m, 3).astype(np.float32), ws.reshape(6 * m, m)


def _hammersley(count: int) -> np.ndarray:
    i = np.arange(count, dtype=np.uint32)
    bits = i.copy()
    bits = ((bits << 16) | (bits >> 16)) & 0xFFFFFFFF
    bits = ((bits & 0x55555555) << 1) | ((bits & 0xAAAAAAAA) >> 1)
    bits = ((bits & 0x33333333) << 2) | ((bits & 0xCCCCCCCC) >> 2)
    bits = ((bits & 0x0F0F0F0F) << 4) | ((bits & 0xF0F0F0F0) >> 4)
    bits = ((bits & 0x00FF00FF) << 8) | ((bits & 0xFF00FF00) >> 8)
    return np.stack([(i + 0.5) / count, bits.astype(np.float64) / 2.0 ** 32], axis=-1)


def ggx_d(cos_h: np.ndarray, alpha: float) -> np.ndarray:
    """GGX / Trowbridge-Reitz normal distribution D(h) = a^2 / (pi ((n.h)^2 (a^2 - 1) + 1)^2).

    Parameters
    ----------
    cos_h : numpy.ndarray, n.h, the cosine between the normal and the half vector, any shape.
    alpha : float, the GGX alpha a (perceptual roughness squared).

    Returns
    -------
    numpy.ndarray : D(h) per element, the shape of `cos_h` (per steradian of h).
    """
    a2 = alpha * alpha
    t = cos_h * cos_h * (a2 - 1) + 1
    return a2 / (np.float32(math.pi) * t * t)


def ggx_prefilter(envmap: EnvMap, size: int = 128, levels: int | None = None,
                  samples: int = 256, progress: Callable[[int, int], None] | None = None,
                  mapping: str = "linear", alphas: Sequence[float] | None = None
                  ) -> list[EnvMap]:
    """GGX-prefiltered radiance, one cube map per roughness level (split-sum, n = v = r).

    Notes
    -----
    Level k (faces size / 2^k, alpha_k from `ggx_roughness(levels, mapping)`) holds

        P_k(r) = int L(l) D(h) max(0, r.l) dl / int D(h) max(0, r.l) dl,   h = normalize(r + l),

    Karis's (2013) prefiltered radiance with n = v = r. Where it is cheap (rough levels: output
    texels x source texels <= 6e7) it is summed exactly over a source mip whose texels are a quarter
    of the lobe's width. Otherwise it is estimated with `samples` Hammersley
    points importance-sampled from D (h ~ D(h) (n.h), l = 2 (r.h) h - r, pdf(l) = D / 4), each
    weighted by r.l, and looked up with filtered importance sampling (Krivanek and Colbert 2008):
    from the source mip whose texel covers the sample's solid angle,
    lod = 1/2 log2(Omega_s / Omega_p) + b, Omega_s = 1 / (samples pdf), Omega_p = the base texel
    (their bias b = 1 blurs more than the integral; camlight uses b = 0).
    The weights are normalized, so a constant map stays constant at every level (white furnace).
    `levels` defaults to log2(size) - 1 (the last faces 4 x 4).

    Parameters
    ----------
    envmap : EnvMap, any projection (linear RGB radiance); taken as a cube of faces `size`
        (`EnvMap.as_projection`).
    size : int, the face size of level 0, a power of two.
    levels : int or None, the number of levels, 1 .. log2(size) + 1 (default log2(size) - 1,
        at least 1).
    samples : int, Hammersley samples per texel where a level is estimated (not summed).
    progress : callable or None, called as progress(k, levels - 1) after level k >= 1.
    mapping : str, the roughness mapping, as `ggx_roughness` takes it.
    alphas : sequence of float or None, each level's GGX alpha instead of the mapping's (an
        engine's own law, e.g. Babylon's `babylon_env.babylon_alphas`); its length is the
        number of levels and its first entry is ignored (level 0 is the map itself).

    Returns
    -------
    list of EnvMap : `levels` cube maps, level k of shape (6 N_k, N_k, 3), N_k = size / 2^k,
        float32 linear radiance, GL face order and orientation; level 0 the map itself.

    Raises
    ------
    UsageError
        For a size that is not a power of two, levels out of range, samples < 1 or an unknown
        mapping.
    """
    size = int(size)
    levels = _ggx_levels(size, levels, alphas, samples)
    chain, omegas = _source_mips(envmap, size)
    omega_texel = 4 * math.pi / (6 * size * size)
    xi = _hammersley(samples)
    out = [EnvMap(chain[0].copy(), _CUBE.name)]
    if alphas is None:
        alphas = [a for _, a in ggx_roughness(levels, mapping)]
    for k, alpha in enumerate(alphas[1:], start=1):
        out.append(_ggx_level(size, size >> k, alpha, chain, omegas, xi, omega_texel))
        if progress:
            progress(k, levels - 1)
    return out


def _ggx_levels(size: int, levels: int | None, alphas: Sequence[float] | None,
                samples: int) -> int:
    """`ggx_prefilter`'s arguments checked: its number of levels (that of `alphas` where they
    are given, else `levels`, by default log2(size) - 1 and at least 1)."""
    if size < 1 or size & (size - 1):
        raise UsageError(f"the GGX mip chain needs a power-of-two face size, got {size}")
    max_levels = int(math.log2(size)) + 1
    if alphas is not None:
        levels = len(alphas)
    levels = max(1, max_levels - 2) if levels is None else int(levels)
    if not 1 <= levels <= max_levels:
        raise UsageError(f"must be 1..{max_levels} for faces of {size}, got {levels}",
                         param="levels")
    if samples < 1:
        raise UsageError(f"samples must be >= 1, got {samples}")
    return levels


def _source_mips(envmap: EnvMap, size: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The map as a float32 cube of faces `size` and its box-filtered mips down to 1 x 1, with
    each one's texel solid angles."""
    base = envmap.as_projection(_CUBE.name, size)
    chain = [base.data.astype(np.float32)]
    omegas = [_CUBE.solid_angles(*_CUBE.shape_for(size))]
    while chain[-1].shape[1] > 1:
        data, omega = _box_down(chain[-1], omegas[-1])
        chain.append(data)
        omegas.append(omega)
    return chain, omegas


def _ggx_level(size: int, n: int, alpha: float, chain: list[np.ndarray],
               omegas: list[np.ndarray], xi: np.ndarray, omega_texel: float) -> EnvMap:
    """One level of `ggx_prefilter`, faces n x n at GGX `alpha` from the source `chain` of
    faces `size` (`_source_mips`): summed exactly over a source mip where that is cheap, else
    by filtered importance sampling with the points `xi`."""
    dirs, _ = _CUBE.pixel_directions(*_CUBE.shape_for(n))
    dirs = dirs.reshape(-1, 3)
    # the source mip whose texels are a quarter of the lobe's half-width (~1.3 alpha in l)
    span = math.ceil(math.log2(4 * (math.pi / 2) / (1.3 * alpha)))
    m = min(size, max(8, 1 << max(0, span)))  # alpha > 4.8 (Babylon's roughest): span < 0
    if 36 * (n * n) * (m * m) <= _BRUTE_FORCE_BUDGET:
        j = int(round(math.log2(size // m)))
        data = _prefilter_brute(dirs, alpha, chain[j], omegas[j])
    else:
        data = _prefilter_sampled(dirs, alpha, xi, chain, omega_texel)
    return EnvMap(data.reshape(*_CUBE.shape_for(n), 3), _CUBE.name)


#: output texels x source texels up to which a level is integrated exactly (brute force)
_BRUTE_FORCE_BUDGET = 6e7
#: lod bias of filtered importance sampling: Krivanek and Colbert use 1; 0 measured 3x closer to
#: the brute-force integral here (max error 2.6 % vs 9.8 % at alpha 0.0625, 256 samples)
_LOD_BIAS = 0.0


def _prefilter_brute(normals: np.ndarray, alpha: float, source: np.ndarray, omega: np.ndarray
                     ) -> np.ndarray:
    """The level's integral summed over every source texel: with n = v, n.h = sqrt((1 + n.l) / 2),
    so the weight D(h) max(0, n.l) Omega is a function of n.l alone."""
    src_dirs, _ = _CUBE.pixel_directions(*source.shape[:2])
    src_dirs = src_dirs.reshape(-1, 3).astype(np.float32)
    rad = source.reshape(-1, 3).astype(np.float32)
    om = omega.ravel().astype(np.float32)
    out = np.empty((len(normals), 3))
    chunk = max(1, 20_000_000 // len(src_dirs))
    for start in range(0, len(normals), chunk):
        c = normals[start:start + chunk].astype(np.float32) @ src_dirs.T
        w = ggx_d(np.sqrt(np.clip((1.0 + c) * 0.5, 0.0, 1.0)), np.float32(alpha))
        w *= np.maximum(c, 0.0) * om
        out[start:start + chunk] = (w @ rad) / w.sum(axis=1, dtype=np.float64)[:, None]
    return out.astype(np.float32)


def _prefilter_sampled(normals: np.ndarray, alpha: float, xi: np.ndarray, chain, omega_texel
                     ) -> np.ndarray:
    alpha = max(alpha, 1e-4)
    a2 = alpha * alpha
    cos_h = np.sqrt((1.0 - xi[:, 0]) / (1.0 + (a2 - 1.0) * xi[:, 0]))
    sin_h = np.sqrt(np.maximum(0.0, 1.0 - cos_h * cos_h))
    phi = 2 * math.pi * xi[:, 1]
    h_local = np.stack([sin_h * np.cos(phi), sin_h * np.sin(phi), cos_h], axis=-1)
    # l = 2 (n.h) h - n in the local frame (n = +z)
    l_local = 2.0 * cos_h[:, None] * h_local - np.array([0.0, 0.0, 1.0])
    n_dot_l = l_local[:, 2]
    keep = n_dot_l > 0
    l_local, n_dot_l, cos_h = l_local[keep], n_dot_l[keep], cos_h[keep]
    pdf = ggx_d(cos_h, alpha) / 4.0
    omega_s = 1.0 / (len(xi) * pdf)
    lod = np.clip(0.5 * np.log2(omega_s / omega_texel) + _LOD_BIAS, 0.0, len(chain) - 1)
    lo = np.floor(lod).astype(int)
    frac = (lod - lo).astype(np.float32)
    result = np.zeros((len(normals), 3), dtype=np.float64)
    total_w = float(n_dot_l.sum())
    groups = [np.nonzero(lo == level)[0] for level in np.unique(lo)]
    chunk = max(1, 300_000 // max(len(l_local), 1))
    for start in range(0, len(normals), chunk):
        nrm = normals[start:start + chunk]
        t, b = orthonormal_frame(nrm)
        frame = np.stack([t, b, nrm], axis=-1)  # columns: tangent, bitangent, normal
        world = np.einsum("nij,sj->nsi", frame, l_local)
        acc = np.zeros((len(nrm), 3))
        for sel in groups:
            level = int(lo[sel[0]])
            d = world[:, sel]
            c = sample_image(chain[level], _CUBE, d).astype(np.float64)
            if level + 1 < len(chain):
                f = frac[sel][None, :, None]
                c = (1 - f) * c + f * sample_image(chain[level + 1], _CUBE, d)
            acc += np.einsum("s,nsc->nc", n_dot_l[sel], c)
        result[start:start + chunk] = acc / total_w
    return result.astype(np.float32)


def mip_chain_cross(mips: Sequence[EnvMap]) -> np.ndarray:
    """The picture of a mip chain: every level's horizontal cross (`faces_to_cross`), scaled up
    (nearest) to level 0's size, one under another, level 0 on top.

    Parameters
    ----------
    mips : sequence of EnvMap, cube maps of faces N, N / 2, N / 4, ... (level 0 first), as
        `ggx_prefilter` gives them.

    Returns
    -------
    numpy.ndarray : (3 N L, 4 N, 3) for L levels, the maps' dtype; level k's cross with each
        texel repeated 2^k times down and across.
    """
    n = mips[0].shape[1]
    tiles = []
    for level in mips:
        cross = faces_to_cross(strip_to_faces(level.data))
        k = n // level.shape[1]
        tiles.append(np.repeat(np.repeat(cross, k, axis=0), k, axis=1))
    return np.concatenate(tiles, axis=0)
