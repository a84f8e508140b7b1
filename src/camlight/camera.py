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

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ._checks import as_directions, choose
from .errors import UsageError

__all__ = ["CAMERA_MODELS", "Camera", "CameraModel", "EquidistantModel", "LensModel",
           "PinholeModel", "apertures_from_diagonal", "parse_fov", "register_camera_model"]

CameraModel = Literal["pinhole", "equidistant"]


class LensModel:
    """A camera model: how normalized image coordinates (p, q) in [-1, 1] (p to the image
    right, q up) map to directions in the camera frame (x the image right, y up, z the optical
    axis) and back, for full apertures (gx, gy) in radians. Register one with
    :func:`register_camera_model`; `Camera.model` names it.

    A model gives `scale(fov)`, the half extent of the image in its own plane (tan(fov / 2)
    for a pinhole, fov / 2 for an equidistant lens); `unproject(p, q, sx, sy)` and
    `project(x, y, z, sx, sy) -> (p, q, in_front)` with sx, sy the scales of both apertures.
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

    def unproject(self, p: np.ndarray, q: np.ndarray, sx: float, sy: float) -> np.ndarray:
        """Directions in the camera frame of normalized image coordinates.

        Parameters
        ----------
        p, q : (...) normalized image coordinates, p in [-1, 1] left to right, q in [-1, 1]
            bottom to top (outside [-1, 1] extends the frame).
        sx, sy : `scale` of the full horizontal and vertical apertures.

        Returns
        -------
        numpy.ndarray : (..., 3) float64 unit directions in the lens's camera frame: x toward
            the image right, y up, z along the optical axis. (`Camera` negates x for a raw
            feed, whose image right is world -x.)
        """
        raise NotImplementedError

    def project(self, x: np.ndarray, y: np.ndarray, z: np.ndarray, sx: float, sy: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Normalized image coordinates of unit camera-frame directions (`unproject`'s inverse).

        Parameters
        ----------
        x, y, z : (...) components of unit directions in the lens's camera frame (x toward the
            image right, y up, z along the optical axis).
        sx, sy : `scale` of the full horizontal and vertical apertures.

        Returns
        -------
        p, q : (...) float64 normalized image coordinates (|p|, |q| <= 1 inside the frame).
        in_front : (...) bool, whether the model can image the direction at all (a pinhole:
            z > 0, p and q meaningless otherwise; an equidistant lens: always True).
        """
        raise NotImplementedError

    def pixel_solid_angle(self, p: np.ndarray, q: np.ndarray, gx: float, gy: float,
                          nx: int, ny: int) -> np.ndarray:
        """Solid angle (steradians) of the cells of an nx x ny grid over the frame at their
        centres (p, q): the cell's area in the image plane times the model's Jacobian there.

        Parameters
        ----------
        p, q : (...) normalized image coordinates of the cell centres, in [-1, 1].
        gx, gy : full horizontal and vertical apertures (widening applied), radians.
        nx, ny : the grid's cells across and down (the frame's width and height in pixels
            for one cell per pixel).

        Returns
        -------
        numpy.ndarray : (...) float64 steradians per cell (a first-order value at the centre).
        """
        raise NotImplementedError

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

    def unproject(self, p, q, sx, sy):
        a = p * sx
        b = q * sy
        dirs = np.stack([a, b, np.ones_like(a)], axis=-1)
        dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
        return dirs

    def project(self, x, y, z, sx, sy):
        in_front = z > 1e-12
        zs = np.where(in_front, z, 1.0)
        return x / zs / sx, y / zs / sy, in_front

    def pixel_solid_angle(self, p, q, gx, gy, nx, ny):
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

    def unproject(self, p, q, sx, sy):
        alpha = p * sx
        beta = q * sy
        theta = np.hypot(alpha, beta)
        phi = np.arctan2(beta, alpha)
        s = np.sin(theta)
        return np.stack([s * np.cos(phi), s * np.sin(phi), np.cos(theta)], axis=-1)

    def project(self, x, y, z, sx, sy):
        theta = np.arccos(np.clip(z, -1.0, 1.0))
        rho = np.hypot(x, y)
        safe = rho > 1e-300
        inv = np.where(safe, theta / np.where(safe, rho, 1.0), 0.0)
        return x * inv / sx, y * inv / sy, np.ones(np.shape(z), dtype=bool)

    def pixel_solid_angle(self, p, q, gx, gy, nx, ny):
        alpha, beta = p * gx / 2, q * gy / 2
        theta = np.hypot(alpha, beta)
        return (gx / nx) * (gy / ny) * np.sinc(theta / math.pi)  # sin(theta) / theta

    def apertures_from_diagonal(self, diagonal_rad, width, height):
        half_diag = math.hypot(width, height) / 2
        return diagonal_rad * width / (2 * half_diag), diagonal_rad * height / (2 * half_diag)


