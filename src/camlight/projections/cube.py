"""Cube map, stored as the six faces stacked vertically: shape (6 N, N, 3).

Faces in the order +X, -X, +Y, -Y, +Z, -Z, each with the OpenGL orientation (the GL
specification's cube-map table), stored top row first as uploaded to a GL cube texture: s grows
with the column and t with the row. For a direction w, the major axis picks the face, then

    face   major   sc    tc              +----+
    +X      +x     -z    -y              | +Y |
    -X      -x     +z    -y         +----+----+----+----+
    +Y      +y     +x    +z         | -X | +Z | +X | -Z |      (a horizontal cross as an
    -Y      -y     +x    -z         +----+----+----+----+       engine shows it, seen from
    +Z      +z     +x    -y              | -Y |                 inside)
    -Z      -z     -x    -y              +----+

s = (sc / |ma| + 1) / 2, t = (tc / |ma| + 1) / 2. In the stacked image u = s and
v = (face + t) / 6.

The cube's own cases live here, so that callers ask the projection instead of testing its name:
its size is the face size N (`size_of`), it stands for 2 N rows where a size carries over to
another projection (`nominal_height`, `size_for_height`), a bilinear tap or a cv2.remap
coordinate stays within its face (`clamp_pixel`, `remap_pixels`), and the mirror in x swaps +X
and -X (`mirror_x`). The face layouts: `strip_to_faces` / `faces_to_strip` (views of the
stacked image by name) and the horizontal cross (`faces_to_cross`, `cross_to_faces`).
"""

from __future__ import annotations

import numpy as np

from ..errors import UsageError
from ._base import Projection, bilinear_split

__all__ = ["CROSS_CELLS", "Cube", "FACE_NAMES", "cross_to_faces", "faces_to_cross",
           "faces_to_strip", "flip_faces_x", "strip_to_faces"]

FACE_NAMES = ("px", "nx", "py", "ny", "pz", "nz")

#: (row, col) cell of each face in the horizontal cross, in face units
CROSS_CELLS = {"py": (0, 1), "nx": (1, 0), "pz": (1, 1), "px": (1, 2), "nz": (1, 3),
               "ny": (2, 1)}

# For each face: (major axis index, sign), then sc and tc as (axis index, sign).
_FACES = (
    ((0, +1), (2, -1), (1, -1)),
    ((0, -1), (2, +1), (1, -1)),
    ((1, +1), (0, +1), (2, +1)),
    ((1, -1), (0, +1), (2, -1)),
    ((2, +1), (0, +1), (1, -1)),
    ((2, -1), (0, -1), (1, -1)),
)


