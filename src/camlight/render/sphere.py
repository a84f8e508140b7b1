"""A numpy sphere renderer: a diffuse and a glossy sphere seen from +z, lit by the maps.

Orthographic view along -z (the viewer at +z looks at the object at the origin), image right =
+x, up = +y. At image point (x, y) inside the unit disk the normal is n = (x, y, sqrt(1 - r^2));
the view vector toward the viewer is v = +z and the reflected direction r = 2 (n.v) n - v.

    diffuse sphere:  albedo * D(n)
    glossy sphere:   specular * G(r)

with D and G looked up bilinearly in their angular maps. Pixels outside the sphere are 0 (the
mask is returned too).
"""

from __future__ import annotations

import numpy as np

from ..envmap import sample_image
from ..projections import get_projection

__all__ = ["render_sphere", "sphere_normals"]


def sphere_normals(size: int) -> tuple[np.ndarray, np.ndarray]:
    """Normals (size, size, 3) of the sphere's visible half and the mask of sphere pixels.

    Parameters
    ----------
    size : the image's side in pixels (pixel centres at (i + 0.5) / size across [-1, 1]).

    Returns
    -------
    normals : (size, size, 3) float64 unit normals (x, y, sqrt(1 - r^2)), world frame (+x
        right, +y up, +z toward the viewer); (0, 0, 1) outside the sphere.
    mask : (size, size) bool, True where r <= 1.

    Examples
    --------
    >>> n, mask = sphere_normals(4)
    >>> bool(mask[0, 0]), bool(mask[1, 1]), n[1, 1].round(3).tolist()
    (False, True, [-0.25, 0.25, 0.935])
    """
    c = 2.0 * (np.arange(size) + 0.5) / size - 1.0
    x, y = np.meshgrid(c, -c)
    r2 = x * x + y * y
    mask = r2 <= 1.0
    z = np.sqrt(np.clip(1.0 - r2, 0.0, 1.0))
    n = np.stack([x, y, z], axis=-1)
    n[~mask] = (0.0, 0.0, 1.0)
    return n, mask


def render_sphere(diffuse: np.ndarray | None = None, glossy: np.ndarray | None = None,
                  size: int = 256, albedo=(0.8, 0.8, 0.8), specular=(0.0, 0.0, 0.0),
                  projection: str = "angular") -> tuple[np.ndarray, np.ndarray]:
    """Linear RGB image (size, size, 3) of a sphere shaded by `albedo * D(n) + specular * G(r)`.

    `diffuse` and `glossy` are maps in `projection` (angular by default); either may be None.

    Parameters
    ----------
    diffuse : the diffuse map D (linear RGB, world frame), or None.
    glossy : the glossy map G, or None.
    size : the image's side in pixels.
    albedo : linear RGB factor of D(n).
    specular : linear RGB factor of G(r) (0 by default: a glossy map needs a specular given).
    projection : the maps' projection name (camlight.projections).

    Returns
    -------
    image : (size, size, 3) float32 linear RGB, 0 outside the sphere.
    mask : (size, size) bool, the sphere's pixels.
    """
    proj = get_projection(projection)
    n, mask = sphere_normals(size)
    image = np.zeros((size, size, 3), dtype=np.float32)
    if diffuse is not None:
        image += np.asarray(albedo, dtype=np.float32) * sample_image(
            np.asarray(diffuse, dtype=np.float32), proj, n)
    if glossy is not None:
        refl = 2.0 * n[..., 2:3] * n - np.array([0.0, 0.0, 1.0])
        image += np.asarray(specular, dtype=np.float32) * sample_image(
            np.asarray(glossy, dtype=np.float32), proj, refl)
    image[~mask] = 0.0
    return image, mask
