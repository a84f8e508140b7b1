"""Shared pieces of the two disk-shaped projections (angular map and mirror ball)."""

from __future__ import annotations

import numpy as np


def uv_to_disk(uv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x, y, r): x = 2u - 1 to the right, y = 1 - 2v up, r = sqrt(x^2 + y^2)."""
    uv = np.asarray(uv, dtype=np.float64)
    x = 2.0 * uv[..., 0] - 1.0
    y = 1.0 - 2.0 * uv[..., 1]
    return x, y, np.hypot(x, y)


def disk_to_uv(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.stack([(x + 1.0) * 0.5, (1.0 - y) * 0.5], axis=-1)


def azimuth_unit(dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(cos phi, sin phi) of the directions' projection on the xy plane; (1, 0) on the z axis."""
    rho = np.hypot(dirs[..., 0], dirs[..., 1])
    safe = rho > 1e-300
    inv = np.where(safe, 1.0 / np.where(safe, rho, 1.0), 0.0)
    return np.where(safe, dirs[..., 0] * inv, 1.0), dirs[..., 1] * inv


def pixels_touching_disk(height: int, width: int) -> np.ndarray:
    """(H, W) mask of the pixels any part of which lies inside the unit disk."""
    x0 = 2.0 * np.arange(width) / width - 1.0
    x1 = x0 + 2.0 / width
    y1 = 1.0 - 2.0 * np.arange(height) / height
    y0 = y1 - 2.0 / height
    nx = np.where(x1 < 0, x1, np.where(x0 > 0, x0, 0.0))  # nearest point of each pixel to 0
    ny = np.where(y1 < 0, y1, np.where(y0 > 0, y0, 0.0))
    return np.hypot(nx[None, :], ny[:, None]) < 1.0


def disk_solid_angles(height: int, width: int, density, subsamples: int = 8,
                      valid: np.ndarray | None = None) -> np.ndarray:
    """Integrate `density(r)` (sr per unit disk area) over the part of each pixel inside the
    unit disk.

    Midpoint quadrature with `subsamples`^2 points per pixel. Pixels outside `valid` get 0; by
    default those whose centre lies outside the disk.
    """
    s = subsamples
    offsets = (np.arange(s) + 0.5) / s
    cols = (np.arange(width)[:, None] + offsets[None, :]).ravel() / width
    rows = (np.arange(height)[:, None] + offsets[None, :]).ravel() / height
    x = 2.0 * cols - 1.0
    y = 1.0 - 2.0 * rows
    r = np.hypot(x[None, :], y[:, None])
    d = np.where(r <= 1.0, density(np.minimum(r, 1.0)), 0.0)
    pixel_area = (2.0 / width) * (2.0 / height)
    omega = d.reshape(height, s, width, s).mean(axis=(1, 3)) * pixel_area
    if valid is None:
        xc = 2.0 * (np.arange(width) + 0.5) / width - 1.0
        yc = 1.0 - 2.0 * (np.arange(height) + 0.5) / height
        valid = np.hypot(xc[None, :], yc[:, None]) <= 1.0
    return np.where(valid, omega, 0.0)