def face_st_to_direction(face: int, s: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Unit directions of face coordinates s, t in [0, 1] on one face."""
    (ma, ma_sign), (sa, s_sign), (ta, t_sign) = _FACES[face]
    vec = np.zeros(np.shape(s) + (3,))
    vec[..., ma] = ma_sign
    vec[..., sa] = s_sign * (2.0 * s - 1.0)
    vec[..., ta] = t_sign * (2.0 * t - 1.0)
    return vec / np.linalg.norm(vec, axis=-1, keepdims=True)


def direction_to_face_st(dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(face index, s, t) of unit directions; ties between axes go to x, then y, then z."""
    dirs = np.asarray(dirs, dtype=np.float64)
    a = np.abs(dirs)
    axis = np.where((a[..., 0] >= a[..., 1]) & (a[..., 0] >= a[..., 2]), 0,
                    np.where(a[..., 1] >= a[..., 2], 1, 2))
    major = np.take_along_axis(dirs, axis[..., None], axis=-1)[..., 0]
    face = 2 * axis + (major < 0)
    s = np.empty(dirs.shape[:-1])
    t = np.empty(dirs.shape[:-1])
    for f, (_, (sa, s_sign), (ta, t_sign)) in enumerate(_FACES):
        sel = face == f
        ma = np.abs(major[sel])
        s[sel] = (s_sign * dirs[..., sa][sel] / ma + 1.0) * 0.5
        t[sel] = (t_sign * dirs[..., ta][sel] / ma + 1.0) * 0.5
    return face, s, t


def _area(x, y):
    return np.arctan2(x * y, np.sqrt(x * x + y * y + 1.0))


class Cube(Projection):
    """The cube map, (6 N, N): faces +X, -X, +Y, -Y, +Z, -Z stacked top to bottom, each in the
    GL cube-map orientation (the module docstring's table; docs/conventions.md).

    Registered as "cube". Its size is the face size N; exact solid angles (the arctan area
    formula); bilinear taps and remap coordinates stay within a face. The methods are
    `Projection`'s.
    """

    name = "cube"
    aspect = 1.0 / 6.0

    def shape_for(self, size):
        return 6 * size, size

    def size_of(self, height, width):
        return int(width)

    @property
    def shape_note(self):
        """The shape rule, as an error message states it: "6N x N, faces stacked"."""
        return "6N x N, faces stacked"

    @property
    def ratio_text(self):
        """The shape as width:height for a message to a user: "1:6 (faces stacked vertically)"."""
        return "1:6 (faces stacked vertically)"

    def nominal_height(self, height, width):
        return 2 * int(width)

    def size_for_height(self, height):
        return max(int(height) // 2, 1)

    def great_circle_pixels(self, height, width):
        return 4 * int(width)

    def mirror_x(self, data):
        return faces_to_strip(flip_faces_x(strip_to_faces(data)))

    def remap_pixels(self, uv, height, width):
        x, y = super().remap_pixels(uv, height, width)
        n = width
        face = np.clip(np.floor(np.asarray(uv)[..., 1] * 6), 0, 5)
        return np.clip(x, 0, n - 1), np.clip(y, face * n, face * n + n - 1)

    def uv_to_direction(self, uv):
        uv = np.asarray(uv, dtype=np.float64)
        fv = uv[..., 1] * 6.0
        face = np.clip(np.floor(fv), 0, 5).astype(np.int64)
        s = uv[..., 0]
        t = fv - face
        dirs = np.empty(uv.shape[:-1] + (3,))
        for f in range(6):
            sel = face == f
            dirs[sel] = face_st_to_direction(f, s[sel], t[sel])
        valid = (uv[..., 1] >= 0) & (uv[..., 1] <= 1)
        return dirs, valid

    def direction_to_uv(self, dirs):
        face, s, t = direction_to_face_st(dirs)
        # t = 1 (a face's bottom edge) would read back as the next face's top edge: keep it
        # inside its own face (the shift is 1e-9 of a face, far below a pixel).
        t = np.minimum(t, 1.0 - 1e-9)
        return np.stack([s, (face + t) / 6.0], axis=-1)

    def solid_angles(self, height, width):
        n = width
        if height != 6 * n:
            raise ValueError(f"a cube map is (6N, N); got {height}x{width}")
        edges = 2.0 * np.arange(n + 1) / n - 1.0
        x0, x1 = edges[:-1][None, :], edges[1:][None, :]
        y0, y1 = edges[:-1][:, None], edges[1:][:, None]
        face = _area(x0, y0) - _area(x0, y1) - _area(x1, y0) + _area(x1, y1)
        return np.tile(np.abs(face), (6, 1))

    def clamp_pixel(self, x, y, height, width):
        n = width
        face = np.clip(np.floor((y + 0.5) / n), 0, 5).astype(np.int64)
        lo = face * n
        x0, y0, fx, fy = bilinear_split(x, y)
        x1 = np.clip(x0 + 1, 0, n - 1)
        x0 = np.clip(x0, 0, n - 1)
        y1 = np.clip(y0 + 1, lo, lo + n - 1)
        y0 = np.clip(y0, lo, lo + n - 1)
        return x0, x1, y0, y1, fx, fy


# -- face layouts -------------------------------------------------------------------------------

def strip_to_faces(strip: np.ndarray) -> dict[str, np.ndarray]:
    """Views of the six faces of a stacked image, by name.

    Parameters
    ----------
    strip : numpy.ndarray (6 N, N, ...), a cube map in camlight's layout (faces px nx py ny
        pz nz, top to bottom).

    Returns
    -------
    dict of str to numpy.ndarray : {"px", "nx", "py", "ny", "pz", "nz": (N, N, ...) views of
        `strip`}, each in GL orientation, top row first.
    """
    n = strip.shape[1]
    return {name: strip[i * n:(i + 1) * n] for i, name in enumerate(FACE_NAMES)}


def faces_to_strip(faces: dict[str, np.ndarray]) -> np.ndarray:
    """Faces stacked vertically in the order px nx py ny pz nz: camlight's cube layout.

    Parameters
    ----------
    faces : dict of str to numpy.ndarray, the six faces {"px", ..., "nz": (N, N, ...)} in GL
        orientation.

    Returns
    -------
    numpy.ndarray : (6 N, N, ...), a new array (the inverse of `strip_to_faces`).
    """
    return np.concatenate([faces[name] for name in FACE_NAMES], axis=0)


def flip_faces_x(faces: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """GL faces of the mirrored map L'(x, y, z) = L(-x, y, z): swap px/nx, flip each face.

    From the face table: +X (s, t) <- -X (1 - s, t), and +-Y, +-Z (s, t) <- (1 - s, t).

    Parameters
    ----------
    faces : dict of str to numpy.ndarray, the six GL faces {"px", ..., "nz": (N, N, ...)}.

    Returns
    -------
    dict of str to numpy.ndarray : the six faces of the mirrored map, (N, N, ...) copies.
    """
    source = {"px": "nx", "nx": "px", "py": "py", "ny": "ny", "pz": "pz", "nz": "nz"}
    return {name: faces[source[name]][:, ::-1].copy() for name in FACE_NAMES}


def faces_to_cross(faces: dict[str, np.ndarray]) -> np.ndarray:
    """The horizontal cross of six GL faces; empty cells black.

    Parameters
    ----------
    faces : dict of str to numpy.ndarray, the six faces {"px", ..., "nz": (N, N, 3)} in GL
        orientation.

    Returns
    -------
    numpy.ndarray : (3 N, 4 N, 3) float32, the faces at `CROSS_CELLS` (+Y above, -X +Z +X -Z
        across the middle, -Y below: the cube seen from inside).
    """
    n = faces["px"].shape[0]
    cross = np.zeros((3 * n, 4 * n, 3), dtype=np.float32)
    for name, (r, c) in CROSS_CELLS.items():
        cross[r * n:(r + 1) * n, c * n:(c + 1) * n] = faces[name]
    return cross


def cross_to_faces(cross: np.ndarray) -> dict[str, np.ndarray]:
    """The six faces of a horizontal cross (the inverse of `faces_to_cross`).

    Parameters
    ----------
    cross : numpy.ndarray (3 N, 4 N, ...), a horizontal cross laid out as `CROSS_CELLS`.

    Returns
    -------
    dict of str to numpy.ndarray : {"px", ..., "nz": (N, N, ...) copies}, GL orientation.

    Raises
    ------
    UsageError
        Where the image is not 4 N x 3 N.
    """
    h, w = cross.shape[:2]
    if 3 * w != 4 * h or h % 3:
        raise UsageError(f"a horizontal cross is 4N x 3N, got {w}x{h}")
    n = h // 3
    return {name: cross[r * n:(r + 1) * n, c * n:(c + 1) * n].copy()
            for name, (r, c) in CROSS_CELLS.items()}
