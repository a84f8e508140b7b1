"""Angular map (Debevec's light-probe format; the paper's virtual mirror ball, equation 1).

Pixel centre (x, y) = (2u - 1, 1 - 2v), r = sqrt(x^2 + y^2) <= 1 valid; theta = pi r is the angle
from +z, phi = atan2(y, x):  w = (sin theta cos phi, sin theta sin phi, cos theta).
Centre = +z (toward the user), rim = -z (behind the display), image right = +x.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ._base import Projection
from ._disk import azimuth_unit, disk_solid_angles, disk_to_uv, uv_to_disk

__all__ = ["Angular"]


class Angular(Projection):
    """The angular map, N x N: centre +z, rim -z, image right +x, up +y; theta = pi r.

    Registered as "angular". Valid inside the inscribed disk r <= 1; solid angles
    pi sin(pi r) / r dx dy per pixel, integrated with 8 x 8 sub-samples (0 outside the disk).
    The methods are `Projection`'s; see the module docstring and docs/conventions.md.
    """

    name = "angular"
    aspect = 1.0

    def uv_to_direction(self, uv):
        x, y, r = uv_to_disk(uv)
        valid = r <= 1.0
        theta = np.pi * np.minimum(r, 1.0)
        safe = r > 0
        inv = np.where(safe, 1.0 / np.where(safe, r, 1.0), 0.0)
        cos_phi = np.where(safe, x * inv, 1.0)
        sin_phi = y * inv
        s = np.sin(theta)
        dirs = np.stack([s * cos_phi, s * sin_phi, np.cos(theta)], axis=-1)
        return dirs, valid

    def direction_to_uv(self, dirs):
        dirs = np.asarray(dirs, dtype=np.float64)
        r = np.arccos(np.clip(dirs[..., 2], -1.0, 1.0)) / np.pi
        c, s = azimuth_unit(dirs)
        return disk_to_uv(r * c, r * s)

    def solid_angles(self, height, width):
        return _solid_angles(height, width).copy()


#: maps at least this large get their solid angles through `solid_angle_store` when one is set
_PERSIST_PIXELS = 256 * 256

#: None, or store(height, width, build) -> the (H, W) solid angles, build() when not stored: the
#: disk cache's, set by camlight.filtering.fast (this layer does no file I/O)
solid_angle_store = None


@lru_cache(maxsize=8)
def _solid_angles(height: int, width: int) -> np.ndarray:
    # d(omega) = sin(theta) d(theta) d(phi) with theta = pi r, and dx dy = r dr d(phi):
    # d(omega) = pi sin(pi r) / r dx dy  (-> pi^2 at the centre, 0 at the rim).
    def build() -> np.ndarray:
        return disk_solid_angles(height, width, lambda r: np.pi * np.sinc(r) * np.pi)

    store = solid_angle_store
    omega = store(height, width, build) if store is not None and \
        height * width >= _PERSIST_PIXELS else build()
    omega.setflags(write=False)
    return omega
