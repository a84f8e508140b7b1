"""OpenCV's fisheye camera model (an equidistant lens with a polynomial in the angle),
registered as "fisheye"."""

from __future__ import annotations

import math

import numpy as np

from ._radial import _UNDISTORT_STEPS, _coeffs, _monotone_radius
from .equidistant import EquidistantModel
from .lens import LensModel, register_camera_model

__all__ = ["FisheyeModel"]


class FisheyeModel(LensModel):
    """OpenCV's fisheye model (``cv2.fisheye``, Kannala-Brandt): the angle theta from the optical
    axis is distorted by an odd polynomial, coefficients (k1, k2, k3, k4):

        theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
        (a_d, b_d) = theta_d (cos phi, sin phi)

    with phi the azimuth in OpenCV's camera frame (y down), and the pixel (u, v) =
    (fx a_d + cx, fy b_d + cy) (no skew). With zero coefficients it is the equidistant lens:
    sx = gx / 2 = W / (2 fx). `unproject` solves theta_d(theta) by Newton's method; up to 180
    degrees off the axis (``cv2.fisheye`` itself, through atan(r), stops at 90).
    """

    name = "fisheye"
    max_aperture = 2 * math.pi
    max_inclusive = True
    n_coeffs = 4
    coeff_names = ("k1", "k2", "k3", "k4")

    def scale(self, fov_rad):
        return fov_rad / 2

    def aperture(self, scale):
        return 2 * scale

    @staticmethod
    def distort_angle(theta: np.ndarray, coeffs: tuple[float, ...]) -> np.ndarray:
        """theta_d of angles theta (radians) off the axis (the class docstring's polynomial).

        Parameters
        ----------
        theta : (...) radians.
        coeffs : (k1, k2, k3, k4); fewer are padded with zeros.

        Returns
        -------
        numpy.ndarray : (...) float64 theta_d.
        """
        k1, k2, k3, k4 = _coeffs(coeffs, 4)
        t2 = theta * theta
        return theta * (1 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))))

    @classmethod
    def undistort_angle(cls, theta_d: np.ndarray, coeffs: tuple[float, ...]) -> np.ndarray:
        """`distort_angle`'s inverse by Newton's method (float64 precision).

        Parameters
        ----------
        theta_d : (...) distorted angles.
        coeffs : (k1, k2, k3, k4).

        Returns
        -------
        numpy.ndarray : (...) float64 theta.
        """
        k1, k2, k3, k4 = c = _coeffs(coeffs, 4)
        theta_d = np.asarray(theta_d, np.float64)
        if not any(c):
            return theta_d.copy()
        theta = theta_d.copy()
        for _ in range(_UNDISTORT_STEPS):
            t2 = theta * theta
            f = cls.distort_angle(theta, c) - theta_d
            df = 1 + t2 * (3 * k1 + t2 * (5 * k2 + t2 * (7 * k3 + 9 * k4 * t2)))
            step = f / np.where(np.abs(df) > 1e-12, df, 1e-12)
            theta = theta - step
            if float(np.max(np.abs(step), initial=0.0)) < 1e-15:
                break
        return theta

    def unproject(self, p, q, sx, sy, coeffs=()):
        a_d = np.asarray(p, np.float64) * sx
        b_d = -np.asarray(q, np.float64) * sy
        theta_d = np.hypot(a_d, b_d)
        theta = self.undistort_angle(theta_d, coeffs)
        phi = np.arctan2(b_d, a_d)
        s = np.sin(theta)
        return np.stack([s * np.cos(phi), -s * np.sin(phi), np.cos(theta)], axis=-1)

    def project(self, x, y, z, sx, sy, coeffs=()):
        c = _coeffs(coeffs, 4)
        theta = np.arccos(np.clip(z, -1.0, 1.0))
        rho = np.hypot(x, y)
        safe = rho > 1e-300
        theta_d = self.distort_angle(theta, c)
        inv = np.where(safe, theta_d / np.where(safe, rho, 1.0), 0.0)
        in_front = theta <= _monotone_radius("fisheye", c) if any(c) \
            else np.ones(np.shape(z), dtype=bool)
        return x * inv / sx, y * inv / sy, in_front

    def apertures_from_diagonal(self, diagonal_rad, width, height):
        return EquidistantModel.apertures_from_diagonal(self, diagonal_rad, width, height)


register_camera_model(FisheyeModel())
