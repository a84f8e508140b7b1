"""Sampling the lobes of the filtered maps (docs/conventions.md) around an axis, with their densities.

Diffuse: pdf(w) = max(0, n.w) / pi (cosine-weighted hemisphere about n).
Glossy:  pdf(w) = (s + 1) / (2 pi) max(0, r.w)^s (normalized Phong lobe about r).
Drawing w from the lobe's own density makes the Monte Carlo estimate of
D(n) = (1/pi) int L max(0, n.w) dw, and of G(r), the plain mean of L over the samples.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["cosine_pdf", "orthonormal_frame", "phong_pdf", "sample_cosine", "sample_phong"]


def orthonormal_frame(axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents (t, b) with (t, b, axis) right-handed, for unit axes (..., 3).

    Duff et al. 2017, "Building an orthonormal basis, revisited": continuous except at -z.

    Parameters
    ----------
    axes : (..., 3) unit vectors (any frame; the tangents are in the same frame).

    Returns
    -------
    t, b : (..., 3) each, unit and orthogonal to each other and to `axes`, t x b = axis.

    Examples
    --------
    >>> import numpy as np
    >>> t, b = orthonormal_frame(np.array([0.0, 0.0, 1.0]))
    >>> t.tolist(), b.tolist()
    ([1.0, -0.0, -0.0], [-0.0, 1.0, -0.0])
    """
    x, y, z = axes[..., 0], axes[..., 1], axes[..., 2]
    sign = np.where(z >= 0, 1.0, -1.0)
    a = -1.0 / (sign + z)
    b = x * y * a
    t = np.stack([1.0 + sign * x * x * a, sign * b, -sign * x], axis=-1)
    bt = np.stack([b, sign + y * y * a, -y], axis=-1)
    return t, bt


def _lobe_directions(axes, cos_theta, phi):
    t, b = orthonormal_frame(axes)
    sin_theta = np.sqrt(np.clip(1.0 - cos_theta * cos_theta, 0.0, 1.0))
    return (t[..., None, :] * (sin_theta * np.cos(phi))[..., None]
            + b[..., None, :] * (sin_theta * np.sin(phi))[..., None]
            + axes[..., None, :] * cos_theta[..., None])


def sample_phong(axes: np.ndarray, exponent: float, count: int, rng: np.random.Generator
                 ) -> np.ndarray:
    """`count` directions per axis from the normalized Phong lobe: (..., 3) -> (..., count, 3).

    cos(theta) = u1^(1 / (s + 1)), phi = 2 pi u2. The cosine lobe is the exponent 1.

    Parameters
    ----------
    axes : (..., 3) unit lobe axes (the reflection directions r).
    exponent : the Phong exponent s >= 0 (1: the cosine lobe).
    count : directions drawn per axis.
    rng : the generator that draws them (float64 uniforms, two per direction).

    Returns
    -------
    (..., count, 3) float64 unit directions, in the frame of `axes`, with density
    `phong_pdf` (1/sr); none lies below the lobe's tangent plane.
    """
    axes = np.asarray(axes, dtype=np.float64)
    shape = axes.shape[:-1] + (count,)
    u1 = rng.random(shape)
    u2 = rng.random(shape)
    cos_theta = (1.0 - u1) ** (1.0 / (exponent + 1.0))  # 1 - u1 in (0, 1]: never exactly 0
    return _lobe_directions(axes, cos_theta, 2.0 * math.pi * u2)


def sample_cosine(axes: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """`count` cosine-distributed directions per axis: (..., 3) -> (..., count, 3).

    Parameters
    ----------
    axes : (..., 3) unit normals.
    count : directions drawn per axis.
    rng : the generator that draws them.

    Returns
    -------
    (..., count, 3) float64 unit directions with density `cosine_pdf` (1/sr).
    """
    return sample_phong(axes, 1.0, count, rng)


def phong_pdf(axes: np.ndarray, dirs: np.ndarray, exponent: float) -> np.ndarray:
    """Density (1/sr) of `dirs` under the Phong lobe about `axes`.

    Parameters
    ----------
    axes, dirs : unit vectors (..., 3), broadcast against each other: the lobe axes and the
        directions whose density is asked.
    exponent : the Phong exponent s.

    Returns
    -------
    (...) densities (s + 1) / (2 pi) max(0, r.w)^s, in 1/sr; 0 below the tangent plane.
    """
    c = np.clip(np.sum(np.asarray(axes) * np.asarray(dirs), axis=-1), 0.0, 1.0)
    return (exponent + 1.0) / (2.0 * math.pi) * c ** exponent


def cosine_pdf(axes: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Density (1/sr) of `dirs` under the cosine lobe about `axes`.

    Parameters
    ----------
    axes, dirs : unit vectors (..., 3), broadcast: the normals and the directions.

    Returns
    -------
    (...) densities max(0, n.w) / pi, in 1/sr.

    Examples
    --------
    >>> import numpy as np
    >>> round(float(cosine_pdf(np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 1.0]))) * np.pi, 12)
    1.0
    """
    return phong_pdf(axes, dirs, 1.0) * 2.0 / 2.0  # (1 + 1) / (2 pi) = 1 / pi
