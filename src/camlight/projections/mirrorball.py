"""Mirror ball (sphere map): a mirrored sphere seen orthographically from +z.

Pixel centre (x, y) = (2u - 1, 1 - 2v) inside the unit disk; the ball's normal there is
n = (x, y, sqrt(1 - r^2)), and the viewer's ray (0, 0, -1) reflects to
w = (2 n_z x, 2 n_z y, 2 n_z^2 - 1). theta = 2 asin(r): centre = +z, rim = -z, image right = +x.
Inverse: n = normalize(w + (0, 0, 1)), (x, y) = (n_x, n_y).

Unlike the angular map, whose solid-angle density falls to 0 at the rim, the mirror ball's
density is uniform (d(omega) = 4 dx dy) and the rim is the single direction -z: a pixel is valid
when any part of it lies inside the disk, its solid angle is what it covers of the disk, and a
rim pixel whose centre lies outside takes the direction of the nearest rim point. So the valid
pixels' solid angles sum to 4 pi and no energy is lost at the rim.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ._base import Projection, pixel_centres_uv
from ._disk import azimuth_unit, disk_solid_angles, disk_to_uv, pixels_touching_disk, uv_to_disk

__all__ = ["MirrorBall"]


class MirrorBall(Projection):
    """The mirror ball (sphere map), N x N: a mirrored sphere seen orthographically from +z.

    Registered as "mirrorball". Normal n = (x, y, sqrt(1 - r^2)), w = (2 n_z x, 2 n_z y,
    2 n_z^2 - 1), theta = 2 asin(r): centre +z, rim -z, image right +x. Valid inside the disk;
    d(omega) = 4 dx dy. The methods are `Projection`'s; see docs/conventions.md.
    """

    name = "mirrorball"
    aspect = 1.0

    def uv_to_direction(self, uv):
        x, y, r = uv_to_disk(uv)
        valid = r <= 1.0
        nz = np.sqrt(np.clip(1.0 - r * r, 0.0, 1.0))
        dirs = np.stack([2 * nz * x, 2 * nz * y, 2 * nz * nz - 1.0], axis=-1)
        dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
        return dirs, valid

    def direction_to_uv(self, dirs):
        dirs = np.asarray(dirs, dtype=np.float64)
        # |w + z| = sqrt(2 + 2 w_z); r = sin(theta / 2) with the azimuth of w.
        r = np.sqrt(np.clip((1.0 - dirs[..., 2]) * 0.5, 0.0, 1.0))
        c, s = azimuth_unit(dirs)
        return disk_to_uv(r * c, r * s)

    def solid_angles(self, height, width):
        # theta = 2 asin(r): d(omega) = sin(theta) d(theta) d(phi) = 4 r dr d(phi) = 4 dx dy,
        # integrated over the part of each pixel inside the disk.
        return _solid_angles(height, width).copy()

    def pixel_directions(self, height, width):
        uv = pixel_centres_uv(height, width)
        x, y, r = uv_to_disk(uv)
        shrink = np.minimum(1.0, 1.0 / np.maximum(r, 1e-300))
        dirs, _ = self.uv_to_direction(disk_to_uv(x * shrink, y * shrink))
        return dirs, _solid_angles(height, width) > 0


@lru_cache(maxsize=8)
def _solid_angles(height: int, width: int) -> np.ndarray:
    omega = disk_solid_angles(height, width, lambda r: np.full_like(r, 4.0),
                              valid=pixels_touching_disk(height, width))
    omega.setflags(write=False)
    return omega
