"""`Camera`: a webcam's resolution, apertures, lens model, feed and orientation, and its
pixel <-> world-direction maps (the conventions: `camlight.camera`'s docstring and
docs/conventions.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import as_directions, choose
from ..errors import UsageError
from .lens import CAMERA_MODELS, CameraModel, LensModel

__all__ = ["Camera"]


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=np.float64)


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=np.float64)


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=np.float64)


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
        self._check_distortion()
        if self.principal is not None:
            self._check_principal()

    def _check_distortion(self) -> None:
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

    def _check_principal(self) -> None:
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
