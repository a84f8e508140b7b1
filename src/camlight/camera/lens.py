"""The lens-model interface and its registry: `LensModel` (normalized image coordinates <->
camera-frame directions), `CAMERA_MODELS` and `register_camera_model`; the models camlight
ships are one a module beside this one (pinhole, equidistant, opencv, fisheye).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

__all__ = ["CAMERA_MODELS", "CameraModel", "LensModel", "register_camera_model"]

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
