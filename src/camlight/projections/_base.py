"""What every projection provides. See docs/conventions.md for the pictures.

Image coordinates: ``uv`` with u = (col + 1/2) / W growing to the right and v = (row + 1/2) / H
growing down, both in [0, 1]; pixel centres at +1/2. Directions are world-frame unit vectors,
last axis (x, y, z).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

__all__ = ["Projection", "bilinear_split", "pixel_centres_uv"]


def bilinear_split(x: np.ndarray, y: np.ndarray):
    """Continuous pixel coordinates -> integer corners (x0, y0) and fractions (fx, fy).

    Parameters
    ----------
    x, y : array_like (...), continuous pixel coordinates (column, row; pixel centres at
        integers, as ``u W - 1/2``, ``v H - 1/2``).

    Returns
    -------
    x0, y0 : int64 arrays (...), the floors of `x` and `y` (the top-left tap; not clamped).
    fx, fy : float arrays (...), the fractions ``x - x0`` and ``y - y0`` in [0, 1).
    """
    x0 = np.floor(x)
    y0 = np.floor(y)
    return x0.astype(np.int64), y0.astype(np.int64), x - x0, y - y0


def pixel_centres_uv(height: int, width: int) -> np.ndarray:
    """uv of every pixel centre of an H x W image.

    Parameters
    ----------
    height, width : int, the image's rows H and columns W.

    Returns
    -------
    numpy.ndarray : (H, W, 2) float64, ``[..., 0]`` = u = (col + 1/2) / W (to the right),
        ``[..., 1]`` = v = (row + 1/2) / H (downward).
    """
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    uu, vv = np.meshgrid(u, v)
    return np.stack([uu, vv], axis=-1)


class Projection(ABC):
    """A mapping between the unit sphere and an image of shape (H, W, 3)."""

    #: registry name
    name: str
    #: the width / height ratio of the image
    aspect: float

    @abstractmethod
    def uv_to_direction(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Directions of image coordinates, and a mask of the valid ones.

        Parameters
        ----------
        uv : array_like (..., 2), image coordinates (u right, v down, in [0, 1]).

        Returns
        -------
        dirs : (..., 3) float64 unit directions, world frame (+x right, +y up, +z toward the
            viewer); undefined where not valid.
        valid : (...) bool, where `uv` lies on the map (inside the disk of the angular map and
            the mirror ball; everywhere on the lat-long and the cube).
        """

    @abstractmethod
    def direction_to_uv(self, dirs: np.ndarray) -> np.ndarray:
        """Image coordinates of unit directions; the inverse of `uv_to_direction`.

        Parameters
        ----------
        dirs : array_like (..., 3), unit directions, world frame.

        Returns
        -------
        numpy.ndarray : (..., 2) float64 image coordinates (u, v) in [0, 1].
        """

    @abstractmethod
    def solid_angles(self, height: int, width: int) -> np.ndarray:
        """Solid angle of every pixel of an H x W map.

        Parameters
        ----------
        height, width : int, the map's rows H and columns W.

        Returns
        -------
        numpy.ndarray : (H, W) float64, steradians; 0 for invalid pixels; sums to 4 pi.
        """

    #: columns of wrapped padding `remap_pixels` expects on each side of the source (0: none)
    remap_pad: int = 0

    def shape_for(self, size: int) -> tuple[int, int]:
        """(H, W) of a map `size` pixels high (a face size for the cube).

        Parameters
        ----------
        size : int, the map's height in pixels (the cube: the face size N).

        Returns
        -------
        tuple of int : (H, W); (size, round(size * aspect)) by default, (6 N, N) for the cube.
        """
        return size, int(round(size * self.aspect))

    def size_of(self, height: int, width: int) -> int:
        """The size of an H x W map, as `shape_for` takes it: its height (the cube: its width,
        the face size).

        Parameters
        ----------
        height, width : int, the map's rows H and columns W.

        Returns
        -------
        int : H (the cube: W, the face size N).
        """
        return int(height)

    def fits(self, height: int, width: int) -> bool:
        """Whether an H x W image is a map of this projection: `shape_for(size_of(H, W))`.

        Parameters
        ----------
        height, width : int, the image's rows H and columns W.

        Returns
        -------
        bool : True where (H, W) == ``shape_for(size_of(H, W))``.
        """
        return self.shape_for(self.size_of(height, width)) == (height, width)

    @property
    def shape_note(self) -> str:
        """The shape rule, as an error message states it (e.g. "aspect 2")."""
        return f"aspect {self.aspect:g}"

    @property
    def ratio_text(self) -> str:
        """The shape as width:height, as a message to a user writes it (e.g. "2:1")."""
        w, h = self.shape_for(1)[::-1]
        return f"{w}:{h}"

    def nominal_height(self, height: int, width: int) -> int:
        """The height an H x W map stands for where a size carries over to another projection
        (a default size): its own height; a cube's two faces (2 N, the rows of the lat-long map
        of a face's resolution). `size_for_height` is the inverse.

        Parameters
        ----------
        height, width : int, the map's rows H and columns W.

        Returns
        -------
        int : the rows it stands for: H; 2 N for a cube of faces N.
        """
        return int(height)

    def size_for_height(self, height: int) -> int:
        """The size of a map in this projection that stands for `height` rows (the inverse of
        `nominal_height`): `height`; the cube's face size, max(height // 2, 1).

        Parameters
        ----------
        height : int, rows of the lat-long map of the resolution wanted.

        Returns
        -------
        int : the size `shape_for` takes.
        """
        return int(height)

    def great_circle_pixels(self, height: int, width: int) -> int:
        """Pixels along a great circle through the map's centre direction on an H x W map:
        by default the width, which spans one (the lat-long's equator; a disk's horizontal
        diameter, rim to rim through +z); the cube's four faces round its equator (+-X, +-Z).
        Half of it is the height of the lat-long map of about the same resolution.

        Parameters
        ----------
        height, width : int, the map's rows H and columns W.

        Returns
        -------
        int : pixels round the great circle: W by default, 4 N for the cube.
        """
        return int(width)

    def mirror_x(self, data: np.ndarray) -> np.ndarray:
        """The map of L'(x, y, z) = L(-x, y, z) as an exact permutation of texels, for an image
        (H, W, ...) (a mask (H, W) too); a view where it can be one.

        The default flips left-right: right where u -> 1 - u takes x to -x and keeps y and z
        (lat-long, angular map, mirror ball); the cube swaps +X and -X and flips each face.

        Parameters
        ----------
        data : numpy.ndarray (H, W, ...), a map of this projection (or a mask (H, W)).

        Returns
        -------
        numpy.ndarray : the mirrored map, the same shape (a view by default; a copy for the
            cube).
        """
        return data[:, ::-1]

    def remap_pixels(self, uv: np.ndarray, height: int, width: int
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Continuous pixel coordinates (x, y) (..., float64) at which `cv2.remap` (bilinear,
        BORDER_REPLICATE) reads an H x W map at image coordinates uv (..., 2), the source padded
        with `remap_pad` wrapped columns on each side; the seams kept.

        The default leaves x = u W - 1/2, y = v H - 1/2 as they are (BORDER_REPLICATE clamps to
        the image); the lat-long wraps x into its padding, the cube clamps within each face.

        Parameters
        ----------
        uv : array_like (..., 2), image coordinates (u right, v down) to read at.
        height, width : int, the source map's rows H and columns W (without the padding).

        Returns
        -------
        x, y : (...) float64 arrays, the column (counting the `remap_pad` padding columns) and
            row to give `cv2.remap` as map1 and map2 (after a cast to float32).
        """
        uv = np.asarray(uv)
        return uv[..., 0] * width - 0.5, uv[..., 1] * height - 0.5

    def pixel_directions(self, height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
        """Direction of every pixel centre of an H x W map, and the valid mask.

        Parameters
        ----------
        height, width : int, the map's rows H and columns W.

        Returns
        -------
        dirs : (H, W, 3) float64 unit directions, world frame.
        valid : (H, W) bool, the pixels that lie on the map.
        """
        return self.uv_to_direction(pixel_centres_uv(height, width))

    def clamp_pixel(self, x: np.ndarray, y: np.ndarray, height: int, width: int):
        """Integer pixel indices for bilinear taps at continuous pixel coordinates (x, y).

        The default clamps to the image; the lat-long map wraps in x and the cube clamps within
        each face.

        Parameters
        ----------
        x, y : array_like (...), continuous pixel coordinates (column, row; pixel centres at
            integers).
        height, width : int, the map's rows H and columns W.

        Returns
        -------
        x0, x1, y0, y1 : (...) int64 arrays, the columns and rows of the four taps, in range.
        fx, fy : (...) float arrays, the bilinear weights of x1 and y1 (x0 and y0 take 1 - fx,
            1 - fy).
        """
        x0, y0, fx, fy = bilinear_split(x, y)
        x1 = np.clip(x0 + 1, 0, width - 1)
        y1 = np.clip(y0 + 1, 0, height - 1)
        x0 = np.clip(x0, 0, width - 1)
        y0 = np.clip(y0, 0, height - 1)
        return x0, x1, y0, y1, fx, fy
