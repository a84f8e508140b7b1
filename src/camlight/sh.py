"""Real spherical harmonics up to band 2, in the basis and order of three.js
`SphericalHarmonics3` and WebXR (docs/conventions.md), over camlight's world axes.

    Y0 = 0.282095
    Y1, Y2, Y3 = 0.488603 (y, z, x)
    Y4 = 1.092548 x y,  Y5 = 1.092548 y z,  Y6 = 0.315392 (3 z^2 - 1),
    Y7 = 1.092548 x z,  Y8 = 0.546274 (x^2 - y^2)

Coefficients are of radiance, shape (9, 3) (RGB interleaved per coefficient). Irradiance
E(n) = sum_l A_l L_lm Y_lm(n) with A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4 (Ramamoorthi and
Hanrahan 2001); the Lambertian diffuse map of docs/conventions.md is D(n) = E(n) / pi.
White furnace: a constant L0 gives L_00 = 4 pi 0.282095 L0 = 2 sqrt(pi) L0 and zeros elsewhere.
"""

from __future__ import annotations

import math

import numpy as np

from ._checks import as_directions

__all__ = [
    "BAND_OF",
    "IRRADIANCE_FACTORS",
    "SH_BASIS_CONSTANTS",
    "SH_POLYNOMIALS",
    "sh_basis",
    "sh_evaluate",
    "sh_irradiance",
    "sh_polynomials",
    "sh_project",
    "sh_project_envmap",
    "sh_rotate",
]

#: the band l of each of the nine coefficients
BAND_OF = np.array([0, 1, 1, 1, 2, 2, 2, 2, 2])
#: A_l per coefficient, for irradiance from radiance
IRRADIANCE_FACTORS = np.array([math.pi, 2 * math.pi / 3, math.pi / 4])[BAND_OF]
#: |K_k|, the constants of the basis Y_k = K_k p_k(w)
SH_BASIS_CONSTANTS = np.array([0.282095, 0.488603, 0.488603, 0.488603, 1.092548, 1.092548,
                               0.315392, 1.092548, 0.546274])
#: the polynomials p_k(x, y, z) of the basis, in its order
SH_POLYNOMIALS = ("1", "y", "z", "x", "x*y", "y*z", "3*z*z - 1", "x*z", "x*x - y*y")


def sh_polynomials(dirs) -> np.ndarray:
    """p_k(w) (..., 9) at unit directions: 1, y, z, x, xy, yz, 3z^2 - 1, xz, x^2 - y^2, float64
    (`SH_POLYNOMIALS`; the basis is Y_k = K_k p_k, engines' pre-scaled forms use p_k alone).

    Parameters
    ----------
    dirs : (..., 3) unit directions, world frame (not checked or normalized here).

    Returns
    -------
    (..., 9) float64 polynomial values, in the basis's order.

    Examples
    --------
    >>> sh_polynomials([0.0, 0.0, 1.0]).tolist()
    [1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0]
    """
    d = np.asarray(dirs, dtype=np.float64)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    return np.stack([np.ones_like(x), y, z, x, x * y, y * z, 3 * z * z - 1, x * z, x * x - y * y],
                    axis=-1)


def sh_basis(dirs) -> np.ndarray:
    """The nine basis functions Y_k = K_k p_k at unit directions (..., 3) -> (..., 9), float64
    (three.js / WebXR order and signs, docs/conventions.md).

    Parameters
    ----------
    dirs : (..., 3) unit directions, world frame.

    Returns
    -------
    (..., 9) float64 basis values.

    Raises
    ------
    UsageError
        If the last axis of `dirs` is not 3.

    Examples
    --------
    >>> [round(float(v), 6) for v in sh_basis([0.0, 1.0, 0.0])[:4]]
    [0.282095, 0.488603, 0.0, 0.0]
    """
    return sh_polynomials(as_directions(dirs)) * SH_BASIS_CONSTANTS


