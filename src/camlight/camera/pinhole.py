"""The pinhole (rectilinear) lens model, registered as "pinhole"."""

from __future__ import annotations

import math

import numpy as np

from .lens import LensModel, register_camera_model

__all__ = ["PinholeModel"]


class PinholeModel(LensModel):
    """Rectilinear: (a, b) = (p tan(gx / 2), q tan(gy / 2)), w = normalize(a, b, 1); apertures
    below 180 degrees."""

    name = "pinhole"
    max_aperture = math.pi
    corners_bound_view = True

    def scale(self, fov_rad):
        return math.tan(fov_rad / 2)

    def aperture(self, scale):
        return 2 * math.atan(scale)

    def unproject(self, p, q, sx, sy, coeffs=()):
        a = p * sx
        b = q * sy
        dirs = np.stack([a, b, np.ones_like(a)], axis=-1)
        dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
        return dirs

    def project(self, x, y, z, sx, sy, coeffs=()):
        in_front = z > 1e-12
        zs = np.where(in_front, z, 1.0)
        return x / zs / sx, y / zs / sy, in_front

    def pixel_solid_angle(self, p, q, gx, gy, nx, ny, coeffs=()):
        tx, ty = math.tan(gx / 2), math.tan(gy / 2)
        a, b = p * tx, q * ty
        return (2 * tx / nx) * (2 * ty / ny) / (1 + a * a + b * b) ** 1.5

    def apertures_from_diagonal(self, diagonal_rad, width, height):
        half_diag = math.hypot(width, height) / 2
        t = math.tan(diagonal_rad / 2) / half_diag
        return 2 * math.atan(t * width / 2), 2 * math.atan(t * height / 2)


register_camera_model(PinholeModel())
