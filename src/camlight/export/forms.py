"""The maths of camlight's exports: maps, coefficients and documents in the forms engines and
content tools read (docs/lighting-design.md), as arrays and JSON-ready dicts; no file is
opened here (`camlight.export.files` writes them).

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
    `sh_json` is the document that holds all three; `sh_diffuse_latlong` draws the diffuse map
    they stand for.

GGX mip chain
    `ggx_prefilter`: level k of L has faces N / 2^k, perceptual roughness r_k = k / (L - 1) and
    GGX alpha_k = r_k^2 (a shader picks lod = r (L - 1)); or, with mapping "filament", the
    quadratic r_k (2 - r_k) = k / (L - 1) of today's Filament cmgen. Level 0 is the map itself.

Manifests
    `describe_cube_export` and `describe_ggx_export`: the manifest.json of a folder of faces
    (what the files are, their orientation, the levels' roughness), marked with
    `EXPORT_GENERATOR` so that a later export may replace the folder.

glTF lights
    `gltf_document`: a glTF 2.0 scene of KHR_lights_punctual directional lights (one per light,
    its node turned by `quaternion_from_z`), in camlight's world frame, which is glTF's.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from .._checks import choose
from ..envmap import EnvMap, sample_image
from ..errors import UsageError
from ..projections import (CROSS_CELLS, FACE_NAMES, cross_to_faces, faces_to_cross,
                           faces_to_strip, flip_faces_x, get_projection, strip_to_faces)
from ..sampling import orthonormal_frame
from ..sh import (IRRADIANCE_FACTORS, SH_BASIS_CONSTANTS, SH_POLYNOMIALS, sh_polynomials,
                  sh_project_envmap)

__all__ = [
    "CONDON_SHORTLEY_SIGNS",
    "CROSS_CELLS",
    "EXPORT_GENERATOR",
    "LUX_PER_UNIT",
    "ROUGHNESS_MAPPINGS",
    "cross_to_faces",
    "cube_faces",
    "describe_cube_export",
    "describe_ggx_export",
    "faces_to_cross",
    "faces_to_strip",
    "flip_faces_x",
    "flip_x",
    "ggx_d",
    "ggx_prefilter",
    "ggx_roughness",
    "gltf_document",
    "mip_chain_cross",
    "quaternion_from_z",
    "sh_diffuse_latlong",
    "sh_forms",
    "sh_json",
    "sh_polynomials",
    "sh_prescale_factors",
    "strip_to_faces",
    "unity_sh_document",
]

#: the projection of the cube formats
_CUBE = get_projection("cube")


# -- cube faces, the cross, mirroring -----------------------------------------------------------
# The face layouts (strip_to_faces, faces_to_strip, flip_faces_x, the cross) are the cube
# projection's (projections/cube.py), re-exported here.

def cube_faces(envmap: EnvMap, size: int | None = None, *,
               progress=None) -> dict[str, np.ndarray]:
    """The six GL faces of a map, resampled area-correctly (`EnvMap.convert`) unless it already
    is a cube of faces `size`.

    Parameters
    ----------
    envmap : the map, any projection.
    size : the face size N in pixels (default: a cube map's own; another map's
        `EnvMap.convert` default, half its height).
    progress : None, or called (done, total) as the conversion goes (`EnvMap.convert`).

    Returns
    -------
    {name: (N, N, 3) float32} in `FACE_NAMES` order, each face in the GL orientation, top row
    first (views of the cube map's stacked image).
    """
    return strip_to_faces(envmap.as_projection(_CUBE.name, size, progress=progress).data)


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

    - ``unity``: the numbers of ``filament`` (F_k = L_k K_k A_l / pi, no Condon-Shortley
      signs), which is Unity's `SphericalHarmonicsL2` scaling and order; `camlight.engines`
      gives it over Unity's left-handed axes, `unity_sh_document` in Unity's layouts.

    All four over camlight's world axes (x right, y up, z toward the user): a right-handed,
    y-up frame like three.js's, Filament's and ARCore's world; nothing is permuted.

    Parameters
    ----------
    coeffs : array_like (9, 3) (or 27 values), radiance SH L_k, three.js / WebXR basis and
        order, interleaved RGB.

    Returns
    -------
    dict : {"threejs", "filament", "arcore_raw", "unity": (9, 3) float64 arrays}.
    """
    c = np.asarray(coeffs, dtype=np.float64).reshape(9, 3)
    return {
        "threejs": c,
        "filament": c * sh_prescale_factors()[:, None],
        "arcore_raw": c * CONDON_SHORTLEY_SIGNS[:, None],
        "unity": c * sh_prescale_factors()[:, None],
    }


def unity_sh_document(unity: np.ndarray) -> dict:
    """Unity's SH of a light probe in the forms a Unity script and shader take.

    Unity's `SphericalHarmonicsL2` holds, per colour channel, nine coefficients in the order
    of three.js (1; y, z, x; xy, yz, 3z^2 - 1, xz, x^2 - y^2) with the basis constants and the
    Lambertian convolution over pi already multiplied in, ``sh[rgb, k] = L_k K_k A_l / pi``,
    over Unity's (left-handed) axes: ``ShadeSH9(n)`` then returns E(n) / pi, what a white
    Lambertian surface reflects, with no further constants (sh_forms' ``unity``). The
    built-in shaders read it as seven float4 constants (UnityShaderVariables.cginc), set by
    the engine from SphericalHarmonicsL2 as

        unity_SHA{r,g,b} = (sh[c,3], sh[c,1], sh[c,2], sh[c,0] - sh[c,6])
        unity_SHB{r,g,b} = (sh[c,4], sh[c,5], 3 sh[c,6], sh[c,7])
        unity_SHC        = (sh[0,8], sh[1,8], sh[2,8], 1)

    and evaluated by ``ShadeSH9`` (UnityCG.cginc: ``SHEvalLinearL0L1`` dots SHA with
    (n, 1), ``SHEvalLinearL2`` dots SHB with n.xyzz * n.yzzx and adds SHC (x^2 - y^2)).

    Parameters
    ----------
    unity : array_like (9, 3), the ``unity`` form of `sh_forms` over Unity's axes.

    Returns
    -------
    dict : JSON-ready {"SphericalHarmonicsL2": 3 x 9 nested list, sh[rgb][k] (assign
        ``sh[c, k] = value`` in C#), "shader_constants": {"unity_SHAr", "unity_SHAg",
        "unity_SHAb", "unity_SHBr", "unity_SHBg", "unity_SHBb", "unity_SHC": 4 floats each}}.

    Examples
    --------
    >>> import numpy as np
    >>> doc = unity_sh_document(np.eye(9, 3))
    >>> doc["shader_constants"]["unity_SHAr"]
    [0.0, 0.0, 0.0, 1.0]
    """
    sh = np.asarray(unity, dtype=np.float64).reshape(9, 3).T  # [rgb, k]
    constants = {}
    for c, channel in enumerate("rgb"):
        constants[f"unity_SHA{channel}"] = [sh[c, 3], sh[c, 1], sh[c, 2], sh[c, 0] - sh[c, 6]]
    for c, channel in enumerate("rgb"):
        constants[f"unity_SHB{channel}"] = [sh[c, 4], sh[c, 5], 3 * sh[c, 6], sh[c, 7]]
    constants["unity_SHC"] = [sh[0, 8], sh[1, 8], sh[2, 8], 1.0]
    return {"SphericalHarmonicsL2": sh.tolist(),
            "shader_constants": {k: [float(x) for x in v] for k, v in constants.items()}}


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


def sh_diffuse_latlong(coeffs: np.ndarray, height: int = 128) -> np.ndarray:
    """The diffuse map D(n) = E(n) / pi that radiance SH stand for, as a lat-long image: the
    ``filament`` form of `sh_forms` evaluated, D(n) = sum_k F_k p_k(n), clamped at 0 (the
    picture of an SH export).

    Parameters
    ----------
    coeffs : array_like (9, 3) (or 27 values), radiance SH L_k, three.js / WebXR basis and
        order, interleaved RGB.
    height : int, the image's rows H.

    Returns
    -------
    numpy.ndarray : (H, 2 H, 3) float32 linear RGB, >= 0, top row first (camlight's lat-long,
        docs/conventions.md).
    """
    dirs, _ = get_projection("latlong").pixel_directions(height, 2 * height)
    return np.maximum(sh_polynomials(dirs) @ sh_forms(coeffs)["filament"], 0).astype(np.float32)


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


# -- the manifests of folders of faces ----------------------------------------------------------

#: the manifest's mark of an export folder that camlight wrote
EXPORT_GENERATOR = "camlight export"
#: the orientation of camlight's own faces, in a manifest's words
_GL_ORIENTATION = "OpenGL cube-map table (GL spec): upload each face as it is, top row first"


def describe_cube_export(size: int, flipped: bool, engine: dict | None = None,
                         orientation: str | None = None) -> dict:
    """The manifest.json of a folder of cube faces: what the six files are and how to read them.

    Parameters
    ----------
    size : int, the face size N in pixels.
    flipped : bool, whether the faces are mirrored in x (`flip_x`); the world's description
        says so.
    engine : dict or None, the engine preset's record (`EnginePreset.to_dict`), stored under
        "engine" (last); None for camlight's own conventions.
    orientation : str or None, how the faces are oriented, in words (default: the OpenGL
        cube-map table, upload as they are, top row first).

    Returns
    -------
    dict : JSON-ready {"generator": `EXPORT_GENERATOR`, "faces" (the six names in
        `FACE_NAMES` order), "size", "orientation", "world"[, "engine"]}.
    """
    doc = {
        "generator": EXPORT_GENERATOR,
        "faces": list(FACE_NAMES),
        "size": int(size),
        "orientation": _GL_ORIENTATION if orientation is None else orientation,
        "world": "camlight world frame (x right, y up, z toward the user)"
                 + ("; mirrored: L'(x,y,z) = L(-x,y,z) (--flip-x)" if flipped else ""),
    }
    if engine is not None:
        doc["engine"] = engine
    return doc


def describe_ggx_export(mips: Sequence[EnvMap], mapping: str, flipped: bool,
                        engine: dict | None = None) -> dict:
    """The manifest.json of a folder of GGX levels (files ``m<level>_<face>.<ext>``): the cube
    manifest (`describe_cube_export`, size that of level 0) and each level's size, perceptual
    roughness and GGX alpha, the mapping between them in words, and the integral.

    Parameters
    ----------
    mips : sequence of EnvMap, the levels as `ggx_prefilter` gives them (level 0 first).
    mapping : str, the roughness mapping they were made with (`ROUGHNESS_MAPPINGS`).
    flipped : bool, whether the map was mirrored in x before (`flip_x`).
    engine : dict or None, the engine preset's record (`EnginePreset.to_dict`), or None.

    Returns
    -------
    dict : JSON-ready: the cube manifest's keys, then "files", "levels" (one {"level", "size",
        "roughness", "alpha"} per level), "roughness", "integral" and "ktx2".

    Raises
    ------
    UsageError
        For an unknown mapping (`ggx_roughness`).
    """
    rough = ggx_roughness(len(mips), mapping)
    doc = describe_cube_export(int(mips[0].shape[1]), flipped, engine)
    doc.update({
        "files": "m<level>_<face>.<ext>",
        "levels": [{"level": k, "size": int(level.shape[1]), "roughness": r, "alpha": a}
                   for k, (level, (r, a)) in enumerate(zip(mips, rough))],
        "roughness": ("perceptual roughness r = level / (levels - 1), GGX alpha = r^2;"
                      " a shader samples lod = r * (levels - 1)")
        if mapping == "linear" else
        ("perceptual roughness r with r (2 - r) = level / (levels - 1) (Filament's "
         "cmgen), GGX alpha = r^2; a shader samples lod = (levels - 1) r (2 - r)"),
        "integral": "P(r) = int L(l) D(h) max(0, r.l) dl / int D(h) max(0, r.l) dl,"
                    " h = normalize(r + l) (split sum, n = v = r)",
        "ktx2": "not written: no libktx Python binding installs here",
    })
    return doc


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
