"""An export's cube faces: a map's six GL faces and its mirror in x (the maths; the face
layouts and the cross are the cube projection's, projections/cube.py). See
`camlight.export.forms`."""

from __future__ import annotations

import numpy as np

from ..envmap import EnvMap
from ..projections import get_projection, strip_to_faces

__all__ = ["cube_faces", "flip_x"]


#: the projection of the cube formats
_CUBE = get_projection("cube")


# -- cube faces, the cross, mirroring -----------------------------------------------------------
# The face layouts (strip_to_faces, faces_to_strip, flip_faces_x, the cross) are the cube
# projection's (projections/cube.py), re-exported here.

def cube_faces(envmap: EnvMap, size: int | None = None, *,
               progress=None) -> dict[str, np.ndarray]:
    """The six GL faces of a map, resampled area-correctly (`EnvMap.convert`) unless it already
    is a cube of faces `size`.

    Parameters
    ----------
    envmap : the map, any projection.
    size : the face size N in pixels (default: a cube map's own; another map's
        `EnvMap.convert` default, half its height).
    progress : None, or called (done, total) as the conversion goes (`EnvMap.convert`).

    Returns
    -------
    {name: (N, N, 3) float32} in `FACE_NAMES` order, each face in the GL orientation, top row
    first (views of the cube map's stacked image).
    """
    return strip_to_faces(envmap.as_projection(_CUBE.name, size, progress=progress).data)


def flip_x(envmap: EnvMap) -> EnvMap:
    """The map mirrored in the world's x axis, L'(x, y, z) = L(-x, y, z), by permuting texels
    exactly (`Projection.mirror_x`: lat-long, angular and mirror ball a left-right flip, the
    cube `flip_faces_x`).

    Parameters
    ----------
    envmap : the map, any projection, with or without a known mask.

    Returns
    -------
    EnvMap : the same projection and shape, data C-contiguous, the known mask mirrored alike.
    """
    proj = envmap.proj
    known = None if envmap.known is None else proj.mirror_x(envmap.known)
    return EnvMap(np.ascontiguousarray(proj.mirror_x(envmap.data)), envmap.projection, known)
