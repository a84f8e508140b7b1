"""How much of the sphere a camera sees: the figures an estimate reports beside its maps.

A webcam of 62 x 48 degrees sees 6.7% of the sphere's solid angle (the fraction of the angular
map's *pixels* it covers, 2.2%, is a different and misleading figure: the angular map's pixels
are not of equal solid angle). Three figures, each a solid-angle integral over the directions
the camera sees (S), computed on a fine angular grid and cached per camera:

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
from .projections import get_projection

__all__ = ["Coverage", "camera_coverage", "cone_seen_fraction"]

#: side of the angular grid the integrals are taken on: the solid angle of 62 x 48 degrees
#: comes out within 0.1% of the closed form 4 asin(sin(gx/2) sin(gy/2))
GRID = 1024


@dataclass(frozen=True)
class Coverage:
    """What a camera sees, as fractions in [0, 1] (see the module's docstring)."""

    seen_solid_angle_fraction: float
    view_axis_diffuse_seen_fraction: float
    view_axis: tuple[float, float, float]

    def to_dict(self) -> dict:
        return {"seen_solid_angle_fraction": self.seen_solid_angle_fraction,
                "view_axis_diffuse_seen_fraction": self.view_axis_diffuse_seen_fraction,
                "view_axis": list(self.view_axis)}


@functools.lru_cache(maxsize=2)
def _grid() -> tuple[np.ndarray, np.ndarray]:
    proj = get_projection("angular")
    dirs, valid = proj.pixel_directions(GRID, GRID)
    omega = proj.solid_angles(GRID, GRID)
    return dirs[valid], omega[valid]


@functools.lru_cache(maxsize=8)
def _seen(camera: Camera) -> np.ndarray:
    dirs, _ = _grid()
    _, _, seen = camera.direction_to_pixel(dirs)
    return seen


def camera_coverage(camera: Camera) -> Coverage:
    """The seen solid-angle fraction and the view axis's diffuse-lobe fraction of `camera`."""
    dirs, omega = _grid()
    seen = _seen(camera)
    axis = camera.world_from_camera @ np.array([0.0, 0.0, 1.0])
    cos = np.maximum(dirs[seen] @ axis, 0.0)
    return Coverage(
        seen_solid_angle_fraction=float(omega[seen].sum() / (4 * math.pi)),
        view_axis_diffuse_seen_fraction=float(min(1.0, (cos * omega[seen]).sum() / math.pi)),
        view_axis=tuple(float(v) for v in axis))


def cone_seen_fraction(camera: Camera, direction, cone_rad: float) -> float:
    """The fraction of the cone of half-angle `cone_rad` about the unit `direction` (world)
    that `camera` sees, by solid angle, in [0, 1]."""
    d = as_directions(direction, "direction").reshape(3)
    d = d / np.linalg.norm(d)
    dirs, omega = _grid()
    inside = dirs @ d >= math.cos(cone_rad)
    total = omega[inside].sum()
    if total <= 0:  # a cone narrower than the grid: the direction itself
        _, _, seen = camera.direction_to_pixel(d[None])
        return float(seen[0])
    return float(omega[inside & _seen(camera)].sum() / total)