register_camera_model(PinholeModel())
register_camera_model(EquidistantModel())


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

    def __post_init__(self) -> None:
        choose(self.model, CAMERA_MODELS, "camera model")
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
        width, height : the new frame size in pixels (made whole numbers). The apertures are
            kept, so a frame resized with another aspect ratio changes the pixels' shape.

        Returns
        -------
        Camera : a new camera; this one is unchanged (frozen).
        """
        from dataclasses import replace
        return replace(self, width=int(width), height=int(height))

    def to_dict(self) -> dict:
        """The camera as JSON-ready settings, angles in degrees (the command line's units).

        Returns
        -------
        dict : keys width, height, fov_x_deg, fov_y_deg (before widening), model, mirrored,
            widen, yaw_deg, pitch_deg, roll_deg; ``Camera.from_degrees(**d)`` rebuilds it (to
            rounding).
        """
        return {
            "width": self.width, "height": self.height,
            "fov_x_deg": math.degrees(self.fov_x_rad), "fov_y_deg": math.degrees(self.fov_y_rad),
            "model": self.model, "mirrored": self.mirrored, "widen": self.widen,
            "yaw_deg": math.degrees(self.yaw_rad), "pitch_deg": math.degrees(self.pitch_rad),
            "roll_deg": math.degrees(self.roll_rad),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Camera":
        """The camera `to_dict` describes, as a file stored it (estimate.json, ROOM.json).

        Parameters
        ----------
        d : width, height, fov_x_deg, fov_y_deg (required); model (default pinhole),
            mirrored, widen, yaw_deg, pitch_deg, roll_deg (default 0 / False / 1).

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
            pitch_deg=float(d.get("pitch_deg", 0.0)), roll_deg=float(d.get("roll_deg", 0.0)))

    # -- pixel <-> direction -------------------------------------------------------------

    def _normalized(self, cols, rows):
        """Pixel coordinates -> (p, q) in [-1, 1]: p to the image right, q up."""
        p = 2.0 * (np.asarray(cols, dtype=np.float64) + 0.5) / self.width - 1.0
        q = 1.0 - 2.0 * (np.asarray(rows, dtype=np.float64) + 0.5) / self.height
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
        dirs = self.lens.unproject(p, q, *self.image_scales)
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
        p, q, in_front = self.lens.project(x, y, z, *self.image_scales)
        cols = (p + 1.0) * self.width / 2 - 0.5
        rows = (1.0 - q) * self.height / 2 - 0.5
        valid = in_front & (np.abs(p) <= 1.0) & (np.abs(q) <= 1.0)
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
        scale = np.maximum(np.abs(px), np.abs(py))
        scale = np.where(scale > 0, scale, 1.0)
        p_edge, q_edge = px / scale, py / scale
        half_w, half_h = self.width / 2, self.height / 2
        edge_cols = (p_edge + 1.0) * half_w - 0.5
        edge_rows = (1.0 - q_edge) * half_h - 0.5
        out_rows = np.where(valid, rows, edge_rows)
        out_cols = np.where(valid, cols, edge_cols)
        return (np.clip(out_rows, 0, self.height - 1), np.clip(out_cols, 0, self.width - 1))
