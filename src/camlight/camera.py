"""Camera models: pixel <-> direction for a webcam on the display (docs/conventions.md).

The webcam looks along +z (toward the user). Raw frames: the image column grows toward world -x;
mirrored ("selfie") frames: toward +x. Rows grow toward -y.

Pinhole, pixel (u, v) = (col, row) of a W x H frame, full apertures gx, gy:
    a = (2 (u + 1/2) / W - 1) tan(gx / 2),  b = (1 - 2 (v + 1/2) / H) tan(gy / 2),
    w_camera = normalize(-a, b, 1) raw, normalize(a, b, 1) mirrored.
Equidistant (the paper's artificial widening, section 6.4, valid up to 360 degrees):
    alpha = (2 (u + 1/2) / W - 1) gx / 2,  beta = (1 - 2 (v + 1/2) / H) gy / 2,
    theta = sqrt(alpha^2 + beta^2), phi = atan2(beta, alpha),
    w_camera = (sin theta cos phi, sin theta sin phi, cos theta), x negated for raw frames.
Widening by a factor w multiplies gx and gy by w. An orientation (yaw, pitch, roll) turns the
camera frame into the world frame: world_from_camera = R_y(yaw) R_x(-pitch) R_z(roll), so a
positive yaw turns the optical axis toward +x and a positive pitch turns it up.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ._checks import as_directions, choose
from .errors import UsageError

__all__ = ["CAMERA_MODELS", "Camera", "CameraModel", "EquidistantModel", "FisheyeModel",
           "LensModel", "OpenCVModel", "PinholeModel", "apertures_from_diagonal", "parse_fov",
           "register_camera_model"]

CameraModel = Literal["pinhole", "equidistant", "opencv", "fisheye"]


class LensModel:
    """A camera model: how normalized image coordinates (p, q) in [-1, 1] (p to the image
    right, q up) map to directions in the camera frame (x the image right, y up, z the optical
    axis) and back, for full apertures (gx, gy) in radians. Register one with
    :func:`register_camera_model`; `Camera.model` names it.

    A model gives `scale(fov)`, the half extent of the image in its own plane (tan(fov / 2)
    for a pinhole, fov / 2 for an equidistant lens); `unproject(p, q, sx, sy)` and
    `project(x, y, z, sx, sy) -> (p, q, in_front)` with sx, sy the scales of both apertures;
    `aperture(scale)` inverts `scale`. A model with distortion coefficients (`n_coeffs` > 0,
    `coeff_names` in their order) takes them as `coeffs` in each of these; the others ignore
    `coeffs`.
    """

    name: str = ""
    #: the largest full aperture the model can represent, radians (exclusive for a pinhole)
    max_aperture: float = math.pi
    #: whether an aperture may equal `max_aperture`
    max_inclusive: bool = False
    #: whether every direction the frame sees lies within the cone of its corners' directions
    #: about the optical axis (a pinhole: less than a hemisphere, widest at the corners); False
    #: (the safe default) for a lens that may see a hemisphere or more
    corners_bound_view: bool = False
    #: how many distortion coefficients `Camera.distortion` holds for this model (0: none)
    n_coeffs: int = 0
    #: their names, in the order `Camera.distortion` and OpenCV hold them
    coeff_names: tuple[str, ...] = ()

    def aperture(self, scale: float) -> float:
        """The full aperture (radians) whose `scale` is `scale` (`scale`'s inverse).

        Parameters
        ----------
        scale : a half extent of the image in the model's own plane (> 0).

        Returns
        -------
        float : the full aperture, radians: 2 atan(s) for a pinhole, 2 s for an equidistant
            lens.
        """
        raise NotImplementedError

    def scale(self, fov_rad: float) -> float:
        """The half extent of the image in the model's own plane for a full aperture.

        Parameters
        ----------
        fov_rad : a full aperture (horizontal or vertical, widening applied), radians.

        Returns
        -------
        float : s with p = 1 at the image edge: tan(fov / 2) for a pinhole (tangent-plane
            units), fov / 2 for an equidistant lens (radians off the axis).
        """
        raise NotImplementedError

    def unproject(self, p: np.ndarray, q: np.ndarray, sx: float, sy: float,
                  coeffs: tuple[float, ...] = ()) -> np.ndarray:
        """Directions in the camera frame of normalized image coordinates.

        Parameters
        ----------
        p, q : (...) normalized image coordinates, p in [-1, 1] left to right, q in [-1, 1]
            bottom to top (outside [-1, 1] extends the frame), about the principal point.
        sx, sy : `scale` of the full horizontal and vertical apertures.
        coeffs : the model's distortion coefficients (`coeff_names`), or () for none.

        Returns
        -------
        numpy.ndarray : (..., 3) float64 unit directions in the lens's camera frame: x toward
            the image right, y up, z along the optical axis. (`Camera` negates x for a raw
            feed, whose image right is world -x.)
        """
        raise NotImplementedError

    def project(self, x: np.ndarray, y: np.ndarray, z: np.ndarray, sx: float, sy: float,
                coeffs: tuple[float, ...] = ()) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Normalized image coordinates of unit camera-frame directions (`unproject`'s inverse).

        Parameters
        ----------
        x, y, z : (...) components of unit directions in the lens's camera frame (x toward the
            image right, y up, z along the optical axis).
        sx, sy : `scale` of the full horizontal and vertical apertures.
        coeffs : the model's distortion coefficients (`coeff_names`), or () for none.

        Returns
        -------
        p, q : (...) float64 normalized image coordinates (|p|, |q| <= 1 inside the frame).
        in_front : (...) bool, whether the model can image the direction at all (a pinhole:
            z > 0, p and q meaningless otherwise; an equidistant lens: always True; a
            distorting lens: also within the radius up to which its distortion is one to one).
        """
        raise NotImplementedError

    def pixel_solid_angle(self, p: np.ndarray, q: np.ndarray, gx: float, gy: float,
                          nx: int, ny: int, coeffs: tuple[float, ...] = ()) -> np.ndarray:
        """Solid angle (steradians) of the cells of an nx x ny grid over the frame at their
        centres (p, q): the cell's area in the image plane times the model's Jacobian there.

        This default differentiates `unproject` numerically (central differences); the
        pinhole and equidistant models give it in closed form.

        Parameters
        ----------
        p, q : (...) normalized image coordinates of the cell centres, in [-1, 1].
        gx, gy : full horizontal and vertical apertures (widening applied), radians.
        nx, ny : the grid's cells across and down (the frame's width and height in pixels
            for one cell per pixel).
        coeffs : the model's distortion coefficients, or () for none.

        Returns
        -------
        numpy.ndarray : (...) float64 steradians per cell (a first-order value at the centre).
        """
        sx, sy = self.scale(gx), self.scale(gy)
        p = np.asarray(p, np.float64)
        q = np.asarray(q, np.float64)
        h = 1e-5
        dp = (self.unproject(p + h, q, sx, sy, coeffs)
              - self.unproject(p - h, q, sx, sy, coeffs)) / (2 * h)
        dq = (self.unproject(p, q + h, sx, sy, coeffs)
              - self.unproject(p, q - h, sx, sy, coeffs)) / (2 * h)
        return np.linalg.norm(np.cross(dp, dq), axis=-1) * (2.0 / nx) * (2.0 / ny)

    def apertures_from_diagonal(self, diagonal_rad: float, width: int, height: int
                                ) -> tuple[float, float]:
        """The full apertures of a frame whose full diagonal aperture is `diagonal_rad`
        (square pixels); the public entry is :func:`apertures_from_diagonal`, which checks.

        Parameters
        ----------
        diagonal_rad : the full diagonal aperture, radians.
        width, height : the frame's size in pixels (only their ratio matters).

        Returns
        -------
        fov_x_rad, fov_y_rad : the full horizontal and vertical apertures, radians.
        """
        raise NotImplementedError


#: camera models by name (`Camera.model`); camlight's are below
CAMERA_MODELS: dict[str, LensModel] = {}


def register_camera_model(model: LensModel) -> LensModel:
    """Register a `LensModel` instance under its `name`, replacing any model of that name.

    Parameters
    ----------
    model : the instance; its `name` is what `Camera.model` and the commands' camera flag
        ``--projection`` take.

    Returns
    -------
    LensModel : `model` itself (so that registering can wrap the construction).

    Raises
    ------
    ValueError : `model` has an empty `name`.
    """
    if not model.name:
        raise ValueError(f"{type(model).__name__} has no name")
    CAMERA_MODELS[model.name] = model
    return model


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


register_camera_model(PinholeModel())
register_camera_model(EquidistantModel())


#: Newton steps of the undistortion (each converges quadratically; 30 is never reached inside
#: the one-to-one radius, where |x_k+1 - x_k| falls below 1e-15 in about 5)
_UNDISTORT_STEPS = 30


def _coeffs(coeffs, n: int) -> tuple[float, ...]:
    c = tuple(float(v) for v in coeffs)
    return c + (0.0,) * (n - len(c)) if len(c) < n else c[:n]


@functools.lru_cache(maxsize=64)
def _monotone_radius(kind: str, coeffs: tuple[float, ...]) -> float:
    """The radius (tangent-plane units for "opencv", radians for "fisheye") up to which the
    radial distortion r -> r_d is increasing (one to one), at most 1e3 / pi."""
    top = 1e3 if kind == "opencv" else math.pi
    r = np.linspace(0.0, top, 200001) if kind == "opencv" else np.linspace(0.0, top, 20001)
    if kind == "opencv":
        k1, k2, _, _, k3 = coeffs
        r2 = r * r
        slope = 1 + 3 * k1 * r2 + 5 * k2 * r2 * r2 + 7 * k3 * r2 * r2 * r2
    else:
        k1, k2, k3, k4 = coeffs
        t2 = r * r
        slope = 1 + 3 * k1 * t2 + 5 * k2 * t2 ** 2 + 7 * k3 * t2 ** 3 + 9 * k4 * t2 ** 4
    bad = np.flatnonzero(slope <= 0)
    return float(r[bad[0]]) if bad.size else top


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


register_camera_model(OpenCVModel())
register_camera_model(FisheyeModel())


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=np.float64)


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=np.float64)


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=np.float64)


