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
    """Continuous pixel coordinates -> integer corners (x0, y0) and fractions (fx, fy)."""
    x0 = np.floor(x)
    y0 = np.floor(y)
    return x0.astype(np.int64), y0.astype(np.int64), x - x0, y - y0


def pixel_centres_uv(height: int, width: int) -> np.ndarray:
    """uv of every pixel centre of an H x W image, shape (H, W, 2), float64."""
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
        """Directions (..., 3) of image coordinates (..., 2), and a mask of the valid ones."""

    @abstractmethod
    def direction_to_uv(self, dirs: np.ndarray) -> np.ndarray:
        """Image coordinates (..., 2) of unit directions (..., 3); the inverse of uv_to_direction."""

    @abstractmethod
    def solid_angles(self, height: int, width: int) -> np.ndarray:
        """Solid angle (sr) of every pixel, shape (H, W); 0 for invalid pixels. Sums to 4 pi."""

    #: columns of wrapped padding `remap_pixels` expects on each side of the source (0: none)
    remap_pad: int = 0

    def shape_for(self, size: int) -> tuple[int, int]:
        """(H, W) of a map `size` pixels high (a face size for the cube)."""
        return size, int(round(size * self.aspect))

    def size_of(self, height: int, width: int) -> int:
        """The size of an H x W map, as `shape_for` takes it: its height (the cube: its width,
        the face size)."""
        return int(height)

    def fits(self, height: int, width: int) -> bool:
        """Whether an H x W image is a map of this projection: `shape_for(size_of(H, W))`."""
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
        of a face's resolution). `size_for_height` is the inverse."""
        return int(height)

    def size_for_height(self, height: int) -> int:
        """The size of a map in this projection that stands for `height` rows (the inverse of
        `nominal_height`): `height`; the cube's face size, max(height // 2, 1)."""
        return int(height)

    def great_circle_pixels(self, height: int, width: int) -> int:
        """Pixels along a great circle through the map's centre direction on an H x W map:
        by default the width, which spans one (the lat-long's equator; a disk's horizontal
        diameter, rim to rim through +z); the cube's four faces round its equator (+-X, +-Z).
        Half of it is the height of the lat-long map of about the same resolution."""
        return int(width)

    def mirror_x(self, data: np.ndarray) -> np.ndarray:
        """The map of L'(x, y, z) = L(-x, y, z) as an exact permutation of texels, for an image
        (H, W, ...) (a mask (H, W) too); a view where it can be one.

        The default flips left-right: right where u -> 1 - u takes x to -x and keeps y and z
        (lat-long, angular map, mirror ball); the cube swaps +X and -X and flips each face.
        """
        return data[:, ::-1]

    def remap_pixels(self, uv: np.ndarray, height: int, width: int
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Continuous pixel coordinates (x, y) (..., float64) at which `cv2.remap` (bilinear,
        BORDER_REPLICATE) reads an H x W map at image coordinates uv (..., 2), the source padded
        with `remap_pad` wrapped columns on each side; the seams kept.

        The default leaves x = u W - 1/2, y = v H - 1/2 as they are (BORDER_REPLICATE clamps to
        the image); the lat-long wraps x into its padding, the cube clamps within each face.
        """
        uv = np.asarray(uv)
        return uv[..., 0] * width - 0.5, uv[..., 1] * height - 0.5

    def pixel_directions(self, height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
        """Direction of every pixel centre, (H, W, 3), and the valid mask (H, W)."""
        return self.uv_to_direction(pixel_centres_uv(height, width))

    def clamp_pixel(self, x: np.ndarray, y: np.ndarray, height: int, width: int):
        """Integer pixel indices for bilinear taps at continuous pixel coordinates (x, y).

        Returns the four columns/rows (x0, x1, y0, y1) and weights (fx, fy). The default clamps to
        the image; the lat-long map wraps in x and the cube clamps within each face.
        """
        x0, y0, fx, fy = bilinear_split(x, y)
        x1 = np.clip(x0 + 1, 0, width - 1)
        y1 = np.clip(y0 + 1, 0, height - 1)
        x0 = np.clip(x0, 0, width - 1)
        y0 = np.clip(y0, 0, height - 1)
        return x0, x1, y0, y1, fx, fy
