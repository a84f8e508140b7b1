"""The equidistant lens model (the paper's artificial widening, section 6.4), registered as
"equidistant"."""

from __future__ import annotations

import math

import numpy as np

from .lens import LensModel, register_camera_model

__all__ = ["EquidistantModel"]


class EquidistantModel(LensModel):
    """The angle from the optical axis proportional to the distance from the image centre
    (the paper's widening, section 6.4): (alpha, beta) = (p gx / 2, q gy / 2),
    theta = |(alpha, beta)|; apertures up to 360 degrees."""

    name = "equidistant"
    max_aperture = 2 * math.pi
    max_inclusive = True

    def scale(self, fov_rad):
        return fov_rad / 2

    def aperture(self, scale):
        return 2 * scale

    def unproject(self, p, q, sx, sy, coeffs=()):
        alpha = p * sx
        beta = q * sy
        theta = np.hypot(alpha, beta)
        phi = np.arctan2(beta, alpha)
        s = np.sin(theta)
        return np.stack([s * np.cos(phi), s * np.sin(phi), np.cos(theta)], axis=-1)

    def project(self, x, y, z, sx, sy, coeffs=()):
        theta = np.arccos(np.clip(z, -1.0, 1.0))
        rho = np.hypot(x, y)
        safe = rho > 1e-300
        inv = np.where(safe, theta / np.where(safe, rho, 1.0), 0.0)
        return x * inv / sx, y * inv / sy, np.ones(np.shape(z), dtype=bool)

    def pixel_solid_angle(self, p, q, gx, gy, nx, ny, coeffs=()):
        alpha, beta = p * gx / 2, q * gy / 2
        theta = np.hypot(alpha, beta)
        return (gx / nx) * (gy / ny) * np.sinc(theta / math.pi)  # sin(theta) / theta

    def apertures_from_diagonal(self, diagonal_rad, width, height):
        half_diag = math.hypot(width, height) / 2
        return diagonal_rad * width / (2 * half_diag), diagonal_rad * height / (2 * half_diag)


register_camera_model(EquidistantModel())
