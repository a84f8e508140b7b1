"""Environment maps in the formats engines and content tools read (docs/lighting-design.md).

Cube faces
    Six square images named px nx py ny pz nz (+X, -X, +Y, -Y, +Z, -Z), each in the OpenGL
    cube-map orientation of the GL specification's table (docs/conventions.md,
    projections/cube.py): uploaded to a GL cube texture as they are, top row first, and
    sampled with a world direction w they return L(w).
    `flip_x` mirrors the world's x axis, L'(x, y, z) = L(-x, y, z), for engines that mirror
    (left-handed frames such as DirectX-style engines, or an engine whose skybox appears
    mirrored): faces px and nx swap and every face is flipped left-right, an exact permutation of
    texels (derived from the table: +X (s, t) <- -X (1 - s, t); +-Y, +-Z (s, t) <- (1 - s, t)).

Horizontal cross
    A 4N x 3N image: +Y above, then -X +Z +X -Z, then -Y below +Z, every face in its GL
    orientation as stored (so the seams are continuous, the layout HDRShop, cmft and most cube
    tools read). Empty cells are black.

SH JSON
    `sh_forms` gives the nine RGB coefficients in three forms: three.js / WebXR radiance,
    Filament's pre-scaled irradiance (also what ARCore's sample feeds its shader), and the
    Condon-Shortley-signed radiance of Filament's and ARCore's raw coefficients (formulas there).

GGX mip chain
    `ggx_prefilter`: level k of L has faces N / 2^k, perceptual roughness r_k = k / (L - 1) and
    GGX alpha_k = r_k^2 (a shader picks lod = r (L - 1)); or, with mapping "filament", the
    quadratic r_k (2 - r_k) = k / (L - 1) of today's Filament cmgen. Level 0 is the map itself.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ._checks import choose
from .envmap import EnvMap, sample_image
from .errors import UsageError
from .io import TEMP_PREFIX, atomic_write, json_text, write_folder, write_hdr_image, write_json
from .projections import (CROSS_CELLS, FACE_NAMES, cross_to_faces, faces_to_cross,
                          faces_to_strip, flip_faces_x, get_projection, strip_to_faces)
from .sampling import orthonormal_frame
from .sh import (IRRADIANCE_FACTORS, SH_BASIS_CONSTANTS, SH_POLYNOMIALS, sh_polynomials,
                 sh_project_envmap)

__all__ = [
    "CROSS_CELLS",
    "CUBE_FORMATS",
    "EXPORT_FORMATS",
    "cross_to_faces",
    "cube_faces",
    "faces_to_cross",
    "faces_to_strip",
    "flip_faces_x",
    "gltf_document",
    "quaternion_from_z",
    "sh_json",
    "sh_polynomials",
    "sh_prescale_factors",
    "strip_to_faces",
    "write_faces",
    "write_gltf",
    "flip_x",
    "ggx_prefilter",
    "ggx_roughness",
    "sh_forms",
    "check_export_folder",
    "write_directory",
]

EXPORT_FORMATS = ("cube-faces", "cross", "latlong", "angular", "sh-json", "ggx-mips")
CUBE_FORMATS = ("cube-faces", "cross", "ggx-mips")

#: the projection of the cube formats
_CUBE = get_projection("cube")


# -- cube faces, the cross, mirroring -----------------------------------------------------------
# The face layouts (strip_to_faces, faces_to_strip, flip_faces_x, the cross) are the cube
# projection's (projections/cube.py), re-exported here.

def cube_faces(envmap: EnvMap, size: int | None = None) -> dict[str, np.ndarray]:
    """The six GL faces of a map, resampled area-correctly (`EnvMap.convert`) unless it already
    is a cube of faces `size`.

    Parameters
    ----------
    envmap : the map, any projection.
    size : the face size N in pixels (default: a cube map's own; another map's
        `EnvMap.convert` default, half its height).

    Returns
    -------
    {name: (N, N, 3) float32} in `FACE_NAMES` order, each face in the GL orientation, top row
    first (views of the cube map's stacked image).
    """
    return strip_to_faces(envmap.as_projection(_CUBE.name, size).data)


def flip_x(envmap: EnvMap) -> EnvMap:
    """The map mirrored in the world's x axis, L'(x, y, z) = L(-x, y, z), by permuting texels
    exactly (`Projection.mirror_x`: lat-long, angular and mirror ball a left-right flip, the
    cube `flip_faces_x`).

    Parameters
    ----------
    envmap : the map, any projection, with or without a known mask.

    Returns
    -------
    EnvMap : the same projection and shape, data C-contiguous, the known mask mirrored alike.
    """
    proj = envmap.proj
    known = None if envmap.known is None else proj.mirror_x(envmap.known)
    return EnvMap(np.ascontiguousarray(proj.mirror_x(envmap.data)), envmap.projection, known)


# -- spherical harmonics in engine forms --------------------------------------------------------

#: Condon-Shortley signs: Filament's and ARCore's basis is s_k Y_k (m = -1 and +1 negated)
CONDON_SHORTLEY_SIGNS = np.array([1, -1, 1, -1, 1, -1, 1, -1, 1], dtype=np.float64)


def sh_prescale_factors() -> np.ndarray:
    """f_k = K_k A_l / pi: radiance coefficient (three.js basis) -> Filament's pre-scaled one.

    Equal to ARCore's sample factors (0.282095, -0.325735, 0.325735, -0.325735, 0.273137,
    -0.273137, 0.078848, -0.273137, 0.136569) up to the Condon-Shortley signs of its basis.

    Returns
    -------
    numpy.ndarray : (9,) float64, one factor per coefficient in three.js / WebXR order
        (K_k the basis constants, A_l = pi, 2 pi / 3, pi / 4 by band).
    """
    return SH_BASIS_CONSTANTS * IRRADIANCE_FACTORS / math.pi


def sh_forms(coeffs: np.ndarray) -> dict:
    """Radiance coefficients L_k (9, 3) (three.js / WebXR basis) in the forms engines take.

    - ``threejs``: L_k as they are: three.js `SphericalHarmonics3` / `LightProbe.sh`, WebXR
      `XRLightProbe` estimates. Radiance: L(w) ~ sum_k L_k Y_k(w), Y_k = K_k p_k(w).
    - ``filament``: the pre-scaled form of Filament's cmgen (`sh.txt`,
      `CubemapSH::preprocessSHForShader`, `computeIrradianceSH3Bands`), taken by
      `IndirectLight.Builder.irradiance(3, sh)` and by ARCore's Environmental HDR sample after it
      multiplies ARCore's ambient coefficients by its `sphericalHarmonicFactors`:
      F_k = L_k K_k A_l / pi, with A_l = pi, 2 pi / 3, pi / 4. The shader then computes
      D(n) = sum_k F_k p_k(n) = E(n) / pi, the radiance a white Lambertian surface reflects
      (the diffuse map D of docs/conventions.md), with no further constants.
    - ``arcore_raw``: s_k L_k, the radiance coefficients in the Condon-Shortley basis s_k Y_k
      (Filament's `CubemapSH::computeSH`, ARCore's `getEnvironmentalHdrAmbientSphericalHarmonics`
      as its sample's factors imply), so that arcore_raw * ARCore's factors = ``filament``.

    All three over camlight's world axes (x right, y up, z toward the user): a right-handed,
    y-up frame like three.js's, Filament's and ARCore's world; nothing is permuted.

    Parameters
    ----------
    coeffs : array_like (9, 3) (or 27 values), radiance SH L_k, three.js / WebXR basis and
        order, interleaved RGB.

    Returns
    -------
    dict : {"threejs", "filament", "arcore_raw": (9, 3) float64 arrays}.
    """
    c = np.asarray(coeffs, dtype=np.float64).reshape(9, 3)
    return {
        "threejs": c,
        "filament": c * sh_prescale_factors()[:, None],
        "arcore_raw": c * CONDON_SHORTLEY_SIGNS[:, None],
    }


def sh_json(envmap: EnvMap) -> dict:
    """The SH JSON document `camlight export --format sh-json` writes.

    Parameters
    ----------
    envmap : EnvMap, any projection (linear RGB radiance, camlight's world frame); projected
        with `camlight.sh.sh_project_envmap`.

    Returns
    -------
    dict : JSON-ready: "axes", "order" (the nine names), "polynomials", and the three forms of
        `sh_forms` ("threejs" with its constants "K", "filament", "arcore_raw" with its
        "factors"), each with "about", "coefficients" (9 x 3 nested list) and "flat" (27,
        interleaved RGB).
    """
    forms = sh_forms(sh_project_envmap(envmap))
    factors = sh_prescale_factors() * CONDON_SHORTLEY_SIGNS
    return {
        "axes": "camlight world frame: x right, y up, z toward the user (right-handed, y up)",
        "order": ["L00", "L1-1", "L10", "L11", "L2-2", "L2-1", "L20", "L21", "L22"],
        "polynomials": list(SH_POLYNOMIALS),
        "threejs": {
            "about": "radiance coefficients, three.js SphericalHarmonics3 / WebXR order and "
                     "basis Y_k = K_k p_k; load with new THREE.LightProbe("
                     "new THREE.SphericalHarmonics3().fromArray(flat))",
            "K": SH_BASIS_CONSTANTS.tolist(),
            "coefficients": forms["threejs"].tolist(),
            "flat": forms["threejs"].ravel().tolist(),
        },
        "filament": {
            "about": "pre-scaled: F_k = L_k K_k A_l / pi, A_l = pi, 2pi/3, pi/4; "
                     "D(n) = sum_k F_k p_k(n) = irradiance / pi; Filament "
                     "IndirectLight.Builder.irradiance(3, F), as cmgen's sh.txt",
            "coefficients": forms["filament"].tolist(),
            "flat": forms["filament"].ravel().tolist(),
        },
        "arcore_raw": {
            "about": "radiance coefficients in the Condon-Shortley basis s_k Y_k "
                     "(s = 1,-1,1,-1,1,-1,1,-1,1); times ARCore's sample factors gives 'filament'",
            "factors": factors.tolist(),
            "coefficients": forms["arcore_raw"].tolist(),
            "flat": forms["arcore_raw"].ravel().tolist(),
        },
    }


# -- GGX prefiltered radiance -------------------------------------------------------------------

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
    """GGX / Trowbridge-Reitz normal distribution D(h) = a^2 / (pi ((n.h)^2 (a^2 - 1) + 1)^2)."""
    a2 = alpha * alpha
    t = cos_h * cos_h * (a2 - 1) + 1
    return a2 / (np.float32(math.pi) * t * t)


def ggx_prefilter(envmap: EnvMap, size: int = 128, levels: int | None = None,
                  samples: int = 256, progress: Callable[[int, int], None] | None = None,
                  mapping: str = "linear") -> list[EnvMap]:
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
    if size < 1 or size & (size - 1):
        raise UsageError(f"the GGX mip chain needs a power-of-two face size, got {size}")
    max_levels = int(math.log2(size)) + 1
    levels = max(1, max_levels - 2) if levels is None else int(levels)
    if not 1 <= levels <= max_levels:
        raise UsageError(f"must be 1..{max_levels} for faces of {size}, got {levels}",
                         param="levels")
    if samples < 1:
        raise UsageError(f"samples must be >= 1, got {samples}")
    base = envmap.as_projection(_CUBE.name, size)
    chain = [base.data.astype(np.float32)]
    omegas = [_CUBE.solid_angles(*_CUBE.shape_for(size))]
    while chain[-1].shape[1] > 1:
        data, omega = _box_down(chain[-1], omegas[-1])
        chain.append(data)
        omegas.append(omega)
    omega_texel = 4 * math.pi / (6 * size * size)
    xi = _hammersley(samples)
    out = [EnvMap(chain[0].copy(), _CUBE.name)]
    for k, (_, alpha) in enumerate(ggx_roughness(levels, mapping)[1:], start=1):
        n = size >> k
        dirs, _ = _CUBE.pixel_directions(*_CUBE.shape_for(n))
        dirs = dirs.reshape(-1, 3)
        # the source mip whose texels are a quarter of the lobe's half-width (~1.3 alpha in l)
        m = min(size, max(8, 1 << math.ceil(math.log2(4 * (math.pi / 2) / (1.3 * alpha)))))
        if 36 * (n * n) * (m * m) <= _BRUTE_FORCE_BUDGET:
            j = int(round(math.log2(size // m)))
            data = _prefilter_brute(dirs, alpha, chain[j], omegas[j])
        else:
            data = _prefilter_sampled(dirs, alpha, xi, chain, omega_texel)
        out.append(EnvMap(data.reshape(*_CUBE.shape_for(n), 3), _CUBE.name))
        if progress:
            progress(k, levels - 1)
    return out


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


# -- writing folders atomically -----------------------------------------------------------------

#: what an export folder may hold: its faces (m<level>_ for GGX levels), its manifest
_EXPORT_FILE = re.compile(r"^(m\d+_)?(px|nx|py|ny|pz|nz)\.(exr|hdr)$")
#: the manifest's mark of an export folder that camlight wrote
EXPORT_GENERATOR = "camlight export"


def _is_own_manifest(path: Path) -> bool:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(doc, dict) and (doc.get("generator") == EXPORT_GENERATOR or (
        doc.get("faces") == list(FACE_NAMES) and "orientation" in doc and "size" in doc))


def check_export_folder(path: str | os.PathLike, marker: str = "manifest.json") -> Path:
    """Raise `UsageError` unless `path` may receive an export folder: it does not exist, is an
    empty folder, or is an earlier camlight export (its `marker` is camlight's and every file
    in it is one an export writes). Called before any work: nothing the export did not write
    is ever replaced or deleted.

    Parameters
    ----------
    path : str or os.PathLike, the export folder to be.
    marker : str, the file name of the manifest that marks a camlight export.

    Returns
    -------
    pathlib.Path : `path`, checked.

    Raises
    ------
    UsageError
        Where `path` is a file, or a folder that holds anything but an earlier export's files.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UsageError(f"{path}: exists and is not a folder")
    if not path.is_dir():
        return path
    entries = [e for e in path.iterdir() if not e.name.startswith(TEMP_PREFIX)]
    if not entries:
        return path
    if not (path / marker).is_file() or not _is_own_manifest(path / marker):
        raise UsageError(f"{path}: a folder that holds other files (not a camlight export); "
                         "give a new or empty folder")
    foreign = [e.name for e in entries if e.name != marker
               and not (e.is_file() and not e.is_symlink() and _EXPORT_FILE.match(e.name))]
    if foreign:
        raise UsageError(f"{path}: an earlier export, but it also holds {foreign[0]!r}"
                         f"{f' and {len(foreign) - 1} more' if len(foreign) > 1 else ''}, "
                         "which an export did not write; give a new or empty folder")
    return path


def write_directory(path: str | os.PathLike, fill: Callable[[Path], None],
                    marker: str = "manifest.json") -> Path:
    """Call `fill(tmpdir)` on a fresh temporary folder, then move its files into `path`.

    `path` must pass `check_export_folder` (new, empty, or an earlier export): a folder of other
    files is never touched. The temporary folder is made inside `path`, so that every move stays
    on its filesystem (a mount point, a symlink to another disk); the files move in one by one
    (each atomic, the marker last), then the earlier export's files that the new one did not
    write are removed. A failure leaves `path` as it was.

    Parameters
    ----------
    path : str or os.PathLike, the export folder.
    fill : callable, fill(tmpdir: pathlib.Path) writes the export's files into the temporary
        folder (the marker among them).
    marker : str, the manifest's file name, moved in last.

    Returns
    -------
    pathlib.Path : `path`.

    Raises
    ------
    UsageError
        Where `path` may not receive an export (`check_export_folder`).
    """
    path = check_export_folder(path, marker)
    write_folder(path, fill, last=marker, shared_permissions=True,
                 stale=lambda name: name == marker or bool(_EXPORT_FILE.match(name)))
    return path


def write_faces(folder: Path, faces: dict[str, np.ndarray], ext: str, prefix: str = "") -> list[Path]:
    """Write six cube faces as images named ``<prefix><face>.<ext>``, px nx py ny pz nz.

    Parameters
    ----------
    folder : pathlib.Path, an existing folder (usually `write_directory`'s temporary one).
    faces : dict of str to numpy.ndarray, {"px", ..., "nz": (N, N, 3)} float linear RGB, each
        written as it is (top row first as stored).
    ext : str, "exr" (float32) or "hdr" (RGBE); a leading dot is dropped.
    prefix : str, put before each face name (``m<level>_`` for GGX levels).

    Returns
    -------
    list of pathlib.Path : the six files written, in `FACE_NAMES` order.

    Raises
    ------
    UsageError
        For another extension.
    """
    ext = choose(ext.lstrip("."), ("exr", "hdr"), "ext")
    return [write_hdr_image(folder / f"{prefix}{name}.{ext}", faces[name]) for name in FACE_NAMES]


def write_manifest(folder: Path, obj: dict) -> Path:
    return write_json(folder / "manifest.json", obj)


def describe_cube_export(size: int, flipped: bool) -> dict:
    return {
        "generator": EXPORT_GENERATOR,
        "faces": list(FACE_NAMES),
        "size": int(size),
        "orientation": "OpenGL cube-map table (GL spec): upload each face as it is, top row first",
        "world": "camlight world frame (x right, y up, z toward the user)"
                 + ("; mirrored: L'(x,y,z) = L(-x,y,z) (--flip-x)" if flipped else ""),
    }


# -- glTF 2.0 with KHR_lights_punctual ------------------------------------------------------------

#: lux per map irradiance unit: 683 lm/W reads map radiance as W m^-2 sr^-1 (Blender's glTF
#: importer divides a sun's lux by the same 683 to get its strength in W/m^2)
LUX_PER_UNIT = 683.0


def quaternion_from_z(direction: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of the shortest rotation taking +z onto `direction`, so
    that a node's -Z axis (where a glTF directional light shines) points along -direction.

    Parameters
    ----------
    direction : array_like (3,), a direction (normalized here), camlight's world frame = glTF's.

    Returns
    -------
    numpy.ndarray : (4,) float64 unit quaternion (x, y, z, w), glTF's order; a half turn about
        +x for direction -z.
    """
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    if d[2] < -1 + 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    q = np.array([-d[1], d[0], 0.0, 1.0 + d[2]])
    return q / np.linalg.norm(q)


def gltf_document(lights, lux_per_unit: float = LUX_PER_UNIT, extras: dict | None = None
                  ) -> dict:
    """A glTF 2.0 scene with one KHR_lights_punctual directional light (and node) per light.

    Each light (anything with `direction` (3,) toward the light and `rgb` (3,) irradiance):
    color = rgb / max(rgb) (linear, max 1), intensity = lux_per_unit max(rgb) lux, so that
    color x intensity = lux_per_unit rgb. The node's rotation turns its -Z axis onto -direction:
    the light travels from the light toward the object at the origin. glTF's frame (right-handed,
    +Y up, an asset's front facing +Z) is camlight's world frame: no axis change.

    Parameters
    ----------
    lights : iterable of lights (`Light`, `DominantLight` or alike), each with `direction` (3,)
        (unit, world frame, toward the light) and `rgb` (3,) (irradiance: map radiance x sr);
        an optional `name`.
    lux_per_unit : float, lux per map irradiance unit (683 reads radiance as W m^-2 sr^-1).
    extras : dict or None, put under the scene's "extras".

    Returns
    -------
    dict : the glTF 2.0 JSON document (asset, KHR_lights_punctual lights, one scene, one node
        per light).
    """
    gl_lights, nodes = [], []
    for i, light in enumerate(lights):
        rgb = np.maximum(np.asarray(light.rgb, dtype=np.float64), 0.0)
        peak = float(rgb.max())
        color = (rgb / peak).tolist() if peak > 0 else [1.0, 1.0, 1.0]
        name = getattr(light, "name", None) or f"camlight_light_{i:03d}"
        gl_lights.append({"type": "directional", "name": name, "color": color,
                          "intensity": float(lux_per_unit * peak)})
        nodes.append({"name": name, "rotation": quaternion_from_z(light.direction).tolist(),
                      "extensions": {"KHR_lights_punctual": {"light": i}}})
    doc = {
        "asset": {"version": "2.0", "generator": "camlight"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": gl_lights}},
        "scene": 0,
        "scenes": [{"name": "camlight lights", "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
    }
    if extras:
        doc["scenes"][0]["extras"] = extras
    return doc


def write_gltf(path: str | os.PathLike, doc: dict, *, atomic: bool = True) -> Path:
    """Write a glTF document as .gltf (JSON) or .glb (binary container, one JSON chunk);
    `atomic=False` writes `path` directly (already a temporary).

    Parameters
    ----------
    path : str or os.PathLike, the file to write, ending in .gltf or .glb.
    doc : dict, a glTF document (as `gltf_document` gives it).
    atomic : bool, write through a temporary file and rename (default), or write `path`
        directly.

    Returns
    -------
    pathlib.Path : `path`.

    Raises
    ------
    UsageError
        For another extension.
    InputError
        For a document with NaN or infinite numbers (`camlight.io.json_text`).
    """

    def put(path: Path, write: Callable[[str], None]) -> Path:
        if atomic:
            return atomic_write(path, write)
        write(str(path))
        return path

    path = Path(path)
    ext = path.suffix.lower()
    text = json_text(doc, path)
    if ext == ".gltf":
        return put(path, lambda tmp: Path(tmp).write_text(text + "\n"))
    if ext == ".glb":
        import struct

        body = text.encode("utf-8")
        body += b" " * (-len(body) % 4)
        blob = (struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(body))
                + struct.pack("<I4s", len(body), b"JSON") + body)
        return put(path, lambda tmp: Path(tmp).write_bytes(blob))
    raise UsageError(f"{path}: expected a .gltf or .glb file name, got {ext or 'no extension'!r}")
