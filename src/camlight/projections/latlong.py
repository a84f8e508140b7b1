"""Lat-long (equirectangular) map, W x H = 2 : 1, seen from inside.

u = (j + 1/2) / W, v = (i + 1/2) / H; azimuth phi = 2 pi (u - 1/2), elevation e = pi (1/2 - v);
w = (-sin(phi) cos(e), sin(e), cos(phi) cos(e)). Image centre = +z, moving right turns toward -x,
top row = +y. Per-pixel solid angle (cos(pi i / H) - cos(pi (i + 1) / H)) 2 pi / W, exactly.
"""

from __future__ import annotations

import numpy as np

from ._base import Projection, bilinear_split

__all__ = ["LatLong"]


class LatLong(Projection):
    """The lat-long (equirectangular) map, W x H = 2 : 1, seen from inside.

    Registered as "latlong". phi = 2 pi (u - 1/2), elevation e = pi (1/2 - v);
    w = (-sin phi cos e, sin e, cos phi cos e): image centre +z, moving right turns toward -x,
    top row +y. Every pixel is valid; u wraps (`clamp_pixel` and `remap_pixels` wrap in x, with
    `remap_pad` = 2 wrapped columns). The methods are `Projection`'s; see docs/conventions.md.
    """

    name = "latlong"
    aspect = 2.0

    def uv_to_direction(self, uv):
        uv = np.asarray(uv, dtype=np.float64)
        phi = 2.0 * np.pi * (uv[..., 0] - 0.5)
        e = np.pi * (0.5 - uv[..., 1])
        ce = np.cos(e)
        dirs = np.stack([-np.sin(phi) * ce, np.sin(e), np.cos(phi) * ce], axis=-1)
        valid = (uv[..., 1] >= 0.0) & (uv[..., 1] <= 1.0)
        return dirs, valid

    def direction_to_uv(self, dirs):
        dirs = np.asarray(dirs, dtype=np.float64)
        phi = np.arctan2(-dirs[..., 0], dirs[..., 2])
        e = np.arcsin(np.clip(dirs[..., 1], -1.0, 1.0))
        return np.stack([phi / (2.0 * np.pi) + 0.5, 0.5 - e / np.pi], axis=-1)

    #: two wrapped columns each side: a bilinear tap at x in [-1/2, W - 1/2) reads them
    remap_pad = 2

    def remap_pixels(self, uv, height, width):
        x, y = super().remap_pixels(uv, height, width)
        return np.mod(x, width) + self.remap_pad, np.clip(y, 0, height - 1)

    def solid_angles(self, height, width):
        i = np.arange(height)
        rows = (np.cos(np.pi * i / height) - np.cos(np.pi * (i + 1) / height)) * 2.0 * np.pi / width
        return np.repeat(rows[:, None], width, axis=1)

    def clamp_pixel(self, x, y, height, width):
        x0, y0, fx, fy = bilinear_split(x, y)
        x1 = (x0 + 1) % width
        x0 = x0 % width
        y1 = np.clip(y0 + 1, 0, height - 1)
        y0 = np.clip(y0, 0, height - 1)
        return x0, x1, y0, y1, fx, fy
