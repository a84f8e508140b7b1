"""OpenCV's standard camera model (a pinhole with Brown-Conrady distortion), registered as
"opencv"."""

from __future__ import annotations

import math

import numpy as np

from ._radial import _UNDISTORT_STEPS, _coeffs, _monotone_radius
from .lens import LensModel, register_camera_model
from .pinhole import PinholeModel

__all__ = ["OpenCVModel"]


class OpenCVModel(LensModel):
    """OpenCV's standard camera model (``cv2.projectPoints``, ``cv2.calibrateCamera``): a
    pinhole followed by Brown-Conrady distortion, coefficients in OpenCV's order
    (k1, k2, p1, p2, k3).

    In OpenCV's camera frame (X right, Y down, Z forward; camlight's lens frame with y
    negated) a direction has the normalized coordinates a = X / Z, b = Y / Z, r^2 = a^2 + b^2:

        a_d = a (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 a b + p2 (r^2 + 2 a^2)
        b_d = b (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 b^2) + 2 p2 a b

    and the pixel (u, v) = (fx a_d + cx, fy b_d + cy); camlight's normalized coordinates are
    p = a_d / sx, q = -b_d / sy with sx = tan(gx / 2) = W / (2 fx). `unproject` inverts the
    distortion by Newton's method to float64 precision (``cv2.undistortPoints`` stops after
    a few fixed-point steps). Directions beyond the radius where r -> r_d stops increasing
    are not imaged (`project`'s in_front is False there).
    """

    name = "opencv"
    max_aperture = math.pi
    corners_bound_view = False  # tangential terms and strong pincushion bend the edges out
    n_coeffs = 5
    coeff_names = ("k1", "k2", "p1", "p2", "k3")

    def scale(self, fov_rad):
        return math.tan(fov_rad / 2)

    def aperture(self, scale):
        return 2 * math.atan(scale)

    @staticmethod
    def distort(a: np.ndarray, b: np.ndarray, coeffs: tuple[float, ...]
                ) -> tuple[np.ndarray, np.ndarray]:
        """(a_d, b_d) of normalized OpenCV coordinates (a, b) (the class docstring's formula).

        Parameters
        ----------
        a, b : (...) X / Z and Y / Z in OpenCV's camera frame (y down).
        coeffs : (k1, k2, p1, p2, k3); fewer are padded with zeros.

        Returns
        -------
        a_d, b_d : (...) float64 distorted normalized coordinates.
        """
        k1, k2, p1, p2, k3 = _coeffs(coeffs, 5)
        r2 = a * a + b * b
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        return (a * radial + 2 * p1 * a * b + p2 * (r2 + 2 * a * a),
                b * radial + p1 * (r2 + 2 * b * b) + 2 * p2 * a * b)

    @classmethod
    def undistort(cls, a_d: np.ndarray, b_d: np.ndarray, coeffs: tuple[float, ...]
                  ) -> tuple[np.ndarray, np.ndarray]:
        """`distort`'s inverse by Newton's method on the 2 x 2 Jacobian, to float64 precision
        inside the one-to-one radius.

        Parameters
        ----------
        a_d, b_d : (...) distorted normalized coordinates.
        coeffs : (k1, k2, p1, p2, k3).

        Returns
        -------
        a, b : (...) float64 undistorted normalized coordinates.
        """
        k1, k2, p1, p2, k3 = c = _coeffs(coeffs, 5)
        a_d = np.asarray(a_d, np.float64)
        b_d = np.asarray(b_d, np.float64)
        if not any(c):
            return a_d.copy(), b_d.copy()
        # start from the radial inverse's first-order guess, then Newton
        r2 = a_d * a_d + b_d * b_d
        start = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        start = np.where(start > 0.2, start, 1.0)
        a, b = a_d / start, b_d / start
        for _ in range(_UNDISTORT_STEPS):
            fa, fb = cls.distort(a, b, c)
            ea, eb = fa - a_d, fb - b_d
            r2 = a * a + b * b
            radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
            dr = k1 + r2 * (2 * k2 + 3 * k3 * r2)  # d radial / d r^2
            jaa = radial + 2 * a * a * dr + 2 * p1 * b + 6 * p2 * a
            jbb = radial + 2 * b * b * dr + 6 * p1 * b + 2 * p2 * a
            jab = 2 * a * b * dr + 2 * p1 * a + 2 * p2 * b
            det = jaa * jbb - jab * jab
            det = np.where(np.abs(det) > 1e-12, det, 1e-12)
            da = (jbb * ea - jab * eb) / det
            db = (jaa * eb - jab * ea) / det
            a, b = a - da, b - db
            if float(np.max(np.abs(da), initial=0.0)) < 1e-15 and \
                    float(np.max(np.abs(db), initial=0.0)) < 1e-15:
                break
        return a, b

    def unproject(self, p, q, sx, sy, coeffs=()):
        a, b = self.undistort(np.asarray(p) * sx, -np.asarray(q) * sy, coeffs)
        dirs = np.stack([a, -b, np.ones_like(a)], axis=-1)
        dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
        return dirs

    def project(self, x, y, z, sx, sy, coeffs=()):
        c = _coeffs(coeffs, 5)
        in_front = z > 1e-12
        zs = np.where(in_front, z, 1.0)
        a, b = x / zs, -y / zs
        if any(c):
            in_front = in_front & (np.hypot(a, b) < _monotone_radius("opencv", c))
        a_d, b_d = self.distort(a, b, c)
        return a_d / sx, -b_d / sy, in_front

    def apertures_from_diagonal(self, diagonal_rad, width, height):
        return PinholeModel.apertures_from_diagonal(self, diagonal_rad, width, height)


register_camera_model(OpenCVModel())
