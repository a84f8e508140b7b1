"""How much of the sphere a camera sees: the figures an estimate reports beside its maps.

A webcam of 62 x 48 degrees sees 6.7% of the sphere's solid angle (the fraction of the angular
map's *pixels* it covers, 2.2%, is a different and misleading figure: the angular map's pixels
are not of equal solid angle). Three figures, each a solid-angle integral over the directions
the camera sees (S), integrated over the camera's image plane, the first two cached per camera
(`camera_coverage`: a live run writes them with every estimate):

- ``seen_solid_angle_fraction`` = |S| / (4 pi);
- ``view_axis_diffuse_seen_fraction`` = (1/pi) int_S max(0, a.w) dw, the share of the cosine
  (diffuse) lobe around the camera's view axis a that was seen: 1 - alpha(a) of the paper's
  blend at the one normal the camera looks along, the most any normal gets;
- `cone_seen_fraction(camera, direction, cone_rad)`: the share of a cone's solid angle that
  was seen, e.g. of the dominant light's cone. A dominant light far behind the display was
  invented by the fill, not observed; this figure says so.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ._checks import as_directions
from .camera import Camera
from .filtering.kernels import lobe_kernel, lobe_norm

__all__ = ["Coverage", "camera_coverage", "cone_seen_fraction"]

#: cells across the frame (and in proportion down it) of the quadrature over the image plane
GRID_COLUMNS = 512


@dataclass(frozen=True)
class Coverage:
    """What a camera sees, as fractions in [0, 1] (see the module's docstring).

    Attributes
    ----------
    seen_solid_angle_fraction : |S| / (4 pi), the share of the sphere's solid angle seen.
    view_axis_diffuse_seen_fraction : the share of the cosine lobe about the view axis that
        was seen, (1/pi) int_S max(0, a.w) dw.
    view_axis : (x, y, z) the camera's optical axis, a unit vector in the world frame.
    """

    seen_solid_angle_fraction: float
    view_axis_diffuse_seen_fraction: float
    view_axis: tuple[float, float, float]

    def to_dict(self) -> dict:
        """The three figures as JSON-ready values (``view_axis`` as a list), keyed by name.

        Returns
        -------
        dict : {"seen_solid_angle_fraction", "view_axis_diffuse_seen_fraction", "view_axis"}.
        """
        return {"seen_solid_angle_fraction": self.seen_solid_angle_fraction,
                "view_axis_diffuse_seen_fraction": self.view_axis_diffuse_seen_fraction,
                "view_axis": list(self.view_axis)}


@functools.lru_cache(maxsize=8)
def _frame_quadrature(camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """(world directions (K, 3), solid angles (K,)) of a midpoint grid over the camera's image
    plane: the integrand is smooth there and the frame's edge is the grid's, so the sums are
    exact to O(cell^2).

    Notes
    -----
    In normalized coordinates p, q in [-1, 1]: a pinhole camera has a = p tan(gx/2),
    b = q tan(gy/2) and dw = da db / (1 + a^2 + b^2)^(3/2); an equidistant one alpha = p gx/2,
    beta = q gy/2, theta = hypot(alpha, beta) and dw = (sin theta / theta) dalpha dbeta.
    """
    nx = GRID_COLUMNS
    ny = max(1, int(round(nx * camera.height / camera.width)))
    p = (np.arange(nx) + 0.5) / nx * 2 - 1
    q = (np.arange(ny) + 0.5) / ny * 2 - 1
    pp, qq = np.meshgrid(p, q)
    gx, gy = camera.fov_x_eff, camera.fov_y_eff
    # pixel coordinates of the same points (centres at integers, edges at -1/2 and W - 1/2)
    cols = (pp + 1) / 2 * camera.width - 0.5
    rows = (1 - qq) / 2 * camera.height - 0.5
    # the lens's own coordinates: about the principal point, with its distortion
    pp = (cols - camera.cx) * (2.0 / camera.width)
    qq = (camera.cy - rows) * (2.0 / camera.height)
    coeffs = (camera.distortion,) if camera.lens.n_coeffs else ()
    omega = camera.lens.pixel_solid_angle(pp, qq, gx, gy, nx, ny, *coeffs)
    dirs = camera.pixel_to_direction(rows, cols)
    return dirs.reshape(-1, 3), omega.ravel()


@functools.lru_cache(maxsize=8)
def camera_coverage(camera: Camera) -> Coverage:
    """The seen solid-angle fraction and the view axis's diffuse-lobe fraction of `camera`,
    computed once per camera (cached: every estimate folder of a live run reports them).

    Parameters
    ----------
    camera : the camera (its size, apertures, lens model and orientation count).

    Returns
    -------
    Coverage : both fractions in [0, 1] and the view axis (world frame).

    Examples
    --------
    >>> from camlight import Camera
    >>> cov = camera_coverage(Camera.from_degrees(640, 480, 62, 48))
    >>> round(cov.seen_solid_angle_fraction, 3), cov.view_axis
    (0.067, (0.0, 0.0, 1.0))
    """
    dirs, omega = _frame_quadrature(camera)
    axis = camera.world_from_camera @ np.array([0.0, 0.0, 1.0])
    # the diffuse lobe about the view axis over the seen directions (the lobe core's kernel)
    seen_lobe = lobe_kernel(axis[None, :], dirs, omega, None, dtype=np.float64).sum()
    return Coverage(
        seen_solid_angle_fraction=float(min(1.0, omega.sum() / (4 * math.pi))),
        view_axis_diffuse_seen_fraction=float(min(1.0, seen_lobe * lobe_norm(None))),
        view_axis=tuple(float(v) for v in axis))


def cone_seen_fraction(camera: Camera, direction, cone_rad: float) -> float:
    """The fraction of the cone of half-angle `cone_rad` about the unit `direction` (world)
    that `camera` sees, by solid angle, in [0, 1].

    Parameters
    ----------
    camera : the camera.
    direction : (3,) the cone's axis in the world frame (normalized here).
    cone_rad : the cone's half-angle, radians.

    Returns
    -------
    float : seen solid angle inside the cone / the cone's solid angle 2 pi (1 - cos), in [0, 1].

    Raises
    ------
    UsageError
        If `direction`'s last axis does not hold three components.
    """
    d = as_directions(direction, "direction").reshape(3)
    d = d / np.linalg.norm(d)
    dirs, omega = _frame_quadrature(camera)
    cone = 2 * math.pi * (1 - math.cos(cone_rad))
    return float(min(1.0, omega[dirs @ d >= math.cos(cone_rad)].sum() / cone))