def parse_fov(text: str) -> tuple[float, float]:
    """'62x48' -> (62.0, 48.0) degrees, horizontal x vertical full apertures.

    A single number is refused: webcam sheets often give a diagonal field of view, and taking it
    for both apertures would quietly light the object from wrong directions.

    Parameters
    ----------
    text : "HxV" in degrees, the separator ``x``, ``X`` or ``*`` (the ``--fov`` flag's form).
        The values are not range-checked here; `Camera` checks them against its model.

    Returns
    -------
    fov_x_deg, fov_y_deg : the horizontal and vertical full apertures, degrees.

    Raises
    ------
    UsageError : not two numbers (``param="fov"``).
    """
    parts = text.lower().replace("*", "x").split("x")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise UsageError(f"expected DEGxDEG such as 62x48, got {text!r}", param="fov") from None
    if len(values) == 1:
        raise UsageError(f"give the horizontal and vertical apertures, HxV such as 62x48 "
                         f"(got {text!r}; a webcam's single figure is often its diagonal)",
                         param="fov")
    if len(values) != 2:
        raise UsageError(f"expected DEGxDEG such as 62x48, got {text!r}", param="fov")
    return values[0], values[1]


def apertures_from_diagonal(diagonal_rad: float, width: int, height: int,
                            model: str = "pinhole") -> tuple[float, float]:
    """The full horizontal and vertical apertures (radians) of a camera whose full diagonal
    aperture is `diagonal_rad`, for a `width` x `height` frame (square pixels).

    Parameters
    ----------
    diagonal_rad : the full diagonal aperture, radians, in (0, the model's `max_aperture`).
    width, height : the frame's size in pixels, each >= 1.
    model : a registered camera model's name (`CAMERA_MODELS`), "pinhole" by default.

    Returns
    -------
    fov_x_rad, fov_y_rad : the full horizontal and vertical apertures, radians (for `Camera`'s
        ``fov_x_rad`` and ``fov_y_rad``).

    Raises
    ------
    UsageError : an unknown model, an aperture out of range or a frame smaller than 1 x 1.

    Notes
    -----
    With the half-diagonal c = sqrt(w^2 + h^2) / 2 in pixels: a pinhole (rectilinear) camera
    has tan(fov_x / 2) = (w / 2c) tan(d / 2); an equidistant one, angle proportional to the
    distance from the centre, has fov_x = (w / 2c) d; the same with h for fov_y.

    Examples
    --------
    >>> [round(math.degrees(a), 1) for a in apertures_from_diagonal(math.radians(78), 16, 9)]
    [70.4, 43.3]
    """
    lens = CAMERA_MODELS[choose(model, CAMERA_MODELS, "camera model")]
    if not (math.isfinite(diagonal_rad) and 0 < diagonal_rad < lens.max_aperture):
        limit = round(math.degrees(lens.max_aperture))
        raise UsageError(f"expected an aperture in (0, {lens.max_aperture:.4g}) radians "
                         f"(0 to {limit} degrees) for a {model} camera, got {diagonal_rad:g}",
                         param="diagonal_rad")
    if width < 1 or height < 1:
        raise UsageError(f"expected a frame size >= 1x1, got {width}x{height}")
    return lens.apertures_from_diagonal(diagonal_rad, width, height)


