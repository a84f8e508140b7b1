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

    def shape_for(self, size: int) -> tuple[int, int]:
        """(H, W) of a map `size` pixels high (a face size for the cube)."""
        return size, int(round(size * self.aspect))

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
