"""Projections between the sphere of directions and images; see docs/conventions.md.

Each projection maps image coordinates uv (u right, v down, pixel centres at +1/2) to world
directions and back, with a validity mask and the solid angle of every pixel:

>>> from camlight.projections import get_projection
>>> p = get_projection("angular")
>>> p.direction_to_uv([0.0, 0.0, 1.0]).tolist()   # +z is the centre of the virtual mirror ball
[0.5, 0.5]
"""

from __future__ import annotations

from typing import Literal

from .._checks import choose
from ._base import Projection, pixel_centres_uv
from .angular import Angular
from .cube import (CROSS_CELLS, FACE_NAMES, Cube, cross_to_faces, faces_to_cross,
                   faces_to_strip, flip_faces_x, strip_to_faces)
from .latlong import LatLong
from .mirrorball import MirrorBall

__all__ = [
    "CROSS_CELLS",
    "FACE_NAMES",
    "PROJECTIONS",
    "Projection",
    "ProjectionName",
    "cross_to_faces",
    "faces_to_cross",
    "faces_to_strip",
    "flip_faces_x",
    "get_projection",
    "pixel_centres_uv",
    "strip_to_faces",
]

ProjectionName = Literal["angular", "latlong", "cube", "mirrorball"]

PROJECTIONS: dict[str, Projection] = {
    p.name: p for p in (Angular(), LatLong(), Cube(), MirrorBall())
}


def get_projection(name: str | Projection) -> Projection:
    """The projection registered under `name`; the error lists the valid names.

    Parameters
    ----------
    name : str or Projection, a registered name ("angular", "latlong", "cube", "mirrorball")
        or a projection, given back as it is.

    Returns
    -------
    Projection : the shared instance of `PROJECTIONS`.

    Raises
    ------
    UsageError
        For an unknown name; the message lists the registered ones.
    """
    if isinstance(name, Projection):
        return name
    return PROJECTIONS[choose(name, PROJECTIONS, "projection")]