@dataclass(frozen=True)
class Camera:
    """A webcam: resolution, apertures (radians, full angles), model, feed and orientation.

    Parameters
    ----------
    width, height : frame size in pixels.
    fov_x_rad, fov_y_rad : full apertures before widening, radians.
    model : a registered camera model's name (`CAMERA_MODELS`): "pinhole" or "equidistant".
    mirrored : True for a selfie feed (column grows toward +x).
    widen : factor applied to both apertures (paper section 6.4).
    yaw_rad, pitch_rad, roll_rad : orientation of the camera in the world.
    principal : (cx, cy), the principal point in pixels, OpenCV's convention (the top-left
        pixel's centre is (0, 0), x to the right, y down), or None for the frame's centre
        ((W - 1) / 2, (H - 1) / 2).
    distortion : the model's distortion coefficients (`LensModel.coeff_names`: k1, k2, p1, p2,
        k3 for "opencv", k1..k4 for "fisheye"), or () for none.

    Notes
    -----
    The focal lengths in pixels follow from the apertures: fx = (W / 2) / s(gx),
    fy = (H / 2) / s(gy) with s the model's `scale` (tan(g / 2) for "pinhole" and "opencv",
    g / 2 for "equidistant" and "fisheye"); `from_intrinsics` goes the other way. The apertures
    of a distorting lens are those of its undistorted model (they fix fx and fy);
    `apertures_seen` gives the angles its frame really spans.
    """

    width: int
    height: int
    fov_x_rad: float
    fov_y_rad: float
    model: CameraModel = "pinhole"
    mirrored: bool = False
    widen: float = 1.0
    yaw_rad: float = 0.0
    pitch_rad: float = 0.0
    roll_rad: float = 0.0
    principal: tuple[float, float] | None = None
    distortion: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        choose(self.model, CAMERA_MODELS, "camera model")
        self._check_intrinsics()
        if self.width < 2 or self.height < 2:
            raise UsageError(f"a camera needs at least 2x2 pixels, got {self.width}x{self.height}")
        if not (math.isfinite(self.widen) and self.widen > 0):
            raise UsageError(f"widen must be a positive number, got {self.widen}")
        for name in ("yaw_rad", "pitch_rad", "roll_rad"):
            angle = getattr(self, name)
            if not (isinstance(angle, (int, float, np.number)) and math.isfinite(angle)):
                raise UsageError(f"{name.split('_')[0]}: expected a finite angle, got {angle!r}")
        lens = self.lens
        limit = lens.max_aperture
        bound = (f"at most {math.degrees(limit):.0f}" if lens.max_inclusive
                 else f"less than {math.degrees(limit):.0f}")
        for name, fov in (("horizontal", self.fov_x_rad), ("vertical", self.fov_y_rad)):
            eff = fov * self.widen
            if not (math.isfinite(fov) and 0 < eff < limit + (1e-12 if lens.max_inclusive
                                                             else 0)):
                raise UsageError(
                    f"{name} field of view {math.degrees(eff):.4g} deg is impossible for a "
                    f"{self.model} camera: expected more than 0 and {bound} deg"
                )

    def _check_intrinsics(self) -> None:
        lens = CAMERA_MODELS[self.model]
        try:
            coeffs = tuple(float(v) for v in self.distortion)
        except (TypeError, ValueError):
            raise UsageError(f"distortion: expected numbers, got {self.distortion!r}",
                             param="distortion") from None
        if not all(math.isfinite(v) for v in coeffs):
            raise UsageError(f"distortion: expected finite coefficients, got {coeffs}",
                             param="distortion")
        if lens.n_coeffs == 0 and any(coeffs):
            raise UsageError(f"a camera of model {self.model!r} has no distortion coefficients "
                             f"(got {len(coeffs)}); use model 'opencv' or 'fisheye'",
                             param="distortion")
        if lens.n_coeffs and coeffs and len(coeffs) != lens.n_coeffs:
            raise UsageError(f"a camera of model {self.model!r} takes {lens.n_coeffs} "
                             f"distortion coefficients ({', '.join(lens.coeff_names)}), got "
                             f"{len(coeffs)}",
                             param="distortion")
        object.__setattr__(self, "distortion", coeffs if any(coeffs) else ())
        if self.principal is not None:
            try:
                cx, cy = (float(v) for v in self.principal)
            except (TypeError, ValueError):
                raise UsageError(f"principal: expected (cx, cy) in pixels, got "
                                 f"{self.principal!r}", param="principal") from None
            if not (math.isfinite(cx) and math.isfinite(cy) and -0.5 <= cx <= self.width - 0.5
                    and -0.5 <= cy <= self.height - 0.5):
                raise UsageError(f"principal: expected a point inside the {self.width}x"
                                 f"{self.height} frame, got ({cx:g}, {cy:g})", param="principal")
            object.__setattr__(self, "principal", (cx, cy))

    @classmethod
    def from_intrinsics(cls, width: int, height: int, fx: float, fy: float, cx: float,
                        cy: float, *, model: str = "opencv",
                        distortion: tuple[float, ...] = (), **kwargs) -> "Camera":
        """A camera from OpenCV's intrinsics: focal lengths and principal point in pixels.

        Parameters
        ----------
        width, height : frame size in pixels.
        fx, fy : focal lengths in pixels (> 0), OpenCV's camera matrix [[fx, 0, cx],
            [0, fy, cy], [0, 0, 1]].
        cx, cy : the principal point in pixels (OpenCV's convention: the top-left pixel's
            centre is (0, 0)).
        model : a registered camera model ("opencv" by default; "fisheye" for cv2.fisheye's).
        distortion : its coefficients in OpenCV's order (k1, k2, p1, p2, k3 / k1..k4).
        **kwargs : the other `Camera` fields (``mirrored``, orientation).

        Returns
        -------
        Camera : with fov_x_rad = aperture(W / (2 fx)), fov_y_rad = aperture(H / (2 fy)).

        Raises
        ------
        UsageError : a focal length that is not a positive number, or an impossible camera.

        Examples
        --------
        >>> cam = Camera.from_intrinsics(640, 480, 500.0, 500.0, 319.5, 239.5, model="pinhole")
        >>> round(math.degrees(cam.fov_x_rad), 3), cam.principal
        (65.238, (319.5, 239.5))
        """
        lens = CAMERA_MODELS[choose(model, CAMERA_MODELS, "camera model")]
        for name, f in (("fx", fx), ("fy", fy)):
            if not (isinstance(f, (int, float, np.number)) and math.isfinite(f) and f > 0):
                raise UsageError(f"expected a focal length > 0 pixels, got {f!r}", param=name)
        return cls(int(width), int(height), lens.aperture(width / (2.0 * fx)),
                   lens.aperture(height / (2.0 * fy)), model=model,
                   principal=(float(cx), float(cy)), distortion=tuple(distortion), **kwargs)

    @property
    def fx(self) -> float:
        """The horizontal focal length in pixels, (W / 2) / scale(fov_x_eff)."""
        return self.width / 2.0 / self.image_scales[0]

    @property
    def fy(self) -> float:
        """The vertical focal length in pixels, (H / 2) / scale(fov_y_eff)."""
        return self.height / 2.0 / self.image_scales[1]

    @property
    def cx(self) -> float:
        """The principal point's column in pixels (OpenCV's x; the frame's centre by default)."""
        return self.principal[0] if self.principal is not None else (self.width - 1) / 2.0

    @property
    def cy(self) -> float:
        """The principal point's row in pixels (OpenCV's y; the frame's centre by default)."""
        return self.principal[1] if self.principal is not None else (self.height - 1) / 2.0

    @property
    def intrinsic_matrix(self) -> np.ndarray:
        """(3, 3) float64 OpenCV camera matrix K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], of
        the frame as delivered (a mirrored feed's own image coordinates)."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def distortion_coefficients(self) -> tuple[float, ...]:
        """The distortion in the model's full OpenCV order (`LensModel.coeff_names`), zeros
        where none is set: 5 for "opencv", 4 for "fisheye", () for the others."""
        n = self.lens.n_coeffs
        return self.distortion if self.distortion else (0.0,) * n

    @property
    def _coeff_args(self) -> tuple:
        """The lens calls' trailing `coeffs` argument: none for a model without coefficients
        (so a model registered with the older four-argument signature keeps working)."""
        return (self.distortion,) if self.lens.n_coeffs else ()

    def apertures_seen(self) -> tuple[float, float, float]:
        """The angles the frame really spans (through the distortion), radians: between the
        left and right edges along the principal point's row, the top and bottom edges along
        its column, and the top-left and bottom-right corners.

        Returns
        -------
        fov_x_rad, fov_y_rad, fov_diagonal_rad : float each; for an undistorted camera with a
            centred principal point the first two are `fov_x_eff` and `fov_y_eff`.
        """
        w, h = self.width - 0.5, self.height - 0.5
        rows = np.array([self.cy, self.cy, -0.5, h, -0.5, h])
        cols = np.array([-0.5, w, self.cx, self.cx, -0.5, w])
        d = self.pixel_to_direction(rows, cols)

        def angle(i: int) -> float:
            return math.acos(float(np.clip(d[i] @ d[i + 1], -1.0, 1.0)))
        return angle(0), angle(2), angle(4)

    @classmethod
    def from_degrees(cls, width: int, height: int, fov_x_deg: float, fov_y_deg: float, *,
                     yaw_deg: float = 0.0, pitch_deg: float = 0.0, roll_deg: float = 0.0,
                     **kwargs) -> "Camera":
        """Build a camera from apertures and orientation in degrees (command-line units).

        Parameters
        ----------
        width, height : frame size in pixels (made whole numbers).
        fov_x_deg, fov_y_deg : full horizontal and vertical apertures before widening, degrees.
        yaw_deg, pitch_deg, roll_deg : the orientation in degrees (see `world_from_camera`):
            positive yaw turns the optical axis toward world +x, positive pitch turns it up.
        **kwargs : the other `Camera` fields (``model``, ``mirrored``, ``widen``).

        Returns
        -------
        Camera : the same camera with every angle held in radians.

        Examples
        --------
        >>> cam = Camera.from_degrees(800, 600, 62, 48, yaw_deg=90)
        >>> round(cam.fov_x_rad, 4), round(cam.yaw_rad, 4)
        (1.0821, 1.5708)
        """
        return cls(int(width), int(height), math.radians(fov_x_deg), math.radians(fov_y_deg),
                   yaw_rad=math.radians(yaw_deg), pitch_rad=math.radians(pitch_deg),
                   roll_rad=math.radians(roll_deg), **kwargs)

    @property
    def fov_x_eff(self) -> float:
        """The full horizontal aperture with widening applied, radians: fov_x_rad * widen."""
        return self.fov_x_rad * self.widen

    @property
    def fov_y_eff(self) -> float:
        """The full vertical aperture with widening applied, radians: fov_y_rad * widen."""
        return self.fov_y_rad * self.widen

    @property
    def lens(self) -> LensModel:
        """The registered camera model `model` names (`CAMERA_MODELS`)."""
        return CAMERA_MODELS[self.model]

    @property
    def image_scales(self) -> tuple[float, float]:
        """(sx, sy): the lens model's half extents of the image for both apertures."""
        lens = self.lens
        return lens.scale(self.fov_x_eff), lens.scale(self.fov_y_eff)

    @property
    def world_from_camera(self) -> np.ndarray:
        """(3, 3) float64 rotation taking camera-frame directions to the world frame:
        R_y(yaw) R_x(-pitch) R_z(roll), all right-handed. The camera frame is the world frame
        of an unturned camera (optical axis +z toward the viewer, +y up); a positive yaw turns
        the axis toward world +x, a positive pitch turns it up (toward +y)."""
        return _rot_y(self.yaw_rad) @ _rot_x(-self.pitch_rad) @ _rot_z(self.roll_rad)

    def with_size(self, width: int, height: int) -> "Camera":
        """The same camera (apertures, model, feed, orientation) at another frame size.

        Parameters
        ----------
        width, height : the new frame size in pixels (made whole numbers). The apertures and
            the distortion are kept and the principal point scaled with the frame, so a frame
            resized with another aspect ratio changes the pixels' shape.

        Returns
        -------
        Camera : a new camera; this one is unchanged (frozen).
        """
        from dataclasses import replace
        width, height = int(width), int(height)
        principal = None
        if self.principal is not None:
            principal = ((self.principal[0] + 0.5) * width / self.width - 0.5,
                         (self.principal[1] + 0.5) * height / self.height - 0.5)
        return replace(self, width=width, height=height, principal=principal)

    def check_frames(self, width: int, height: int, what: str = "the camera") -> "Camera":
        """This camera, if its frames are `width` x `height`; else a one-line error.

        A calibration holds for the resolution it was made at: another mode of the same
        webcam is often a crop, whose intrinsics are not a scaled copy.

        Parameters
        ----------
        width, height : the size of the frames the camera is used on.
        what : how the error names the camera (a file's path).

        Returns
        -------
        Camera : `self`.

        Raises
        ------
        UsageError : the sizes differ (``param="camera_file"``).
        """
        if (int(width), int(height)) != (self.width, self.height):
            raise UsageError(f"{what} is for {self.width}x{self.height} frames, these are "
                             f"{int(width)}x{int(height)}: calibrate at the resolution in use "
                             "(or ask the camera for that one)", param="camera_file")
        return self

    def to_dict(self) -> dict:
        """The camera as JSON-ready settings, angles in degrees (the command line's units).

        Returns
        -------
        dict : keys width, height, fov_x_deg, fov_y_deg (before widening), model, mirrored,
            widen, yaw_deg, pitch_deg, roll_deg, and where set principal_px ([cx, cy]) and
            distortion (the model's coefficients in OpenCV's order); `from_dict` rebuilds it
            (to rounding).
        """
        d = {
            "width": self.width, "height": self.height,
            "fov_x_deg": math.degrees(self.fov_x_rad), "fov_y_deg": math.degrees(self.fov_y_rad),
            "model": self.model, "mirrored": self.mirrored, "widen": self.widen,
            "yaw_deg": math.degrees(self.yaw_rad), "pitch_deg": math.degrees(self.pitch_rad),
            "roll_deg": math.degrees(self.roll_rad),
        }
        if self.principal is not None:
            d["principal_px"] = list(self.principal)
        if self.distortion:
            d["distortion"] = list(self.distortion)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Camera":
        """The camera `to_dict` describes, as a file stored it (estimate.json, ROOM.json).

        Parameters
        ----------
        d : width, height, fov_x_deg, fov_y_deg (required); model (default pinhole),
            mirrored, widen, yaw_deg, pitch_deg, roll_deg (default 0 / False / 1),
            principal_px and distortion (default: centred, none).

        Returns
        -------
        Camera

        Raises
        ------
        KeyError, TypeError, ValueError
            Where a required key is missing or a value is not a number (a `CamlightError`,
            itself a ValueError, where the camera is impossible).
        """
        return cls.from_degrees(
            d["width"], d["height"], d["fov_x_deg"], d["fov_y_deg"],
            model=d.get("model", "pinhole"), mirrored=bool(d.get("mirrored", False)),
            widen=float(d.get("widen", 1.0)), yaw_deg=float(d.get("yaw_deg", 0.0)),
            pitch_deg=float(d.get("pitch_deg", 0.0)), roll_deg=float(d.get("roll_deg", 0.0)),
            principal=(tuple(d["principal_px"]) if d.get("principal_px") is not None
                       else None),
            distortion=tuple(d.get("distortion") or ()))

    # -- pixel <-> direction -------------------------------------------------------------

    def _normalized(self, cols, rows):
        """Pixel coordinates -> (p, q) about the principal point, +-1 at the edges of a
        centred frame: p to the image right, q up."""
        p = (np.asarray(cols, dtype=np.float64) - self.cx) * (2.0 / self.width)
        q = (self.cy - np.asarray(rows, dtype=np.float64)) * (2.0 / self.height)
        return p, q

    def pixel_to_direction(self, rows, cols) -> np.ndarray:
        """World directions of pixels at (row, col); fractional pixels allowed.

        Parameters
        ----------
        rows, cols : (...) pixel coordinates, broadcast together: row 0 is the frame's top,
            column 0 its left; pixel centres at whole numbers, edges at -1/2 and H - 1/2
            (W - 1/2). Coordinates outside the frame extend the lens model.

        Returns
        -------
        numpy.ndarray : (..., 3) float64 unit directions in the world frame (+x right, +y up,
            +z toward the viewer), each the direction the pixel sees: for an unturned raw
            camera the columns grow toward world -x, for a mirrored one toward +x; the rows
            grow toward -y.
        """
        p, q = self._normalized(cols, rows)
        dirs = self.lens.unproject(p, q, *self.image_scales, *self._coeff_args)
        if not self.mirrored:
            dirs[..., 0] = -dirs[..., 0]
        return dirs @ self.world_from_camera.T

    def pixel_directions(self) -> np.ndarray:
        """World direction of every pixel centre.

        Returns
        -------
        numpy.ndarray : (H, W, 3) float64 unit world-frame directions, indexed [row, col]
            (`pixel_to_direction` of the whole-number grid).
        """
        rows, cols = np.meshgrid(np.arange(self.height), np.arange(self.width), indexing="ij")
        return self.pixel_to_direction(rows, cols)

    def direction_to_pixel(self, dirs_world) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(row, col, valid) of world directions: continuous pixel coordinates and whether the
        direction falls inside the frame (pixel centres at integers, edges at -1/2 and W - 1/2).

        Parameters
        ----------
        dirs_world : (..., 3) unit directions in the world frame (not normalized here).

        Returns
        -------
        rows, cols : (...) float64 continuous pixel coordinates, `pixel_to_direction`'s
            inverse (meaningless where a pinhole cannot image the direction).
        valid : (...) bool, in front of the lens and within the frame's edges.
        """
        dirs = as_directions(dirs_world, "dirs_world") @ self.world_from_camera
        x = dirs[..., 0] if self.mirrored else -dirs[..., 0]
        y, z = dirs[..., 1], dirs[..., 2]
        p, q, in_front = self.lens.project(x, y, z, *self.image_scales, *self._coeff_args)
        cols = self.cx + p * (self.width / 2)
        rows = self.cy - q * (self.height / 2)
        edge = 0.5 + 1e-9  # the frame's edges, with a round-off's margin (a pixel edge's ray
        # comes back within 1e-10 pixels through a distortion's inverse)
        valid = in_front & (cols >= -edge) & (cols <= self.width - 1 + edge) & \
            (rows >= -edge) & (rows <= self.height - 1 + edge)
        return rows, cols, valid

    def border_pixel(self, dirs_world) -> tuple[np.ndarray, np.ndarray]:
        """(row, col) of the frame's border pixel nearest in image space to each direction: the
        radial clamp from the image centre along the direction's azimuth about the optical axis
        (the paper's "no extrapolation", figure 3a). Directions inside the frame map to
        themselves.

        Parameters
        ----------
        dirs_world : (..., 3) unit directions in the world frame. Directions behind the camera
            keep their azimuth (the clamp does not divide by z); the optical axis's own
            direction backwards maps to the centre.

        Returns
        -------
        rows, cols : (...) float64 continuous pixel coordinates, clipped to [0, H - 1] and
            [0, W - 1] (pixel centres), for a bilinear lookup of the frame.
        """
        rows, cols, valid = self.direction_to_pixel(dirs_world)
        dirs = as_directions(dirs_world) @ self.world_from_camera
        x = dirs[..., 0] if self.mirrored else -dirs[..., 0]
        y = dirs[..., 1]
        # Azimuth in normalized image space: scale by the aperture so that radial lines in the
        # image stay radial; directions behind the camera keep their azimuth (no division by z).
        sx, sy = self.image_scales
        px, py = x / sx, y / sy
        # from the principal point along (px, py) to the first frame edge it meets
        half_w, half_h = self.width / 2, self.height / 2
        room_x = np.where(px >= 0, self.width - 0.5 - self.cx, self.cx + 0.5) / half_w
        room_y = np.where(py >= 0, self.cy + 0.5, self.height - 0.5 - self.cy) / half_h
        scale = np.maximum(np.abs(px) / room_x, np.abs(py) / room_y)
        scale = np.where(scale > 0, scale, 1.0)
        p_edge, q_edge = px / scale, py / scale
        edge_cols = self.cx + p_edge * half_w
        edge_rows = self.cy - q_edge * half_h
        out_rows = np.where(valid, rows, edge_rows)
        out_cols = np.where(valid, cols, edge_cols)
        return (np.clip(out_rows, 0, self.height - 1), np.clip(out_cols, 0, self.width - 1))