def sh_project(dirs, radiance, solid_angles) -> np.ndarray:
    """Coefficients (9, 3) of radiance (N, 3) seen at directions (N, 3) with weights (N,) sr.

    The quadrature c_k = sum_i L_i Y_k(w_i) dw_i; any leading shape is flattened, so an
    (H, W, 3) map with (H, W) solid angles works as is.

    Parameters
    ----------
    dirs : (..., 3) unit directions, world frame.
    radiance : (..., 3) linear RGB radiance at them.
    solid_angles : (...) weights in steradians (0 drops a sample).

    Returns
    -------
    (9, 3) float64 radiance coefficients.

    Examples
    --------
    White furnace: a constant radiance of 1 over the sphere (six axis samples of 4 pi / 6 sr)
    gives L_00 = 2 sqrt(pi) and nothing in bands 1 and 2:

    >>> axes = np.vstack([np.eye(3), -np.eye(3)])
    >>> c = sh_project(axes, np.ones((6, 3)), np.full(6, 4 * np.pi / 6))
    >>> round(float(c[0, 0]), 4), round(2 * math.sqrt(math.pi), 4), bool(np.allclose(c[1:4], 0))
    (3.5449, 3.5449, True)
    """
    basis = sh_basis(dirs).reshape(-1, 9)
    w = np.asarray(solid_angles, dtype=np.float64).reshape(-1)
    rad = np.asarray(radiance, dtype=np.float64).reshape(-1, 3)
    return basis.T @ (rad * w[:, None])


def sh_project_envmap(envmap) -> np.ndarray:
    """Radiance coefficients (9, 3) of an `EnvMap`, integrated over its pixels' solid angles.

    Parameters
    ----------
    envmap : any projection's `EnvMap` (its invalid pixels weigh 0).

    Returns
    -------
    (9, 3) float64 radiance coefficients.
    """
    dirs, valid = envmap.directions()
    omega = envmap.solid_angles() * valid
    return sh_project(dirs, envmap.data, omega)


def sh_evaluate(coeffs, dirs) -> np.ndarray:
    """sum_k c_k Y_k(dirs): coefficients (9, 3) at directions (..., 3) -> (..., 3).

    Parameters
    ----------
    coeffs : (9, 3) coefficients (of radiance, or of irradiance after `sh_irradiance`).
    dirs : (..., 3) unit directions, world frame.

    Returns
    -------
    (..., 3) float64 linear RGB values.
    """
    return sh_basis(dirs) @ np.asarray(coeffs, dtype=np.float64)


def sh_irradiance(coeffs) -> np.ndarray:
    """Irradiance coefficients (9, 3) from radiance coefficients: multiply band l by A_l.

    Parameters
    ----------
    coeffs : (9, 3) radiance coefficients.

    Returns
    -------
    (9, 3) float64 irradiance coefficients (A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4); divided
    by pi and evaluated they give the Lambertian diffuse map D(n).
    """
    return np.asarray(coeffs, dtype=np.float64) * IRRADIANCE_FACTORS[:, None]


def sh_rotate(coeffs, rotation) -> np.ndarray:
    """Coefficients (9, 3) of the environment turned by the 3 x 3 rotation R.

    The turned environment is L'(w) = L(R^T w). Each band is closed under rotation, so the
    9 x 9 block-diagonal matrix M with sum_k c_k Y_k(R^T w) = sum_k (M c)_k Y_k(w) follows
    exactly from the basis at a few directions (least squares on 64 well-spread ones).

    Parameters
    ----------
    coeffs : (9, 3) coefficients.
    rotation : (3, 3) rotation matrix R in the world frame (the environment turns by it).

    Returns
    -------
    (9, 3) float64 coefficients of L'(w) = L(R^T w).

    Raises
    ------
    ValueError
        If `rotation` is not 3 x 3.
    """
    r = np.asarray(rotation, dtype=np.float64)
    if r.shape != (3, 3):
        raise ValueError(f"rotation: expected a 3 x 3 matrix, got shape {r.shape}")
    i = np.arange(64) + 0.5
    z = 1 - 2 * i / 64
    phi = np.pi * (1 + 5**0.5) * i
    dirs = np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z], -1)
    basis = sh_basis(dirs)                 # Y(w)
    turned = sh_basis(dirs @ r)            # Y(R^T w): row vectors, w R = (R^T w)^T
    m, *_ = np.linalg.lstsq(basis, turned, rcond=None)  # basis @ m = turned
    return m @ np.asarray(coeffs, dtype=np.float64)
