"""Spherical harmonics in engine forms: three.js / WebXR radiance, Filament's pre-scaled
irradiance, the Condon-Shortley-signed raw coefficients, Unity's document, the SH JSON and
the diffuse map it stands for. See `camlight.export.forms`."""

from __future__ import annotations

import math

import numpy as np

from ..envmap import EnvMap
from ..projections import get_projection
from ..sh import (IRRADIANCE_FACTORS, SH_BASIS_CONSTANTS, SH_POLYNOMIALS, sh_polynomials,
                  sh_project_envmap)

__all__ = ["CONDON_SHORTLEY_SIGNS", "sh_diffuse_latlong", "sh_forms", "sh_json",
           "sh_prescale_factors", "unity_sh_document"]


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
